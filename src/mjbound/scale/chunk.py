"""The unit of work of a sweep: a batch of configs given as plain dicts, summaries out
(plain data, so a Dask worker can run it)."""

from __future__ import annotations

from .. import config as cfg
from ..sim.batch import run_batch


def run_chunk(configs: list[dict], nthread: int, energetics: bool = False) -> list[dict]:
    """Summaries (without config) of configs given as dicts: the unit of work a Dask
    worker runs (plain data in and out)."""
    results = run_batch([cfg.from_dict(c) for c in configs], nthread=nthread,
                        energetics=energetics)
    return [{k: v for k, v in r.summary.items() if k not in ("config", "tracking_segments")}
            for r in results]
