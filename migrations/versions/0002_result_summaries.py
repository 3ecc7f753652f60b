"""Result payloads in their own table; summary columns of results and wells; jobs by well.

Read paths (fleet, well list, batch status, compare) read only summary columns: the payload
moves to ``result_payloads`` (JSON text), read by the result and chart endpoints alone, and
wells get copies of the configuration values the fleet table shows. Existing rows are filled
from their payloads and configurations.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-20 10:00:00.000000
"""

import json
import math
from collections.abc import Sequence

import sqlalchemy as sa
import sqlmodel
from alembic import op

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

NEW_COLUMNS = {
    "status": sqlmodel.sql.sqltypes.AutoString(length=32),
    "yearly_saving_low": sa.Float(),
    "yearly_saving_high": sa.Float(),
    "model_version": sqlmodel.sql.sqltypes.AutoString(length=32),
    "current_centre_distance": sa.Float(),
    "recommendation": sa.JSON(),
}
results = sa.table(
    "results",
    sa.column("id", sa.Integer),
    sa.column("job_id", sa.String),
    sa.column("payload", sa.JSON),
    *(sa.column(name, type_) for name, type_ in NEW_COLUMNS.items()),
)
WELL_COLUMNS = {
    "unit_designation": sqlmodel.sql.sqltypes.AutoString(length=200),
    "motor_rated_power": sa.Float(),
    "measured_centre_distance": sa.Float(),
    "currency": sqlmodel.sql.sqltypes.AutoString(length=16),
}
wells = sa.table(
    "wells",
    sa.column("id", sa.Integer),
    sa.column("config", sa.JSON),
    *(sa.column(name, type_) for name, type_ in WELL_COLUMNS.items()),
)
payloads = sa.table(
    "result_payloads", sa.column("job_id", sa.String), sa.column("payload_json", sa.Text)
)


def upgrade() -> None:
    with op.batch_alter_table("jobs", schema=None) as batch_op:
        batch_op.create_index("ix_jobs_well_created", ["well_id", "created_at"], unique=False)
    with op.batch_alter_table("wells", schema=None) as batch_op:
        for name, type_ in WELL_COLUMNS.items():
            batch_op.add_column(sa.Column(name, type_, nullable=True))
    _fill_well_columns()
    with op.batch_alter_table("results", schema=None) as batch_op:
        for name, type_ in NEW_COLUMNS.items():
            batch_op.add_column(sa.Column(name, type_, nullable=True))
    # The foreign key comes last: SQLite alters `results` by copying it into a new table and
    # dropping the old one, and that drop would cascade to every payload already copied.
    op.create_table(
        "result_payloads",
        sa.Column("job_id", sa.String(length=32), nullable=False),
        sa.Column("payload_json", sa.Text(), nullable=False),
        sa.PrimaryKeyConstraint("job_id"),
    )
    _move_payloads()
    with op.batch_alter_table("results", schema=None) as batch_op:
        batch_op.drop_column("payload")
    with op.batch_alter_table("result_payloads", schema=None) as batch_op:
        batch_op.create_foreign_key(
            "fk_result_payloads_job_id_results", "results", ["job_id"], ["job_id"],
            ondelete="CASCADE",
        )  # fmt: skip


def _fill_well_columns() -> None:
    bind = op.get_bind()
    for well_id, config in bind.execute(sa.select(wells.c.id, wells.c.config)).all():
        section = lambda name, c=config or {}: c.get(name) or {}  # noqa: E731
        values = {
            "unit_designation": section("unit").get("designation"),
            "motor_rated_power": section("motor").get("rated_power"),
            "measured_centre_distance": section("setting").get("centre_distance"),
            "currency": section("economics").get("currency"),
        }
        bind.execute(wells.update().where(wells.c.id == well_id).values(**values))


def _move_payloads() -> None:
    """Copy every payload as text and fill the new summary columns from it (one row at a time:
    a payload can be large)."""
    bind = op.get_bind()
    ids = [row.id for row in bind.execute(sa.select(results.c.id))]
    for result_id in ids:
        job_id, payload = bind.execute(
            sa.select(results.c.job_id, results.c.payload).where(results.c.id == result_id)
        ).one()
        payload = payload or {}
        text = json.dumps(payload, separators=(",", ":"))
        bind.execute(payloads.insert().values(job_id=job_id, payload_json=text))
        bind.execute(
            results.update().where(results.c.id == result_id).values(**_summary_columns(payload))
        )


def _summary_columns(payload: dict) -> dict:
    """The new columns as of this revision (frozen here: later code may change the app's)."""
    summary = payload.get("summary") or {}
    if payload.get("kind") == "recommend":
        recommendation = payload.get("result")
    else:
        recommendation = ((payload.get("sections") or {}).get("recommend") or {}).get("result")
    figures = None
    if isinstance(recommendation, dict):
        figures = {k: v for k, v in recommendation.items() if k != "points"}
        figures["points_evaluated"] = len(recommendation.get("points") or [])

    def number(value):
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        return float(value) if ok and math.isfinite(value) else None

    def text(value):
        return None if value is None else str(value)

    return {
        "status": text(summary.get("status")),
        "yearly_saving_low": number(summary.get("yearly_saving_low")),
        "yearly_saving_high": number(summary.get("yearly_saving_high")),
        "model_version": text(summary.get("model_version")),
        "current_centre_distance": number((figures or {}).get("current_centre_distance")),
        "recommendation": figures,
    }


def downgrade() -> None:
    with op.batch_alter_table("results", schema=None) as batch_op:
        batch_op.add_column(sa.Column("payload", sa.JSON(), nullable=True))
    bind = op.get_bind()
    for job_id, text in bind.execute(sa.select(payloads.c.job_id, payloads.c.payload_json)):
        bind.execute(
            results.update().where(results.c.job_id == job_id).values(payload=json.loads(text))
        )
    bind.execute(results.update().where(results.c.payload.is_(None)).values(payload={}))
    op.drop_table("result_payloads")  # before `results` is copied (see upgrade)
    with op.batch_alter_table("results", schema=None) as batch_op:
        batch_op.alter_column("payload", existing_type=sa.JSON(), nullable=False)
        for name in reversed(NEW_COLUMNS):
            batch_op.drop_column(name)
    # Not in batch mode: copying `wells` and dropping the old table would set every well_id
    # referring to it to NULL (ON DELETE SET NULL); SQLite >= 3.35 drops columns in place.
    for name in reversed(WELL_COLUMNS):
        op.drop_column("wells", name)
    with op.batch_alter_table("jobs", schema=None) as batch_op:
        batch_op.drop_index("ix_jobs_well_created")
