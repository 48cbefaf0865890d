"""Scout-II-like settings of the clocked prototype: knee held (no thrust), stance hip
feed-forward sweep torque plus pitch servo, one stance-end rule; default floor."""
import sys, itertools
sys.path.insert(0, __import__("os").path.dirname(__file__))  # beside runner.py
import runner, clocked
from mjbound.sim.batch import run_batch

grid = []
for sweep, kpp, kv, tdk in itertools.product((-10.0, -25.0, -40.0), (0.0, 40.0), (0.08, 0.2), (0.6, 0.9)):
    grid.append(dict(td_knee=tdk, swing_knee=1.7, stance_kp_knee=800.0, stance_kd_knee=8.0,
                     thrust0=(0.0, 0.0), kH=0.0, thrust_max=0.0, tau_sweep=(sweep, sweep),
                     kp_pitch=kpp, kd_pitch=2.0, kv=kv, gate=0.0, t_sw_min=0.0))
v = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
dur = 10.0
cfgs = [runner.default_floor_cfg(v, dur) for _ in grid]
inits = [runner.initial_state(v, knee=p["td_knee"]) for p in grid]
clocked.Clocked.PARAMS = grid
res = run_batch(cfgs, controller=clocked.Clocked, energetics=False, nthread=2, initial=inits)
out = []
for p, r in zip(grid, res):
    s = r.summary
    out.append((s["t_end_s"], p, s))
out.sort(key=lambda x: -x[0])
for t, p, s in out[:12]:
    print(f"sweep {p['tau_sweep'][0]:5.0f} kpp {p['kp_pitch']:4.0f} kv {p['kv']:.2f} tdk {p['td_knee']:.1f}: {s['status']:4s} t={t:5.1f} v={s['mean_speed_mps']:.2f} Pcv={s['stride_period_cv']} bound={s['bound_cycle_fraction']} strikes={s['swing_strikes']} ds={s['double_stance_fraction']:.2f} fl={s['flight_fraction']:.2f} n={s['cycles']}")
