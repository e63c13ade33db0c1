"""The README's (and docs/'s) commands and field names against the code, where a machine can
check them: every ``gesto`` command parses with the CLI's own parser (a usage synopsis: each
sub-command, option and listed choice exists), every ``make`` target is in the Makefile,
every script run exists and takes the options given, every ``curl`` names a route of the app
and its body validates as that route's request model, every ``json`` block's keys are the
fields of a schema of the API, the endpoint table's request fields and their listed values
are the request model's, dotted response fields (``distortion.limit_tolerance``) exist, and
the project's Python names (``planning.rescale``) import. Nothing runs: no server, no model.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import importlib
import io
import json
import re
import shlex
from functools import cache
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

import pytest
from pydantic import ValidationError

from gesto.cli.main import build_parser
from gesto.service import schemas

ROOT = Path(__file__).parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
SHELL = {"sh", "bash", "shell", "console", "zsh"}
# The project's packages, named in the docs as gesto.<package> or, in running text, <package>.
PACKAGES = ("gesto", "robots", "planning", "generative", "service")
FENCE = re.compile(r"^(?P<indent> *)```(?P<lang>[\w+-]*)[^\n]*\n(?P<body>.*?)^(?P=indent)```",
                   re.S | re.M)


def blocks(page: Path) -> list[tuple[str, str, int]]:
    """(language, body, first line) of each fenced block."""
    text = page.read_text()
    return [(m["lang"].lower(), m["body"], text.count("\n", 0, m.start()) + 2)
            for m in FENCE.finditer(text)]


def prose(page: Path) -> str:
    """The page without its fenced blocks."""
    return FENCE.sub("", page.read_text())


def inline_code(page: Path) -> list[str]:
    return re.findall(r"`([^`\n]+)`", prose(page))


def commands(body: str) -> list[list[str]]:
    """Shell command lines of a block as argument lists: continuation lines and quoted strings
    that run across lines joined, comments dropped, cut at a pipe, redirection, ``&`` or
    ``;``."""
    lines, pending = [], ""
    for line in body.splitlines():
        pending += line + "\n"
        if pending.rstrip().endswith("\\"):
            pending = pending.rstrip()[:-1] + " "
            continue
        try:
            words = shlex.split(pending, comments=True)
        except ValueError:  # a quotation still open: the string goes on on the next line
            continue
        pending = ""
        for i, word in enumerate(words):
            if word in {"|", "||", "&&", ";", "&", ">", ">>", "<", "2>"}:
                words = words[:i]
                break
        if words:
            lines.append(words)
    assert not pending.strip(), f"unclosed quotation or continuation: {pending!r}"
    return lines


def synopsis(words: list[str]) -> bool:
    """A usage line ([optional], (a | b), PLACEHOLDER ...) rather than a command to run."""
    return any(re.search(r"[\[\]()|]|\.\.\.", w) for w in words)


# --- gesto --------------------------------------------------------------------------------


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _option(chain: list[argparse.ArgumentParser], name: str) -> argparse.Action | None:
    for parser in reversed(chain):
        if name in parser._option_string_actions:
            return parser._option_string_actions[name]
    return None


def check_gesto_synopsis(words: list[str]) -> list[str]:
    """Each sub-command and option exists where it is used, and values listed for an option
    with choices are among them (``--model flow|cgan``)."""
    chain, problems, action, values = [build_parser()], [], None, 0
    for raw in words:
        word = raw.strip("[](),")
        if word in {"", "|", "...", "<", ">"}:
            continue
        if word.startswith("-"):
            name, _, value = word.partition("=")
            action = _option(chain, name)
            if action is None:
                problems.append(f"{' '.join(p.prog for p in chain[-1:])}: no option {name}")
                continue
            values = 0 if value or action.nargs == 0 else (
                1 if action.nargs in (None, "?") else 99)
            if value:
                problems += _choices(action, value)
            continue
        subcommands = _subcommands(chain[-1])
        if values:
            values -= 1
            problems += _choices(action, word)
        elif subcommands and word in subcommands:
            chain.append(subcommands[word])
        elif subcommands and len(chain) == 1:
            problems.append(f"gesto: no sub-command {word!r} (has {', '.join(subcommands)})")
    return problems


def _choices(action: argparse.Action, value: str) -> list[str]:
    if not action.choices or not re.fullmatch(r"[a-z0-9_|-]+", value):
        return []  # no choices, or a placeholder (FILE, N, C)
    return [f"{action.option_strings[0]}: {v!r} is not one of {sorted(action.choices)}"
            for v in value.split("|") if v and v not in action.choices]


def check_gesto_command(words: list[str]) -> list[str]:
    """A command to run parses as given with the CLI's own parser."""
    stderr = io.StringIO()
    try:
        with contextlib.redirect_stderr(stderr):
            build_parser().parse_args(words)
    except SystemExit:
        return [stderr.getvalue().strip().splitlines()[-1]]
    return []


