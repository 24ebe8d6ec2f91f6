"""A plan drawn over its map (`sw plan --picture`, `sw go --picture`): a PNG, drawn in memory
first, so nothing is written unless the whole picture was made.

The map in world coordinates (free white, occupied black, unknown grey, and, pale red, the
free cells where the chair's centre may not go: `Grid.blocked(radius)`); the start and the
goal as arrows, the chair's disc at the goal and the goal's tolerance; each planned path as
a line through its predicted poses (the first bold, later replans faint); the path driven,
a marker after each loop. Without a map: a plain frame around the poses.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..paths import write_regular
from .geometry import Pose2
from .grid import Grid

# A map larger than this is cropped to the poses (with a margin); a smaller one is shown whole.
WHOLE_MAP_M = 12.0
FREE, OCCUPIED, UNKNOWN, KEPT_OUT = (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), (0.62, 0.62, 0.62), \
    (1.0, 0.85, 0.85)


def render(grid: Grid | None, start: Pose2, goal: Pose2, planned: Sequence[Sequence[Pose2]],
           driven: Sequence[Pose2] | None = None, *, radius: float = 0.0, title: str = "",
           tol_m: float = 0.05) -> bytes:
    """The picture as PNG bytes, 1056 x 792 pixels, the legend right of the map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Patch

    fig, ax = plt.subplots(figsize=(9.6, 7.2), dpi=110)
    fig.subplots_adjust(left=0.08, right=0.70, bottom=0.08, top=0.93)  # the legend beside
    try:
        poses = [start, goal, *(p for path in planned for p in path), *(driven or ())]
        handles = []
        if grid is not None:
            ax.imshow(_colours(grid, radius), origin="lower", extent=grid.bounds(),
                      interpolation="nearest", zorder=0)
            handles += [Patch(facecolor=OCCUPIED, label="occupied"),
                        Patch(facecolor=UNKNOWN, label="unknown")]
            if radius > 0:
                handles.append(Patch(facecolor=KEPT_OUT, edgecolor="0.7",
                                     label=f"chair's centre kept out ({radius:g} m disc)"))
        for i, path in enumerate(planned):
            xy = np.array([(p[0], p[1]) for p in path], dtype=float).reshape(-1, 2)
            first = i == 0
            line, = ax.plot(xy[:, 0], xy[:, 1], "-o" if first else "-", color="tab:blue",
                            lw=2.4 if first else 1.0, ms=3.5, alpha=1.0 if first else 0.35,
                            zorder=3 if first else 2)
            if first:
                line.set_label("planned")
            elif i == 1:
                line.set_label("replanned")
        if driven:
            xy = np.array([(p[0], p[1]) for p in driven], dtype=float).reshape(-1, 2)
            ax.plot(xy[:, 0], xy[:, 1], "-s", color="tab:orange", lw=1.6, ms=5, zorder=4,
                    label="driven (after each loop)")
        size = _arrow_size(grid, poses)
        for pose, colour, label in ((start, "tab:green", "start"), (goal, "tab:red", "goal")):
            dx, dy = size * math.cos(math.radians(pose[2])), size * math.sin(math.radians(pose[2]))
            ax.arrow(pose[0], pose[1], dx, dy, width=size * 0.08, head_width=size * 0.35,
                     length_includes_head=True, color=colour, zorder=5, label=label)
        if radius > 0:
            ax.add_patch(Circle((goal[0], goal[1]), radius, fill=False, ls="--",
                                color="tab:red", lw=1.2, zorder=5, label="chair at the goal"))
        if tol_m > 0:
            ax.add_patch(Circle((goal[0], goal[1]), tol_m, fill=False, color="tab:red",
                                lw=0.8, zorder=5, label=f"goal tolerance ({tol_m:g} m)"))
        xmin, xmax, ymin, ymax = _limits(grid, poses, radius)
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        if grid is None:
            ax.grid(True, color="0.88")
        if title:
            ax.set_title(_plain(title))
        lines, labels = ax.get_legend_handles_labels()
        ax.legend(lines + handles, labels + [h.get_label() for h in handles],
                  loc="upper left", bbox_to_anchor=(1.03, 1.0), fontsize=8)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=110)
    finally:
        plt.close(fig)
    return buffer.getvalue()


def draw(out: Path, grid: Grid | None, start: Pose2, goal: Pose2,
         planned: Sequence[Sequence[Pose2]], driven: Sequence[Pose2] | None = None, *,
         radius: float = 0.0, title: str = "", tol_m: float = 0.05) -> Path:
    """`render`, then write it to `out`: checked first (`paths.check_output`, which raises
    `paths.OutputError`, an OSError naming the path), written only once drawn."""
    from ..paths import OutputError, check_output

    out = check_output(out, "picture")
    png = render(grid, start, goal, planned, driven, radius=radius, title=title, tol_m=tol_m)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        write_regular(out, png)
    except OSError as err:
        raise OutputError(f"{out}: {err.strerror or err}") from None
    return out


def _colours(grid: Grid, radius: float) -> np.ndarray:
    """RGB [rows, cols, 3], row 0 the bottom (imshow's origin="lower")."""
    image = np.empty(grid.shape + (3,))
    image[:] = FREE
    if radius > 0:
        image[grid.blocked(radius)] = KEPT_OUT
    image[grid.unknown] = UNKNOWN
    image[grid.occupied] = OCCUPIED
    return image


def _limits(grid: Grid | None, poses: list, radius: float) -> tuple[float, ...]:
    """xmin, xmax, ymin, ymax shown: the whole map if it is small, else the poses with room
    around (within the map)."""
    xy = np.array([(p[0], p[1]) for p in poses], dtype=float)
    xy = xy[np.isfinite(xy).all(axis=1)]
    if not len(xy):
        xy = np.zeros((1, 2))
    margin = max(1.0, 2 * radius)
    box = [xy[:, 0].min() - margin, xy[:, 0].max() + margin,
           xy[:, 1].min() - margin, xy[:, 1].max() + margin]
    if grid is None:
        return tuple(box)
    xmin, xmax, ymin, ymax = grid.bounds()
    if max(xmax - xmin, ymax - ymin) <= WHOLE_MAP_M:
        return xmin, xmax, ymin, ymax
    return (max(box[0], xmin), min(box[1], xmax), max(box[2], ymin), min(box[3], ymax))


def _arrow_size(grid: Grid | None, poses: list) -> float:
    xmin, xmax, ymin, ymax = _limits(grid, poses, 0.0)
    return 0.06 * max(xmax - xmin, ymax - ymin)


def _plain(text: str) -> str:
    """A title as shown: control characters escaped, `$` a dollar sign (not mathtext)."""
    shown = "".join(c if c.isprintable() else f"\\x{ord(c):02x}" if ord(c) < 0x100
                    else f"\\u{ord(c):04x}" for c in str(text))
    return shown.replace("$", r"\$")
