"""Build the bound controller's gain schedule from search files: one point per file,
at the file's command and incline, with its searched values.

    python scripts/tools/build_bound_schedule.py docs/bound/search_latched_0.5_strikes.json ... \\
        [--out src/mjbound/control/bound_schedule.json] [--hip-torque-limit 50]
        [--knee-torque-limit 100] [--description TEXT]

A point also keeps the fields its search held (`bound_schedule.HELD`: the torque
limits, the speed integral's clip and the swing hip's pitch-rate gain; the search's
`--set`, else the defaults). A
point keeps the search's command, its cost and the summary of its best run, so the
schedule says where each gain set came from.
"""

from __future__ import annotations

import argparse
import json
import os
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("searches", nargs="+", help="search files (scripts/tools/search_bound.py)")
    ap.add_argument("--out", default="src/mjbound/control/bound_schedule.json")
    ap.add_argument("--hip-torque-limit", type=float, default=50.0,
                    help="N m: the hips' limit of searches that did not fix "
                    "bound.hip_torque_limit (default 50)")
    ap.add_argument("--knee-torque-limit", type=float, default=100.0,
                    help="N m: the knees' limit of searches that did not fix "
                    "bound.knee_torque_limit (default 100)")
    ap.add_argument("--description", default="The bound controller's searched fields at "
                    "several commands, interpolated at the ramped command (docs/bound.md).")
    args = ap.parse_args(argv)
    from mjbound.control.bound_schedule import SEARCHED, held_fields

    torque = {"bound.hip_torque_limit": args.hip_torque_limit,
              "bound.knee_torque_limit": args.knee_torque_limit}
    points = []
    for path in args.searches:
        try:
            with open(path) as fh:
                data = json.load(fh)
            values = {f"bound.{k}": float(data["values"][f"bound.{k}"]) for k in SEARCHED}
        except (OSError, ValueError, KeyError) as exc:
            print(f"{path!r} is not a search file: {exc}", file=sys.stderr)
            return 2
        # a search that held a field fixed ran under it; the options serve the others
        values.update(held_fields(data.get("fixed", []), torque))
        incline = float(data.get("incline", 0.0))
        points.append({"speed": float(data["speed"]),
                       **({"incline": incline} if incline else {}), "search": path,
                       "produced_by": data["command"], "cost": data["best_cost"],
                       "best_summary": data["best_summary"], "values": values})
    if not os.path.isdir(os.path.dirname(os.path.abspath(args.out))):
        print(f"--out {args.out!r}: no such directory", file=sys.stderr)
        return 2
    points.sort(key=lambda p: (p.get("incline", 0.0) != 0.0, p.get("incline", 0.0), p["speed"]))
    out = {"description": args.description,
           "produced_by": " ".join(["python scripts/tools/build_bound_schedule.py"]
                                   + (argv if argv is not None else sys.argv[1:])),
           "points": points}
    tmp = args.out + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")
    os.replace(tmp, args.out)
    where = lambda p: f"{p['speed']}" + (f" ({p['incline']:+g} rad)" if "incline" in p  # noqa: E731
                                         else "")
    print(f"{len(points)} points at {', '.join(where(p) for p in points)} m/s -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
