"""The searched bounds against the period-one row, 60 s each at their command: strides
from the 8th within 5 %, the mean, the CVs, strikes (and when), the shortest lower link."""
import sys, json, numpy as np
sys.path.insert(0, __import__("os").path.dirname(__file__))  # beside runner.py
import runner, clocked
from mjbound import config as cfg
from mjbound.sim.batch import run_batch
from mjbound.metrics.contact import strikes
for f, v in (("rows_search_0.5_bound.json", 0.5), ("rows_search_1.0_bound.json", 1.0),
             ("rows_search_1.5_bound.json", 1.5), ("rows_search_1.0_from_0.5.json", 1.0),
             ("rows_search_1.5_speed.json", 1.5)):
    p = json.load(open(__import__("os").path.join(__import__("os").path.dirname(__file__), f)))["best_params"]
    p["thrust0"], p["tau_sweep"] = tuple(p["thrust0"]), tuple(p["tau_sweep"])
    c = cfg.replace(cfg.RunConfig(), {"scenario.speed_command": f"{v}", "scenario.duration": 60.0,
            "scenario.initial_speed": v, "solver.control_period": 0.0005})
    clocked.Clocked.PARAMS = [p]
    r = run_batch([c], controller=clocked.Clocked, nthread=1, initial=[runner.initial_state(v, knee=p["td_knee"])])[0]
    s = r.summary
    sp = np.array([x["mean_speed_mps"] for x in r.strides])
    late = sp[7:]
    within = np.abs(late / v - 1) <= 0.05
    mn = min(r.log["back_spring_length"].min(), r.log["front_spring_length"].min())
    st = strikes(r.log)
    print(f, s["status"], round(s["t_end_s"],1), "mean", round(s["mean_speed_mps"],4), "Pcv", round(s["stride_period_cv"],4), "Vcv", round(s["stride_speed_cv"],4),
          "from 8th within 5%:", int(within.sum()), "of", len(late), "mean of those", round(late.mean(),4), "bound", s["bound_cycle_fraction"], "strikes", len(st), "at", [round(x["t_start"],2) for x in st][:6],
          "min lower link", round(mn,4), "clearance", round(s["median_swing_clearance_m"],3))
