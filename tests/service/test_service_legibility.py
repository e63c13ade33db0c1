"""Legibility over HTTP: every response says how its style reads in the desired, planned and
executed movement by both judges, and the legible mode keeps a style that closest loses."""

import pytest

# Baxter's oblique line cuts this quick not-careful movement (experiment case ProfileNC1).
LOST = {"robot": "baxter", "plane": "oblique", "style": "not_careful", "seed": 1,
        "repetitions": 3}


def test_every_response_reads_its_style_by_both_judges(client):
    body = client.post("/v1/trajectories", json={"robot": "icub", "plane": "frontal",
                                                  "style": "careful", "seed": 3}).json()
    legibility = body["legibility"]
    assert legibility["style"] == "careful"
    for stage in ("desired", "planned", "executed"):
        for judge in ("classifier", "style_judge"):
            assert 0.0 <= legibility[stage][judge] <= 1.0, (stage, judge)
    median = body["validation"]["median"]
    assert legibility["executed"]["classifier"] == pytest.approx(median["legibility"], abs=1e-6)
    assert legibility["executed"]["style_judge"] == \
        pytest.approx(median["legibility_style_judge"], abs=1e-6)
    assert legibility["slow_down"] == 1.0
    assert legibility["min_legibility"] is None and legibility["reached"] is None
    plan_only = client.post("/v1/trajectories", json={"robot": "icub", "plane": "frontal",
                                                       "style": "careful", "seed": 3,
                                                       "validate": False}).json()
    assert plan_only["legibility"]["executed"] is None
    assert plan_only["legibility"]["planned"] == legibility["planned"]


def test_legible_keeps_the_style_closest_loses(client):
    closest = client.post("/v1/trajectories", json=LOST).json()
    legible = client.post("/v1/trajectories", json={**LOST, "mode": "legible"}).json()
    assert closest["legibility"]["executed"]["classifier"] < 0.5
    assert legible["mode"] == "legible"
    assert legible["legibility"]["executed"]["classifier"] >= 0.8
    assert legible["legibility"]["executed"]["style_judge"] >= 0.8
    assert legible["legibility"]["slow_down"] > 1.0
    assert legible["legibility"]["reached"] is True
    assert legible["legibility"]["min_legibility"] == 0.9
    assert any(w.startswith("legible: the profile is slowed by") for w in legible["warnings"])
    # The limits hold as in every mode.
    for joint in legible["distortion"]["joints"]:
        assert joint["velocity_fraction"] <= 1.0 + legible["distortion"]["limit_tolerance"]
        assert joint["acceleration_fraction"] <= 1.0 + legible["distortion"]["limit_tolerance"]
    # closest with the same floor is the same plan.
    floor = client.post("/v1/trajectories", json={**LOST, "min_legibility": 0.9}).json()
    assert floor["trajectory"] == legible["trajectory"]


@pytest.mark.parametrize("change, words", [
    ({"mode": "exact", "min_legibility": 0.9}, "min_legibility applies to modes closest and "
                                               "legible, not exact"),
    ({"mode": "legible", "min_legibility": 0.3}, "min_legibility"),
    ({"mode": "legible", "min_legibility": 1.5}, "min_legibility"),
])
def test_a_floor_is_checked(client, change, words):
    response = client.post("/v1/trajectories", json={**LOST, **change})
    assert response.status_code == 422
    assert words in response.text
