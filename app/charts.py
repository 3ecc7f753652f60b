"""Plotly figure JSON (``{"data": [...], "layout": {...}}``) built from result payloads.

One function per chart, each taking the payload of the analysis kind that feeds it (see
:data:`CHARTS`); a full_report payload carries one such payload per section. Figures are plain
dicts, so the browser's plotly.js and ``plotly.graph_objects.Figure`` both accept them.

Payload data read (SI units):

- ``simulate``: ``series`` with ``t`` [s], ``omega1``/``omega2`` [rad/s], ``F1``/``F2`` [N],
  ``M_ed``/``M_bf`` [N*m], ``K1``/``K2`` [N/m].
- ``amplitude_frequency``: ``result.frequencies`` [rad/s] and, per sweep ``up``/``down``, a
  dict of amplitude lists by quantity (``K1``/``K2`` [N/m] are the stiffness amplitudes);
  optional ``result.jumps``: ``[{"sweep", "frequency"}]``.
- ``energy_vs_preload``: ``result.preloads`` [N], ``result.loss_percent`` [%],
  ``result.eta_ec_percent`` [%], optional ``result.feasible`` (bools) and
  ``summary.recommended_centre_distance`` [m].
- ``energy_vs_load``: ``result.load_values`` [N*m], ``result.loss_percent`` [%],
  ``result.eta_ec_percent`` [%].
"""

from __future__ import annotations

from collections.abc import Callable

SWEEPS = ("up", "down")
_DASH = {"up": "solid", "down": "dot"}


def _layout(title: str, x_title: str, y_title: str, **extra) -> dict:
    return {
        "title": {"text": title},
        "xaxis": {"title": {"text": x_title}},
        "yaxis": {"title": {"text": y_title}},
        "legend": {"orientation": "h"},
        "margin": {"t": 50, "r": 20},
        **extra,
    }


def _line(x, y, name: str, **extra) -> dict:
    return {"type": "scatter", "mode": "lines", "x": list(x), "y": list(y), "name": name, **extra}


def time_series(payload: dict) -> dict:
    """Pulley speeds, belt tensions and torques against time, three stacked panels."""
    s = payload["series"]
    panels = (
        (("omega1", "ω1"), ("omega2", "ω2"), "speed [rad/s]"),
        (("F1", "F1 tight"), ("F2", "F2 slack"), "tension [N]"),
        (("M_ed", "M_ed motor"), ("M_bf", "M_bf load"), "torque [N·m]"),
    )
    data, layout = [], _layout("Time series", "", "")
    layout["grid"] = {"rows": 3, "columns": 1, "pattern": "coupled"}
    for i, (first, second, y_title) in enumerate(panels, start=1):
        axis = "" if i == 1 else str(i)
        for key, label in (first, second):
            data.append(_line(s["t"], s[key], label, xaxis=f"x{axis}", yaxis=f"y{axis}"))
        layout[f"yaxis{axis}"] = {"title": {"text": y_title}}
    layout["xaxis"] = {"title": {"text": "t [s]"}}
    return {"data": data, "layout": layout}


def _sweep_traces(result: dict, keep: Callable[[str], bool]) -> list[dict]:
    traces = []
    for sweep in SWEEPS:
        for quantity, values in (result.get(sweep) or {}).items():
            if keep(quantity) and isinstance(values, list):
                dash = {"dash": _DASH[sweep]}
                traces.append(
                    _line(result["frequencies"], values, f"{quantity} ({sweep})", line=dash)
                )
    return traces


def _jump_markers(result: dict) -> list[dict]:
    jumps = result.get("jumps") or []
    if not jumps:
        return []
    return [
        {
            "type": "scatter",
            "mode": "markers",
            "x": [j["frequency"] for j in jumps],
            "y": [0.0] * len(jumps),
            "name": "jumps",
            "marker": {"symbol": "x", "size": 10},
            "text": [j.get("sweep", "") for j in jumps],
        }
    ]


def _is_stiffness(quantity: str) -> bool:
    return quantity.startswith("K")


