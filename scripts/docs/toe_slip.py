"""How fast a loaded toe slides along the ground, on the hard floor and on the foot pad:
the default open loop (3 s) replayed at every physics step, the tangential speed of the
toe's contact point read wherever the toe carries more than 50 N; writes
docs/analysis/toe_slip.json.

    python scripts/docs/toe_slip.py        # about 3 minutes on 2 cores

The paper's toe does not slip in stance. MuJoCo's friction is a soft constraint whose
impedance is the contact's: on the foot pad a toe in the pad's soft layer (impedance
rising from zero over 2 mm) grips less than on the hard floor, whose impedance is 0.9
from zero distance. `solver.impratio` makes the friction stiffer than the normal.
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def cases() -> dict[str, dict]:
    hard = json.loads((ROOT / "docs" / "analysis" / "hard_floor.json").read_text())["solver"]
    return {"hard floor": {f"solver.{k}": v for k, v in hard.items()},
            "foot pad (the default)": {},
            "foot pad, solver.impratio 10": {"solver.impratio": 10.0},
            "foot pad, solver.impratio 100": {"solver.impratio": 100.0}}


def measure(job: tuple[str, dict, float]) -> dict:
    import numpy as np  # after the argument parse: --help stays instant

    from mjbound import config as cfg
    from mjbound.analysis.friction import LOADED, replay_toe_friction
    from mjbound.sim.run import run

    label, overrides, duration = job
    result = run(cfg.replace(cfg.RunConfig(), {"scenario.duration": duration, **overrides}))
    steps = replay_toe_friction(result.config, result.log)
    s = steps["slip_speed"][steps["normal"] >= LOADED]
    return {"contact": label, "overrides": overrides, "status": result.summary["status"],
            "mean_speed_mps": result.summary["mean_speed_mps"],
            "loaded_steps": int(s.size),
            "median_slip_mps": float(np.median(s)), "mean_slip_mps": float(s.mean()),
            "p90_slip_mps": float(np.percentile(s, 90)),
            "share_above_0.1_mps": float(np.mean(s > 0.1))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="s of open loop")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "analysis" / "toe_slip.json")
    args = parser.parse_args()
    from mjbound.analysis.friction import LOADED  # after the parse: --help stays instant
    jobs = [(label, over, args.duration) for label, over in cases().items()]
    with ProcessPoolExecutor(2) as pool:
        rows = list(pool.map(measure, jobs))
    for row in rows:
        print(json.dumps(row), flush=True)
    tmp = args.out.with_suffix(".tmp")
    tmp.write_text(json.dumps({"command": "python scripts/docs/toe_slip.py",
                               "duration_s": args.duration, "loaded_n": LOADED,
                               "rows": rows}, indent=1) + "\n")
    tmp.replace(args.out)


if __name__ == "__main__":
    main()
