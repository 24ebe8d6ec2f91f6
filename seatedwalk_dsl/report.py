"""`sw report LOG`: what a run did, from its telemetry log; `--plots DIR` draws it.

Works from the ticks alone, so the log of a run that was killed reports too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .runtime.telemetry import read_log


@dataclass
class Loop:
    item: int
    motion: str
    loop: int
    dx: float
    dy: float
    dyaw_deg: float
    ticks: int
    start: float
    end: float


def loops(ticks: list[dict]) -> list[Loop]:
    """Per-loop displacement in the run's frame, from the poses of the ticks."""
    out: list[Loop] = []
    before = {"x": 0.0, "y": 0.0, "yaw_deg": 0.0}
    current: list[dict] = []
    start_pose = before

    def close():
        if current and current[0]["pose"] is not None:
            last = current[-1]["pose"]
            out.append(Loop(current[0]["item"], current[0]["motion"], current[0]["loop"],
                            last["x"] - start_pose["x"], last["y"] - start_pose["y"],
                            last["yaw_deg"] - start_pose["yaw_deg"], len(current),
                            current[0]["time"], current[-1]["time"]))

    for tick in ticks:
        key = (tick["item"], tick["loop"])
        if tick["state"] == "p_init":
            close()
            current = []
        elif not current or (current[0]["item"], current[0]["loop"]) != key:
            close()
            current, start_pose = [tick], before
        else:
            current.append(tick)
        if tick["pose"] is not None:
            before = tick["pose"]
    close()
    return out


def teaching(log: Path) -> str:
    """A teaching session: how long it took, state by state, and what it taught."""
    run, ticks, summary = read_log(log)
    lines = [f"teaching {run.get('teach')} on {run.get('robot', '?')} ({run.get('backend', '?')}, "
             f"{run.get('panel', '?')} panel, {run.get('clock', '?')} clock)", ""]
    spans: dict[str, list[float]] = {}
    for tick in ticks:
        if tick["state"] != "p_init":
            spans.setdefault(tick["state"], []).append(tick["time"])
    rate = (run.get("rates_hz") or [5.0])[0]
    taught = (summary or {}).get("teaching", {}).get("taught", {})
    for state, times in spans.items():
        value = taught.get(state)
        shown = f"C = {value:.4g}" if value is not None else "not taught"
        lines.append(f" {state:<16} {len(times) / rate:6.1f} s  {shown}")
    if summary:
        t = summary["teaching"]
        lines += ["", f" {t['status']} in {t['duration_s']:.1f} s ({t['ticks']} ticks)"]
        lines += [f" FAULT: {fault}" for fault in t["faults"]]
    else:
        lines += ["", " (the session did not end by itself: no summary in the log)"]
    return "\n".join(lines)


def is_teaching(log: Path) -> bool:
    return "teach" in read_log(log)[0]


def compare(teach_log: Path, run_log: Path) -> str:
    """Teaching time next to reproduction time (the paper's E6: 47 s -> 17 s)."""
    _, _, summary = read_log(teach_log)
    taught_s = summary["teaching"]["duration_s"] if summary else float("nan")
    run, ticks, _ = read_log(run_log)
    rows = loops(ticks)
    rates = run.get("rates_hz") or [5.0]
    per_loop = [r.ticks / rates[min(r.item, len(rates) - 1)] for r in rows]
    if not per_loop:
        return " reproduction: no complete loop"
    loop_s = sum(per_loop) / len(per_loop)
    return (f" teaching {taught_s:.1f} s -> reproduction {loop_s:.1f} s per loop "
            f"({loop_s / taught_s:.2f} of the teaching time)")


def table(log: Path) -> str:
    run, ticks, summary = read_log(log)
    rows = loops(ticks)
    lines = [f"{run.get('plan', '?')} on {run.get('robot', '?')} ({run.get('backend', '?')}, "
             f"{run.get('clock', '?')} clock, balancer {'on' if run.get('balance') else 'off'})",
             "",
             " loop  motion            dx [m]   dy [m]  dyaw [deg]  ticks  time [s]",
             " ----  ----------------  -------  -------  ----------  -----  --------"]
    rates = run.get("rates_hz") or [5.0]

    def seconds(r: Loop) -> float:
        return r.ticks / rates[min(r.item, len(rates) - 1)]

    for i, r in enumerate(rows, 1):
        lines.append(f" {i:>4}  {r.motion:<16}  {r.dx:+7.3f}  {r.dy:+7.3f}  {r.dyaw_deg:+10.1f}  "
                     f"{r.ticks:>5}  {seconds(r):8.1f}")
    by_motion: dict[str, list[Loop]] = {}
    for r in rows:
        by_motion.setdefault(r.motion, []).append(r)
    if by_motion:
        lines.append("")
        for motion, rs in by_motion.items():
            n = len(rs)
            travel = sum(math.copysign(math.hypot(r.dx, r.dy), r.dx) for r in rs) / n
            lines.append(f" {motion}: {n} loop{'s' if n != 1 else ''}, per loop "
                         f"{travel:+.3f} m of travel, {sum(r.dyaw_deg for r in rs) / n:+.1f} deg "
                         f"of yaw, {sum(seconds(r) for r in rs) / n:.1f} s")
    if ticks:
        last = ticks[-1]
        pose = last["pose"]
        lines.append("")
        lines.append(f" {len(ticks)} ticks, {last['time'] - ticks[0]['time']:.1f} s")
        if pose:
            lines.append(f" final pose: x {pose['x']:+.3f} m, y {pose['y']:+.3f} m, "
                         f"yaw {pose['yaw_deg']:+.1f} deg")
    faults = summary["faults"] if summary else [t["fault"] for t in ticks if t.get("fault")]
    for fault in faults:
        lines.append(f" FAULT: {fault}")
    if summary is None:
        lines.append(" (the run did not end by itself: no summary in the log)")
    return "\n".join(lines)


