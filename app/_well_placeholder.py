"""Stand-in for ``bds_model.well`` until it lands; imported only by :mod:`app.schemas`.

Same shape as the planned module: a pydantic ``WellConfig`` with sections
unit/motor/drive/gearbox/load/economics, ``well_to_scenario(config)`` and ``example_wells()``.
Field bounds and units come from :data:`bds_model.scenario.PARAMETER_BOUNDS`.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, create_model

from bds_model.scenario import PARAMETER_BOUNDS, Scenario

_SECTIONS = {
    "motor": ("P_H", "n0", "nH", "lambda_k", "J_es"),
    "drive": ("D1", "D2", "Ld", "E", "A", "z", "mu", "gamma", "F0", "rho", "mu_b", "d_b1"),
    "gearbox": ("i_box", "eta_box", "d_b2"),
    "unit": ("J_b0", "J_b1", "omega_J", "phi_J", "theta_c0"),
    "load": ("M0", "M1", "M2", "omega_f"),
}


def _bounded_field(name: str):
    low, high, low_inclusive, unit, description = PARAMETER_BOUNDS[name]
    bounds = {"ge" if low_inclusive else "gt": low, "le": high}
    kind = int if name == "z" else float
    default = kind(getattr(Scenario, name))
    return kind, Field(default, description=f"{description} [{unit}]", **bounds)


def _section_model(section: str, names: tuple[str, ...]) -> type[BaseModel]:
    fields = {name: _bounded_field(name) for name in names}
    return create_model(
        f"{section.capitalize()}Section", __config__=ConfigDict(extra="forbid"), **fields
    )


class EconomicsSection(BaseModel):
    model_config = ConfigDict(extra="forbid")
    price_per_kwh: float = Field(0.1, ge=0, le=10, description="Electricity price [currency/kWh]")
    hours_per_year: float = Field(8000, gt=0, le=8784, description="Running hours per year [h]")


MotorSection = _section_model("motor", _SECTIONS["motor"])
DriveSection = _section_model("drive", _SECTIONS["drive"])
GearboxSection = _section_model("gearbox", _SECTIONS["gearbox"])
UnitSection = _section_model("unit", _SECTIONS["unit"])
LoadSection = _section_model("load", _SECTIONS["load"])


class WellConfig(BaseModel):
    """One well's belt drive, SI units except motor speeds [rpm]."""

    model_config = ConfigDict(extra="forbid")
    name: str = Field("well", min_length=1, max_length=200)
    unit: UnitSection = Field(default_factory=UnitSection)
    motor: MotorSection = Field(default_factory=MotorSection)
    drive: DriveSection = Field(default_factory=DriveSection)
    gearbox: GearboxSection = Field(default_factory=GearboxSection)
    load: LoadSection = Field(default_factory=LoadSection)
    economics: EconomicsSection = Field(default_factory=EconomicsSection)


def well_to_scenario(config: WellConfig) -> Scenario:
    flat: dict = {}
    for section in _SECTIONS:
        flat.update(getattr(config, section).model_dump())
    return Scenario(**flat, name=config.name)


def example_wells() -> list[WellConfig]:
    return [
        WellConfig(name="example-table1"),
        WellConfig(name="example-heavy", load={"M2": 7200.0}, drive={"F0": 2500.0}),
    ]
