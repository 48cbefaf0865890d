"""Setting B at 1.0 m/s, 20 s, with the lower link's travel limit and free length changed
(robot.lower_link_min_length, robot.spring_free_length): does the travel bind?"""
import sys
sys.path.insert(0, __import__("os").path.dirname(__file__))  # beside runner.py
import runner, clocked
from mjbound.config import replace
from mjbound.sim.batch import run_batch
B = dict(td_knee=0.7, swing_knee=1.6, stance_kp_knee=800.0, stance_kd_knee=8.0, thrust0=(0.5, 0.5),
         thrust_max=0.7, H_d=(0.62, 0.62), kv=0.08, gate=0.0, t_sw_min=0.0)
cases = [(0.125, 0.270181237940955), (0.05, 0.270181237940955), (0.05, 0.32), (0.02, 0.35)]
cfgs, inits, params = [], [], []
for mn, l0 in cases:
    c = replace(runner.cfg(1.0, 20.0), {"robot.lower_link_min_length": mn, "robot.spring_free_length": l0})
    cfgs.append(c); params.append(B)
    q, qd = runner.initial_state(1.0, knee=0.7)
    q[[5, 8]] = l0 - 0.325
    inits.append((q, qd))
clocked.Clocked.PARAMS = params
res = run_batch(cfgs, controller=clocked.Clocked, energetics=True, nthread=2, initial=inits)
for (mn, l0), r in zip(cases, res):
    s = r.summary; log = r.log
    minlen = min(log["back_spring_length"].min(), log["front_spring_length"].min())
    print(f"min {mn} l0 {l0:.3f}: {s['status']} t={s['t_end_s']:.1f} v={s['mean_speed_mps']:.2f} Pcv={s['stride_period_cv']} bound={s['bound_cycle_fraction']} strikes={s['swing_strikes']} ds={s['double_stance_fraction']:.2f} fl={s['flight_fraction']:.2f} shortest={minlen:.3f}")
