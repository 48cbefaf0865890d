"""mjbound's stamp inside the pictures it writes (videos, filmstrips, figures), so that
a later command can tell its own file, which it may replace, from a user's, which it
must not touch, wherever the file lies and whatever it is called.

The stamp is a few bytes at the end of the file, in a place each format sets aside
for data a reader may skip: a `tEXt` "Comment" chunk before a PNG's `IEND`, a comment
extension before a GIF's trailer, a top-level `free` box after an MP4's last box.
Players and image readers ignore it; the pixels are untouched.

Plain file code, no MuJoCo: the CLI checks paths before it loads anything heavy.
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

#: The text every stamp carries.
TEXT = b"written by mjbound"

_PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"
_GIF_END = b"\x3b"


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


#: What each format's stamp is: (the end it replaces, the end it leaves).
_TAILS = {
    ".png": (_PNG_END, _png_chunk(b"tEXt", b"Comment\x00" + TEXT) + _PNG_END),
    ".gif": (_GIF_END, b"\x21\xfe" + bytes([len(TEXT)]) + TEXT + b"\x00" + _GIF_END),
    ".mp4": (b"", struct.pack(">I", 8 + len(TEXT)) + b"free" + TEXT),
}

#: The file suffixes a stamp is defined for.
SUFFIXES = tuple(_TAILS)


def _tail(path: Path) -> tuple[bytes, bytes]:
    try:
        return _TAILS[path.suffix.lower()]
    except KeyError:
        raise ValueError(f"{str(path)!r}: mjbound stamps only {', '.join(SUFFIXES)} "
                         "files") from None


def _ends_with(path: Path, tail: bytes) -> bool:
    try:
        size = path.stat().st_size
        if size < len(tail):
            return False
        with open(path, "rb") as fh:
            fh.seek(size - len(tail))
            return fh.read(len(tail)) == tail
    except OSError:
        return False


def stamp(path: str | Path) -> None:
    """Stamp a complete PNG, GIF or MP4 that mjbound has just written (in place, before
    it is moved to its name). Raises ValueError for a file that does not end as its
    format does."""
    path = Path(path)
    old, new = _tail(path)
    if _ends_with(path, new):
        return
    if not _ends_with(path, old):
        raise ValueError(f"{str(path)!r} does not end as a {path.suffix} file does")
    with open(path, "r+b") as fh:
        fh.seek(os.path.getsize(path) - len(old))
        fh.write(new)
        fh.truncate()


def stamped(path: str | Path) -> bool:
    """Whether path is a file mjbound wrote and stamped (False for a missing file, a
    folder or an unknown suffix)."""
    path = Path(path)
    tail = _TAILS.get(path.suffix.lower())
    return tail is not None and path.is_file() and _ends_with(path, tail[1])


def _save_stamped(path: str | Path, write) -> None:
    """write(tmp) a PNG beside path, stamp it and move it to path: whole or not at all."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.partial.png")
    try:
        write(tmp)
        stamp(tmp)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def save_figure(fig, path: str | Path, dpi: int = 110) -> None:
    """Save a matplotlib figure as a PNG at path, whole or not at all, stamped."""
    _save_stamped(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"))


def save_image(image, path: str | Path) -> None:
    """Save a PIL image as a PNG at path (its folder made), whole or not at all,
    stamped."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    _save_stamped(path, lambda tmp: image.save(tmp, format="PNG"))
