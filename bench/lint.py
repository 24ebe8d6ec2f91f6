"""Lint speed (targets: the README, "Lint performance"): throughput on a large generated file,
cold-process time.

Prints one JSON object. Everything is measured in this run, side by side:

- `lines_per_s`: `sw lint` in-process (read, parse, lower, check, thresholds,
  render) on a file made of the shipped motions repeated under new names;
- peers on the same file: lark's stock LALR configuration for the same grammar
  (contextual lexer, parse tree, then a Transformer) and our parse alone, so the
  cost of each stage shows;
- `cold_ms`: median wall time of `sw lint motions/move_forward.sw` as a new
  process, beside its peer, the bare import of lark + pydantic + yaml, and the
  interpreter's own start-up (`python -c pass`), run interleaved;
  `cold_over_bare_import` is the ratio of the first two (target: at most 1.5);
  `pydantic_in_use_ms` adds to that peer what any use of pydantic costs (its
  models module and validator machinery, one model validated), and
  `cold_over_pydantic_in_use` is the lint's ratio to it;
- `lint_imports`: heavy modules on the lint path (the runtime, numpy, matplotlib,
  starlette, uvicorn, mcap, serial): none.

Usage: python bench/lint.py [--lines N] [--runs K] [--cold-only]
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
MOTIONS = REPO / "motions"


def generate(lines: int, folder: Path) -> Path:
    """The four motions of the paper, round robin, renamed, until `lines` lines."""
    sources = [(p.stem, p.read_text()) for p in sorted(MOTIONS.glob("*.sw"))
               if p.stem != "carry_bag"]
    out, count, i = [], 0, 0
    while count < lines:
        stem, text = sources[i % len(sources)]
        block = text.replace(f"motion {stem}", f"motion {stem}_{i}")
        out.append(block)
        count += block.count("\n") + 1
        i += 1
    path = folder / "big.sw"
    path.write_text("\n".join(out))
    return path


def best_of(runs: int, fn) -> float:
    times = []
    for _ in range(runs):
        gc.collect()
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def throughput(path: Path, runs: int) -> dict:
    from seatedwalk_dsl import syntax
    from seatedwalk_dsl.loader import Loader
    from seatedwalk_dsl.render import render
    from seatedwalk_dsl.source import read

    lines = read(path).line_count

    def lint():
        loader = Loader()
        _, diagnostics = loader.program(path)
        render(diagnostics, "concise", loader.sources, 1)

    source = read(path)
    reference = syntax.reference_parser()

    def stock_lark():  # lark's parse tree, then the same node builder over it
        syntax.reference_nodes(source.text, reference)

    gc.set_threshold(100_000, 50, 100)  # as `sw` itself runs
    lint_s = best_of(runs, lint)
    parse_s = best_of(runs, lambda: syntax.parse(source))
    stock_s = best_of(runs, stock_lark)
    return {
        "file_lines": lines,
        "lines_per_s": round(lines / lint_s),
        "parse_only_lines_per_s": round(lines / parse_s),
        "stock_lark_parse_lines_per_s": round(lines / stock_s),
        "speedup_of_parse_over_stock_lark": round(stock_s / parse_s, 2),
    }


def cold(runs: int) -> dict:
    """Medians of new processes, interleaved run by run so that the machine's load falls on
    every command alike: `sw lint` on one motion, its bare-import peer (`import lark,
    pydantic, yaml`), `python -c pass`, and pydantic in use (below).

    The processes may write bytecode, into a folder of their own (never the working tree),
    as an installed package has it: one untimed run of each first, so that no timed run
    compiles (an environment with PYTHONDONTWRITEBYTECODE would otherwise compile our
    modules in every run and never the peer's, which pip compiled at install).
    """
    commands = {
        "cold_ms": [sys.executable, "-m", "seatedwalk_dsl", "lint", "motions/move_forward.sw"],
        "import_lark_pydantic_yaml_ms": [sys.executable, "-c", "import lark, pydantic, yaml"],
        "python_startup_ms": [sys.executable, "-c", "pass"],
        # the floor of any validation with pydantic: its models module and its validator
        # machinery (what `import pydantic`, a lazy shell, does not load), one model validated
        "pydantic_in_use_ms": [sys.executable, "-c",
                               ("import lark, yaml\nfrom pydantic import BaseModel\n"
                                "class M(BaseModel):\n    x: int\nM(x=1)")],
    }
    with tempfile.TemporaryDirectory() as cache:
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env["PYTHONPYCACHEPREFIX"] = cache
        times: dict[str, list[float]] = {name: [] for name in commands}
        for round_ in range(runs + 1):
            for name, cmd in commands.items():
                start = time.perf_counter()
                done = subprocess.run(cmd, cwd=REPO, check=False, capture_output=True, env=env)
                elapsed = time.perf_counter() - start
                if done.returncode != 0:
                    raise SystemExit(f"{' '.join(cmd)} failed: {done.stderr.decode()[-500:]}")
                if round_:  # the first round only writes the bytecode
                    times[name].append(elapsed)
    result = {name: round(statistics.median(t) * 1000, 1) for name, t in times.items()}
    result["cold_runs"] = runs
    result["cold_over_bare_import"] = round(
        result["cold_ms"] / result["import_lark_pydantic_yaml_ms"], 2)
    result["cold_over_pydantic_in_use"] = round(result["cold_ms"] / result["pydantic_in_use_ms"], 2)
    return result


HEAVY = ("numpy", "matplotlib", "starlette", "uvicorn", "mcap", "serial")


def lint_imports() -> list[str]:
    """Modules the lint path must not load: the runtime, numpy, plotting, the panel, logs, ports."""
    code = ("import sys; from seatedwalk_dsl.commands import main; import io, contextlib\n"
            "with contextlib.redirect_stdout(io.StringIO()):"
            " main(['lint', 'motions/move_forward.sw'])\n"
            f"print(' '.join(m for m in sys.modules if m.split('.')[0] in {HEAVY!r}"
            " or m.startswith('seatedwalk_dsl.runtime')))")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True)
    return out.stdout.split()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lines", type=int, default=100_000)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--cold-only", action="store_true", help="only the new-process measures")
    args = parser.parse_args()
    result = {"bench": "lint"}
    if not args.cold_only:
        with tempfile.TemporaryDirectory() as folder:
            path = generate(args.lines, Path(folder))
            result.update(throughput(path, max(1, args.runs // 2 + 1)))
    result.update(cold(args.runs * 2 + 1))
    result["lint_imports"] = lint_imports()
    result["targets"] = {"lines_per_s": 50_000, "cold_over_bare_import": 1.5}
    result["meets"] = {"cold_over_bare_import": result["cold_over_bare_import"] <= 1.5,
                       "lint_imports": result["lint_imports"] == []}
    if "lines_per_s" in result:
        result["meets"]["lines_per_s"] = result["lines_per_s"] >= 50_000
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    main()
