"""The answer's size is bounded (GESTO_MAX_ANSWER_BYTES): estimated from samples x joints x
items before anything is computed, and again once planned, from above but not far above."""

from __future__ import annotations

import time

import pytest
from fastapi.testclient import TestClient

from gesto.service import pipeline
from gesto.service.app import create_app
from gesto.service.schemas import TrajectoryRequest
from gesto.service.settings import Settings

PROFILE = {"dt": 1.0, "speed": [0] + [0.1] * 9 + [0]}  # 10 s


def _pipeline(body: dict):
    return TrajectoryRequest.model_validate(body).pipeline_request()


@pytest.mark.parametrize("robot", ["baxter", "icub", "ur5e"])
@pytest.mark.parametrize("fmt", ["columnar", "ros2"])
@pytest.mark.parametrize("validate", [False, True])
def test_the_estimate_covers_the_answer_and_is_close(client, robot, fmt, validate):
    request = {"robot": robot, "plane": "frontal", "profile": PROFILE, "format": fmt,
               "validate": validate, "control_rate": 200}
    answer = client.post("/v1/trajectories", json=request)
    assert answer.status_code == 200, answer.text[:300]
    body = answer.json()
    joints = len(body["trajectory"]["joint_names"])
    duration = body["distortion"]["duration_ratio"] * body["profile"]["duration"]
    estimate = pipeline.answer_bytes(_pipeline(request), joints, float(duration))
    assert len(answer.content) <= estimate <= 1.6 * len(answer.content), (
        len(answer.content), estimate)


def test_the_issues_batch_is_refused_before_any_computation(client):
    item = {"robot": "baxter", "plane": "frontal", "validate": False, "control_rate": 1000,
            "format": "ros2", "profile": PROFILE}
    started = time.perf_counter()
    answer = client.post("/v1/trajectories/batch", json={"items": [item] * 50})
    took = time.perf_counter() - started
    assert answer.status_code == 422 and took < 1.0
    problem = answer.json()
    assert problem["type"] == "urn:gesto:problem:answer-too-large"
    assert problem["limit"] == Settings().max_answer_bytes < problem["estimate"]
    assert "GESTO_MAX_ANSWER_BYTES" in problem["detail"] and len(answer.content) < 1000


def test_the_longest_single_answer_fits_the_default_limit(client):
    request = {"robot": "baxter", "plane": "frontal", "control_rate": 1000, "format": "ros2",
               "profile": PROFILE, "validate": True}
    answer = client.post("/v1/trajectories", json=request)
    assert answer.status_code == 200, answer.text[:300]
    assert len(answer.content) < Settings().max_answer_bytes


def test_a_lower_limit_refuses_a_single_answer_and_a_batch_item_in_its_place(client,
                                                                              model_path):
    big = {"robot": "ur5e", "plane": "frontal", "control_rate": 1000, "profile": PROFILE,
           "validate": False}
    # A profile far too fast for the arm, slowed uniformly: its plan lasts many times the
    # profile, so only the estimate after planning sees its size.
    fast = {**big, "mode": "scaled", "profile": {"dt": 0.05, "speed": [0, 2, 3, 2, 0]}}
    planned = client.post("/v1/trajectories", json=fast).json()
    duration = planned["distortion"]["duration_ratio"] * planned["profile"]["duration"]
    one = pipeline.answer_bytes(_pipeline(fast), 6, duration)
    before = pipeline.answer_bytes(_pipeline(fast), 6, 0.2)
    assert one > 3 * before
    settings = Settings(model_path=model_path, max_answer_bytes=int(1.5 * one))
    with TestClient(create_app(settings, wait=True)) as limited:
        answer = limited.post("/v1/trajectories", json=big)
        assert answer.status_code == 422
        assert answer.json()["type"] == "urn:gesto:problem:answer-too-large"
        assert limited.post("/v1/trajectories", json={**big, "control_rate": 10}
                            ).status_code == 200
        # The batch's estimate before computing fits; its first item takes most of the
        # budget, and the second, past what is left, is reported in its place.
        batch = limited.post("/v1/trajectories/batch", json={"items": [fast, fast]})
        assert batch.status_code == 200, batch.text[:300]
        results = batch.json()["results"]
        assert results[0]["ok"] and not results[1]["ok"]
        assert results[1]["problem"]["type"] == "urn:gesto:problem:answer-too-large"
        assert len(batch.content) <= settings.max_answer_bytes
