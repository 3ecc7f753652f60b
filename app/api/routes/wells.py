"""Wells: CRUD with keyset pagination, filters and sorting; CSV import, export and template."""

from __future__ import annotations

import functools
import json
from typing import Annotated, Any

from fastapi import APIRouter, Body, Query, Request, Response
from fastapi.responses import PlainTextResponse
from pydantic import ValidationError
from sqlmodel import Session, String, cast, col, select

from app.api.deps import (
    IdempotencyKey,
    SessionDep,
    SettingsDep,
    WellIdPath,
    body_hash,
    idempotent,
)
from app.api.paging import Order, decode_token, encode_token
from app.api.raw_json import json_response, with_member
from app.csv_io import CsvImportError, csv_to_wells, template_csv, wells_to_csv
from app.models import Well, json_text, utcnow
from app.problems import Problem, validation_errors
from app.schemas import (
    SortKey,
    WellCreate,
    WellPage,
    WellPublic,
)

router = APIRouter(prefix="/wells", tags=["wells"])

_ORDERS = {
    "id": Order("id", col(Well.id), col(Well.id)),
    "name": Order("name", col(Well.name), col(Well.id)),
    "loss": Order("loss", col(Well.loss_percent), col(Well.id), nullable=True),
    "-loss": Order("-loss", col(Well.loss_percent), col(Well.id), True, True),
    "saving": Order("saving", col(Well.yearly_saving), col(Well.id), nullable=True),
    "-saving": Order("-saving", col(Well.yearly_saving), col(Well.id), True, True),
}
_SORT_VALUES = {
    "id": lambda w: w.id,
    "name": lambda w: w.name,
    "loss": lambda w: w.loss_percent,
    "saving": lambda w: w.yearly_saving,
}
CSV_MEDIA = "text/csv; charset=utf-8"


def get_well(session: Session, well_id: int) -> Well:
    well = session.get(Well, well_id)
    if well is None:
        raise Problem(404, f"well {well_id} does not exist")
    return well


def _public(well: Well) -> dict:
    return WellPublic.model_validate(well, from_attributes=True).model_dump(mode="json")


def _filtered(query, name: str | None, field: str | None, tag: str | None):
    if name:
        query = query.where(col(Well.name).icontains(name, autoescape=True))
    if field:
        query = query.where(Well.field == field)
    if tag:
        # tags is a JSON list; match the quoted element so "ab" does not match "abc".
        query = query.where(cast(Well.tags, String).contains(f'"{tag}"', autoescape=True))
    return query


@router.get("", response_model=WellPage, summary="List wells (paginated)")
def list_wells(
    session: SessionDep,
    page_size: Annotated[int, Query(ge=1, le=500)] = 50,
    page_token: Annotated[str | None, Query(description="From next_page_token")] = None,
    sort: SortKey = "id",
    name: Annotated[str | None, Query(description="Name contains (case-insensitive)")] = None,
    field: Annotated[str | None, Query(description="Oil field equals")] = None,
    tag: Annotated[str | None, Query(description="Has this tag")] = None,
) -> Response:
    order = _ORDERS[sort]
    filters = {"name": name, "field": field, "tag": tag}
    query = _filtered(select(*_LISTED), name, field, tag)
    if page_token:
        query = query.where(order.after(*decode_token(page_token, order, filters)))
    rows = session.exec(query.order_by(*order.order_by()).limit(page_size + 1)).all()
    items, more = rows[:page_size], len(rows) > page_size
    token = None
    if more:
        last = items[-1]
        value = _SORT_VALUES[sort.lstrip("-")](last)
        token = encode_token(order, filters, order.row_key(value, last.id))
    return json_response(_well_page_json(tuple(map(_frozen, items)), token))


# The list reads every WellPublic column and the configuration as its stored JSON text.
_LISTED_FIELDS = tuple(name for name in WellPublic.model_fields if name != "config")
_LISTED = (*(getattr(Well, name) for name in _LISTED_FIELDS),
           json_text(Well.config).label("config_json"))  # fmt: skip


def _frozen(row) -> tuple:
    return tuple(tuple(value) if isinstance(value, list) else value for value in row)  # tags


@functools.lru_cache(maxsize=16)
def _well_page_json(items: tuple[tuple, ...], token: str | None) -> str:
    """A page of wells: a pure function of its rows, so repeated listings between two changes
    of those wells are not built again."""
    listed = ",".join(_public_json(item) for item in items)
    return f'{{"items":[{listed}],"next_page_token":{json.dumps(token)}}}'


def _public_json(item: tuple) -> str:
    *values, config = item
    fields = {**dict(zip(_LISTED_FIELDS, values, strict=True)), "config": {}}
    head = WellPublic.model_validate(fields).model_dump_json(exclude={"config"})
    return with_member(head, "config", config)


