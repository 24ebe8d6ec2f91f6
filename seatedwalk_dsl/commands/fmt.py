"""`sw fmt`: print, check or rewrite `.sw` files in their canonical form."""

from __future__ import annotations

import sys

from ..atomic import write_atomic
from ..diagnostic import Span, make
from ..paths import display_name
from ..render import full, printable, render
from ..usage import EXIT_ERRORS, EXIT_OK, UsageError
from . import options


def arguments(parser) -> None:
    parser.description = ("Canonical formatting (comments kept). Prints the result "
                          "unless --check or -w is given.")
    parser.add_argument("paths", nargs="+", metavar="PATH", help=".sw files or directories")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="change nothing; exit 1 if any file is not canonical")
    mode.add_argument("-w", "--write", action="store_true", help="rewrite files in place")


def run(args) -> int:
    from ..diagnostic import hide_content
    from ..fmt import format_module
    from ..source import MAX_BYTES, SourceError, read
    from ..syntax import parse

    status = EXIT_OK
    for file in options.motion_files(args.paths):
        name = display_name(file)
        try:
            source = read(file, name)
        except OSError as err:
            raise UsageError(f"cannot read {file}: {err.strerror or err}") from None
        except SourceError as err:
            d = make(err.code, err.message, name, Span.point(err.line, err.column), err.help)
            print(full(d if err.shown else hide_content(d), None), file=sys.stderr)
            status = EXIT_ERRORS
            continue
        module, errors = parse(source)
        if errors:
            if not source.shown:  # not ours by name: say where, never what
                errors = [hide_content(d) for d in errors]
            print(render(errors, "full", {name: source} if source.shown else {}, 1),
                  file=sys.stderr)
            print(printable(f"sw fmt: {name}: not formatted (syntax errors)"), file=sys.stderr)
            status = EXIT_ERRORS
            continue
        text = format_module(module, source)
        size = len(text.encode("utf-8"))
        if size > MAX_BYTES and text != source.text:
            # `sw lint` would refuse the file (SW004): keep it as it is
            d = make("SW004", f"formatted, the file would be too large ({size:,} bytes; the "
                     f"limit is {MAX_BYTES:,})", name, Span(1, 1, 1, 1),
                     "split it into files joined with `use`")
            print(full(d, None), file=sys.stderr)
            print(printable(f"sw fmt: {name}: not formatted"), file=sys.stderr)
            status = EXIT_ERRORS
            continue
        if args.check:
            if text != source.text:
                print(printable(f"would reformat {name}"))
                status = EXIT_ERRORS
        elif args.write:
            if text != source.text:
                write_atomic(file, text)
                print(printable(f"reformatted {name}"), file=sys.stderr)
        else:
            sys.stdout.write(text)
    return status
