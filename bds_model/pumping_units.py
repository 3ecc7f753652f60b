"""Conventional pumping-unit geometry presets from ``data/pumping_units.csv``.

Source of the table: Guo, Lyons & Ghalambor, *Petroleum Production Engineering*, Table 12.1
(conventional units, API geometry letters in inches). The API designation C-114D-133-54 reads:
conventional unit, peak gearbox torque rating 114 thousand in·lbf, double-reduction gearbox,
polished-rod (structural) rating 13 300 lbf, maximum stroke 54 in; the ratings below come from
the designation.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from functools import cache
from importlib import resources

from .units import INCH, POUND_FORCE

_DESIGNATION = re.compile(r"^C-(\d+)([A-Z]?)-(\d+)-(\d+)$")


@dataclass(frozen=True)
class PumpingUnitGeometry:
    """API geometry and ratings of one conventional (Class I) unit, SI.

    Attributes
    ----------
    designation : str
        API designation, e.g. ``"C-114D-133-54"``.
    A, C, I, P, H, G : float
        Beam front, beam rear, crankshaft-to-saddle horizontal offset, pitman, saddle-bearing
        height and crankshaft height [m].
    crank_holes : tuple of float
        Crank radii of the wrist-pin holes, largest first [m]; empty when the table has none.
    structural_unbalance : float or None
        Cs, the polished-rod force needed to hold the beam level with the pitmen disconnected [N].
    gearbox_rating : float
        Peak torque rating of the gear reducer [N·m].
    structural_rating : float
        Polished-rod load rating [N].
    max_stroke : float
        Rated maximum stroke [m].
    """

    designation: str
    A: float
    C: float
    I: float
    P: float
    H: float
    G: float
    crank_holes: tuple[float, ...]
    structural_unbalance: float | None
    gearbox_rating: float
    structural_rating: float
    max_stroke: float


def _ratings(designation: str) -> tuple[float, float, float]:
    match = _DESIGNATION.match(designation)
    if match is None:
        raise ValueError(f"{designation!r} is not a conventional-unit designation C-xxxD-yyy-zz")
    torque_kin_lbf, _, load_hundreds_lbf, stroke_in = match.groups()
    return (
        float(torque_kin_lbf) * 1e3 * INCH * POUND_FORCE,
        float(load_hundreds_lbf) * 100 * POUND_FORCE,
        float(stroke_in) * INCH,
    )


def _parse_row(row: dict[str, str]) -> PumpingUnitGeometry:
    name = row["designation"].strip()
    holes = tuple(float(r) * INCH for r in row["R_holes"].split("/") if r.strip())
    cs = row["Cs"].strip()
    letters = {key: float(row[key]) * INCH for key in ("A", "C", "I", "P", "H", "G")}
    gearbox_rating, structural_rating, max_stroke = _ratings(name)
    return PumpingUnitGeometry(
        name,
        **letters,
        crank_holes=holes,
        structural_unbalance=float(cs) * POUND_FORCE if cs else None,
        gearbox_rating=gearbox_rating,
        structural_rating=structural_rating,
        max_stroke=max_stroke,
    )


@cache
def _table() -> dict[str, PumpingUnitGeometry]:
    text = resources.files("bds_model").joinpath("data/pumping_units.csv").read_text()
    lines = [line for line in text.splitlines() if line.strip() and not line.startswith("#")]
    return {unit.designation: unit for unit in map(_parse_row, csv.DictReader(lines))}


def pumping_unit_names() -> list[str]:
    """Designations available as presets (Guo, Lyons & Ghalambor, Table 12.1)."""
    return list(_table())


def pumping_unit(designation: str) -> PumpingUnitGeometry:
    """Geometry and ratings of a preset unit (Guo, Lyons & Ghalambor, Table 12.1)."""
    try:
        return _table()[designation.strip()]
    except KeyError:
        raise ValueError(
            f"unknown pumping unit {designation!r}; presets: {pumping_unit_names()}"
        ) from None
