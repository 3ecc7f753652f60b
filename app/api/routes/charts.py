"""Chart endpoints: Plotly figure JSON for a finished job's result."""

from __future__ import annotations

from fastapi import APIRouter

from app import charts
from app.api.deps import SessionDep
from app.api.routes.jobs import get_job, get_result
from app.problems import Problem

router = APIRouter(prefix="/jobs/{job_id}/charts", tags=["charts"])


@router.get("", summary="Charts available for this job's result")
def list_charts(job_id: str, session: SessionDep) -> dict:
    result = get_result(session, get_job(session, job_id))
    names = charts.available(result.kind, result.payload)
    return {"charts": [{"name": n, "href": f"/api/v1/jobs/{job_id}/charts/{n}"} for n in names]}


@router.get("/{chart}", summary="One chart as Plotly figure JSON ({data, layout})")
def read_chart(job_id: str, chart: str, session: SessionDep) -> dict:
    if chart not in charts.CHARTS:
        raise Problem(404, f"unknown chart {chart!r}; known: {sorted(charts.CHARTS)}")
    result = get_result(session, get_job(session, job_id))
    try:
        return charts.figure(result.kind, result.payload, chart)
    except KeyError:
        raise Problem(404, f"a {result.kind} result has no data for chart {chart!r}") from None
