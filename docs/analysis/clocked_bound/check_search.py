"""A search file's best parameters run for 30 s at several commands on the default
floor, with the energetics; prints one line per command.

    python docs/analysis/clocked_bound/check_search.py rows_search_1.0.json [0.5 0.75 1.0 1.5]
"""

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
    from mjbound.sim.batch import run_batch

    p = runner.best_params(sys.argv[1])
    speeds = [float(v) for v in sys.argv[2:]] or [0.5, 0.75, 1.0, 1.5]
    configs = [runner.default_floor_cfg(v, 30.0) for v in speeds]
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
