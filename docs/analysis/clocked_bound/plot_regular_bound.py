"""The regular bound of rows_search_1.0_bound.json: 30 s at a 1.0 m/s command on the
default floor, per-stride speed and period, and the phase of each stride; writes
regular_bound.png beside this file.

    python docs/analysis/clocked_bound/plot_regular_bound.py
"""

import os
import sys

HERE = os.path.dirname(__file__)
sys.path.insert(0, HERE)  # beside runner.py


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    import clocked
    import runner
    from mjbound.sim.batch import run_batch

    p = runner.best_params("rows_search_1.0_bound.json")
    c = runner.default_floor_cfg(1.0, 30.0)
    clocked.Clocked.PARAMS = [p]
    r = run_batch([c], controller=clocked.Clocked, nthread=1,
                  initial=[runner.initial_state(1.0, knee=p["td_knee"])])[0]
    st = r.strides
    t = np.array([x["t_start"] for x in st])
    fig, (a, b, d) = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    a.plot(t, [x["mean_speed_mps"] for x in st], ".-")
    a.axhline(1.0, color="k", ls="--", lw=0.8, label="command")
    a.set_ylabel("stride speed (m/s)")
    a.legend()
    b.plot(t, [x["duration_s"] for x in st], ".-")
    b.set_ylabel("stride period (s)")
    for key, label in (("back_stance_s", "back only"), ("front_stance_s", "front only"),
                       ("double_stance_s", "both"), ("flight_s", "flight")):
        d.plot(t, [x[key] / x["duration_s"] for x in st], ".-", label=label)
    d.set_ylabel("share of the stride")
    d.set_xlabel("stride start (s)")
    d.legend(ncol=4, fontsize=8)
    s = r.summary
    fig.suptitle(f"Prototype bound, 1.0 m/s commanded: {s['mean_speed_mps']:.3f} m/s, period CV "
                 f"{s['stride_period_cv']:.4f}, speed CV {s['stride_speed_cv']:.4f}, "
                 f"{s['cycles']} cycles, {s['swing_strikes']} strike(s)", fontsize=10)
    fig.tight_layout()
    out = os.path.join(HERE, "regular_bound.png")
    fig.savefig(out, dpi=100)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
