"""Plotly figures and self-contained HTML pages for the CLI's ``--html`` output.

Panels are the plain data of :func:`bds_model.figures.run_figure` (also produced by ``bds sweep``
and ``bds energy``): x values with a label and unit, series with y values, a sweep direction
(up: solid, down: dotted), detected jumps and reference lines. Figures are plain dicts in
Plotly's ``{"data", "layout"}`` form; the page embeds plotly.js so it works offline.
"""

from __future__ import annotations

import html

import plotly.io as pio

from .charts import _layout, _line

_DASH = {"up": "solid", "down": "dot", None: "solid"}


def axis_title(label: str, unit: str) -> str:
    """``label [unit]``, the axis title convention of the project."""
    return f"{label} [{unit}]"


def _series_name(series: dict) -> str:
    sweep = series.get("sweep")
    return f"{series['label']} ({sweep})" if sweep else series["label"]


def _jump_trace(panel: dict, series: dict) -> dict | None:
    jumps = series.get("jumps") or []
    if not jumps:
        return None
    return {
        "type": "scatter",
        "mode": "markers",
        "x": [j["frequency_to"] for j in jumps],
        "y": [j["amplitude_to"] for j in jumps],
        "name": f"jump: {_series_name(series)}",
        "marker": {"symbol": "x", "size": 11},
        "showlegend": False,
    }


def panel_figure(panel: dict, title: str = "") -> dict:
    """One panel as a Plotly figure dict with axis titles and units."""
    x = panel["x"]
    data = []
    for series in panel["series"]:
        style = {"dash": _DASH[series.get("sweep")]}
        data.append(_line(x["values"], series["y"], _series_name(series), line=style))
        jump = _jump_trace(panel, series)
        if jump is not None:
            data.append(jump)
    heading = f"{title} {panel['title']}".strip()
    layout = _layout(
        heading,
        axis_title(x["label"], x["unit"]),
        axis_title(panel["y"]["label"], panel["y"]["unit"]),
    )
    if x.get("log"):
        layout["xaxis"]["type"] = "log"
    layout["shapes"] = [
        {"type": "line", "xref": "x", "yref": "paper", "x0": r["x"], "x1": r["x"], "y0": 0,
         "y1": 1, "line": {"dash": "dash", "width": 1}}
        for r in panel.get("references") or []
    ]  # fmt: skip
    layout["annotations"] = [
        {"text": r["label"], "xref": "x", "yref": "paper", "x": r["x"], "y": 1.0,
         "showarrow": False, "xanchor": "left"}
        for r in panel.get("references") or []
    ]  # fmt: skip
    return {"data": data, "layout": layout}


def html_page(title: str, figures: list[dict], notes: list[str] = ()) -> str:
    """A self-contained HTML page (plotly.js embedded once) with the figures stacked."""
    parts = []
    for i, fig in enumerate(figures):
        parts.append(
            pio.to_html(fig, include_plotlyjs=(i == 0), full_html=False, default_width="100%")
        )
    notes_html = "".join(f"<p>{html.escape(n)}</p>" for n in notes)
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title></head><body>"
        f"<h1>{html.escape(title)}</h1>{notes_html}{''.join(parts)}</body></html>"
    )


def panels_page(title: str, panels: list[dict], notes: list[str] = ()) -> str:
    """The HTML page of a list of panels."""
    return html_page(title, [panel_figure(p, title) for p in panels], notes)
