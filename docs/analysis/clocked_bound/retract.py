"""Setting B at 1.0 m/s, 20 s, default floor, with a retraction after lift-off
(t_retract: the hip only damps while the knee folds), swing knee and its gain."""
import sys, itertools
sys.path.insert(0, __import__("os").path.dirname(__file__))  # beside runner.py
import runner, clocked
from mjbound.sim.batch import run_batch
B = dict(td_knee=0.7, swing_knee=1.6, stance_kp_knee=800.0, stance_kd_knee=8.0, thrust0=(0.5, 0.5),
         thrust_max=0.7, H_d=(0.62, 0.62), kv=0.08, gate=0.0, t_sw_min=0.0)
grid = []
for tr, sk, kpk in itertools.product((0.0, 0.04, 0.08, 0.12), (1.6, 2.0), (300.0, 800.0)):
    grid.append(dict(B, t_retract=tr, swing_knee=sk, swing_kp_knee=kpk))
v, dur = 1.0, 20.0
cfgs = [runner.default_floor_cfg(v, dur) for _ in grid]
inits = [runner.initial_state(v, knee=p["td_knee"]) for p in grid]
clocked.Clocked.PARAMS = grid
res = run_batch(cfgs, controller=clocked.Clocked, energetics=False, nthread=2, initial=inits)
for p, r in zip(grid, res):
    s = r.summary
    print(f"retract {p['t_retract']:.2f} swing_knee {p['swing_knee']:.1f} kpk {p['swing_kp_knee']:4.0f}: {s['status']:4s} t={s['t_end_s']:5.1f} v={s['mean_speed_mps']:.2f} Pcv={s['stride_period_cv']} bound={s['bound_cycle_fraction']} strikes={s['swing_strikes']} clr={s['median_swing_clearance_m']} ds={s['double_stance_fraction']:.2f} n={s['cycles']}")
