"""Wells as CSV: one row per well, config flattened to ``section.parameter`` columns.

``tags`` are joined with ``;``; values that are not scalars (tables, series) are JSON in the
cell. Empty cells take the schema default on import.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable

from pydantic import ValidationError

from app.schemas import WellConfig, WellCreate, example_wells

META_COLUMNS = ("name", "field", "tags")


def flatten(data: dict, prefix: str = "") -> dict[str, object]:
    """``{"drive": {"D1": 0.17}}`` -> ``{"drive.D1": 0.17}``; leaves lists as they are."""
    flat: dict[str, object] = {}
    for key, value in data.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict) and value:
            flat.update(flatten(value, f"{path}."))
        else:
            flat[path] = value
    return flat


def unflatten(flat: dict[str, object]) -> dict:
    nested: dict = {}
    for path, value in flat.items():
        *parents, leaf = path.split(".")
        node = nested
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return nested


def config_columns() -> list[str]:
    """The config columns, in the schema's order (from a default configuration)."""
    template = example_wells()[0].model_dump(mode="json")
    return [c for c in flatten(template) if c not in META_COLUMNS]


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, list | dict):
        return json.dumps(value, separators=(",", ":"))
    return str(value)


def wells_to_csv(wells: Iterable[dict]) -> str:
    """CSV text of wells given as ``{"name", "field", "tags", "config"}`` dicts."""
    columns = config_columns()
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([*META_COLUMNS, *columns])
    for well in wells:
        flat = flatten(well["config"])
        meta = [well["name"], well.get("field", ""), ";".join(well.get("tags", []))]
        writer.writerow([*meta, *(_cell(flat.get(c)) for c in columns)])
    return out.getvalue()


def template_csv() -> str:
    """Header plus the example wells, as a starting point for an import."""
    rows = [
        {"name": getattr(c, "name", f"well-{i}"), "field": "", "tags": [], "config": c.model_dump()}
        for i, c in enumerate(example_wells(), start=1)
    ]
    return wells_to_csv(rows)


class CsvImportError(ValueError):
    """Rows that failed validation; ``errors`` has pydantic-style entries with the row number."""

    def __init__(self, errors: list[dict]):
        super().__init__(f"{len(errors)} invalid cell(s)")
        self.errors = errors


def _parse_cell(text: str):
    text = text.strip()
    if text[:1] in "[{":
        try:
            return json.loads(text)
        except json.JSONDecodeError:
            return text
    return text


def _row_to_well(row: dict[str, str]) -> WellCreate:
    config_cells = {
        k: _parse_cell(v)
        for k, v in row.items()
        if k not in META_COLUMNS and k is not None and v is not None and v.strip()
    }
    config = unflatten(config_cells)
    if "name" in WellConfig.model_fields:
        config["name"] = row.get("name", "")
    tags = [t.strip() for t in (row.get("tags") or "").split(";") if t.strip()]
    return WellCreate(
        name=row.get("name") or "", field=row.get("field") or "", tags=tags, config=config
    )


def csv_to_wells(text: str) -> list[WellCreate]:
    """Validated wells from CSV text; raises :class:`CsvImportError` listing every bad cell."""
    reader = csv.DictReader(io.StringIO(text))
    if not reader.fieldnames or "name" not in reader.fieldnames:
        raise CsvImportError([{"loc": ["body", "header"], "msg": "a 'name' column is required"}])
    wells, errors = [], []
    for line, row in enumerate(reader, start=2):
        try:
            wells.append(_row_to_well(row))
        except ValidationError as exc:
            for error in exc.errors():
                column = ".".join(str(p) for p in error["loc"] if p != "config")
                errors.append(
                    {
                        "loc": ["body", f"line {line}", column],
                        "msg": error["msg"],
                        "type": error["type"],
                    }
                )
    if errors:
        raise CsvImportError(errors)
    return wells
