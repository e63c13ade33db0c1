"""POST /v1/profiles: speed profiles sampled from the generative model."""

from __future__ import annotations

import time

from fastapi import APIRouter, Request

from gesto.service.dependencies import Ready, compute
from gesto.service.observability import observe_stages
from gesto.service.schemas import Profile, ProfileList, ProfileRequest, problem_responses

router = APIRouter(prefix="/v1/profiles", tags=["profiles"])


def profile_out(profile) -> Profile:
    return Profile(dt=profile.dt, style=profile.style, carefulness=profile.carefulness,
                   duration=profile.duration, speed=[round(float(v), 6) for v in profile.speed])


@router.post("", response_model=ProfileList, name="sample_profiles",
             responses=problem_responses(400, 401, 413, 422, 503, 504))
async def sample_profiles(request: ProfileRequest, resources: Ready,
                          http: Request) -> ProfileList:
    """Sample ``n`` human-like hand speed profiles of a style; the same seed, the same ones."""
    return await compute(http, resources, _sample, resources, request)


def _sample(resources, request: ProfileRequest) -> ProfileList:
    started = time.perf_counter()
    style = request.style or ("careful" if request.carefulness >= 0.5 else "not_careful")
    profiles = resources.sampler.sample(style, request.n, request.seed,
                                        carefulness=request.carefulness)
    observe_stages({"sampling": time.perf_counter() - started})
    return ProfileList(dt=resources.sampler.dt, profiles=[profile_out(p) for p in profiles])
