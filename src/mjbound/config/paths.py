"""Where a command may write: output folders mjbound may replace, output files it may
create, and the checks that refuse a bad path before any work is done.

Every folder mjbound writes holds a marker file, `.mjbound-run`: one line of JSON
naming the command that wrote it and the files it holds. A folder may be replaced
(or, for a sweep, resumed) only when it is mjbound's own: it carries the marker, or
(written before the marker existed) its entries are exactly a known set of that
command's outputs, and in both cases nothing else is in it. Anything else that is
not empty, the current folder or one holding it, and a file where a folder is
meant, are refused with a `UsageError` (exit 2) naming the path.

A picture (video, filmstrip, figure: PNG, GIF, MP4) is mjbound's only when it
carries mjbound's stamp (`stamp`), whatever a marker lists: only such a picture is
ever replaced, whether it is named by `--video`/`--filmstrip` or lies in a folder
being replaced or given to `--figures`.

Plain file-system code, no MuJoCo: the CLI runs these checks before it loads
anything heavy.
"""

from __future__ import annotations

import fnmatch
import json
import os
import re
import shutil
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ..errors import UsageError
from . import stamp

#: The marker file inside every folder mjbound writes.
MARKER = ".mjbound-run"


@dataclass(frozen=True)
class Outputs:
    """What a command writes into its folder: names that must be there (to recognise
    a folder written before the marker existed) and the patterns of all it may hold."""

    kind: str
    required: frozenset[str]
    patterns: tuple[str, ...]

    def known(self, name: str) -> bool:
        return name == MARKER or any(fnmatch.fnmatchcase(name, p) for p in self.patterns)


#: A run folder (`run --out`; `mjbound plot` may add its figures beside the files).
RUN_OUTPUTS = Outputs("run", frozenset({"summary.json", "log.npz", "strides.csv"}),
                      ("summary.json", "log.npz", "strides.csv", "*.png"))
#: A sweep folder (`sweep --out`): its definition, results and plots.
SWEEP_OUTPUTS = Outputs("sweep", frozenset({"sweep.json"}),
                        ("sweep.json", "results.csv", "*.png", "*.partial"))
#: A reproduction (`reproduce --out`): report, summary, run folders, videos, figures.
REPRODUCE_OUTPUTS = Outputs("reproduce", frozenset({"report.md", "reproduce.json"}),
                            ("report.md", "reproduce.json", "runs", "survival_map", "*.mp4",
                             "*.png", ".reproduce.*"))


def umask() -> int:
    """The process's umask (read without changing it for longer than one call)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def folder_mode() -> int:
    """The mode a folder gets from the user's umask (0o777 & ~umask)."""
    return 0o777 & ~umask()


def make_temp_folder(parent: Path, prefix: str) -> Path:
    """A fresh hidden folder in parent with the user's umask (tempfile makes 0o700)."""
    tmp = Path(tempfile.mkdtemp(prefix=prefix, dir=parent))
    os.chmod(tmp, folder_mode())
    return tmp


def read_marker(folder: Path) -> dict | None:
    """The marker's content, or None when folder has none (or an unreadable one)."""
    try:
        data = json.loads((Path(folder) / MARKER).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("command"), str) else None


def write_marker(folder: Path, command: str, files: Iterable[str] = ()) -> None:
    """Mark folder as written by `mjbound COMMAND`, listing the files it holds."""
    data = {"written_by": "mjbound", "command": command, "files": sorted(set(files))}
    tmp = Path(folder) / f"{MARKER}.partial"
    tmp.write_text(json.dumps(data) + "\n", encoding="utf-8")
    tmp.replace(Path(folder) / MARKER)


def write_json(path: str | Path, data) -> None:
    """Write data as indented JSON, whole or not at all: into a temporary file beside
    path, then renamed over it (an interrupted write leaves path as it was). Its folder
    is made if missing: `check_output_file` accepts a path whose folder can be made."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    tmp = f"{path}.tmp"
    with open(tmp, "w") as fh:
        json.dump(data, fh, indent=1)
        fh.write("\n")
    os.replace(tmp, path)


def note_written(path: str | Path) -> None:
    """Record a file written into an mjbound folder (a video into a run folder) in its
    marker, so that a later replacement knows it is mjbound's."""
    path = Path(path)
    marker = read_marker(path.parent)
    if marker is not None:
        write_marker(path.parent, marker["command"], [*marker.get("files", []), path.name])


