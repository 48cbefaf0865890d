import numpy as np
def dump(r, t0=0, t1=2, every=0.01):
    lg = r.log
    t = lg["time"]
    idx = np.flatnonzero((t >= t0) & (t <= t1))
    last = -1
    for i in idx:
        if t[i] - (t[last] if last >= 0 else -1) < every - 1e-9: continue
        last = i
        print(f"{t[i]:.3f} mode={lg['leg_mode'][i]} c={lg['contact'][i].astype(int)} "
              f"phi={lg['leg_angle'][i].round(2)} td={lg['touchdown_angle'][i].round(2)} "
              f"pitch={lg['pitch'][i]:.2f} z={lg['com'][i,1]:.3f} vx={lg['com_vel'][i,0]:.2f} "
              f"toez={lg['toe'][i,:,1].round(3)} knee={np.array([lg['back_knee'][i],lg['front_knee'][i]]).round(2)} "
              f"spr={np.array([lg['back_spring_length'][i],lg['front_spring_length'][i]]).round(3)} "
              f"u={lg['ctrl'][i,:4].round(0)}")
