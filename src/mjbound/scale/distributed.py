"""Scale-out of sweeps on Dask distributed (`pip install "mjbound[distributed]"`).

Each chunk of a sweep is one task: a batch (`mjbound.sim.batch`) of plain config dicts in,
plain summary dicts out, on whichever worker the scheduler picks; rows are written as
tasks complete, so an interrupted distributed sweep resumes like a local one.
"""

from __future__ import annotations

from typing import Callable, Sequence

from ..errors import ConfigError, MachineError
from .chunk import run_chunk


def client(address: str):
    """A Dask client connected to the scheduler at address (MachineError without the
    extra, ConfigError if it cannot connect)."""
    try:  # an optional extra: imported only when a sweep asks for a scheduler
        from distributed import Client
    except ImportError:
        raise MachineError('--scheduler needs Dask, which is not installed: '
                           'pip install "mjbound[distributed]"') from None
    try:
        return Client(address, timeout=30)
    except Exception as exc:  # whatever the connection attempt raised: one line
        raise ConfigError(f"--scheduler {address!r}: cannot connect ({exc})") from None


def run_chunks(dask, chunks: Sequence[list[int]], payload: Sequence[list[dict]],
               nthread: int, write: Callable[[list[int], list[dict]], None],
               energetics: bool = False) -> None:
    """Run the chunks on a connected client (`client`), writing each as it completes."""
    from distributed import as_completed  # optional extra, as in client()

    futures = {dask.submit(run_chunk, p, nthread, energetics, pure=False): ix
               for ix, p in zip(chunks, payload)}
    for future in as_completed(futures):
        write(futures[future], future.result())