def _flag(flag: str, path: str | Path) -> str:
    return f"{flag} {str(path)!r}"


def _refuse_cwd(path: str | Path, flag: str) -> Path:
    """The absolute path; refused if it is the current folder or one that holds it."""
    if not str(path).strip():
        raise UsageError(f"{flag} is empty: give a folder name")
    resolved = Path(path).expanduser().resolve()
    cwd = Path.cwd().resolve()
    if resolved == cwd or resolved in cwd.parents:
        raise UsageError(f"{_flag(flag, path)} is the current folder or holds it: mjbound "
                         "writes its outputs into a folder of their own; give a new folder "
                         "name")
    return resolved


def check_writable_parent(path: Path, flag: str) -> None:
    """Refuse path if its nearest existing ancestor is not a folder this process can
    create entries in (probed by creating and removing a hidden folder)."""
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise UsageError(f"{_flag(flag, path)}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{_flag(flag, path)}: cannot write in {str(parent)!r} "
                         "(permission denied)")
    stat = parent.stat()
    try:  # access() says yes to root even where nothing can be made (/proc)
        probe = tempfile.mkdtemp(prefix=".mjbound-probe.", dir=parent)
    except OSError as exc:
        raise UsageError(f"{_flag(flag, path)}: cannot write in {str(parent)!r} "
                         f"({exc.strerror or exc})") from None
    os.rmdir(probe)
    try:  # the probe leaves no trace, not even a folder's modification time
        os.utime(parent, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    except OSError:
        pass


def _some(names: list[str]) -> str:
    """The first three names, for a message."""
    return ", ".join(names[:3]) + (" ..." if len(names) > 3 else "")


def _picture(name: str) -> bool:
    return Path(name).suffix.lower() in stamp.SUFFIXES


def is_ours(path: str | Path) -> bool:
    """Whether an existing file is one mjbound wrote: a picture carries the stamp (a
    user's file saved under a name a marker lists is still the user's); any other file
    is listed by its folder's marker."""
    path = Path(path)
    if _picture(path.name):
        return stamp.stamped(path)
    marker = read_marker(path.parent)
    return marker is not None and path.name in marker.get("files", [])


def _foreign(folder: Path, outputs: Outputs) -> list[str]:
    """The entries of an existing folder that make it not `outputs.kind`'s own; an
    empty list when mjbound may replace (or resume) it. A picture must also carry
    the stamp: a user's PNG dropped into a run folder keeps it from being replaced."""
    names = sorted(p.name for p in folder.iterdir())
    marker = read_marker(folder)
    listed = set(marker.get("files", [])) if marker is not None else set()

    def known(n: str) -> bool:
        if _picture(n):
            return (n in listed or outputs.known(n)) and stamp.stamped(folder / n)
        return n in listed or outputs.known(n)

    if marker is None:
        if not outputs.required <= set(names):
            return [n for n in names if n != MARKER] or [MARKER]
        return [n for n in names if not known(n)]
    if marker["command"] != outputs.kind:
        return [f"{MARKER} of an mjbound {marker['command']} folder"]
    return [n for n in names if not known(n)]


def check_output_folder(path: str | Path, outputs: Outputs, flag: str = "--out") -> bool:
    """Check that `mjbound OUTPUTS.KIND` may write its folder at path; True when it
    will replace (or resume) an earlier folder of its own there, False for a new or
    empty one. Raises UsageError naming the path and what is wrong."""
    resolved = _refuse_cwd(path, flag)
    if resolved.exists() and not resolved.is_dir():
        raise UsageError(f"{_flag(flag, path)} exists and is not a folder")
    if resolved.is_dir():
        try:
            foreign = _foreign(resolved, outputs)
            empty = not any(resolved.iterdir())
        except OSError as exc:
            raise UsageError(f"{_flag(flag, path)} cannot be read "
                             f"({exc.strerror or exc})") from None
        if empty:
            check_writable_parent(resolved / "x", flag)
            check_writable_parent(resolved, flag)
            return False
        if foreign:
            shown = _some(foreign)
            raise UsageError(f"{_flag(flag, path)} is not empty and not an mjbound "
                             f"{outputs.kind} folder (it holds {shown}): mjbound replaces "
                             "only folders it wrote; choose another folder or empty this one")
        check_writable_parent(resolved / "x", flag)
        check_writable_parent(resolved, flag)
        return True
    check_writable_parent(resolved, flag)
    return False


def check_figure_folder(path: str | Path, flag: str) -> None:
    """Figures (`plot`, `--figures`) may go into a new or empty folder, or one mjbound
    wrote (a run folder: the figures are drawn beside its log; a figures folder), and
    replace only pictures mjbound wrote there (`is_ours`); never into a user's folder.
    Raises UsageError."""
    resolved = _refuse_cwd(path, flag)
    if resolved.exists() and not resolved.is_dir():
        raise UsageError(f"{_flag(flag, path)} exists and is not a folder")
    if not resolved.is_dir():
        check_writable_parent(resolved, flag)
        return
    try:
        names = sorted(p.name for p in resolved.iterdir())
    except OSError as exc:
        raise UsageError(f"{_flag(flag, path)} cannot be read ({exc.strerror or exc})") from None
    folder_ours = (not names or read_marker(resolved) is not None
                   or {"summary.json", "log.npz"} <= set(names)
                   or all(stamp.stamped(resolved / n) for n in names))
    if not folder_ours:
        shown = _some(names)
        raise UsageError(f"{_flag(flag, path)} is not empty and not an mjbound folder (it "
                         f"holds {shown}): figures go into a new folder, an empty one or "
                         "one mjbound wrote")
    check_own_pictures(resolved, flag, shown_as=path)
    check_writable_parent(resolved / "x", flag)


def check_own_pictures(folder: str | Path, flag: str, shown_as: str | Path | None = None
                       ) -> None:
    """Refuse a folder figures are to be drawn into if it holds a picture mjbound did
    not write (it might carry a figure's name). Raises UsageError."""
    folder = Path(folder)
    names = sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []
    foreign = [n for n in names if _picture(n) and not is_ours(folder / n)]
    if foreign:
        shown = _some(foreign)
        raise UsageError(f"{_flag(flag, shown_as or folder)} holds pictures mjbound did not "
                         f"write ({shown}): mjbound replaces only its own; choose another "
                         "folder")


def check_output_file(path: str | Path, flag: str) -> Path:
    """A file output (video, filmstrip, config): not a folder, in a folder this process
    can write. Raises UsageError."""
    if not str(path).strip():
        raise UsageError(f"{flag} is empty: give a file name")
    resolved = Path(path).expanduser().resolve()
    if resolved.is_dir():
        raise UsageError(f"{_flag(flag, path)} is a folder, not a file")
    if resolved.exists() and not os.access(resolved, os.W_OK):
        raise UsageError(f"{_flag(flag, path)}: permission denied")
    check_writable_parent(resolved, flag)
    return resolved


def check_picture_file(path: str | Path, flag: str) -> Path:
    """A video or filmstrip to write: as `check_output_file`, and if the file exists,
    one mjbound wrote (`is_ours`), never a user's. Raises UsageError."""
    resolved = check_output_file(path, flag)
    if resolved.exists() and not is_ours(resolved):
        raise UsageError(f"{_flag(flag, path)} exists and was not written by mjbound: "
                         "mjbound replaces only files it wrote; choose another name")
    return resolved


def clean_leftovers(out: Path, outputs: Outputs) -> None:
    """Remove what a killed write into out left beside it: the hidden temporary
    folders `.NAME.XXXXXXXX` write-outs make, when they hold only outputs' files."""
    out = Path(out)
    if not out.parent.is_dir():
        return
    pattern = re.compile(rf"^\.{re.escape(out.name)}\.(old\.)?[A-Za-z0-9_]{{8}}$")
    for item in out.parent.iterdir():
        if pattern.match(item.name) and item.is_dir() and not item.is_symlink():
            try:
                if all(outputs.known(p.name) or p.name == f"{MARKER}.partial"
                       for p in item.iterdir()):
                    shutil.rmtree(item, ignore_errors=True)
            except OSError:
                pass
