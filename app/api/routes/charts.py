"""Chart endpoints: Plotly figure JSON (``{data, layout}``) of a finished job's result.

The figures are those of :mod:`app.charts`; the browser fetches them and only draws.
"""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query

from app import charts
from app.api.deps import SessionDep
from app.api.routes.jobs import get_job, get_result
from app.problems import Problem
from app.results import load_payload

router = APIRouter(prefix="/jobs/{job_id}/charts", tags=["charts"])

Measure = Literal["A_theta1", "A_theta2", "A_delta", "A_K1"]
Span = Literal["all", "last_cycle"]


@router.get("", summary="Charts available for this job's result (and why others are not)")
def list_charts(job_id: str, session: SessionDep) -> dict:
    result = get_result(session, get_job(session, job_id))
    payload = load_payload(session, result.job_id) or {}
    names = charts.available(result.kind, payload)
    missing = charts.missing(result.kind, payload)
    return {
        "charts": [{"name": n, "href": f"/api/v1/jobs/{job_id}/charts/{n}"} for n in names],
        "missing": [{"name": n, "reason": reason} for n, reason in missing.items()],
    }


@router.get("/{chart}", summary="One chart as Plotly figure JSON ({data, layout})")
def read_chart(
    job_id: str,
    chart: str,
    session: SessionDep,
    measure: Annotated[
        Measure | None, Query(description="amplitude_frequency: the amplitude drawn")
    ] = None,
    span: Annotated[
        Span | None, Query(description="time_series: the whole run or the last load cycle")
    ] = None,
) -> dict:
    if chart not in charts.CHARTS:
        raise Problem(404, f"unknown chart {chart!r}; known: {sorted(charts.CHARTS)}")
    options = {k: v for k, v in (("measure", measure), ("span", span)) if v is not None}
    result = get_result(session, get_job(session, job_id))
    payload = load_payload(session, result.job_id) or {}
    try:
        return charts.figure(result.kind, payload, chart, **options)
    except charts.ChartOptionError as exc:
        raise Problem(422, str(exc)) from None
    except KeyError:
        raise Problem(404, f"a {result.kind} result has no data for chart {chart!r}") from None