def gesto_argv(words: list[str]) -> list[str] | None:
    if words and (words[0] == "gesto" or words[0].endswith("/gesto")):
        return words[1:]
    return None


# --- make, scripts, curl --------------------------------------------------------------------


@cache
def make_targets() -> set[str]:
    targets = set()
    for line in (ROOT / "Makefile").read_text().splitlines():
        match = re.match(r"^([A-Za-z0-9_.%/ -]+):(?!=)", line)
        if match and not line.startswith("\t"):
            targets |= set(match[1].split())
    return targets - {".PHONY"}


@cache
def script_options(path: Path) -> set[str]:
    """The option strings a script's argparse takes (literal ``add_argument`` arguments)."""
    options = {"-h", "--help"}
    for node in ast.walk(ast.parse(path.read_text())):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == "add_argument"):
            options |= {a.value for a in node.args
                        if isinstance(a, ast.Constant) and isinstance(a.value, str)}
    return options


def check_python(words: list[str]) -> list[str]:
    """``python script.py --option ...``: the script exists and takes each option;
    ``python -m pytest PATH``: the paths exist."""
    args = words[1:]
    if args[:2] == ["-m", "pytest"]:
        return [f"no test path {a}" for a in args[2:]
                if not a.startswith("-") and not (ROOT / a.split("::")[0]).exists()]
    if args[:1] == ["-m"] and len(args) > 1 and args[1].startswith(("bench.", "gesto.")):
        # A module of the repository (bench.x: bench/x.py) or of the package (gesto.x.y).
        parts = args[1].split(".")
        folder = parts[1:-1] if parts[0] == "gesto" else parts[:-1]
        args = ["/".join([*folder, parts[-1]]) + ".py", *args[2:]]
    if not args or not args[0].endswith(".py"):
        return []
    script = ROOT / args[0]
    if not script.is_file():
        return [f"no script {args[0]}"]
    options = script_options(script)
    return [f"{args[0]}: no option {w}" for w in (a.strip("[]()") for a in args[1:])
            if w.startswith("--") and w.split("=")[0] not in options]


@cache
def app():
    from gesto.service.app import create_app

    return create_app()


@cache
def spec() -> dict:
    return app().openapi()


def _operation(path: str, method: str) -> dict | None:
    """The spec's operation at ``path``; {} for a route the spec leaves out (/metrics, /docs,
    static files); None when the app has no such route."""
    for template, operations in spec()["paths"].items():
        pattern = "^" + re.sub(r"\{[^/]+\}", "[^/]+", template) + "$"
        if re.match(pattern, path) and method in operations:
            return operations[method]
    from starlette.routing import Match

    scope = {"type": "http", "path": path, "method": method.upper(), "root_path": ""}
    if any(route.matches(scope)[0] is Match.FULL for route in app().routes):
        return {}
    return None


def check_curl(words: list[str], variables: dict[str, str]) -> list[str]:
    """The route exists for the method; a JSON body validates as its request model; query
    parameters are the route's."""
    url, method, data, i = None, "get", None, 1
    while i < len(words):
        word = words[i]
        if word in {"-X", "--request"}:
            method, i = words[i + 1].lower(), i + 1
        elif word in {"-d", "--data", "--data-raw", "--json"}:
            data, i = words[i + 1], i + 1
            method = "post" if method == "get" else method
        elif word in {"-H", "--header", "-o", "--output", "-u", "-w"}:
            i += 1
        elif not word.startswith("-") and ("localhost" in word or "://" in word
                                           or word.startswith("127.")):
            url = word
        i += 1
    if url is None:
        return []
    parts = urlsplit(url if "://" in url else f"http://{url}")
    operation = _operation(parts.path or "/", method)
    if operation is None:
        return [f"no route {method.upper()} {parts.path}"]
    problems = []
    declared = {p["name"] for p in operation.get("parameters", []) if p["in"] == "query"}
    problems += [f"{parts.path}: no query parameter {name!r}"
                 for name in parse_qs(parts.query) if name not in declared]
    if data is not None:
        body = re.sub(r"\$(?:\{(\w+)\}|(\w+))",
                      lambda m: variables.get(m[1] or m[2], m[0]), data)
        content = operation.get("requestBody", {}).get("content", {})
        ref = content.get("application/json", {}).get("schema", {}).get("$ref")
        if ref is None:
            return [*problems, f"{method.upper()} {parts.path} takes no JSON body"]
        model = getattr(schemas, ref.rsplit("/", 1)[-1])
        try:
            model.model_validate_json(body)
        except ValidationError as error:
            problems.append(f"{method.upper()} {parts.path}: {error}")
    return problems


# --- the checks, per page ---------------------------------------------------------------------


