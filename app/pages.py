"""The browser pages: fleet (``/``), well, compare and paper; server-rendered with Jinja2.

Pages carry no inline script or style: ``static/js`` reads ``data-*`` attributes and calls the
REST API under /api/v1 for everything that changes (save, run, progress, results).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Annotated

from fastapi import APIRouter, Query, Request
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.templating import Jinja2Templates
from sqlmodel import Session, col, select

from app import charts, page_views, paper_views
from app.api.deps import SessionDep
from app.models import Job, Result, Well, WellSnapshot
from app.results import load_payload, recommendation_of
from app.schemas import WellConfig
from bds_model import presets
from bds_model.well import well_summary

TEMPLATES = Jinja2Templates(directory=Path(__file__).parent / "templates")
REPORT_KINDS = ("full_report", "recommend")
HISTORY_LENGTH = 20
MAX_COMPARED = 6

router = APIRouter(include_in_schema=False)


def _num(value, digits: int = 2, scale: float = 1.0) -> str:
    """A number for a table cell; ``—`` when missing."""
    if value is None:
        return "—"
    return f"{value * scale:,.{digits}f}"


TEMPLATES.env.filters["num"] = _num


def _page(request: Request, name: str, status_code: int = 200, **context) -> HTMLResponse:
    return TEMPLATES.TemplateResponse(request, name, context, status_code=status_code)


def _not_found(request: Request, detail: str) -> HTMLResponse:
    return _page(request, "error.html", 404, title="Not found", detail=detail)


@functools.lru_cache(maxsize=8)
def _fleet_html(records: tuple[tuple, ...], query: str) -> str:
    """The fleet page: a pure function of the fleet's records and the filter text, so it is
    rendered once per change of the fleet (a hundred rows take ~5 ms of Jinja), not once per
    request. Anything else the page comes to show must join the arguments."""
    rows = page_views.rows_of(records)
    return TEMPLATES.get_template("fleet.html").render(title="Fleet", rows=rows, query=query)


@router.get("/", response_class=HTMLResponse)
def fleet_page(session: SessionDep, q: str = "") -> HTMLResponse:
    return HTMLResponse(_fleet_html(page_views.fleet_records(session), q))


@router.get("/fleet.csv")
def fleet_csv(session: SessionDep, q: str = "") -> Response:
    rows = [r for r in page_views.fleet_rows(session) if page_views.matches(r, q)]
    headers = {"Content-Disposition": 'attachment; filename="fleet.csv"'}
    return Response(page_views.fleet_csv(rows), media_type="text/csv", headers=headers)


def _history(session: Session, well_id: int) -> list[tuple[Job, WellSnapshot | None]]:
    rows = session.exec(
        select(Job, WellSnapshot)
        .outerjoin(WellSnapshot, col(WellSnapshot.id) == col(Job.snapshot_id))
        .where(Job.well_id == well_id)
        .order_by(col(Job.created_at).desc())
        .limit(HISTORY_LENGTH)
    ).all()
    return list(rows)


def _summary(config: dict):
    try:
        return well_summary(WellConfig.model_validate(config)), None
    except ValueError as exc:
        return None, str(exc)


@router.get("/wells/{well_id}", response_class=HTMLResponse)
def well_page(request: Request, well_id: int, session: SessionDep) -> HTMLResponse:
    well = session.get(Well, well_id)
    if well is None:
        return _not_found(request, f"well {well_id} does not exist")
    history = _history(session, well_id)
    latest = next(
        (j.id for j, _ in history if j.status == "succeeded" and j.kind in REPORT_KINDS), None
    )
    summary, summary_error = _summary(well.config)
    return _page(
        request,
        "well.html",
        title=well.name,
        well=well,
        sections=page_views.editor_sections(well.config),
        load_sections=page_views.load_sections(well.config),
        load_kind=(well.config.get("load") or {}).get("kind", ""),
        load_kinds=page_views.LOAD_KINDS,
        summary=summary,
        summary_error=summary_error,
        history=history,
        latest_job_id=latest,
    )


def _compared_jobs(session: Session, jobs: str, wells: str) -> tuple[list[str], list[str]]:
    """Job ids to compare: given ones, else each listed well's latest analysed job."""
    problems = []
    job_ids = [j for j in jobs.split(",") if j][:MAX_COMPARED]
    for text in [w for w in wells.split(",") if w][:MAX_COMPARED]:
        well = session.get(Well, int(text)) if text.isdigit() else None
        if well is None or not well.latest_job_id:
            problems.append(f"well {text} has no finished analysis")
        else:
            job_ids.append(well.latest_job_id)
    return job_ids, problems


