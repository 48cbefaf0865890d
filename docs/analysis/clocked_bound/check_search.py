"""A search file's best parameters run for 30 s at several commands on the default
floor, with the energetics; prints one line per command.

    python docs/analysis/clocked_bound/check_search.py rows_search_1.0.json [0.5 0.75 1.0 1.5]
"""

import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))  # beside runner.py


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return
    import clocked
    import runner
    from mjbound import config as cfg
    from mjbound.sim.batch import run_batch

    path = sys.argv[1]
    if not os.path.exists(path):
        path = os.path.join(os.path.dirname(__file__), path)
    with open(path) as fh:
        p = json.load(fh)["best_params"]
    p["thrust0"], p["tau_sweep"] = tuple(p["thrust0"]), tuple(p["tau_sweep"])
    speeds = [float(v) for v in sys.argv[2:]] or [0.5, 0.75, 1.0, 1.5]
    configs = [cfg.replace(cfg.RunConfig(), {"scenario.speed_command": f"{v}",
                                             "scenario.duration": 30.0,
                                             "scenario.initial_speed": v,
                                             "solver.control_period": 0.0005}) for v in speeds]
    clocked.Clocked.PARAMS = [p] * len(speeds)
    res = run_batch(configs, controller=clocked.Clocked, nthread=2, energetics=True,
                    initial=[runner.initial_state(v, knee=p["td_knee"]) for v in speeds])
    for v, r in zip(speeds, res):
        s = r.summary
        single = np.mean([(x["back_stance_s"] + x["front_stance_s"]) / x["duration_s"]
                          for x in r.strides]) if r.strides else float("nan")
        print(f"command {v:4.2f}: {s['status']:4s} t={s['t_end_s']:5.1f} v={s['mean_speed_mps']:.3f} "
              f"period CV {s['stride_period_cv']} speed CV {s['stride_speed_cv']} "
              f"true bound {s['bound_cycle_fraction']} strikes {s['swing_strikes']} "
              f"clearance {s['median_swing_clearance_m']} double stance "
              f"{s['double_stance_fraction']:.3f} single stance {single:.3f} flight "
              f"{s['flight_fraction']:.3f} cycles {s['cycles']} penetration "
              f"{s['max_toe_penetration_m']} CoT {s['cost_of_transport']}", flush=True)


if __name__ == "__main__":
    main()
