"""Self-contained HTML pages for the CLI's ``--html`` output.

The figures are those of :mod:`app.charts` (``panel_figure`` for the panels of
:func:`bds_model.figures.run_figure`, ``bds sweep`` and ``bds energy``); the page embeds
plotly.js once so it works offline.
"""

from __future__ import annotations

import html

import plotly.io as pio

from .charts import panel_figure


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
