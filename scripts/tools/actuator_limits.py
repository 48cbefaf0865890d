"""The paper's open loop under joint torque limits: each run sets every hip's and knee's
actuator limit (`robot.hip_torque_limit`, `robot.knee_torque_limit`: the MJCF's
actuatorfrcrange, which the servo and the motor of a joint share) and reports how far
the default gait gets; prints one JSON line per limit pair.

    python scripts/tools/actuator_limits.py [--duration 10] [--limits 50:100,100:150,...]

The model's own limit is 150 N m at every joint; the stabilising controller's actuator
limits are hips 50 N m and knees 100 N m (twice the paper's largest stance torque of
each kind).
"""

from __future__ import annotations

import argparse
import json

DEFAULT_LIMITS = "150:150,50:150,75:150,100:150,150:100,50:100"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0, help="s per run")
    ap.add_argument("--limits", default=DEFAULT_LIMITS,
                    help="comma-separated HIP:KNEE torque limits, N m")
    args = ap.parse_args()
    # after the argument parse: --help stays instant
    from mjbound import config as cfg
    from mjbound.sim.run import run

    base = cfg.replace(cfg.RunConfig(), {"scenario.duration": args.duration})
    for pair in args.limits.split(","):
        hip, knee = (float(x) for x in pair.split(":"))
        s = run(cfg.replace(base, {"robot.hip_torque_limit": hip,
                                   "robot.knee_torque_limit": knee})).summary
        print(json.dumps({"hip_limit_nm": hip, "knee_limit_nm": knee, "status": s["status"],
                          "t_end_s": round(s["t_end_s"], 3),
                          "mean_speed_mps": round(s["mean_speed_mps"], 3),
                          "cycles": s["cycles"]}), flush=True)


if __name__ == "__main__":
    main()
