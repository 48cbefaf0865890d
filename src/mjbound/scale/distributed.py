"""Scale-out of sweeps on Dask distributed (`pip install "mjbound[distributed]"`).

Each chunk of a sweep is one task: a batch (`mjbound.sim.batch`) of plain config dicts in,
plain summary dicts out, on whichever worker the scheduler picks; rows are written as
tasks complete, so an interrupted distributed sweep resumes like a local one.
"""

from __future__ import annotations

from typing import Callable, Sequence

from ..errors import ConfigError
from .chunk import run_chunk


def client(address: str):
    try:  # an optional extra: imported only when a sweep asks for a scheduler
        from distributed import Client
    except ImportError:
        raise ConfigError("--scheduler needs Dask: pip install 'mjbound[distributed]'") from None
    try:
        return Client(address, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise ConfigError(f"--scheduler {address!r}: cannot connect ({exc})") from None


def run_chunks(address: str, chunks: Sequence[list[int]], payload: Sequence[list[dict]],
               nthread: int, write: Callable[[list[int], list[dict]], None],
               energetics: bool = False) -> None:
    from distributed import as_completed  # optional extra, as in client()

    with client(address) as c:
        futures = {c.submit(run_chunk, p, nthread, energetics, pure=False): ix
                   for ix, p in zip(chunks, payload)}
        for future in as_completed(futures):
            write(futures[future], future.result())
