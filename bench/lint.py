"""Lint speed (targets: the README, "Lint performance"): throughput on a large generated file, cold-process time.

Prints one JSON object. Everything is measured in this run, side by side:

- `lines_per_s`: `sw lint` in-process (read, parse, lower, check, thresholds,
  render) on a file made of the shipped motions repeated under new names;
- peers on the same file: lark's stock LALR configuration for the same grammar
  (contextual lexer, parse tree, then a Transformer) and our parse alone, so the
  cost of each stage shows;
- `cold_ms`: median wall time of `sw lint motions/move_forward.sw` as a new
  process, beside the interpreter's own start-up (`python -c pass`) and the bare
  import of lark + pydantic + yaml;
- `lint_imports`: heavy modules on the lint path (numpy, the runtime): none.

Usage: python bench/lint.py [--lines N] [--runs K]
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
    sources = [(p.stem, p.read_text()) for p in sorted(MOTIONS.glob("*.sw")) if p.stem != "carry_bag"]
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
    from seatedwalk_dsl.compiler import Compiler
    from seatedwalk_dsl.render import render
    from seatedwalk_dsl.source import read

    lines = read(path).line_count

    def lint():
        compiler = Compiler()
        _, diagnostics = compiler.program(path)
        render(diagnostics, "concise", compiler.sources, 1)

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
    sw = [sys.executable, "-m", "seatedwalk_dsl", "lint", "motions/move_forward.sw"]

    def median_ms(cmd):
        times = []
        for _ in range(runs):
            start = time.perf_counter()
            subprocess.run(cmd, cwd=REPO, check=False, capture_output=True)
            times.append(time.perf_counter() - start)
        return round(statistics.median(times) * 1000, 1)

    return {
        "cold_ms": median_ms(sw),
        "python_startup_ms": median_ms([sys.executable, "-c", "pass"]),
        "import_lark_pydantic_yaml_ms": median_ms([sys.executable, "-c", "import lark, pydantic, yaml"]),
    }


def lint_imports() -> list[str]:
    code = ("import sys; from seatedwalk_dsl.cli import main; import io, contextlib\n"
            "with contextlib.redirect_stdout(io.StringIO()): main(['lint', 'motions/move_forward.sw'])\n"
            "print(' '.join(m for m in sys.modules if m.split('.')[0] in ('numpy', 'matplotlib')"
            " or m.startswith('seatedwalk_dsl.runtime')))")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True)
    return out.stdout.split()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lines", type=int, default=100_000)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        path = generate(args.lines, Path(folder))
        result = {"bench": "lint", **throughput(path, max(1, args.runs // 2 + 1)), **cold(args.runs * 2 + 1),
                  "lint_imports": lint_imports()}
    result["targets"] = {"lines_per_s": 50_000, "cold_ms": 300}
    result["meets"] = {"lines_per_s": result["lines_per_s"] >= 50_000,
                       "cold_ms": result["cold_ms"] < 300,
                       "lint_imports": result["lint_imports"] == []}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    main()
