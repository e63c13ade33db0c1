"""schemathesis hooks (``SCHEMATHESIS_HOOKS=tests.service.schemathesis_hooks``): the one
exception to "a request that fits the schema is accepted".

A request may fit the schema and still ask for what the arm cannot do: a target out of its
reach, a start configuration outside its joint ranges or without one of its joints (the
joints of the robot named in the path), a profile the arm cannot play exactly. JSON Schema
cannot say which points an arm reaches or which joints a robot has. Those answers are 422
problems whose type names the cause; any other 422 to a schema-valid request is a finding.
The built-in ``positive_data_acceptance`` lets 422 through on these operations
(``schemathesis.toml``) and this check holds it to those causes.
"""

from __future__ import annotations

import json

import schemathesis

# The problem types where the arm's geometry or limits decide, and the service's two
# documented caps that several fields decide together (a duration of dt x samples, an answer
# of samples x joints x items), which JSON Schema cannot state either.
GEOMETRY = frozenset({
    "urn:gesto:problem:unreachable-path",  # the IK gives out along the path
    "urn:gesto:problem:unplannable-goal",  # beyond the arm's reach; a path too short or long
    "urn:gesto:problem:invalid-start",  # the start's joints: the robot's own, in their ranges
    "urn:gesto:problem:invalid-configuration",  # the start: its joints and their ranges
    "urn:gesto:problem:infeasible-profile",  # mode exact: the profile passes its limits
    "urn:gesto:problem:answer-too-large",  # GESTO_MAX_ANSWER_BYTES: samples x joints
    "urn:gesto:problem:profile-too-long",  # GESTO_MAX_DURATION: the profile's dt x samples
})


@schemathesis.check
def refused_only_where_geometry_decides(ctx, response, case):
    meta = case.meta
    if meta is None or not meta.generation.mode.is_positive or response.status_code != 422:
        return None
    try:
        problem = json.loads(response.content)
    except ValueError:
        problem = {}
    if problem.get("type") not in GEOMETRY:
        raise AssertionError(f"a schema-valid request was refused 422 {problem.get('type')!r}: "
                             f"{str(problem.get('detail'))[:300]}")
    return None
