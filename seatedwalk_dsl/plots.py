"""`sw report LOG --plots DIR`: the PNGs of a log that `logs` has read and checked.

Every plot is drawn in memory first and every path checked before any is written: a plot
that cannot be made leaves no others behind.
"""

from __future__ import annotations

import math
from pathlib import Path

from .logs import Log, is_number, shown, teaching_summary
from .paths import write_regular
from .report import loops, no_pose, num, unit_of
from .usage import UsageError


def plots(log: Log, folder: Path) -> list[str]:
    """The PNGs that make sense for `log` in `folder`; a line for each plot, written or not."""
    return write(render(log, folder))


def render(log: Log, folder: Path) -> list[tuple[Path | None, bytes | None, str]]:
    """(path, PNG, line) of each plot of `log`, drawn in memory: nothing is written yet.
    Without a plot, the path and the PNG are None and the line says why."""
    if not log.ticks:
        return [(None, None, f"no plots for {shown(log.name)}: it has no ticks")]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .paths import display_name

    where = display_name(folder)
    if log.teaching:  # the dotted lines: each *next*
        marks = [a["time"] for a, b in zip(log.ticks, log.ticks[1:]) if a["state"] != b["state"]
                 and a["state"] != "p_init"]
    else:
        marks = [r.end for r in loops(log) if r.complete]
    out = []

    def drawn(figure, name: str, why: str) -> None:
        if figure is None:
            out.append((None, None, f"no {name} in {where}: {why}"))
        else:
            out.append((folder / name, _png(plt, figure), ""))

    drawn(_imbalance(plt, log, marks), "imbalance.png",
          "the log has neither F_lhip and F_rhip nor T-r")
    if log.teaching:
        drawn(None, "trajectory.png", "a teaching session (run the motion to see where the "
              "chair goes)")
    elif not log.pose_known:
        drawn(None, "trajectory.png", no_pose(log))
    else:
        drawn(_trajectory(plt, log), "trajectory.png", "")
    drawn(_states(plt, log, marks), "states.png", "the log has no state ticks")
    return out


def write(rendered: list[tuple[Path | None, bytes | None, str]]) -> list[str]:
    """Write the plots `render` drew, each path checked first; a line for each."""
    from .paths import display_name
    from .paths import OutputError, check_output

    for path, _, _ in rendered:
        if path is not None:
            try:
                check_output(path, "plot")
            except OutputError as err:
                raise UsageError(f"cannot write {shown(err)}") from None
    lines = []
    for path, png, line in rendered:
        if path is not None:
            _write(path, png)
            line = f"wrote {display_name(path)}"
        lines.append(line)
    return lines


def _png(plt, fig) -> bytes:
    import io

    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format="png", dpi=110)
    finally:
        plt.close(fig)
    return buffer.getvalue()


def _write(path: Path, png: bytes) -> None:
    try:
        write_regular(path, png)
    except OSError as err:
        raise UsageError(f"cannot write {shown(path)}: {err.strerror or err}") from None


def make_folder(folder: Path) -> None:
    """The plots' folder, made if need be, and writable: proved by making a file there (the
    permission bits say nothing to root, nor of a read-only disk)."""
    from .paths import OutputError, check_folder

    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise UsageError(f"--plots {shown(folder)}: not a directory") from None
    except OSError as err:
        raise UsageError(f"--plots {shown(folder)}: cannot make it: {err.strerror or err}") \
            from None
    try:
        check_folder(folder, "plots")
    except OutputError as err:
        raise UsageError(f"--plots {shown(err)}") from None


def _plain(text: str) -> str:
    """A name as a plot shows it: escaped as printed (matplotlib warns of a glyph it lacks
    by printing it), and never mathtext (`$` is a dollar sign, not a formula to parse)."""
    return shown(text).replace("$", r"\$")


def _title(log: Log) -> str:
    return _plain(f"teaching {log.text('teach')}" if log.teaching else
                  f"recording {log.text('record')}" if log.recording else log.text("plan"))


