"""Plotly figure JSON (``{"data": [...], "layout": {...}}``) built from result payloads.

One function per chart, each taking the payload of the analysis kind that feeds it (see
:data:`CHARTS`); a full_report payload carries one such payload per section. Figures are plain
dicts, so the browser's plotly.js and ``plotly.graph_objects.Figure`` both accept them.

Payload data read (SI units):

- ``simulate``: ``series`` with ``t`` [s], ``omega1``/``omega2`` [rad/s], ``F1``/``F2`` [N],
  ``M_ed``/``M_bf`` [N*m].
- ``amplitude_frequency``: ``result`` = ``AmplitudeFrequencyCurve.to_dict()``: ``frequencies``
  [rad/s] and per sweep ``curves[up|down].values`` (``A_theta1``/``A_theta2`` [rad], ``A_K1``
  [N/m]) and ``curves[...].jumps[quantity]`` (``frequency_to``, ``amplitude_to``).
- ``energy_vs_preload`` / ``energy_vs_load``: ``result.points`` of ``EnergyPoint`` dicts
  (``value``, ``F0`` [N], ``loss_percent``, ``eta_ec_energy_percent`` [%], ``ok``; a report
  adds ``feasible``, ``result.recommended_preload`` [N] and ``result.band_preload`` [N]).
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


def _sweep_traces(result: dict, quantities: tuple[str, ...]) -> list[dict]:
    traces = []
    for sweep, curve in result["curves"].items():
        for quantity in quantities:
            values = curve["values"].get(quantity)
            if values is not None:
                dash = {"dash": _DASH.get(sweep, "solid")}
                name = f"{quantity} ({sweep})"
                traces.append(_line(result["frequencies"], values, name, line=dash))
    return traces


def _jump_markers(result: dict, quantities: tuple[str, ...]) -> list[dict]:
    jumps = [
        (sweep, jump)
        for sweep, curve in result["curves"].items()
        for quantity in quantities
        for jump in (curve.get("jumps") or {}).get(quantity, [])
    ]
    if not jumps:
        return []
    return [
        {
            "type": "scatter",
            "mode": "markers",
            "x": [j["frequency_to"] for _, j in jumps],
            "y": [j["amplitude_to"] for _, j in jumps],
            "name": "jumps",
            "marker": {"symbol": "x", "size": 11},
            "text": [f"jump ({sweep} sweep)" for sweep, _ in jumps],
        }
    ]


ANGLE_AMPLITUDES = ("A_theta1", "A_theta2")
STIFFNESS_AMPLITUDES = ("A_K1",)


def amplitude_frequency(payload: dict) -> dict:
    """Pulley angle amplitudes against load frequency, sweep up (solid) and down (dotted)."""
    result = payload["result"]
    data = _sweep_traces(result, ANGLE_AMPLITUDES) + _jump_markers(result, ANGLE_AMPLITUDES)
    layout = _layout("Amplitude-frequency", "frequency [rad/s]", "angle amplitude [rad]")
    return {"data": data, "layout": layout}


def stiffness_amplitude(payload: dict) -> dict:
    """Amplitude of the tight-side equivalent stiffness K1 against load frequency."""
    result = payload["result"]
    data = _sweep_traces(result, STIFFNESS_AMPLITUDES)
    data += _jump_markers(result, STIFFNESS_AMPLITUDES)
    layout = _layout("Stiffness amplitude", "frequency [rad/s]", "K1 amplitude [N/m]")
    return {"data": data, "layout": layout}


def _energy_traces(points: list[dict], x: list) -> list[dict]:
    return [
        _line(x, [p["loss_percent"] for p in points], "loss [%]", mode="lines+markers"),
        _line(
            x,
            [p["eta_ec_energy_percent"] for p in points],
            "η_ec,E [%]",
            yaxis="y2",
            line={"dash": "dot"},
        ),
    ]


def _energy_layout(title: str, x_title: str) -> dict:
    layout = _layout(title, x_title, "belt-drive loss [%]")
    layout["yaxis2"] = {"title": {"text": "η_ec,E [%]"}, "overlaying": "y", "side": "right"}
    return layout


def energy_vs_preload(payload: dict) -> dict:
    """Loss and η_ec,E against preload; feasible band shaded, recommendation marked."""
    result = payload["result"]
    points = result["points"]
    preloads = [p["F0"] for p in points]
    layout = _energy_layout("Energy vs preload", "preload per belt F0 [N]")
    band = result.get("band_preload") or _feasible_extent(points)
    shapes = []
    if band:
        shapes.append(
            {"type": "rect", "xref": "x", "yref": "paper", "x0": band[0], "x1": band[1],
             "y0": 0, "y1": 1, "fillcolor": "rgba(40,160,80,0.12)", "line": {"width": 0},
             "layer": "below"}
        )  # fmt: skip
    recommended = result.get("recommended_preload")
    if recommended is not None:
        shapes.append(
            {"type": "line", "xref": "x", "yref": "paper", "x0": recommended, "x1": recommended,
             "y0": 0, "y1": 1, "line": {"dash": "dash", "color": "rgb(40,120,60)"}}
        )  # fmt: skip
        a = (payload.get("summary") or {}).get("recommended_centre_distance")
        text = f"recommended F0 = {recommended:.0f} N" + (f", a = {a:.4f} m" if a else "")
        layout["annotations"] = [
            {"text": text, "xref": "paper", "yref": "paper", "x": 1, "y": 1.08,
             "showarrow": False},
        ]  # fmt: skip
    layout["shapes"] = shapes
    return {"data": _energy_traces(points, preloads), "layout": layout}


def _feasible_extent(points: list[dict]) -> list[float] | None:
    inside = [p["F0"] for p in points if p.get("feasible", p.get("ok"))]
    return [min(inside), max(inside)] if inside else None


def energy_vs_load(payload: dict) -> dict:
    """Loss and η_ec,E against the swept load term (M2 by default)."""
    result = payload["result"]
    points = result["points"]
    x_title = f"{result.get('parameter', 'M2')} [{result.get('unit', 'N*m')}]"
    layout = _energy_layout("Energy vs load", x_title)
    return {"data": _energy_traces(points, [p["value"] for p in points]), "layout": layout}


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
