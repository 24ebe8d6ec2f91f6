"""The `sw` command line (also `python -m seatedwalk_dsl`).

Exit status: 0 no errors (warnings allowed), 1 errors found (or, for
`fmt --check`, a file would change), 2 a usage or I/O problem.
"""

from __future__ import annotations

import argparse
import gc
import json
import sys
from pathlib import Path

from . import __version__
from .compiler import Compiler, display_name
from .diagnostic import Diagnostic, Span, has_errors, make
from .render import FORMATS, full, render

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


class _UsageError(Exception):
    pass


def _motion_files(paths: list[str]) -> list[Path]:
    """Files as given, and the `*.sw` files under directories, sorted."""
    files: list[Path] = []
    for text in paths:
        path = Path(text)
        if path.is_dir():
            found = sorted(p for p in path.rglob("*.sw") if p.is_file())
            if not found:
                print(f"sw: warning: no .sw files under {text}", file=sys.stderr)
            files.extend(found)
        elif path.exists():
            files.append(path)
        else:
            raise _UsageError(f"no such file or directory: {text}")
    return files


def cmd_lint(args) -> int:
    files = _motion_files(args.paths)
    if args.thresholds and len(files) != 1:
        raise _UsageError("--thresholds applies to one motion file; name exactly one")
    compiler = Compiler()
    diagnostics: set[Diagnostic] = set()
    for file in files:
        try:
            _, found = compiler.program(file, Path(args.thresholds) if args.thresholds else None)
        except OSError as err:
            raise _UsageError(f"cannot read {file}: {err.strerror or err}") from None
        diagnostics.update(found)
    ordered = sorted(diagnostics, key=Diagnostic.sort_key)
    print(render(ordered, args.format, compiler.sources, len(files)))
    return EXIT_ERRORS if has_errors(ordered) else EXIT_OK


def cmd_fmt(args) -> int:
    from .fmt import format_module
    from .source import SourceError, read
    from .syntax import parse

    status = EXIT_OK
    for file in _motion_files(args.paths):
        name = display_name(file)
        try:
            source = read(file, name)
        except OSError as err:
            raise _UsageError(f"cannot read {file}: {err.strerror or err}") from None
        except SourceError as err:
            d = make(err.code, err.message, name, Span.point(err.line, err.column), err.help)
            print(full(d, None), file=sys.stderr)
            status = EXIT_ERRORS
            continue
        module, errors = parse(source)
        if errors:
            print(render(errors, "full", {name: source}, 1), file=sys.stderr)
            print(f"sw fmt: {name}: not formatted (syntax errors)", file=sys.stderr)
            status = EXIT_ERRORS
            continue
        text = format_module(module, source)
        if args.check:
            if text != source.text:
                print(f"would reformat {name}")
                status = EXIT_ERRORS
        elif args.write:
            if text != source.text:
                _write_atomic(file, text)
                print(f"reformatted {name}", file=sys.stderr)
        else:
            sys.stdout.write(text)
    return status


def _write_atomic(path: Path, text: str) -> None:
    import os
    import tempfile

    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, path.stat().st_mode & 0o7777)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def cmd_compile(args) -> int:
    from . import ir

    if args.emit == "schema":
        print(json.dumps(ir.Program.model_json_schema(), indent=2))
        return EXIT_OK
    if not args.file:
        raise _UsageError("compile needs a FILE (or --emit schema)")
    path = Path(args.file)
    if not path.is_file():
        raise _UsageError(f"no such file: {args.file}")
    compiler = Compiler()
    try:
        program, diagnostics = compiler.program(
            path, Path(args.thresholds) if args.thresholds else None)
    except OSError as err:
        raise _UsageError(f"cannot read {path}: {err.strerror or err}") from None
    if diagnostics:
        print(render(diagnostics, "full", compiler.sources, 1), file=sys.stderr)
    if program is None:
        return EXIT_ERRORS
    print(program.model_dump_json(indent=2))
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sw", description="The .sw motion language: check, format and compile motions "
        "taught with the constrained teaching method.",
        epilog="exit status: 0 no errors, 1 errors found, 2 usage or I/O problem")
    parser.add_argument("--version", action="version", version=f"sw {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    lint = sub.add_parser("lint", help="check motion files and directories",
                          description="Check .sw files (directories are searched for *.sw) and "
                          "their thresholds files; every problem is reported in one pass.")
    lint.add_argument("paths", nargs="+", metavar="PATH", help=".sw files or directories")
    lint.add_argument("--format", choices=FORMATS, default="full",
                      help="full (default): excerpt and help; concise: one line each; json")
    lint.add_argument("--thresholds", metavar="FILE",
                      help="thresholds file for the (single) motion file named")
    lint.set_defaults(run=cmd_lint)

    fmt = sub.add_parser("fmt", help="print or rewrite files in canonical form",
                         description="Canonical formatting (comments kept). Prints the result "
                         "unless --check or -w is given.")
    fmt.add_argument("paths", nargs="+", metavar="PATH", help=".sw files or directories")
    mode = fmt.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="change nothing; exit 1 if any file is not canonical")
    mode.add_argument("-w", "--write", action="store_true", help="rewrite files in place")
    fmt.set_defaults(run=cmd_fmt)

    comp = sub.add_parser("compile", help="print the checked IR or its JSON Schema",
                          description="Check FILE and print its IR (motions, sequences and "
                          "robots in scope, thresholds applied) as JSON.")
    comp.add_argument("file", nargs="?", metavar="FILE", help="a .sw file")
    comp.add_argument("--emit", choices=("ir", "schema"), default="ir",
                      help="ir (default): the program; schema: the IR's JSON Schema")
    comp.add_argument("--thresholds", metavar="FILE",
                      help="thresholds file for FILE's motions (default: <stem>.thresholds.yaml)")
    comp.set_defaults(run=cmd_compile)
    return parser


def main(argv: list[str] | None = None) -> int:
    # Checking a file allocates many small objects that live until the end; with
    # the default thresholds the collector rescans them over and over (a third of
    # the time of a long file). Nothing here makes reference cycles worth chasing.
    gc.set_threshold(100_000, 50, 100)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except _UsageError as err:
        print(f"sw {args.command}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        return EXIT_OK
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