def plots(log: Path, folder: Path) -> list[Path]:
    """PNGs: buttock imbalance, chair trajectory, u and s per state."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run, ticks, _ = read_log(log)
    folder.mkdir(parents=True, exist_ok=True)
    rows = loops(ticks)
    name = run.get("plan", log.stem)
    t = [tick["time"] for tick in ticks]
    written = []

    fig, ax = plt.subplots(figsize=(10, 4.5))
    diff = [(tick["sensors"]["F_lhip"] - tick["sensors"]["F_rhip"])
            if tick["sensors"].get("F_lhip") is not None else float("nan") for tick in ticks]
    ax.plot(t, diff, color="tab:blue", label="F_lhip - F_rhip")
    ax.axhline(0, color="grey", linewidth=0.8)
    for r in rows:
        ax.axvline(r.end, color="grey", linestyle=":", linewidth=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("buttock imbalance [raw]", color="tab:blue")
    roll = ax.twinx()
    roll.plot(t, [tick["joints"]["T-r"] for tick in ticks], color="tab:orange", linewidth=1,
              label="T-r (balancer output)")
    roll.set_ylabel("T-r [deg]", color="tab:orange")
    ax.set_title(f"{name}: buttock imbalance and torso roll (dotted: loop ends)")
    fig.legend(loc="upper left", bbox_to_anchor=(0.08, 0.88))
    fig.tight_layout()
    written.append(_save(fig, folder / "imbalance.png"))

    fig, ax = plt.subplots(figsize=(7, 7))
    poses = [tick["pose"] for tick in ticks if tick["pose"] is not None]
    if poses:
        ax.plot([p["y"] for p in poses], [p["x"] for p in poses], color="tab:green")
        for r in rows:
            p = next(tick["pose"] for tick in ticks if tick["time"] >= r.end and tick["pose"])
            yaw = math.radians(p["yaw_deg"])
            ax.annotate("", xy=(p["y"] + 0.06 * math.sin(yaw), p["x"] + 0.06 * math.cos(yaw)),
                        xytext=(p["y"], p["x"]), arrowprops={"arrowstyle": "->", "color": "black"})
        ax.plot([0], [0], "o", color="black", label="start")
        ax.plot([poses[-1]["y"]], [poses[-1]["x"]], "s", color="tab:red", label="end")
    ax.set_xlabel("y [m] (left is positive)")
    ax.set_ylabel("x [m] (forward)")
    ax.invert_xaxis()  # seen from above, with forward up: left is on the left
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, linewidth=0.5)
    ax.legend()
    ax.set_title(f"{name}: chair trajectory (arrows: heading at each loop's end)")
    fig.tight_layout()
    written.append(_save(fig, folder / "trajectory.png"))

    states = [tick for tick in ticks if tick["state"] != "p_init"]
    names = list(dict.fromkeys((tick["motion"], tick["state"]) for tick in states))
    fig, (au, asens) = plt.subplots(2, 1, figsize=(12, 6.5), sharex=True)
    colors = plt.get_cmap("tab10")
    for k, key in enumerate(names):
        pts = [tick for tick in states if (tick["motion"], tick["state"]) == key]
        label = f"{key[0]}.{key[1]}" if len({m for m, _ in names}) > 1 else key[1]
        au.plot([p["time"] for p in pts], [p["u"] for p in pts], ".", markersize=2.5,
                color=colors(k % 10), label=label)
        asens.plot([p["time"] for p in pts], [p["s"] for p in pts], ".", markersize=2.5,
                   color=colors(k % 10))
        asens.plot([p["time"] for p in pts], [p["C"] for p in pts], "_", markersize=4,
                   color=colors(k % 10), alpha=0.5)
    au.set_ylabel("u [deg]")
    asens.set_ylabel("s (dots) and C (dashes)")
    asens.set_xlabel("time [s]")
    au.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="state")
    au.set_title(f"{name}: u and s of each state")
    fig.tight_layout()
    written.append(_save(fig, folder / "states.png"))
    return written


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path