def _imbalance(plt, log: Log, marks: list[float]):
    nan = math.nan
    t = [tick["time"] for tick in log.ticks]
    diff = [tick["sensors"]["F_lhip"] - tick["sensors"]["F_rhip"]
            if is_number(tick["sensors"].get("F_lhip"))
            and is_number(tick["sensors"].get("F_rhip")) else nan for tick in log.ticks]
    roll = [tick["joints"].get("T-r", nan) for tick in log.ticks]
    if all(math.isnan(v) for v in diff + roll):
        return None
    fig, ax = plt.subplots(figsize=(10, 4.5))
    ax.plot(t, diff, color="tab:blue", linewidth=1.2, label="F_lhip − F_rhip [raw]")
    ax.axhline(0, color="grey", linewidth=0.8)
    for m in marks:
        ax.axvline(m, color="grey", linestyle=":", linewidth=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("buttock imbalance F_lhip − F_rhip [raw]", color="tab:blue")
    twin = ax.twinx()
    role = "the balancer's output" if log.run.get("balance") else "commanded; balancer off"
    twin.plot(t, roll, color="tab:orange", linewidth=1, label=f"T-r ({role}) [deg]")
    twin.set_ylabel("T-r [deg]", color="tab:orange")
    handles = ax.get_legend_handles_labels()[0] + twin.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    dotted = "each next" if log.teaching else "loop ends"
    ax.set_title(f"{_title(log)}: buttock imbalance and torso roll (dotted: {dotted})")
    fig.tight_layout()
    return fig


def _trajectory(plt, log: Log):
    fig, ax = plt.subplots(figsize=(7, 7))
    poses = [tick["pose"] for tick in log.ticks if tick["pose"] is not None]
    ax.plot([p["y"] for p in poses], [p["x"] for p in poses], color="tab:green", label="chair")
    span = max([0.3] + [abs(p[k]) for p in poses for k in ("x", "y")])
    for r in loops(log):
        if r.complete and r.pose:
            yaw = math.radians(r.pose["yaw_deg"])
            ax.annotate("", xy=(r.pose["y"] + 0.06 * span * math.sin(yaw),
                                r.pose["x"] + 0.06 * span * math.cos(yaw)),
                        xytext=(r.pose["y"], r.pose["x"]),
                        arrowprops={"arrowstyle": "->", "color": "black"})
    ax.plot([poses[0]["y"]], [poses[0]["x"]], "o", color="black", label="start")
    ax.plot([poses[-1]["y"]], [poses[-1]["x"]], "s", color="tab:red", label="end")
    ax.set_xlabel("y [m] (left is positive)")
    ax.set_ylabel("x [m] (forward)")
    ax.invert_xaxis()  # seen from above, with forward up: left is on the left
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, linewidth=0.5)
    ax.legend()
    ax.set_title(f"{_title(log)}: chair trajectory\n(arrows: heading at each loop's end)")
    fig.tight_layout()
    return fig


def _spans(ticks: list[dict], key: tuple[str, str]) -> list[list[dict]]:
    """The runs of consecutive ticks spent in one state."""
    out, previous = [], None
    for tick in ticks:
        if (tick["motion"], tick["state"]) == key:
            if previous is None:
                out.append([])
            out[-1].append(tick)
            previous = tick
        else:
            previous = None
    return out


def _threshold(log: Log, key: tuple[str, str], ticks: list[dict]) -> float | None:
    if log.teaching:
        taught = teaching_summary(log).get("taught")
        value = taught.get(key[1]) if isinstance(taught, dict) else None
        return value if is_number(value) else None
    return next((t["C"] for t in ticks if (t["motion"], t["state"]) == key
                 and t["C"] is not None), None)


def _crowded(labels: list[tuple[float, float]], x: float, y: float, log: Log, panel) -> bool:
    """Whether a C label at (x, y) would overlap one already drawn (the legend has them all)."""
    span_x = max(log.ticks[-1]["time"] - log.ticks[0]["time"], 1e-9)
    low, high = panel.dataLim.y0, panel.dataLim.y1
    span_y = max(high - low, abs(y), 1e-9)
    if any(abs(x - a) < 0.07 * span_x and abs(y - b) < 0.08 * span_y for a, b in labels):
        return True
    labels.append((x, y))
    return False


