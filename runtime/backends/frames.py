"""Key frames of a simulator run as PNGs: `sw run --robot sim --frames DIR`.

Offscreen MuJoCo rendering needs no display: EGL (Debian's libegl1 and libegl-mesa0) by
default, or OSMesa (libosmesa6) with `MUJOCO_GL=osmesa`. A frame is taken when the run
starts, whenever a state of the first loop of a motion has ended (the pose that state
reached), and when the run ends. The camera looks at the chair from its front left
and follows it.
"""

from __future__ import annotations

import os
from pathlib import Path


class FramesUnavailable(Exception):
    pass


def use_offscreen_gl() -> None:
    """With no display, point MuJoCo at an offscreen GL that is installed: EGL, else OSMesa
    (call before `import mujoco`). With neither, MuJoCo keeps its default: the physics runs,
    and only `--frames` fails, saying what to install."""
    if "MUJOCO_GL" in os.environ or os.environ.get("DISPLAY"):
        return
    from ctypes.util import find_library

    for name, library in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if find_library(library):
            os.environ["MUJOCO_GL"] = name
            return


class KeyFrames:
    """A telemetry sink for the engine: passes every tick on, renders the key ones."""

    def __init__(self, backend, folder: Path, width: int = 480, height: int = 360):
        import mujoco

        self.mujoco, self.backend = mujoco, backend
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        try:
            self.renderer = mujoco.Renderer(backend.model, height, width)
        except Exception as err:  # no GL context: say which libraries give one
            raise FramesUnavailable(
                f"offscreen rendering is unavailable ({err}); install Debian's libegl1 and "
                "libegl-mesa0 (MUJOCO_GL=egl), or libosmesa6 with MUJOCO_GL=osmesa") from None
        self.camera = mujoco.MjvCamera()
        self.camera.azimuth, self.camera.elevation, self.camera.distance = 140.0, -18.0, 2.6
        self.count, self.last, self.written = 0, None, []
        # a frame that could not be written stops the frames, not the run
        self.failed: str | None = None

    def __call__(self, tick: dict) -> None:
        key = (tick["item"], tick["motion"], tick["state"], tick["loop"])
        if self.last is None:
            self._shot("start")
        elif key != self.last:
            _, motion, state, loop = self.last
            if loop == 1:
                self._shot(f"{motion}-{state}")
        self.last = key

    def _shot(self, label: str) -> None:
        from matplotlib.image import imsave

        if self.failed:
            return
        data = self.backend.data
        self.camera.lookat[:] = [data.qpos[0], data.qpos[1], 0.55]
        self.renderer.update_scene(data, self.camera)
        path = self.folder / f"{self.count:02d}-{label}.png"
        try:
            imsave(path, self.renderer.render())
        except OSError as err:
            self.failed = f"{path}: {err.strerror or err}"
            return
        self.written.append(path)
        self.count += 1

    def close(self) -> list[Path]:
        """The last frame ("end"), then `release`: the frames written."""
        if self.renderer is not None:
            self._shot("end")
        self.release()
        return self.written

    def release(self) -> None:
        """Let the renderer go (again: harmless)."""
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None
