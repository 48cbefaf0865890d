"""A maintainer script's record: its JSON, which holds the command that made it, and
the figure drawn from that JSON beside it (`--replot` redraws the figure alone)."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable, Sequence

from ..config.paths import check_output_file, write_json
from ..errors import UsageError


def write_or_replot(script: str, argv: Sequence[str], out: str, replot: bool,
                    measure: Callable[[], dict], plot: Callable[[dict, str], None]) -> int:
    """Check `out` (a bad one refused in one line, exit 2, before `measure` runs); with
    replot, draw the figure from out's JSON; else write {"command", **measure()} to out,
    whole or not at all, and draw its figure (out's name with .png). Returns the exit
    status."""
    try:
        path = check_output_file(out, "--out")
    except UsageError as err:
        print(err, file=sys.stderr)
        return 2
    figure = os.path.splitext(str(path))[0] + ".png"
    if replot:
        if not path.is_file():
            print(f"--out {out!r}: no such file to replot", file=sys.stderr)
            return 2
        with open(path) as fh:
            plot(json.load(fh), figure)
        return 0
    record = {"command": " ".join([f"python {script}", *argv]), **measure()}
    write_json(path, record)
    plot(record, figure)
    return 0
