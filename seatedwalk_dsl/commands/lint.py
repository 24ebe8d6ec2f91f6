"""`sw lint`: check motion files and their thresholds; every problem in one pass."""

from __future__ import annotations

from pathlib import Path

from ..diagnostic import Diagnostic, has_errors
from ..loader import Loader
from ..render import FORMATS, render
from ..usage import EXIT_ERRORS, EXIT_OK, UsageError
from . import options


def arguments(parser) -> None:
    parser.description = ("Check .sw files (directories are searched for *.sw) and "
                          "their thresholds files; every problem is reported in one pass.")
    parser.add_argument("paths", nargs="+", metavar="PATH", help=".sw files or directories")
    parser.add_argument("--format", choices=FORMATS, default="full",
                        help="full (default): excerpt and help; concise: one line each; json")
    parser.add_argument("--thresholds", metavar="FILE|DIR",
                        help="thresholds file for the (single) motion file named, or a profile "
                        "folder holding <stem>.thresholds.yaml files (e.g. motions/sim)")


def run(args) -> int:
    from ..paths import input_path

    files = options.motion_files(args.paths)
    if args.thresholds and len(files) != 1:
        raise UsageError("--thresholds applies to one motion file; name exactly one")
    input_path("--thresholds", args.thresholds, folder_ok=True)
    loader = Loader()
    diagnostics: set[Diagnostic] = set()
    for file in files:
        try:
            _, found = loader.program(file, Path(args.thresholds) if args.thresholds else None)
        except OSError as err:
            raise UsageError(f"cannot read {file}: {err.strerror or err}") from None
        diagnostics.update(found)
    ordered = sorted(diagnostics, key=Diagnostic.sort_key)
    print(render(ordered, args.format, loader.sources, len(files)))
    return EXIT_ERRORS if has_errors(ordered) else EXIT_OK
