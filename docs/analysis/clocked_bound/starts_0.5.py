"""The 0.5 m/s bound from 18 starts (drop 0, 2, 5 cm x pitch rate 0, 0.5, 1 rad/s x
forward speed 0.3, 0.5 m/s), 60 s each in one batch."""
import sys, json, itertools, numpy as np
sys.path.insert(0, __import__("os").path.dirname(__file__))  # beside runner.py
import runner, clocked
from mjbound import config as cfg
from mjbound.sim.batch import run_batch
from mjbound.metrics.contact import strikes
p = json.load(open(__import__("os").path.join(__import__("os").path.dirname(__file__), "rows_search_0.5_bound.json")))["best_params"]
p["thrust0"], p["tau_sweep"] = tuple(p["thrust0"]), tuple(p["tau_sweep"])
v = 0.5
starts = list(itertools.product((0.0, 0.02, 0.05), (0.0, 0.5, 1.0), (0.3, 0.5)))
c = cfg.replace(cfg.RunConfig(), {"scenario.speed_command": "0.5", "scenario.duration": 60.0,
        "scenario.initial_speed": v, "solver.control_period": 0.0005})
clocked.Clocked.PARAMS = [p] * len(starts)
init = [runner.initial_state(v0, knee=p["td_knee"], drop=d, pitch_rate=w) for d, w, v0 in starts]
res = run_batch([c] * len(starts), controller=clocked.Clocked, nthread=2, initial=init)
for (d, w, v0), r in zip(starts, res):
    s = r.summary
    sp = np.array([x["mean_speed_mps"] for x in r.strides]); late = sp[7:]
    mn = min(r.log["back_spring_length"].min(), r.log["front_spring_length"].min())
    ok8 = int((np.abs(late / v - 1) <= 0.05).sum()) if len(late) else 0
    print(f"drop {d} pitch rate {w} v0 {v0}: {s['status']} t={s['t_end_s']:.1f} mean {s['mean_speed_mps']:.4f} Pcv {s['stride_period_cv']} Vcv {s['stride_speed_cv']} within5 {ok8}/{len(late)} bound {s['bound_cycle_fraction']} strikes {s['swing_strikes']} minlen {mn:.4f}")
