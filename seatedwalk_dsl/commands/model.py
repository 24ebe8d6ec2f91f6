"""`sw model`: what one loop of each motion moves the chair, learned from run logs."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import yaml

from ..paths import check_output, display_name
from ..render import printable
from ..usage import EXIT_ERRORS, EXIT_OK, UsageError

HEADER = """\
# A motion model, written by `sw model` from {count} log(s).
# Per motion and parameter value: one loop's displacement in the chair's frame at the
# loop's start (mean and covariance of dx, dy in m and dyaw in deg) and its duration; the
# fit is the parameter's effect (polynomials in the value, highest power first).
# `sw plan` and `sw go` compose the motions from it (--model FILE).
"""


def arguments(parser) -> None:
    parser.description = (
        "Learn, per motion and parameter value, what one loop moves the chair: the mean "
        "and covariance of (dx, dy, dyaw) in the chair's frame at the loop's start, and the "
        "loop's duration, from the whole loops of run logs that know the chair's pose "
        "(sw run, sw sweep, sw go; mock, simulator, or hardware with odometry). The "
        "parameter's effect is fitted, so that any value between those measured can be "
        "planned with.")
    parser.epilog = ("exit status: 0 written, 1 a log that cannot teach a model, 2 usage")
    parser.add_argument("logs", nargs="+", metavar="LOG", help="run logs (JSON Lines)")
    parser.add_argument("--out", metavar="FILE",
                        help="the model file (YAML; default: print it)")
    parser.add_argument("--degree", type=int, choices=(0, 1, 2, 3), default=2,
                        help="the fit's degree in the parameter (default 2; fewer values, "
                        "lower)")


def run(args) -> int:
    return write_model(args.logs, args.out, args.degree)


def write_model(names: list[str], out: str | None, degree: int = 2) -> int:
    """Learn the model of the logs `names`; write it to `out` (stdout without), a table of
    it on stdout beside a file."""
    from ..atomic import write_atomic
    from ..logs import LogError, load
    from ..navigation.learn import LearnError, model

    if out is not None:
        try:
            check_output(out, "model")
        except OSError as err:
            raise UsageError(f"--out: {err}") from None
    try:
        logs = [load(name) for name in names]
        learned = model(logs, Path(out) if out else Path("model.yaml"), degree)
    except (LogError, LearnError) as err:
        print(printable(f"sw model: error: {err}"), file=sys.stderr)
        return EXIT_ERRORS
    text = HEADER.format(count=len(logs)) + yaml.safe_dump(
        learned.model_dump(mode="json"), sort_keys=False, default_flow_style=None, width=100)
    if out is None:
        sys.stdout.write(text)
        return EXIT_OK
    try:
        write_atomic(Path(out), text)
    except OSError as err:
        raise UsageError(f"--out: cannot write {out}: {err.strerror or err}") from None
    print(f"model of {len(learned.motions)} motion(s) from {len(logs)} log(s): "
          f"{display_name(Path(out))}")
    for name, m in learned.motions.items():
        for s in m.samples:
            sd = [math.sqrt(max(s.cov[i][i], 0.0)) for i in range(3)]
            at = "" if s.value is None else f" {m.param.name} = {s.value:g} {m.param.unit}"
            print(f"  {name}{at}: {s.loops} loops, dx {s.mean[0]:+.3f}±{sd[0]:.3f} m  "
                  f"dy {s.mean[1]:+.3f}±{sd[1]:.3f} m  dyaw {s.mean[2]:+.1f}±{sd[2]:.1f} deg"
                  f"  {s.duration_s:.1f} s")
    return EXIT_OK
