"""The /api/v1 router: every resource router behind the one bearer-token dependency."""

from __future__ import annotations

from fastapi import APIRouter, Depends

from app.api.deps import require_token
from app.api.routes import analyses, batches, charts, jobs, presets, wells

api_router = APIRouter(dependencies=[Depends(require_token)])
for module in (wells, analyses, batches, jobs, charts, presets):
    api_router.include_router(module.router)
