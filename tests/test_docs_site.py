"""The documentation site builds with warnings as errors, renders the OpenAPI reference, and
the README stays a ten-minute read."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def _nav_pages(nav) -> list[str]:
    pages = []
    for entry in nav:
        for value in entry.values():
            pages.extend(_nav_pages(value) if isinstance(value, list) else [value])
    return pages


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    result = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert result.returncode == 0, f"mkdocs build --strict failed:\n{result.stderr[-4000:]}"
    return out


def test_every_page_of_the_nav_is_built(site):
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text().replace("!!python", "#"))
    pages = _nav_pages(config["nav"])
    assert len(pages) >= 9
    for page in pages:
        built = site / ("index.html" if page == "index.md" else page[:-3] + "/index.html")
        assert built.is_file(), page
        assert len(built.read_text()) > 2000, f"{page} is nearly empty"


def test_every_docs_page_is_in_the_nav():
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    listed = set(_nav_pages(config["nav"]))
    written = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").glob("*.md")}
    assert written == listed


def test_the_openapi_reference_is_rendered_from_the_shipped_spec(site):
    spec = json.loads((ROOT / "openapi" / "openapi.json").read_text())
    html = (site / "api-reference" / "index.html").read_text()
    text = re.sub(r"<[^>]+>", "", html)  # path parameters are wrapped in spans
    for path, operations in spec["paths"].items():
        for method in operations:
            assert f"{method.upper()} {path}" in text, (method, path)
    for schema in spec["components"]["schemas"]:
        assert schema in text, schema


def test_the_figures_the_pages_show_are_in_the_site(site):
    for page in (ROOT / "docs").glob("*.md"):
        for target in re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", page.read_text()):
            assert (page.parent / target).is_file(), f"{page.name}: {target}"
            assert (site / target).is_file(), f"{page.name}: {target} not copied into the site"


def test_the_readme_is_short_and_points_at_the_docs():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 200
    for command in ("make serve", "make test", "make docs"):
        assert command in readme
    for page in ("docs/robots.md", "docs/planning.md", "docs/api.md", "docs/benchmarks.md"):
        assert page in readme and (ROOT / page).is_file()
