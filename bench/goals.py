"""`sw go` on the mock, closed loop beside open loop: ten goals within 2 m of the start on
the lab map (`motions/maps/lab.yaml`), any yaw, drawn with seed 16 where the chair fits, as
tests/test_go.py draws them. Each goal is run with `sw go` (re-planning after each loop)
and `sw go --open-loop` (the first plan run to its end), the mock's noise seeded by the
goal's number. Prints JSON: per goal, each way's loops, distance and yaw left to the goal,
and whether it was reached within 5 cm and 5 deg; `--table` prints the README's rows.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from seatedwalk_dsl.commands import main  # noqa: E402
from seatedwalk_dsl.navigation.grid import load  # noqa: E402

LAB = REPO / "motions" / "maps" / "lab.yaml"


def goals(count: int = 10, within: float = 2.0, seed: int = 16, room: float = 0.45):
    grid = load(LAB)
    blocked = grid.blocked(room)
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        r, a = within * math.sqrt(rng.uniform()), rng.uniform(-math.pi, math.pi)
        x, y, yaw = r * math.cos(a), r * math.sin(a), rng.uniform(-180, 180)
        cell = grid.cell(x, y)
        if cell is not None and not blocked[cell] and r > 0.2:
            out.append((round(x, 3), round(y, 3), round(yaw, 1)))
    return out


def go(to, seed: int, folder: Path, *extra) -> dict:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main(["go", "--to", *map(str, to), "--map", str(LAB), "--seed", str(seed), "--json",
              "--no-mcap", "--log", str(folder / f"go-{seed}{'-open' if extra else ''}.jsonl"),
              *extra])
    r = json.loads(out.getvalue())
    return {"loops": len(r["items"]), "dist_m": r["error"]["dist_m"],
            "yaw_deg": r["error"]["yaw_deg"], "reached": r["reached"], "plans": len(r["plans"]),
            "collision": any(f.startswith("collision") for f in r["faults"])}


def main_() -> None:
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for i, to in enumerate(goals()):
            rows.append({"goal": to, "closed": go(to, i, Path(folder)),
                         "open": go(to, i, Path(folder), "--open-loop")})
    if "--table" in sys.argv:
        for n, r in enumerate(rows, 1):
            c, o = r["closed"], r["open"]
            x, y, yaw = r["goal"]
            print(f"| {n} | {x:+.2f}, {y:+.2f}, {yaw:+.0f} | {c['loops']} ({c['plans']}) | "
                  f"{c['dist_m'] * 100:.1f} cm, {c['yaw_deg']:.1f} deg | {o['loops']} | "
                  f"{o['dist_m'] * 100:.1f} cm, {o['yaw_deg']:.1f} deg"
                  f"{' (stopped: collision)' if o['collision'] else ''} |")
        return
    print(json.dumps({"bench": "goals", "goals": rows,
                      "closed_reached": sum(r["closed"]["reached"] for r in rows),
                      "open_reached": sum(r["open"]["reached"] for r in rows)}, indent=2))


if __name__ == "__main__":
    main_()