def page_ids():
    return [str(p.relative_to(ROOT)) for p in PAGES]


@pytest.fixture(params=PAGES, ids=page_ids())
def page(request) -> Path:
    return request.param


def test_shell_blocks_run_as_written(page):
    problems = []
    for lang, body, line in blocks(page):
        if lang and lang not in SHELL:
            continue
        variables = {}
        for words in commands(body):
            where = f"{page.name}:{line}: {' '.join(words)[:90]}"
            assignment = re.fullmatch(r"([A-Za-z_]\w*)=(.*)", words[0], re.S)
            if assignment and len(words) == 1:
                variables[assignment[1]] = assignment[2]
                continue
            found = []
            argv = gesto_argv(words)
            if argv is not None:
                found = (check_gesto_synopsis(argv) if synopsis(argv) or not lang
                         else check_gesto_command(argv))
            elif words[0] == "make":
                found = [f"no make target {t}" for t in words[1:]
                         if not t.startswith("-") and "=" not in t and t not in make_targets()]
            elif words[0] == "python" or words[0].endswith(("/python", "/python3")):
                found = check_python(words)
            elif words[0] == "curl":
                found = check_curl(words, variables)
            problems += [f"{where}\n    {p}" for p in found]
    assert not problems, "\n".join(problems)


def test_inline_commands_name_what_exists(page):
    """``gesto ...`` and ``make ...`` in the text: sub-commands, options and choices exist."""
    problems = []
    for code in inline_code(page):
        try:
            words = shlex.split(code)
        except ValueError:
            continue
        argv = gesto_argv(words)
        if argv and re.fullmatch(r"-.*|[a-z][a-z-]*", argv[0]):
            problems += [f"`{code}`: {p}" for p in check_gesto_synopsis(argv)]
        elif words[0] == "make" and len(words) > 1:
            problems += [f"`{code}`: no make target {t}" for t in words[1:]
                         if t not in make_targets()]
    assert not problems, "\n".join(problems)


def _component_fields() -> dict[str, set[str]]:
    return {name: set(schema.get("properties", {}))
            for name, schema in spec()["components"]["schemas"].items()}


def test_json_blocks_are_the_api_schemas(page):
    """A ``json`` block is JSON, and an object's keys are all fields of one schema of the API
    (a request or response body, or a part of one)."""
    problems = []
    components = _component_fields()
    for lang, body, line in blocks(page):
        if lang not in {"json", "jsonc"}:
            continue
        try:
            value = json.loads(body)
        except json.JSONDecodeError as error:
            problems.append(f"{page.name}:{line}: not JSON ({error})")
            continue
        for item in value if isinstance(value, list) else [value]:
            if isinstance(item, dict) and not any(set(item) <= f for f in components.values()):
                problems.append(f"{page.name}:{line}: keys {sorted(item)} are the fields of no "
                                "schema of the API")
    assert not problems, "\n".join(problems)


def _request_models() -> dict[str, type]:
    """``POST /v1/...`` -> its request model."""
    models = {}
    for path, operations in spec()["paths"].items():
        for method, operation in operations.items():
            content = operation.get("requestBody", {}).get("content", {})
            ref = content.get("application/json", {}).get("schema", {}).get("$ref")
            if ref:
                models[f"{method.upper()} {path}"] = getattr(schemas, ref.rsplit("/", 1)[-1])
    return models


def _field_schema(model: type, name: str) -> dict | None:
    schema = model.model_json_schema(by_alias=True)
    field = schema["properties"].get(name)
    if field is None:
        return None
    defs = schema.get("$defs", {})
    for option in [field, *field.get("anyOf", [])]:
        if "$ref" in option:
            option = defs[option["$ref"].rsplit("/", 1)[-1]]
        if "enum" in option:
            return option
    return field


def test_endpoint_tables_list_the_request_fields(page):
    """A table row ``| `POST /v1/...` | `{field, a \\| b, field (x \\| y), ...}`: ... |``:
    each field is the request model's (by its JSON name), each listed value of an enum field
    one of its values."""
    problems = []
    models = _request_models()
    for row in re.findall(r"^\|\s*`((?:POST|GET|PUT) /[^`]*)`\s*\|\s*`?\{(.*?)\}`?:", prose(page),
                          re.M):
        endpoint, fields = row
        model = models.get(endpoint.strip())
        if model is None:
            continue
        text = fields.replace("\\|", "|")
        text = re.sub(r"\{[^{}]*\}", "", text)  # a nested object's fields
        for name, values in re.findall(r"([a-z_]+)\s*(?:\(([^()]*)\))?", text):
            field = _field_schema(model, name)
            if field is None:
                problems.append(f"{endpoint}: {model.__name__} has no field {name!r}")
                continue
            listed = [v.strip() for v in (values or "").split("|")]
            if "enum" in field and len(listed) > 1:
                problems += [f"{endpoint}: {name} has no value {v!r} ({field['enum']})"
                             for v in listed if v not in field["enum"]]
    assert not problems, "\n".join(problems)


