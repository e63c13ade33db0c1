"""The words of a 422 problem: a body that is not JSON is placed by line, column and character
with the decoder's reason; every rejected value is quoted as JSON, never as a Python repr, and
cut so that a huge value never makes a huge error. An unknown robot or plane suggests the
closest names."""

from __future__ import annotations

import json

import pytest

from gesto.service.problems import MAX_QUOTE, json_position, quote_json, request_text

BASE = {"robot": "baxter", "plane": "frontal", "style": "careful", "validate": False}


def _post(client, text: str | bytes, path: str = "/v1/trajectories"):
    return client.post(path, content=text, headers={"content-type": "application/json"})


def _decode_error(text: str) -> json.JSONDecodeError:
    with pytest.raises(json.JSONDecodeError) as info:
        json.loads(text)
    return info.value


def _problem(response, status: int = 422) -> dict:
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    body = response.json()
    assert body["status"] == status and body["title"]
    return body


@pytest.mark.parametrize("path", ["/v1/trajectories", "/v1/trajectories/batch"])
def test_a_trailing_comma_names_line_column_character_and_reason(client, path):
    text = '{\n  "robot": "baxter",\n  "plane": "frontal",\n  "style": "careful",\n}'
    error = _decode_error(text)
    body = _problem(_post(client, text, path))
    expected = (f"body: invalid JSON at line {error.lineno}, column {error.colno} (character "
                f"{error.pos}): Expecting property name enclosed in double quotes")
    assert (error.lineno, error.colno) == (5, 1)
    assert body["detail"] == expected
    assert body["type"] == "urn:gesto:problem:invalid-request"
    assert body["errors"] == [{"field": "body", "message": expected.removeprefix("body: "),
                               "value": None}]


def test_the_brief_example_line_3_column_5(client):
    text = '{"robot": "baxter",\n "plane": "frontal", "style": "careful", "seed": 1,\n    ,}'
    error = _decode_error(text)
    assert (error.lineno, error.colno) == (3, 5)
    assert _problem(_post(client, text))["detail"] == (
        f"body: invalid JSON at line 3, column 5 (character {error.pos}): {error.msg}")


def test_columns_count_characters_not_bytes(client):
    text = '{"robot": "bäxtér", "plane": "frontal" "style": "careful"}'
    error = _decode_error(text)
    assert len(text.encode()) > len(text)
    detail = _problem(_post(client, text.encode("utf-8")))["detail"]
    assert detail == (f"body: invalid JSON at line 1, column {error.colno} (character "
                      f"{error.pos}): Expecting ',' delimiter")


@pytest.mark.parametrize("text", ['{"robot": ', "{", '{"robot": "baxter"', "[1, 2"])
def test_truncated_json_names_where_it_ends(client, text):
    error = _decode_error(text)
    detail = _problem(_post(client, text))["detail"]
    assert detail == (f"body: invalid JSON at line {error.lineno}, column {error.colno} "
                      f"(character {error.pos}): {error.msg}")


@pytest.mark.parametrize(("value", "quoted"), [
    (True, "true"), (None, "null"), ("fast", '"fast"'), (1.5, "1.5"),
    ({"a": [1, 2]}, '{"a": [1, 2]}'), (["x", False], '["x", false]'),
])
def test_an_unknown_field_quotes_its_value_as_json(client, value, quoted):
    body = _problem(_post(client, json.dumps({**BASE, "colour": value})))
    assert body["detail"] == f"colour: Extra inputs are not permitted (got {quoted})"
    assert body["errors"][0]["field"] == "colour"


def test_every_offending_value_is_json_and_bounded(client):
    huge = {"speed": list(range(5_000))}
    request = {**BASE, "length": "long", "seed": "x" * 10_000, "extra": huge, "more": "a\"b"}
    body = _problem(_post(client, json.dumps(request)))
    detail = body["detail"]
    assert 'length: Input should be a valid number (got "long")' in detail
    assert '(got "a\\"b")' in detail  # JSON's escape, not Python's repr ('a"b')
    assert "(got '" not in detail  # no Python repr
    quoted = [part.split("(got ", 1)[1][:-1] for part in detail.split("; ") if "(got " in part]
    assert len(quoted) == 4 and all(len(q) <= MAX_QUOTE for q in quoted), quoted
    assert any(q.startswith('{"speed": [0, 1, 2') and q.endswith("...") for q in quoted)
    assert any(q.startswith('"xxxx') and q.endswith("...") for q in quoted)
    assert len(detail) < 1_000


