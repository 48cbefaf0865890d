"""Every exception mjbound raises on purpose, and the exit status each one means.

A command-line run ends with one line on stderr and the class's `exit_code`:
2 for input that cannot mean anything (a value out of range, a bad path, an option
that does not apply), 3 for something this machine lacks (headless OpenGL, a display,
an optional extra). Library code raises these; only `mjbound.cli` turns them into
exit statuses.
"""

from __future__ import annotations

EXIT_BAD_INPUT = 2
EXIT_MACHINE = 3
EXIT_INTERRUPTED = 130
EXIT_INTERNAL = 1  # an unexpected error: a bug, reported in one line (`-v`: traceback)


class MjboundError(Exception):
    """Base of mjbound's own errors; the message is one line for the user."""

    exit_code = 1


class ConfigError(MjboundError, ValueError):
    """A configuration value is missing, malformed or out of its valid range."""

    exit_code = EXIT_BAD_INPUT


class UsageError(MjboundError):
    """Bad command-line input that is not a config field (a flag, a path)."""

    exit_code = EXIT_BAD_INPUT


class RenderError(MjboundError, ValueError):
    """Bad render options (size, frame rate, output path)."""

    exit_code = EXIT_BAD_INPUT


class MachineError(MjboundError, RuntimeError):
    """This machine cannot do what was asked; the message says what to install."""

    exit_code = EXIT_MACHINE


class GLError(MachineError):
    """No headless OpenGL backend works here."""


class ViewerError(MachineError):
    """The live viewer cannot open (no display)."""


def ignore_interrupts() -> None:
    """Initializer of worker processes: Ctrl-C is the parent's to handle (one line,
    exit 130), not every worker's to print a traceback for."""
    import signal  # only where a pool starts a worker

    signal.signal(signal.SIGINT, signal.SIG_IGN)
