"""Find a robot's URDF inside the pip distribution that ships it."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

from gesto.robots.spec import UrdfSource


def urdf_path(source: UrdfSource) -> Path:
    """The URDF file of ``source``; raises FileNotFoundError naming the package and model."""
    if source.source == "file":
        path = Path(source.model)
    elif source.source == "example-robot-data":
        root = importlib.metadata.distribution("example-robot-data").locate_file(
            "cmeel.prefix/share/example-robot-data/robots"
        )
        path = Path(str(root)) / source.model
    else:  # icub-models
        import icub_models

        path = Path(icub_models.get_models_path()) / source.model / "model.urdf"
    if not path.is_file():
        raise FileNotFoundError(f"{source.source} has no model {source.model!r} (looked at {path})")
    return path
