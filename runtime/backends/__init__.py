"""`--robot mock|sim|hardware`: the backend a run or a teaching session drives."""

from __future__ import annotations

from pathlib import Path

KINDS = ("mock", "sim", "hardware")


class BackendUnavailable(Exception):
    """The backend asked for cannot be used here (not built yet, or missing its config)."""


def make_backend(kind: str, robot, clock, seed: int | None = None,
                 mock_params: Path | None = None, config: Path | None = None,
                 sim_params: dict | None = None, network=None):
    if kind == "mock":
        from .mock import MockRobot, load_params
        from ..params import DataFileError

        try:
            return MockRobot(robot, clock, load_params(mock_params), seed=seed)
        except DataFileError as err:
            raise BackendUnavailable(str(err)) from None
    if kind == "sim":
        try:
            from .sim import SimBackend
        except ImportError:
            raise BackendUnavailable("--robot sim needs MuJoCo: pip install '.[sim]'") from None
        from .scene import SceneError

        try:
            return SimBackend(robot, clock, sim_params)
        except (SceneError, ImportError) as err:
            raise BackendUnavailable(str(err)) from None
    if kind == "hardware":
        from .hardware import HardwareBackend, load_config

        if config is None:
            raise BackendUnavailable("--robot hardware needs --config FILE (ports and channel "
                                     "maps; `sw emulate --config FILE` writes one for emulated "
                                     "boards)")
        try:
            return HardwareBackend(robot, load_config(config), clock, network=network).start()
        except (ValueError, OSError) as err:
            raise BackendUnavailable(str(err)) from None
    raise BackendUnavailable(f"unknown backend `{kind}` (one of {', '.join(KINDS)})")
