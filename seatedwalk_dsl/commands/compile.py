"""`sw compile`: the checked IR of a file as JSON, or the IR's JSON Schema."""

from __future__ import annotations

import json
import sys

from ..render import render
from ..usage import EXIT_ERRORS, EXIT_OK, UsageError


def arguments(parser) -> None:
    parser.description = ("Check FILE and print its IR (motions, sequences and "
                          "robots in scope, thresholds applied) as JSON.")
    parser.add_argument("file", nargs="?", metavar="FILE", help="a .sw file")
    parser.add_argument("--emit", choices=("ir", "schema"), default="ir",
                        help="ir (default): the program; schema: the IR's JSON Schema")
    parser.add_argument("--thresholds", metavar="FILE|DIR",
                        help="thresholds file for FILE's motions (default: "
                        "<stem>.thresholds.yaml), or a profile folder holding such files "
                        "(e.g. motions/sim)")


def run(args) -> int:
    from .. import ir

    if args.emit == "schema":
        print(json.dumps(ir.Program.model_json_schema(), indent=2))
        return EXIT_OK
    if not args.file:
        raise UsageError("compile needs a FILE (or --emit schema)")
    from ..paths import input_path
    from .options import load_program

    input_path("--thresholds", args.thresholds, folder_ok=True)
    loader, program, diagnostics = load_program(args.file, args.thresholds)
    if diagnostics:
        print(render(diagnostics, "full", loader.sources, 1), file=sys.stderr)
    if program is None:
        return EXIT_ERRORS
    print(program.model_dump_json(indent=2))
    return EXIT_OK