def _compare_columns(session: Session, job_ids: list[str], problems: list[str]) -> list[tuple]:
    """(result, snapshot, recommendation figures) of each job that has a result.

    The figures are the result's summary column (the recommendation without its points)."""
    columns = []
    for job_id in job_ids:
        result = session.exec(select(Result).where(Result.job_id == job_id)).first()
        if result is None:
            problems.append(f"job {job_id} has no result")
            continue
        snapshot = session.get(WellSnapshot, result.snapshot_id) if result.snapshot_id else None
        columns.append((result, snapshot, result.recommendation or {}))
    return columns


@router.get("/compare", response_class=HTMLResponse)
def compare_page(
    request: Request,
    session: SessionDep,
    jobs: Annotated[str, Query(description="comma-separated job ids")] = "",
    wells: Annotated[str, Query(description="comma-separated well ids")] = "",
) -> HTMLResponse:
    job_ids, problems = _compared_jobs(session, jobs, wells)
    columns = _compare_columns(session, job_ids, problems)
    differing = page_views.differing_fields([s.config if s else {} for _, s, _ in columns])
    candidates = session.exec(select(Well).order_by(col(Well.name))).all()
    return _page(
        request,
        "compare.html",
        title="Compare",
        columns=columns,
        differing=differing,
        problems=problems,
        candidates=candidates,
    )


@router.get("/compare/figure.json")
def compare_figure(
    session: SessionDep,
    jobs: Annotated[str, Query(description="comma-separated job ids")] = "",
) -> JSONResponse:
    job_ids = [j for j in jobs.split(",") if j][:MAX_COMPARED]
    columns = _compare_columns(session, job_ids, [])
    labels = page_views.compare_labels([(r, s) for r, s, _ in columns])
    # the chart draws every evaluated preload: the one read here that decodes payloads
    recommendations = [recommendation_of(load_payload(session, r.job_id)) for r, _, _ in columns]
    entries = [(label, rec or {}) for label, rec in zip(labels, recommendations, strict=True)]
    return JSONResponse(charts.compare_preload(entries))


@router.get("/fleet/savings.json")
def fleet_savings(
    session: SessionDep,
    wells: Annotated[str, Query(description="comma-separated well ids, in chart order")] = "",
) -> JSONResponse:
    rows = {row.id: row for row in page_views.fleet_rows(session)}
    shown = [rows[int(w)] for w in wells.split(",") if w.isdigit() and int(w) in rows]
    saving = [r for r in shown if r.yearly_saving is not None]
    currency = saving[0].currency if saving else ""
    names, values = [r.name for r in saving], [r.yearly_saving for r in saving]
    return JSONResponse(charts.fleet_savings(names, values, currency))


@router.get("/paper", response_class=HTMLResponse)
def paper_page(request: Request) -> HTMLResponse:
    cases = [
        (name, presets.describe(name), *paper_views.PAPER_FIGURES[name], presets.load(name))
        for name in paper_views.PAPER_FIGURES
    ]
    return _page(request, "paper.html", title="Paper cases", cases=cases)


@router.get("/paper/{name}/figure.json")
def paper_figure(name: str) -> JSONResponse:
    try:
        return JSONResponse(paper_views.paper_chart(name))
    except ValueError as exc:
        body = {"title": "Not found", "status": 404, "detail": str(exc)}
        return JSONResponse(body, status_code=404, media_type="application/problem+json")
