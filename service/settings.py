"""Service settings: one pydantic-settings object, read from ``GESTO_*`` environment variables."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Annotated

from pydantic import Field, SecretStr, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

REQUEST_LIMITS = ("max_batch", "max_repetitions", "max_profiles", "max_profile_samples")


class Settings(BaseSettings):
    """Every field can be set as ``GESTO_<NAME>`` (for example ``GESTO_PORT=9000``)."""

    model_config = SettingsConfigDict(env_prefix="GESTO_", extra="ignore")

    host: str = Field("127.0.0.1", description="interface to listen on")
    port: int = Field(8000, ge=1, le=65535)
    workers: int = Field(1, ge=1, le=64, description="uvicorn worker processes")
    model_path: Path | None = Field(
        None, description="profile model (flow or cgan); the shipped flow model if unset")
    classifier_path: Path | None = Field(
        None, description="checkpoint holding the carefulness classifier; model_path if unset")
    max_batch: int = Field(50, ge=1, le=1000, description="items in one batch request")
    max_body_bytes: int = Field(2_000_000, ge=1024, description="largest request body [bytes]")
    # 100: planning.validation.MAX_REPETITIONS (a test checks they agree).
    max_repetitions: int = Field(20, ge=1, le=100, description="simulated repetitions")
    # 10,000: generative.sample.MAX_SAMPLES (a test checks they agree).
    max_profiles: int = Field(100, ge=1, le=10_000, description="profiles in one request")
    max_duration: float = Field(10.0, gt=0, description="longest trajectory [s]")
    max_answer_bytes: int = Field(16_000_000, ge=100_000, description="the largest answer "
                                  "[bytes], estimated before computing (and again before "
                                  "serializing) from samples x joints x items: beyond it, 422")
    max_problems: int = Field(20, ge=1, le=1000, description="invalid fields listed in one "
                              "422 problem; the rest are counted (errors_omitted)")
    max_profile_samples: int = Field(10_000, ge=3, le=1_000_000,
                                     description="samples in a user profile")
    request_timeout: float = Field(120.0, gt=0, description="compute time per request [s], "
                                   "queueing included; past it the computation is stopped")
    compute_threads: int = Field(2, ge=1, le=64, description="computations running at once, "
                                 "per worker process")
    compute_queue: int = Field(32, ge=0, le=1000, description="computations waiting for a "
                               "thread, per worker process; beyond them: 503 Retry-After")
    physics_threads: int = Field(1, ge=1, le=64, description="repetitions of one computation "
                                 "simulated at once (MuJoCo's roll-out threads); 1: the "
                                 "computations already run in parallel")
    max_connections: int = Field(256, ge=1, description="open connections per worker process "
                                 "(uvicorn limit_concurrency); beyond them: 503")
    max_client_connections: int = Field(
        32, ge=0,
        description="open connections one client address may hold, per worker process; beyond "
                    "them: 503 and closed; 0: no cap (behind a balancer, which caps them)")
    body_timeout: float = Field(
        10.0, gt=0,
        description="a request body not received whole this many seconds after its head is "
                    "answered 408 and its connection closed")
    keep_alive: float = Field(5.0, gt=0, description="idle keep-alive connections are closed "
                              "after this many seconds")
    header_timeout: float = Field(10.0, gt=0, description="a connection that has not sent a "
                                  "whole request head this many seconds after opening (or "
                                  "after its last response) is closed")
    api_keys: Annotated[list[SecretStr], NoDecode] = Field(
        default_factory=list, description="comma-separated keys; empty: no authentication")
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list, description="comma-separated origins; empty: CORS off")
    log_level: str = Field("info", description="uvicorn and access log level")

    def request_limits(self) -> dict[str, int]:
        """The limits the request schemas enforce (``service.schemas.LIMITS``)."""
        return {name: getattr(self, name) for name in REQUEST_LIMITS}

    @field_validator("api_keys", "cors_origins", mode="before")
    @classmethod
    def _comma_separated(cls, value):
        if isinstance(value, str):
            return [part.strip() for part in value.split(",") if part.strip()]
        return value


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    return Settings()