RESPONSE = schemas.TrajectoryResponse
FILE_SUFFIXES = {"png", "py", "json", "jsonl", "md", "csv", "yaml", "txt", "npz", "pt", "gz"}


def _resolve_response(path: list[str]) -> str | None:
    """None when ``a.b.c`` is a field path of the trajectory response, else the problem."""
    model = RESPONSE
    for i, name in enumerate(path):
        fields = {f.alias or n: f for n, f in model.model_fields.items()}
        if name not in fields:
            return f"{'.'.join(path[:i]) or 'the response'} has no field {name!r}"
        model = next((a for a in _classes(fields[name].annotation)), None)
        if model is None and i < len(path) - 1:
            return f"{'.'.join(path[:i + 1])} has no fields"
    return None


def _classes(annotation) -> list[type]:
    """The pydantic models in an annotation (``X | None``, ``list[X]``)."""
    from pydantic import BaseModel

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in getattr(annotation, "__args__", ()) for m in _classes(arg)]


def test_dotted_names_exist(page):
    """```distortion.limit_tolerance```: a field of the trajectory response;
    ```planning.rescale```: importable from the project."""
    problems = []
    top = set(RESPONSE.model_fields)
    for code in set(inline_code(page)):
        if not re.fullmatch(r"[A-Za-z_]\w*(\.\w+)+", code):
            continue
        parts = code.split(".")
        if parts[-1] in FILE_SUFFIXES:
            continue
        if parts[0] in top:
            problem = _resolve_response(parts)
        elif parts[0] in PACKAGES[1:] or (parts[0] == "gesto" and parts[1] in PACKAGES[1:]):
            problem = _import(parts)  # (gesto.access and gesto.service are loggers' names)
        else:
            continue
        if problem:
            problems.append(f"`{code}`: {problem}")
    assert not problems, "\n".join(problems)


def _import(parts: list[str]) -> str | None:
    if parts[0] != "gesto":
        parts = ["gesto", *parts]
    for i in range(len(parts), 0, -1):
        try:
            value = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for name in parts[i:]:
            if not hasattr(value, name):
                return f"{'.'.join(parts[:i])} has no {name!r}"
            value = getattr(value, name)
        return None
    return "does not import"


def test_python_blocks_parse_and_import(page):
    """A ``python`` block is Python, and what it imports from the project exists."""
    problems = []
    for lang, body, line in blocks(page):
        if lang not in {"python", "py"}:
            continue
        try:
            tree = ast.parse(body)
        except SyntaxError as error:
            problems.append(f"{page.name}:{line}: {error}")
            continue
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name.split(".") for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [[*node.module.split("."), a.name] for a in node.names]
            for parts in names:
                if parts[0] in PACKAGES and (problem := _import(parts)):
                    problems.append(f"{page.name}:{line}: {'.'.join(parts)}: {problem}")
    assert not problems, "\n".join(problems)


# --- the checker itself -----------------------------------------------------------------------


def test_the_checks_catch_stale_text():
    assert check_gesto_command(["plan", "--robot", "baxter", "--bogus"])
    assert check_gesto_command(["plan", "--mode", "fastest"])
    assert not check_gesto_command(["plan", "--robot", "baxter", "--target=0.7,-0.3,0.1"])
    assert check_gesto_synopsis(["train", "[--model", "flow|gan]"])
    assert check_gesto_synopsis(["plna", "--robot", "x"])
    assert not check_gesto_synopsis(["--robots-dir", "DIR", "plan", "--robot", "arm"])
    assert not check_gesto_synopsis(["experiment", "--mode", "closest", "legible"])
    assert check_curl(["curl", "localhost:8000/v1/trajectoriez"], {})
    assert not check_curl(["curl", "-s", "localhost:8000/metrics"], {})
    assert check_curl(["curl", "-X", "POST", "localhost:8000/v1/robots"], {})
    assert check_curl(["curl", "-X", "POST", "localhost:8000/v1/trajectories", "-d",
                       '{"robot": "baxter", "plane": "frontal", "styl": "careful"}'], {})
    assert not check_curl(["curl", "-X", "POST", "localhost:8000/v1/robots/icub/fk", "-d",
                           '{"start": $S}'], {"S": '{"r_elbow": 0.5}'})
    assert _resolve_response(["distortion", "pearson_normalized"])
    assert not _resolve_response(["validation", "median", "delay"])
    assert _import(["planning", "no_such_function"])
    assert commands('a --x \\\n  --y "1\n 2" # c\nb | c\n') == [["a", "--x", "--y", "1\n 2"],
                                                                   ["b"]]
