"""The `mjbound` command: thin parsing around one library call per subcommand.

Exit status: 0 when the work ran (whatever a simulation's status), 2 for bad input
(one line on stderr, no traceback, no output folder written), 3 when this machine
cannot do it (no headless OpenGL for rendering, no display for the viewer), 130 when
interrupted; `mjbound validate` exits 1 if a row fails. Each error class carries its
status (`mjbound.errors`).
"""

from __future__ import annotations

import argparse
import logging
import sys

from ..errors import EXIT_INTERRUPTED, MjboundError
from . import analyze, fields, reproduce, runs, sweeps
from .options import Parser, build_config, config_from_args  # noqa: F401 (for scripts)

#: The command groups, each adding its subcommands to the parser.
GROUPS = (runs, sweeps, reproduce, analyze, fields)


def make_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="mjbound", description=__doc__.splitlines()[0])
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for group in GROUPS:
        group.add_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = make_parser()
    try:
        args = parser.parse_args(argv)
        logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                            format="%(levelname)s %(name)s: %(message)s")
        return args.func(args)
    except MjboundError as exc:
        print(f"mjbound: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("mjbound: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader (`| head`) left: nothing more to say to it
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
