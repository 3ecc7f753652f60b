"""Liveness (/healthz) and readiness (/readyz: database migrated, coordinator running)."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse
from sqlalchemy.exc import SQLAlchemyError

from app.db import is_migrated

router = APIRouter(tags=["health"])


@router.get("/healthz", summary="The process answers")
async def healthz() -> dict:
    return {"status": "ok"}


@router.get("/readyz", summary="Ready for work: schema at head and a live coordinator")
def readyz(request: Request) -> JSONResponse:
    try:
        migrated = is_migrated(request.app.state.engine)
    except SQLAlchemyError:
        migrated = False
    coordinator = request.app.state.coordinator
    worker = "external" if coordinator is None else ("up" if coordinator.is_alive else "down")
    ready = migrated and worker != "down"
    body = {"status": "ready" if ready else "not ready", "migrated": migrated, "worker": worker}
    return JSONResponse(body, status_code=200 if ready else 503)
