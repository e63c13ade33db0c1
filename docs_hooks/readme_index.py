"""MkDocs hook: the site's home page is the README itself, its ``docs/`` links made relative
to the site, so the two never drift apart (``docs/index.md`` is only a placeholder)."""

from pathlib import Path


def on_page_read_source(page, config):
    if page.file.src_uri != "index.md":
        return None
    readme = Path(config["config_file_path"]).parent / "README.md"
    return readme.read_text().replace("](docs/", "](")
