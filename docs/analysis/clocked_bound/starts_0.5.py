"""The 0.5 m/s bound from 18 starts (drop 0, 2, 5 cm x pitch rate 0, 0.5, 1 rad/s x
forward speed 0.3, 0.5 m/s), 60 s each in one batch.

    python docs/analysis/clocked_bound/starts_0.5.py
"""
import itertools
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))  # beside runner.py
import clocked
import runner
from mjbound.sim.batch import run_batch

V = 0.5
p = runner.best_params("rows_search_0.5_bound.json")
starts = list(itertools.product((0.0, 0.02, 0.05), (0.0, 0.5, 1.0), (0.3, 0.5)))
clocked.Clocked.PARAMS = [p] * len(starts)
init = [runner.initial_state(v0, knee=p["td_knee"], drop=d, pitch_rate=w) for d, w, v0 in starts]
res = run_batch([runner.default_floor_cfg(V, 60.0)] * len(starts), controller=clocked.Clocked,
                nthread=2, initial=init)
for (d, w, v0), r in zip(starts, res):
    s = r.summary
    late = np.array([x["mean_speed_mps"] for x in r.strides])[7:]
    mn = min(r.log["back_spring_length"].min(), r.log["front_spring_length"].min())
    ok8 = int((np.abs(late / V - 1) <= 0.05).sum()) if len(late) else 0
    print(f"drop {d} pitch rate {w} v0 {v0}: {s['status']} t={s['t_end_s']:.1f} "
          f"mean {s['mean_speed_mps']:.4f} Pcv {s['stride_period_cv']} "
          f"Vcv {s['stride_speed_cv']} within5 {ok8}/{len(late)} "
          f"bound {s['bound_cycle_fraction']} strikes {s['swing_strikes']} minlen {mn:.4f}")
