"""The paper page's figures: each preset of :mod:`bds_model.presets` run through the model.

Each case runs into a payload in the shape the analysis tasks produce (``kind`` plus ``result``
or ``series``), drawn by the same :mod:`app.charts` builder as a well's report. Grids are coarse
on purpose (each figure takes about a second) and results are cached per process; the page
fetches the figures one at a time.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

import bds_model
from app import charts
from app.jobs.tasks import SIMULATION_SERIES, plain
from bds_model import presets

PAPER_FIDELITY = "paper"
# preset -> (analysis kind, what the paper shows, what the model draws here)
PAPER_FIGURES: dict[str, tuple[str, str, str]] = {
    "table1": ("simulate", "Table 1 drive", "speeds, belt tensions and slip angle, 2 load periods"),
    "sec323": ("amplitude_frequency", "Figs. 9-11", "θ1 amplitude, ω_f 2-30 rad/s up/down"),
    "sec325a": ("amplitude_frequency", "Fig. 17a", "the M2 = 4200 N·m member, 30 kW"),
    "sec325b": ("amplitude_frequency", "Fig. 17b", "the M1 = 4000 N·m member, 10 kW"),
    "sec41": ("energy_vs_preload", "Fig. 18", "η_ec and loss against F0 = 500-6000 N"),
    "sec42": ("energy_vs_load", "Fig. 19", "η_ec and loss against M2 = 2000-8000 N·m"),
}
FREQUENCIES = np.linspace(2.0, 30.0, 8)  # [rad/s]
PRELOADS = np.linspace(500.0, 6000.0, 8)  # [N]
LOAD_TORQUES = np.linspace(2000.0, 8000.0, 6)  # [N*m]
SIMULATED_PERIODS = 2.0  # [load periods]
# analysis kind -> the chart of :data:`app.charts.CHARTS` that draws it
CHART_OF_KIND = {
    "simulate": "time_series",
    "amplitude_frequency": "amplitude_frequency",
    "energy_vs_preload": "energy_vs_preload",
    "energy_vs_load": "energy_vs_load",
}


@lru_cache(maxsize=len(PAPER_FIGURES))
def paper_figure(name: str) -> dict:
    """The payload regenerating preset ``name``'s figure (``ValueError`` if unknown)."""
    if name not in PAPER_FIGURES:
        raise ValueError(f"unknown paper case {name!r}; choose one of {list(PAPER_FIGURES)}")
    kind = PAPER_FIGURES[name][0]
    scenario = presets.load(name)
    if kind == "simulate":
        result = bds_model.simulate(
            scenario, SIMULATED_PERIODS * scenario.load_period, fidelity=PAPER_FIDELITY, n_out=600
        )
        series = {key: plain(getattr(result, key)) for key in SIMULATION_SERIES}
        return {"kind": kind, "series": series, "warnings": list(result.warnings)}
    if kind == "amplitude_frequency":
        curve = bds_model.amplitude_frequency(scenario, FREQUENCIES, fidelity=PAPER_FIDELITY)
        return {"kind": kind, "result": plain(curve)}
    study = bds_model.energy_vs_preload if kind == "energy_vs_preload" else bds_model.energy_vs_load
    values = PRELOADS if kind == "energy_vs_preload" else LOAD_TORQUES
    return {"kind": kind, "result": plain(study(scenario, values, fidelity=PAPER_FIDELITY))}


def paper_chart(name: str) -> dict:
    """The Plotly figure of preset ``name``, titled with the paper figure it regenerates."""
    payload = paper_figure(name)
    kind, paper_ref, _ = PAPER_FIGURES[name]
    fig = charts.figure(kind, payload, CHART_OF_KIND[kind])
    return charts.retitled(fig, f"{fig['layout']['title']['text']} ({paper_ref})")
