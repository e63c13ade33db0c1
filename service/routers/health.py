"""Liveness and readiness: open to everyone, never blocked by computations."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends
from fastapi.responses import JSONResponse

from gesto.service.dependencies import get_loader
from gesto.service.resources import Loader
from gesto.service.schemas import Health, Readiness, SpecProblemInfo

router = APIRouter(tags=["health"])


@router.get("/healthz", response_model=Health, name="healthz")
async def healthz() -> Health:
    """The process is alive (answers even while requests are being computed)."""
    return Health(status="ok")


@router.get("/readyz", response_model=Readiness, name="readyz",
            responses={503: {"model": Readiness, "description": "still loading, or failed"}})
async def readyz(loader: Annotated[Loader, Depends(get_loader)]):
    """The model and the robots are loaded: requests will be served."""
    if loader.resources is not None:
        resources = loader.resources
        return Readiness(status="ready", robots=sorted(resources.robots),
                         model=resources.sampler.checkpoint_path,
                         spec_problems=[SpecProblemInfo(file=str(p.file), field=p.field,
                                                        problem=p.problem)
                                        for p in resources.spec_problems])
    body = Readiness(status="failed" if loader.error else "loading", robots=[], model=None,
                     detail=loader.error)
    return JSONResponse(body.model_dump(), status_code=503)
