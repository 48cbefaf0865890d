"""The `mjbound` command: thin parsing around one library call per subcommand.

Exit status: 0 when the work ran (whatever a simulation's status), 2 for bad input
(one line on stderr, no traceback, no output folder written), 3 when this machine
cannot do it (no headless OpenGL for rendering, no display for the viewer, an optional
extra missing), 130 when interrupted (Ctrl-C: one line, no traceback); `mjbound
validate` exits 1 if a row fails, and an unexpected error (a bug) exits 1 with one line
(`-v` shows its traceback). Each error class carries its
status (`mjbound.errors`).
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading

from ..errors import EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_MACHINE, MjboundError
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


class _Interrupts:
    """Notes a SIGINT (and raises KeyboardInterrupt as Python does), so that an error
    that an interrupt caused on its way out (ffmpeg's broken pipe, a worker's) still
    ends as the interrupt."""

    def __init__(self) -> None:
        self.seen = False
        self.previous = None

    def __enter__(self) -> "_Interrupts":
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            self.previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, signum, frame):
        self.seen = True
        raise KeyboardInterrupt

    def __exit__(self, *exc) -> None:
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def main(argv: list[str] | None = None) -> int:
    parser = make_parser()
    verbose = False
    with _Interrupts() as interrupts:
        try:
            args = parser.parse_args(argv)
            verbose = args.verbose
            logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                                format="%(levelname)s %(name)s: %(message)s")
            return args.func(args)
        except MjboundError as exc:
            print(f"mjbound: error: {_one_line(exc)}", file=sys.stderr)
            return exc.exit_code
        except KeyboardInterrupt:
            print("mjbound: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        except BrokenPipeError:
            if interrupts.seen:
                print("mjbound: interrupted", file=sys.stderr)
                return EXIT_INTERRUPTED
            sys.stderr.close()  # the reader (`| head`) left: nothing more to say to it
            return 0
        except OSError as exc:  # past the path checks: a full disk, a vanished folder
            if interrupts.seen:
                print("mjbound: interrupted", file=sys.stderr)
                return EXIT_INTERRUPTED
            where = f" ({exc.filename})" if exc.filename else ""
            print(f"mjbound: error: {_one_line(exc.strerror or exc)}{where}", file=sys.stderr)
            return EXIT_MACHINE
        except Exception as exc:
            if interrupts.seen:
                print("mjbound: interrupted", file=sys.stderr)
                return EXIT_INTERRUPTED
            if verbose:
                raise
            if type(exc).__module__.split(".")[0] == "mujoco":  # e.g. no OpenGL context
                print(f"mjbound: error: MuJoCo: {_one_line(exc)}", file=sys.stderr)
                return EXIT_MACHINE
            print(f"mjbound: error: unexpected {type(exc).__name__}: {_one_line(exc)} "
                  "(a bug: rerun with -v for the traceback)", file=sys.stderr)
            return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