def _series(spans: list[list[dict]]) -> tuple[list[float], list[float], list[float]]:
    """The times, u and s of the spans end to end, a NaN after each: one line, with gaps."""
    times, us, ss = [], [], []
    for span in spans:
        times += [t["time"] for t in span] + [math.nan]
        us += [math.nan if t["u"] is None else t["u"] for t in span] + [math.nan]
        ss += [math.nan if t["s"] is None else t["s"] for t in span] + [math.nan]
    return times, us, ss


def _states(plt, log: Log, marks: list[float]):
    """u (top) and s with its threshold C, one panel per unit of s, one colour per state."""
    ticks = [t for t in log.ticks if t["state"] != "p_init"]
    keys = list(dict.fromkeys((t["motion"], t["state"]) for t in ticks))
    if not keys:
        return None
    units = list(dict.fromkeys(_plain(unit_of(log, *key)) for key in keys))
    # u in its own unit: an angle's, a point's metres (a log older than that: the angle's)
    u_of = {key: _plain(log.u_units.get(key, "deg")) for key in keys}
    u_units = list(dict.fromkeys(u_of.values()))
    rows = len(u_units) + len(units)
    fig, axes = plt.subplots(rows, 1, figsize=(12, 1.6 + 2.4 * rows), sharex=True,
                             squeeze=False)
    u_panels, panels = [row[0] for row in axes[:len(u_units)]], \
        [row[0] for row in axes[len(u_units):]]
    au = u_panels[0]
    cmap = plt.get_cmap("tab10" if len(keys) <= 10 else "tab20")
    several = len({m for m, _ in keys}) > 1
    labelled: dict[int, list[tuple[float, float]]] = {}  # the C labels drawn, per panel
    for k, key in enumerate(keys):
        colour, unit = cmap(k % cmap.N), _plain(unit_of(log, *key))
        spans = _spans(log.ticks, key)
        c = _threshold(log, key, ticks)
        name = _plain(f"{key[0]}.{key[1]}" if several else key[1])
        label = f"{name}: C = {num(c, '.4g')} {unit}" if c is not None else f"{name}: no C"
        times, us, ss = _series(spans)
        u_panels[u_units.index(u_of[key])].plot(times, us, color=colour, linewidth=1.4,
                                                label=label)
        panel = panels[units.index(unit)]
        panel.plot(times, ss, color=colour, linewidth=1.4)
        if c is not None:
            for i, span in enumerate(spans):
                panel.hlines(c, span[0]["time"], span[-1]["time"], colors=[colour],
                             linestyles="--", linewidth=1.6, zorder=3)
            first = spans[0]
            if _crowded(labelled.setdefault(id(panel), []), first[0]["time"], c, log, panel):
                continue
            panel.annotate(f"C = {num(c, '.4g')} {unit}", xy=(first[0]["time"], c),
                           xytext=(0, 4), textcoords="offset points", fontsize=7.5,
                           color=colour, fontweight="bold")
    for ax in [*u_panels, *panels]:
        for m in marks:
            ax.axvline(m, color="grey", linestyle=":", linewidth=0.8)
        ax.grid(True, axis="y", linewidth=0.4, alpha=0.6)
    for unit, panel in zip(u_units, u_panels):
        panel.set_ylabel(f"u [{unit}]")
    # one legend of every state, beside the first u panel
    handles = [h for p in u_panels for h in p.get_legend_handles_labels()[0]]
    au.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              title="state")
    for unit, panel in zip(units, panels):
        panel.set_ylabel(f"s [{unit}]" if not unit.startswith("(") else f"s {unit}")
    panels[-1].set_xlabel("time [s]")
    dotted = "each next" if log.teaching else "loop ends"
    au.set_title(f"{_title(log)}: u and s of each state (dashed: its threshold C; dotted: "
                 f"{dotted})")
    fig.tight_layout()
    return fig
