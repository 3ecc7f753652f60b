"""View data of the browser pages: fleet rows, editor fields, compare tables.

Functions over table rows (summary columns, never payloads), so the HTML routes in
:mod:`app.pages` stay thin. Everything is SI here; the templates and ``static/js`` format it
for display.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from functools import cache

from sqlalchemy import and_, func
from sqlmodel import Session, col, select

from app.models import Job, Result, Well, json_text
from app.results import recommendation_of  # noqa: F401  (the pages' import of it)
from app.schemas import WellConfig
from bds_model.cards import card_shape_names
from bds_model.field_tension import belt_section_names
from bds_model.units import BASE_UNITS, UNITS

# Display unit of each quantity in the editor's two unit systems (values are converted in the
# browser with the factors below; the API receives {"value", "unit"} and converts again).
DISPLAY_UNITS: dict[str, dict[str, str]] = {
    "si": {
        "length": "m", "force": "N", "moment": "N*m", "power": "kW",
        "rotational_speed": "rpm", "inertia": "kg*m^2", "mass_per_length": "kg/m",
        "angle": "deg", "time": "ms",
    },
    "field": {
        "length": "in", "force": "lbf", "moment": "in*lbf", "power": "hp",
        "rotational_speed": "rpm", "inertia": "lbm*ft^2", "mass_per_length": "lbm/ft",
        "angle": "deg", "time": "ms",
    },
}  # fmt: skip
EDITED_SECTIONS = ("unit", "motor", "drive", "gearbox", "setting", "economics")
LOAD_KINDS = ("synthetic", "card_shape")
FLEET_COLUMNS = (
    "id", "name", "field", "unit", "motor_kw", "current_centre_distance_mm", "loss_percent",
    "recommended_centre_distance_mm", "move_mm", "yearly_saving", "currency", "status", "warnings",
)  # fmt: skip


# ---- fleet table ------------------------------------------------------------------------------
@dataclass(frozen=True)
class FleetRow:
    """One well of the fleet table (SI: lengths [m], power [W], saving [currency/yr])."""

    id: int
    name: str
    field: str
    unit: str
    motor_power: float
    current_centre_distance: float | None
    loss_percent: float | None
    recommended_centre_distance: float | None
    move: float | None
    yearly_saving: float | None
    currency: str
    status: str
    job_id: str | None
    warnings: tuple[str, ...] = field(default_factory=tuple)
    # The latest recommendation's verdict (tighten, loosen, ok, ...), None before it had one.
    recommendation_status: str | None = None

    def csv_values(self) -> list:
        mm = _mm
        return [
            self.id, self.name, self.field, self.unit, self.motor_power / 1e3,
            mm(self.current_centre_distance), self.loss_percent,
            mm(self.recommended_centre_distance), mm(self.move), self.yearly_saving,
            self.currency, self.status, " | ".join(self.warnings),
        ]  # fmt: skip


def _mm(value: float | None) -> float | None:
    return None if value is None else round(value * 1e3, 3)


def _latest_job_per_well():
    newest = (
        select(Job.well_id, func.max(Job.created_at).label("created_at"))
        .where(col(Job.well_id).is_not(None))
        .group_by(Job.well_id)
        .subquery()
    )
    return (
        select(Job.well_id, Job.id, Job.status)
        .join(newest, and_(Job.well_id == newest.c.well_id, Job.created_at == newest.c.created_at))
        .subquery()
    )


def _fleet_query():
    """The fleet table's query: the wells' fleet columns, their latest job and the summary
    columns of their latest result (never a configuration or a payload)."""
    latest = _latest_job_per_well()
    return (
        select(*_FLEET_COLUMNS.values(), latest.c.id, latest.c.status)
        .outerjoin(latest, latest.c.well_id == Well.id)
        .outerjoin(Result, col(Result.job_id) == col(Well.latest_job_id))
        .order_by(col(Well.id))
    )


_FLEET_COLUMNS = {
    "id": Well.id, "name": Well.name, "field": Well.field, "unit": Well.unit_designation,
    "motor_power": Well.motor_rated_power, "measured": Well.measured_centre_distance,
    "currency": Well.currency, "loss_percent": Result.loss_percent,
    "current": Result.current_centre_distance,
    "recommended_centre_distance": Result.recommended_centre_distance,
    "move": Result.centre_distance_move, "yearly_saving": Result.yearly_saving,
    "recommendation_status": Result.status,
    "warnings": json_text(Result.warnings),  # decoded only when a row is built
}  # fmt: skip
_FLEET_QUERY = _fleet_query()  # built once: constructing it costs as much as running it


def fleet_records(session: Session) -> tuple[tuple, ...]:
    """The fleet table's rows as plain values (warnings still JSON text): cheap to fetch,
    hash and compare, so the fleet page can be rendered once per change of them."""
    return tuple(tuple(row) for row in session.connection().execute(_FLEET_QUERY))


def rows_of(records: tuple[tuple, ...]) -> list[FleetRow]:
    """Fleet rows of :func:`fleet_records`."""
    by_well = {record[0]: record for record in records}  # a tie on the newest job: one of them
    return [_fleet_row(dict(zip(_FLEET_COLUMNS, record, strict=False)), *record[-2:])
            for record in by_well.values()]  # fmt: skip


def fleet_rows(session: Session) -> list[FleetRow]:
    """Every well with its latest job's state and latest result's figures (one query)."""
    return rows_of(fleet_records(session))


def _fleet_row(values: dict, job_id: str | None, job_status: str | None) -> FleetRow:
    measured, current = values.pop("measured"), values.pop("current")
    unit, power, currency = values.pop("unit"), values.pop("motor_power"), values.pop("currency")
    warnings = values.pop("warnings")
    return FleetRow(
        **values,
        unit=unit or "",
        motor_power=power or 0.0,
        currency=currency or "",
        current_centre_distance=current or measured,
        status=job_status or "not analysed",
        job_id=job_id,
        warnings=tuple(json.loads(warnings)) if warnings else (),
    )


def matches(row: FleetRow, query: str) -> bool:
    """The fleet filter: ``query`` in the name, field, unit or status (case-insensitive)."""
    text = " ".join((row.name, row.field, row.unit, row.status)).lower()
    return query.strip().lower() in text


def fleet_csv(rows: list[FleetRow]) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(FLEET_COLUMNS)
    for row in rows:
        writer.writerow(["" if v is None else v for v in row.csv_values()])
    return out.getvalue()


# ---- editor fields ----------------------------------------------------------------------------
@dataclass(frozen=True)
class EditorField:
    """One input of the well editor; ``path`` is the dotted key in the WellConfig."""

    path: str
    label: str
    description: str
    kind: str  # "number", "integer", "text" or "choice"
    value: object
    quantity: str = ""
    base_unit: str = ""
    optional: bool = False
    choices: tuple[str, ...] = ()
    factors: dict = field(default_factory=dict)  # unit system -> (unit, factor to base)

    @property
    def input_id(self) -> str:
        return "f-" + self.path.replace(".", "-")


@dataclass(frozen=True)
class EditorSection:
    name: str
    title: str
    fields: tuple[EditorField, ...]


@cache
def _schema() -> dict:
    return WellConfig.model_json_schema()


def _unit_factors(quantity: str) -> dict:
    factors = {}
    for system, units in DISPLAY_UNITS.items():
        symbol = units.get(quantity)
        info = UNITS.get(quantity, {}).get(symbol) if symbol else None
        factors[system] = (symbol, info.factor) if info else (BASE_UNITS.get(quantity, ""), 1.0)
    return factors


# Text fields whose values come from a fixed list the schema only names in its description.
_CHOICES = {"belt_section": belt_section_names, "shape": card_shape_names}


def _field(path: str, name: str, spec: dict, value) -> EditorField | None:
    options = spec.get("anyOf")
    optional = bool(options) and any(o.get("type") == "null" for o in options)
    inner = next((o for o in options if o.get("type") != "null"), spec) if options else spec
    kind = {"number": "number", "integer": "integer", "string": "text"}.get(inner.get("type"))
    choices = tuple(inner.get("enum") or (_CHOICES[name]() if name in _CHOICES else ()))
    if choices:
        kind = "choice"
    if kind is None:
        return None
    quantity = inner.get("quantity", "")
    return EditorField(
        path=f"{path}.{name}",
        label=spec.get("title") or inner.get("title") or name,
        description=inner.get("description") or spec.get("description", ""),
        kind=kind,
        value=value,
        quantity=quantity,
        base_unit=inner.get("unit", ""),
        optional=optional,
        choices=choices,
        factors=_unit_factors(quantity) if quantity else {},
    )


def _section(name: str, ref: str, values: dict, title: str | None = None) -> EditorSection:
    schema = _schema()["$defs"][ref]
    fields = []
    for key, spec in schema["properties"].items():
        if key == "kind":
            continue
        item = _field(name, key, spec, values.get(key, spec.get("default")))
        if item is not None:
            fields.append(item)
    return EditorSection(name, title or schema.get("title", name), tuple(fields))


_SECTION_REFS = {
    "unit": ("UnitSection", "Pumping unit"),
    "motor": ("MotorSection", "Motor"),
    "drive": ("DriveSection", "V-belt drive"),
    "gearbox": ("GearboxSection", "Gearbox"),
    "setting": ("CurrentSetting", "Current setting"),
    "economics": ("Economics", "Economics"),
}
_LOAD_REFS = {"synthetic": "SyntheticLoad", "card_shape": "CardShapeLoad"}


def editor_sections(config: dict) -> list[EditorSection]:
    """The editable sections of a stored configuration (SI values) in page order."""
    return [
        _section(name, ref, config.get(name) or {}, title)
        for name, (ref, title) in _SECTION_REFS.items()
    ]


def load_sections(config: dict) -> list[EditorSection]:
    """One field set per editable load kind; the stored kind carries the stored values."""
    load = config.get("load") or {}
    return [
        _section("load", ref, load if load.get("kind") == kind else {}, kind.replace("_", " "))
        for kind, ref in _LOAD_REFS.items()
    ]


# ---- compare ----------------------------------------------------------------------------------
def flatten(config: dict, prefix: str = "") -> dict[str, object]:
    """Dotted keys of a nested configuration (lists kept whole)."""
    flat: dict[str, object] = {}
    for key, value in config.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten(value, f"{path}."))
        else:
            flat[path] = value
    return flat


def differing_fields(configs: list[dict]) -> list[tuple[str, list]]:
    """Configuration keys whose values differ between ``configs``, with each one's value."""
    flats = [flatten(c) for c in configs]
    keys = sorted({k for f in flats for k in f})
    rows = []
    for key in keys:
        values = [f.get(key) for f in flats]
        if any(v != values[0] for v in values[1:]):
            rows.append((key, values))
    return rows


def compare_labels(columns: list[tuple[Result, object]]) -> list[str]:
    """A distinct legend label per compared (result, snapshot): well, version, time."""
    labels = []
    for result, snapshot in columns:
        name = snapshot.name if snapshot else f"well {result.well_id}"
        version = f" v{snapshot.well_version}" if snapshot else ""
        label = f"{name}{version} ({result.created_at:%Y-%m-%d %H:%M:%S})"
        labels.append(label if label not in labels else f"{label} #{len(labels) + 1}")
    return labels
