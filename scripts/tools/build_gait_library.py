"""Build the tracking controller's gait library (src/mjbound/control/gait_library.json).

Every entry is an open-loop gait; its `speed` is the mean speed it runs at, measured
over strides 3-20 s of a 20 s open-loop run (not its search target). The entries:

* `slow`: the default gait with both touchdown angles moved ahead by the largest
  offset of `OFFSETS` whose 20 s run survives (the paper's torques): placing the feet
  further ahead brakes;
* `default`: the default gait (docs/gait_search/true_bound_10s.json);
* `fast`: CMA-ES in the `effort` space (posture and stance torques) aiming at 2.5 m/s,
  in two stages, the second continuing from the first (only the second's result is
  kept). These are the exact `mjbound search-gait` calls whose results are in the
  file. Neither stage nor a third in the `effort-wide` space (touchdown angles up to
  0.6 rad, seed 16, from the second) found an open-loop gait faster than 1.93 m/s.

    python scripts/tools/build_gait_library.py [--out src/mjbound/control/gait_library.json]

It takes about 15 minutes on 2 cores (the two searches dominate). With
`--fast-from LIBRARY` the searches are skipped and that library's `fast` entry is
re-measured on this set-up instead (1 minute). That is how
docs/tracking/gait_library_true_bound_base.json was made, on the default gait's set-up
(docs/gait_search/true_bound_10s.json), from the builtin library, whose gaits were
found on the first searched gait's set-up (docs/gait_search/first_search_gait.json);
its `fast` gait runs faster on the default gait's set-up: 2.02 against 1.89 m/s:

    python scripts/tools/build_gait_library.py --fast-from src/mjbound/control/gait_library.json \
        --out docs/tracking/gait_library_true_bound_base.json

The library's `base` is the set-up its entries were measured on: the default
config's spring free length, servo frequency, lift-off rule and posture.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco
from mjbound.control.gait_library import BUILTIN, FIELDS

#: Fields of the set-up the entries are measured on, stored as the library's `base`.
BASE_FIELDS = ("robot.spring_free_length", "gait.servo_frequency",
               "gait.liftoff_on_touchdown", "gait.back_touchdown_angle",
               "gait.front_touchdown_angle", "gait.back_touchdown_knee",
               "gait.front_touchdown_knee", "gait.back_swing_knee", "gait.front_swing_knee",
               "gait.touchdown_window")

OFFSETS = (0.02, 0.04, 0.06, 0.08)  # rad, touchdown-angle offsets tried for the slow entry
SEARCHES = (  # (name, start, arguments, kept in the library)
    ("fast_stage1", None, ["--target-speed", "2.5", "--samples", "12", "--rounds", "16", "--seed", "12",
                    "--sigma", "0.25", "--set", "scenario.initial_speed=2.5"], False),
    ("fast", "fast_stage1", ["--target-speed", "2.5", "--samples", "12", "--rounds", "24", "--seed",
                         "15", "--sigma", "0.2", "--set", "scenario.initial_speed=2.5"], True),
)


def measure(config: cfg.RunConfig) -> dict:
    from mjbound.sim.run import run  # here, not at the top: --help loads no mujoco

    c = cfg.replace(config, {"scenario.duration": 20.0, "scenario.controller": "open-loop",
                             "scenario.speed_command": ""})
    r = run(c)
    v = [row["mean_speed_mps"] for row in r.strides if row["t_start"] >= 3.0]
    return {"status": r.summary["status"], "t_end_s": r.summary["t_end_s"],
            "speed": float(np.mean(v)) if v else float("nan"),
            "stride_speed_sd": float(np.std(v)) if v else float("nan")}


def values_of(config: cfg.RunConfig) -> dict:
    return {f: float(getattr(config.gait, f.split(".")[1])) for f in FIELDS}


def search(name: str, start: Path | None, extra: list[str], workdir: Path) -> cfg.RunConfig:
    cmd = [sys.executable, "-m", "mjbound", "search-gait", "--method", "cma", "--space",
           "effort", "--workers", "1", "--json", *extra]
    if start is not None:
        cmd += ["--config", str(start)]
    print("running:", " ".join(cmd[2:]), file=sys.stderr, flush=True)
    report = json.loads(subprocess.run(cmd, capture_output=True, text=True,
                                       check=True).stdout)
    path = workdir / f"{name}.json"
    path.write_text(json.dumps({"config": report["best_config"]}))
    return cfg.load(path), report, " ".join(["mjbound", *cmd[3:]])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(BUILTIN))
    ap.add_argument("--fast-from", metavar="LIBRARY",
                    help="re-measure this library file's fast entry instead of searching")
    args = ap.parse_args(argv)
    base = cfg.RunConfig()
    entries = []
    # Slow: the largest surviving touchdown-angle offset.
    slow = None
    for d in OFFSETS:
        c = cfg.replace(base, {"gait.back_touchdown_angle": base.gait.back_touchdown_angle + d,
                               "gait.front_touchdown_angle": base.gait.front_touchdown_angle + d})
        m = measure(c)
        print(f"offset {d:+.2f} rad: {m}", file=sys.stderr, flush=True)
        if m["status"] == "ok":
            slow = (d, c, m)
    if slow is not None:
        d, c, m = slow
        entries.append({"name": "slow", "speed": m["speed"], "measured": m,
                        "source": f"default gait, touchdown angles {d:+.2f} rad",
                        "values": values_of(c)})
    m = measure(base)
    entries.append({"name": "default", "speed": m["speed"], "measured": m,
                    "source": "default gait (docs/gait_search)", "values": values_of(base)})
    if args.fast_from:
        old = json.loads(Path(args.fast_from).read_text())
        fast = next(e for e in old["entries"] if e["name"] == "fast")
        m = measure(cfg.replace(base, fast["values"]))
        print(f"fast (re-measured): {m}", file=sys.stderr, flush=True)
        if m["status"] == "ok":
            entries.append({"name": "fast", "speed": m["speed"], "measured": m,
                            "source": fast["source"] + " (found on the first searched "
                            "gait's set-up, docs/gait_search/first_search_gait.json; "
                            "re-measured on this base)", "values": fast["values"]})
    with tempfile.TemporaryDirectory() as tmp:
        found = {}
        for name, start, extra, keep in () if args.fast_from else SEARCHES:
            config, report, command = search(name, found.get(start), extra, Path(tmp))
            found[name] = Path(tmp) / f"{name}.json"
            m = measure(config)
            print(f"{name}: {m}", file=sys.stderr, flush=True)
            if keep and m["status"] == "ok":
                entries.append({"name": name, "speed": m["speed"], "measured": m,
                                "source": command + (f" (from {start})" if start else ""),
                                "search_score": report["best_score"],
                                "values": values_of(config)})
    entries.sort(key=lambda e: e["speed"])
    out = {"about": "mjbound tracking controller gait library; made by "
                    "scripts/tools/build_gait_library.py", "fields": list(FIELDS),
           "base": {f: getattr(getattr(base, f.split(".")[0]), f.split(".")[1])
                    for f in BASE_FIELDS},
           "base_about": "the robot and controller set-up the entries were measured on "
                         "(the default config when the library was built); a tracking run "
                         "with tracking.base=library uses these values",
           "entries": entries}
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    for e in entries:
        print(f"{e['name']:8s} {e['speed']:.3f} m/s  ({e['source']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
