"""A run's files: summary.json, log.npz and strides.csv, written all or nothing, and
read back."""

from __future__ import annotations

import csv
import json
import os
import shutil
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from ..config import paths
from ..errors import UsageError
from ..metrics.log import LOG_KEYS
from ..metrics.strides import STRIDE_COLUMNS
from .run import RunResult

RUN_OUTPUTS = paths.RUN_OUTPUTS


def check_out(out: str | Path, flag: str = "--out") -> bool:
    """Check, before any work, that a run may be written to out: True when it will
    replace an earlier run folder there (`paths.check_output_folder`)."""
    return paths.check_output_folder(out, RUN_OUTPUTS, flag)


def write_outputs(result: RunResult, out: str | Path, *, command: str = "run") -> Path:
    """Write summary.json, log.npz and strides.csv into out, all or nothing.

    out must be new, empty or an earlier run folder (`check_out`; a user's folder is
    refused, never deleted). The files are written into a temporary sibling folder
    that replaces out only when complete, so an interrupted write never leaves a
    half-written output folder; hidden leftovers of a killed write are removed first.
    """
    out = Path(out)
    check_out(out)
    paths.clean_leftovers(out, RUN_OUTPUTS)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = paths.make_temp_folder(out.parent, f".{out.name}.")
    old = None
    try:
        (tmp / "summary.json").write_text(json.dumps(result.summary, indent=2) + "\n")
        save_npz(tmp / "log.npz", result.log)
        with open(tmp / "strides.csv", "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=STRIDE_COLUMNS)
            writer.writeheader()
            writer.writerows(result.strides)
        paths.write_marker(tmp, command, ("summary.json", "log.npz", "strides.csv"))
        if out.exists():  # checked above: an earlier run folder, or empty
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
            os.rmdir(old)
            out.rename(old)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and old.exists() and not out.exists():
            old.rename(out)
            old = None
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    return out


def save_npz(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """np.savez_compressed with fixed zip timestamps, so equal logs are equal files."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, array in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(array), allow_pickle=False)


def read_log(path: str | Path) -> dict[str, np.ndarray]:
    """log.npz (or a run folder holding it) as a dict of arrays."""
    path = Path(path)
    if path.is_dir():
        path = path / "log.npz"
    with np.load(path, allow_pickle=False) as npz:
        log = {k: npz[k] for k in npz.files}
    missing = [k for k in LOG_KEYS if k not in log]
    if missing:
        raise UsageError(f"{path} lacks the log keys {', '.join(missing)}: it was written by "
                         "an older mjbound; rerun it with `mjbound run --config` on its "
                         "summary.json")
    return log