@router.post("", status_code=201, response_model=WellPublic, summary="Create a well")
def create_well(
    body: WellCreate,
    request: Request,
    session: SessionDep,
    idempotency_key: IdempotencyKey = None,
):
    def produce():
        well = Well(**_stored(body))
        session.add(well)
        session.flush()
        return 201, _public(well), f"/api/v1/wells/{well.id}"

    return idempotent(request, session, idempotency_key, body_hash(body), produce)


def _stored(body: WellCreate) -> dict:
    """Table values: the whole configuration plus its name, field and tags for filtering."""
    return {
        "name": body.name,
        "field": body.field,
        "tags": body.tags,
        "config": body.model_dump(mode="json"),
    }


@router.get("/template.csv", response_class=PlainTextResponse, summary="CSV import template")
async def csv_template() -> Response:
    headers = {"Content-Disposition": 'attachment; filename="wells-template.csv"'}
    return Response(template_csv(), media_type=CSV_MEDIA, headers=headers)


@router.get("/export.csv", response_class=PlainTextResponse, summary="Export wells as CSV")
def export_csv(
    session: SessionDep,
    name: str | None = None,
    field: str | None = None,
    tag: str | None = None,
) -> Response:
    wells = session.exec(_filtered(select(Well), name, field, tag).order_by(col(Well.id))).all()
    text = wells_to_csv(w.config for w in wells)
    headers = {"Content-Disposition": 'attachment; filename="wells.csv"'}
    return Response(text, media_type=CSV_MEDIA, headers=headers)


@router.post(
    "/import",
    status_code=201,
    summary="Import wells from CSV (body: text/csv, columns as in template.csv)",
    openapi_extra={
        "requestBody": {"content": {"text/csv": {"schema": {"type": "string"}}}, "required": True}
    },
)
async def import_csv(
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    idempotency_key: IdempotencyKey = None,
):
    raw = await request.body()
    try:
        wells = csv_to_wells(raw.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise Problem(415, "the CSV body must be UTF-8 text") from None
    except CsvImportError as exc:
        raise Problem(422, str(exc), title="Validation failed", errors=exc.errors) from None
    if len(wells) > settings.max_batch_size:
        raise Problem(413, f"{len(wells)} rows exceed BDS_MAX_BATCH_SIZE {settings.max_batch_size}")

    def produce():
        rows = [Well(**_stored(w)) for w in wells]
        session.add_all(rows)
        session.flush()
        return 201, {"created": len(rows), "ids": [w.id for w in rows]}, None

    return idempotent(request, session, idempotency_key, body_hash(raw), produce)


@router.get("/{well_id}", response_model=WellPublic, summary="One well")
def read_well(well_id: WellIdPath, session: SessionDep) -> dict:
    return _public(get_well(session, well_id))


def _save(session: Session, well: Well, values: dict) -> dict:
    for key, value in values.items():
        setattr(well, key, value)
    well.version += 1
    well.updated_at = utcnow()
    session.add(well)
    session.commit()
    session.refresh(well)
    return _public(well)


@router.put("/{well_id}", response_model=WellPublic, summary="Replace a well")
def replace_well(well_id: WellIdPath, body: WellCreate, session: SessionDep) -> dict:
    return _save(session, get_well(session, well_id), _stored(body))


@router.patch(
    "/{well_id}",
    response_model=WellPublic,
    summary="Update part of a well (JSON merge patch of the configuration, RFC 7396)",
)
def patch_well(
    well_id: WellIdPath,
    session: SessionDep,
    patch: Annotated[dict[str, Any], Body(description="Partial WellConfig; null resets")],
) -> dict:
    well = get_well(session, well_id)
    return _save(session, well, _stored(_validated(merge_patch(well.config, patch))))


def merge_patch(target, patch):
    """RFC 7396: objects merge recursively, ``null`` removes the member, anything else replaces."""
    if not isinstance(patch, dict):
        return patch
    merged = dict(target) if isinstance(target, dict) else {}
    for key, value in patch.items():
        if value is None:
            merged.pop(key, None)
        else:
            merged[key] = merge_patch(merged.get(key), value)
    return merged


def _validated(config: dict) -> WellCreate:
    try:
        return WellCreate.model_validate(config)
    except ValidationError as exc:
        errors = validation_errors(exc.errors(), ("body",))
        raise Problem(
            422, "invalid configuration", title="Validation failed", errors=errors
        ) from None


@router.delete("/{well_id}", status_code=204, summary="Delete a well (results keep snapshots)")
def delete_well(well_id: WellIdPath, session: SessionDep) -> Response:
    session.delete(get_well(session, well_id))
    session.commit()
    return Response(status_code=204)
