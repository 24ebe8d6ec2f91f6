"""Model parameter files (`mock.yaml`, `sim.yaml`): the shipped one, or the user's."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml


def load_params(shipped: str, path: Path | None = None) -> dict:
    """The YAML file `path`, or the package's own `shipped` file beside this module."""
    if path is None:
        text = resources.files("seatedwalk_dsl.runtime").joinpath(shipped).read_text("utf-8")
    else:
        text = Path(path).read_text("utf-8")
    return yaml.safe_load(text)