def test_a_missing_field_shows_no_value(client):
    body = _problem(_post(client, json.dumps({"plane": "frontal", "style": "careful"})))
    assert body["detail"] == "robot: Field required"


def test_a_non_finite_number_is_quoted_as_python_json_reads_it(client):
    text = json.dumps(BASE)[:-1] + ', "carefulness": NaN}'
    body = _problem(_post(client, text))
    assert body["detail"] == "carefulness: Input should be a finite number (got NaN)"
    assert body["errors"][0]["value"] == "NaN"  # strict JSON in the list


def test_a_query_value_is_quoted_as_json_too(client):
    body = _problem(client.get("/v1/trajectories/bag", params={**BASE, "seed": "x"}))
    assert '(got "x")' in body["detail"] and "seed" in body["detail"]


@pytest.mark.parametrize(("request_", "status", "words"), [
    ({"robot": "baxtr"}, 404, "unknown robot 'baxtr' (did you mean 'baxter'?); known robots: "
                              "baxter, icub, panda, ur5e"),
    ({"plane": "frontl"}, 404, "unknown plane 'frontl' for robot 'baxter' (did you mean "
                               "'frontal'?); known planes: frontal, sagittal, oblique"),
])
def test_unknown_names_over_http_suggest_the_closest(client, request_, status, words):
    body = _problem(client.post("/v1/trajectories", json={**BASE, **request_}), status)
    assert words in body["detail"]
    assert body["type"].startswith("urn:gesto:problem:unknown-")


def test_get_robot_suggests_the_closest(client):
    body = _problem(client.get("/v1/robots/icb"), 404)
    assert "did you mean 'icub'?" in body["detail"]


def test_quote_json_and_json_position():
    assert quote_json(True) == "true" and quote_json("x") == '"x"'
    assert quote_json(float("inf")) == "Infinity"
    assert quote_json(b"raw") == '"b\'raw\'"'  # not JSON-able: its text, quoted
    long = quote_json(list(range(1000)))
    assert len(long) == MAX_QUOTE and long.endswith("...")
    assert len(quote_json("y" * 10**6)) == MAX_QUOTE
    assert quote_json("é") == '"é"'
    text = '{\n  "a": 1,\n}'
    assert json_position(text, 12) == "line 3, column 1 (character 12)"
    assert json_position(text, 0) == "line 1, column 1 (character 0)"
    assert json_position(None, 7) == "character 7"
    assert json_position("{}", 99) == "character 99"


def test_request_text_decodes_bytes_as_json_loads_does():
    assert request_text(b'{"a": 1}') == '{"a": 1}'
    assert request_text('{"a": 1}'.encode("utf-16")) == '{"a": 1}'
    assert request_text("text") == "text"
    assert request_text(None) is None and request_text({"a": 1}) is None


def test_validation_detail_places_only_the_bodys_own_syntax_error():
    from gesto.service.problems import validation_detail

    text = '{"a": 1,}'
    detail, items, _ = validation_detail([{"type": "json_invalid", "loc": ("body", 8),
                                        "msg": "JSON decode error", "input": {},
                                        "ctx": {"error": "Expecting property name enclosed "
                                                         "in double quotes"}}], text)
    assert detail == ("body: invalid JSON at line 1, column 9 (character 8): Expecting property "
                      "name enclosed in double quotes")
    # A field of its own holding JSON text (pydantic's Json type) keeps its name.
    detail, items, _ = validation_detail([{"type": "json_invalid", "loc": ("body", "config"),
                                        "msg": "Invalid JSON: EOF while parsing",
                                        "input": "{"}], None)
    assert detail == "config: Invalid JSON: EOF while parsing"
    assert items == [{"field": "config", "message": "Invalid JSON: EOF while parsing",
                      "value": None}]


def test_a_robot_named_in_another_case_is_that_robot(client):
    answer = client.post("/v1/trajectories", json={**BASE, "robot": "Baxter"})
    assert answer.status_code == 200, answer.text[:300]
    assert answer.json()["robot"] == "baxter"
    assert client.get("/v1/robots/PANDA").json()["name"] == "panda"