def amplitude_frequency(payload: dict) -> dict:
    """Response amplitude against load frequency, sweep up (solid) and down (dotted)."""
    result = payload["result"]
    data = _sweep_traces(result, lambda q: not _is_stiffness(q)) + _jump_markers(result)
    layout = _layout("Amplitude-frequency", "load frequency ω_f [rad/s]", "amplitude")
    return {"data": data, "layout": layout}


def stiffness_amplitude(payload: dict) -> dict:
    """Amplitude of the equivalent belt stiffness K1/K2 against load frequency."""
    result = payload["result"]
    data = _sweep_traces(result, _is_stiffness)
    layout = _layout("Stiffness amplitude", "load frequency ω_f [rad/s]", "amplitude [N/m]")
    return {"data": data, "layout": layout}


def energy_vs_preload(payload: dict) -> dict:
    """Belt-drive loss and η_ec against preload, feasible band shaded, recommendation marked."""
    result = payload["result"]
    preloads = result["preloads"]
    data = [
        _line(preloads, result["loss_percent"], "loss [%]", mode="lines+markers"),
        _line(preloads, result["eta_ec_percent"], "η_ec [%]", yaxis="y2", line={"dash": "dot"}),
    ]
    layout = _layout("Energy vs preload", "preload per belt F0 [N]", "loss [%]")
    layout["yaxis2"] = {"title": {"text": "η_ec [%]"}, "overlaying": "y", "side": "right"}
    layout["shapes"] = _feasible_band(preloads, result.get("feasible"))
    recommended = (payload.get("summary") or {}).get("recommended_centre_distance")
    if recommended is not None:
        layout["annotations"] = [
            {"text": f"recommended a = {recommended:.4f} m", "xref": "paper", "yref": "paper",
             "x": 1, "y": 1.08, "showarrow": False},
        ]  # fmt: skip
    return {"data": data, "layout": layout}


def _feasible_band(preloads: list, feasible: list | None) -> list[dict]:
    if not feasible or not any(feasible):
        return []
    inside = [p for p, ok in zip(preloads, feasible, strict=True) if ok]
    return [
        {"type": "rect", "xref": "x", "yref": "paper", "x0": min(inside), "x1": max(inside),
         "y0": 0, "y1": 1, "fillcolor": "rgba(40,160,80,0.12)", "line": {"width": 0},
         "layer": "below"},
    ]  # fmt: skip


def energy_vs_load(payload: dict) -> dict:
    """Belt-drive loss and η_ec against the maximum load torque."""
    result = payload["result"]
    x = result["load_values"]
    data = [
        _line(x, result["loss_percent"], "loss [%]", mode="lines+markers"),
        _line(x, result["eta_ec_percent"], "η_ec [%]", yaxis="y2", line={"dash": "dot"}),
    ]
    layout = _layout("Energy vs load", "maximum load torque M2 [N·m]", "loss [%]")
    layout["yaxis2"] = {"title": {"text": "η_ec [%]"}, "overlaying": "y", "side": "right"}
    return {"data": data, "layout": layout}


# chart name -> (analysis kind whose payload it reads, builder)
CHARTS: dict[str, tuple[str, Callable[[dict], dict]]] = {
    "time_series": ("simulate", time_series),
    "amplitude_frequency": ("amplitude_frequency", amplitude_frequency),
    "stiffness_amplitude": ("amplitude_frequency", stiffness_amplitude),
    "energy_vs_preload": ("energy_vs_preload", energy_vs_preload),
    "energy_vs_load": ("energy_vs_load", energy_vs_load),
}


def section_for(kind: str, payload: dict, source_kind: str) -> dict | None:
    """The payload of ``source_kind`` inside a result of ``kind`` (itself or a report section)."""
    if kind == source_kind:
        return payload
    if kind == "full_report":
        return (payload.get("sections") or {}).get(source_kind)
    return None


def available(kind: str, payload: dict) -> list[str]:
    """Charts a result of ``kind`` can draw."""
    return [name for name, (src, _) in CHARTS.items() if section_for(kind, payload, src)]


def figure(kind: str, payload: dict, chart: str) -> dict:
    """The figure ``chart`` for a result; ``KeyError`` if the result cannot feed it."""
    source_kind, build = CHARTS[chart]
    section = section_for(kind, payload, source_kind)
    if section is None:
        raise KeyError(chart)
    return build(section)
