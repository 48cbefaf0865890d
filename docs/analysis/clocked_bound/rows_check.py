"""The searched bounds against the period-one row, 60 s each at their command, in one
batch: strides from the 8th within 5 %, the mean, the CVs, strikes (and when), the
shortest lower link.

    python docs/analysis/clocked_bound/rows_check.py
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))  # beside runner.py
import clocked
import runner
from mjbound.metrics.contact import strikes
from mjbound.sim.batch import run_batch

#: (search file, command m/s)
SEARCHES = (("rows_search_0.5_bound.json", 0.5), ("rows_search_1.0_bound.json", 1.0),
            ("rows_search_1.5_bound.json", 1.5), ("rows_search_1.0_from_0.5.json", 1.0),
            ("rows_search_1.5_speed.json", 1.5))

params = [runner.best_params(f) for f, _ in SEARCHES]
clocked.Clocked.PARAMS = params
res = run_batch([runner.default_floor_cfg(v, 60.0) for _, v in SEARCHES],
                controller=clocked.Clocked, nthread=2,
                initial=[runner.initial_state(v, knee=p["td_knee"])
                         for p, (_, v) in zip(params, SEARCHES)])
for (f, v), r in zip(SEARCHES, res):
    s = r.summary
    late = np.array([x["mean_speed_mps"] for x in r.strides])[7:]
    within = np.abs(late / v - 1) <= 0.05
    mn = min(r.log["back_spring_length"].min(), r.log["front_spring_length"].min())
    st = strikes(r.log)
    print(f, s["status"], round(s["t_end_s"], 1), "mean", round(s["mean_speed_mps"], 4),
          "Pcv", round(s["stride_period_cv"], 4), "Vcv", round(s["stride_speed_cv"], 4),
          "from 8th within 5%:", int(within.sum()), "of", len(late),
          "mean of those", round(late.mean(), 4), "bound", s["bound_cycle_fraction"],
          "strikes", len(st), "at", [round(x["t_start"], 2) for x in st][:6],
          "min lower link", round(mn, 4), "clearance", round(s["median_swing_clearance_m"], 3))
