import sys, json, time as _t
sys.path.insert(0, __import__("os").path.dirname(__file__))  # beside clocked.py
import numpy as np
from mjbound.config import io, replace
from mjbound.sim.batch import run_batch
import clocked

KEYS = ["status", "t_end_s", "mean_speed_mps", "stride_period_cv", "stride_speed_cv",
        "bound_cycle_fraction", "swing_strikes", "median_swing_clearance_m",
        "max_toe_penetration_m", "double_stance_fraction", "flight_fraction", "max_abs_pitch_rad", "cycles"]

def cfg(v, dur=20.0, incline=0.0, tick=0.0005, **extra):
    # measured on a 1 ms floor at a 0.25 ms step, before the default floor became 0.7 ms
    c = replace(io.load(__import__("pathlib").Path(__file__).resolve().parents[1] / "pad_floor.json"),
                {"solver.floor_timeconst": 0.001, "solver.timestep": 0.00025})
    vals = {"scenario.speed_command": f"{v}", "scenario.duration": dur,
            "scenario.initial_speed": float(v), "scenario.incline": incline,
            "solver.control_period": tick}
    vals.update(extra)
    return replace(c, vals)

def default_floor_cfg(v, dur):
    """A run at command v for dur s on the package's default floor, ticking every 0.5 ms."""
    from mjbound.config import RunConfig
    return replace(RunConfig(), {"scenario.speed_command": f"{v}", "scenario.duration": dur,
                                 "scenario.initial_speed": float(v),
                                 "solver.control_period": 0.0005})

def best_params(path):
    """The best parameters of a search file (search.py; a bare name is looked up beside
    this file), as Clocked takes them."""
    os = __import__("os")
    if not os.path.exists(path):
        path = os.path.join(os.path.dirname(__file__), path)
    with open(path) as fh:
        p = json.load(fh)["best_params"]
    p["thrust0"], p["tau_sweep"] = tuple(p["thrust0"]), tuple(p["tau_sweep"])
    return p

def late_stats(res, v):
    st = res.strides
    n = len(st)
    late = st[max(7, n // 4):]
    sp = np.array([r["mean_speed_mps"] for r in late]) if late else np.array([np.nan])
    within5 = float(np.mean(np.abs(sp - v) <= 0.05 * v)) if late else 0.0
    return within5

def evaluate(params, speeds, dur=20.0, energetics=False, incline=0.0, tag=None, init=None):
    """Run each (params, speed) pair in one batch; init: per-run (qpos, qvel) or None
    for each config's own start."""
    clocked.Clocked.PARAMS = params
    cfgs = [cfg(v, dur, incline) for v in speeds]
    t0 = _t.time()
    res = run_batch(cfgs, controller=clocked.Clocked, energetics=energetics, nthread=2,
                    initial=init)
    rows = []
    for p, v, r in zip(params, speeds, res):
        s = r.summary
        row = {k: s.get(k) for k in KEYS}
        row["v_cmd"] = v
        row["within5_after8"] = late_stats(r, v)
        rows.append(row)
    print(f"# {len(cfgs)} runs x {dur}s in {_t.time()-t0:.0f}s")
    return rows, res

def fmt(rows, labels=None):
    for i, r in enumerate(rows):
        lab = labels[i] if labels else ""
        def f(x, d=3):
            return "None" if x is None else (f"{x:.{d}f}" if isinstance(x, float) else str(x))
        print(f"{lab:28s} v={r['v_cmd']:.2f} {r['status']:5s} t={f(r['t_end_s'],1)} "
              f"spd={f(r['mean_speed_mps'])} Pcv={f(r['stride_period_cv'])} Vcv={f(r['stride_speed_cv'])} "
              f"bound={f(r['bound_cycle_fraction'],2)} strk={r['swing_strikes']} clr={f(r['median_swing_clearance_m'])} "
              f"pen={f(r['max_toe_penetration_m'],4)} ds={f(r['double_stance_fraction'],2)} fl={f(r['flight_fraction'],2)} "
              f"pitch={f(r['max_abs_pitch_rad'],2)} n={r['cycles']} w5={f(r['within5_after8'],2)}")

def initial_state(v, knee=0.6, drop=0.05, pitch_rate=1.0, pitch=0.0, vz=0.0):
    l1, L0 = 0.325, 0.270181237940955
    r = np.sqrt(l1**2 + L0**2 + 2*l1*L0*np.cos(knee))
    gam = np.arctan2(L0*np.sin(knee), l1 + L0*np.cos(knee))
    q = np.zeros(9); qd = np.zeros(9)
    q[1] = drop + 0.015 + r - 0.665
    q[2] = pitch
    q[[3, 6]] = -gam - pitch
    q[[4, 7]] = knee
    q[[5, 8]] = L0 - 0.325
    qd[0] = v; qd[1] = vz; qd[2] = pitch_rate
    return q, qd

def evaluate2(params, speeds, dur=20.0, energetics=False, incline=0.0, init=None):
    """`evaluate` from `initial_state` (knees at the touchdown flexion) by default."""
    if init is None:
        init = [initial_state(v, knee=p.get("td_knee", clocked.DEFAULTS["td_knee"]))
                for p, v in zip(params, speeds)]
    return evaluate(params, speeds, dur, energetics, incline, init=init)
