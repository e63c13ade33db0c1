"""One source for every request limit: the settings (GESTO_MAX_*). The request schemas read
them, the OpenAPI spec states them, and raising a setting raises the limit on a real server."""

from __future__ import annotations

import httpx
import pytest

from gesto.service import schemas
from gesto.service.settings import REQUEST_LIMITS, Settings
from tests.localserver import serve

ITEM = {"robot": "ur5e", "plane": "frontal", "validate": False,
        "profile": {"dt": 0.1, "speed": [0.0, 0.2, 0.3, 0.2, 0.0]}}


def test_the_schemas_enforce_the_settings_limits():
    defaults = Settings()
    assert defaults.request_limits() == schemas.LIMITS
    spec = {name: model.model_json_schema() for name, model in (
        ("batch", schemas.BatchRequest), ("trajectory", schemas.TrajectoryRequest),
        ("profiles", schemas.ProfileRequest), ("profile", schemas.UserProfile))}
    assert spec["batch"]["properties"]["items"]["maxItems"] == defaults.max_batch
    assert spec["trajectory"]["properties"]["repetitions"]["maximum"] == defaults.max_repetitions
    assert spec["profiles"]["properties"]["n"]["maximum"] == defaults.max_profiles
    assert spec["profile"]["properties"]["speed"]["maxItems"] == defaults.max_profile_samples


def test_each_settings_upper_bound_is_the_domains_own():
    from gesto.generative.sample import MAX_SAMPLES
    from gesto.planning.validation import MAX_REPETITIONS

    fields = Settings.model_fields
    bound = {name: next(m.le for m in fields[name].metadata if hasattr(m, "le"))
             for name in REQUEST_LIMITS}
    assert bound["max_repetitions"] == MAX_REPETITIONS
    assert bound["max_profiles"] == MAX_SAMPLES


def test_an_app_with_limits_the_schemas_do_not_have_is_refused():
    from gesto.service.app import create_app

    with pytest.raises(ValueError, match="GESTO_MAX"):
        create_app(Settings(max_batch=7))


@pytest.mark.slow
def test_raising_a_setting_raises_the_limit_on_a_real_server(model_path):
    env = {"GESTO_MAX_BATCH": "100", "GESTO_MAX_REPETITIONS": "30"}
    with serve(model_path, env=env) as (url, _), httpx.Client(base_url=url, timeout=120) as client:
        spec = client.get("/openapi.json").json()["components"]["schemas"]
        assert spec["BatchRequest"]["properties"]["items"]["maxItems"] == 100
        assert spec["TrajectoryRequest"]["properties"]["repetitions"]["maximum"] == 30
        answer = client.post("/v1/trajectories/batch", json={"items": [ITEM] * 60})
        assert answer.status_code == 200, answer.text[:500]
        results = answer.json()["results"]
        assert len(results) == 60 and all(r["ok"] for r in results)
        over = client.post("/v1/trajectories/batch", json={"items": [ITEM] * 101})
        assert over.status_code == 422
        assert "100" in over.text and "items" in over.text
        # Checked by the schema, before any computation: 30 repetitions are let through to
        # planning, 31 are not.
        too_many = client.post("/v1/trajectories", json={**ITEM, "repetitions": 31})
        assert too_many.status_code == 422 and "30" in too_many.text
