"""Whether the toe's contact converges with the physics step: the default open loop
(5 s) replayed tick by tick at 0.25, 0.125 and 0.0625 ms on three contacts, each
stance's contact episodes, the median peak touchdown force and the peak penetration
read at every physics step; writes docs/analysis/contact_convergence.json and
docs/figures/contact_convergence.png.

    python scripts/docs/contact_convergence.py        # about 5 minutes on one core

The contacts: MuJoCo's default impedance on the 0.7 ms floor (the hard floor,
docs/analysis/hard_floor.json: the toe chatters at the step's own scale), the
continuous impedance over 1 mm on that floor, and the foot pad (continuous over 2 mm,
0.5 ms floor: the default, docs/analysis/foot_pad.json). Each run is also repeated
free at each step (no replay): a chaotic gait's samples, so its figures move by more
than the step does. On the MuJoCo impedance and the foot pad the open loop's
chaos is measured too (`chaos`: Lyapunov exponent and predictability).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CONTACTS = {
    "MuJoCo impedance, 0.7 ms floor": {"solver.contact_impedance": "mujoco",
                                       "solver.limit_impedance": "contact",
                                       "solver.contact_width": 0.001,
                                       "solver.floor_timeconst": 0.0007},
    "continuous over 1 mm, 0.7 ms floor": {"solver.contact_impedance": "continuous",
                                           "solver.limit_impedance": "contact",
                                           "solver.contact_width": 0.001,
                                           "solver.floor_timeconst": 0.0007},
    "foot pad: continuous over 2 mm, 0.5 ms floor": {"solver.contact_impedance": "continuous",
                                                     "solver.limit_impedance": "mujoco",
                                                     "solver.contact_width": 0.002,
                                                     "solver.floor_timeconst": 0.0005},
}


def measure(overrides: dict, duration: float) -> dict:
    from mjbound import config as cfg  # after the argument parse: --help stays instant
    from mjbound.analysis.contact_convergence import (REFINEMENTS, convergence, replay,
                                                      stances, summarize)
    from mjbound.sim.loop import simulate_one

    base = cfg.replace(cfg.RunConfig(), {"scenario.duration": duration, **overrides})
    out = convergence(base)
    free = []
    for r in REFINEMENTS:
        c = cfg.replace(base, {"solver.timestep": base.solver.timestep / r})
        c, _, log, outcome = simulate_one(c)
        trace = replay(c, log, c.solver.timestep)
        free.append({"status": outcome.status[0],
                     **summarize(stances(trace, c.gait.touch_on), trace)})
    out["free_runs"] = free
    return out


def chaos(overrides: dict) -> dict:
    """The open loop's chaos on a contact, as scripts/docs/stride_map.py measures it:
    the growth rate of the distance between runs 1e-9 apart (6 s; start speed, pitch
    rate, height nudged) and how well a stride's speed is predicted from its lift-off
    state (8 dithered runs of 20 s, even runs fit, odd runs score)."""
    import importlib.util

    from mjbound import config as cfg
    from mjbound.analysis.stride_map import identify
    from mjbound.sim.run import run

    spec = importlib.util.spec_from_file_location("stride_map_script",
                                                  Path(__file__).with_name("stride_map.py"))
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    base = cfg.replace(cfg.RunConfig(), {"scenario.duration": 6.0, **overrides})
    log = run(base).log
    rates = []
    for name in script.PERTURBED:
        sec, fld = name.split(".")
        nudged = cfg.replace(base, {name: getattr(getattr(base, sec), fld) + script.SEPARATION})
        rates.append(script._lyapunov(log, run(nudged).log))
    ident, _, _ = identify(cfg.replace(base, {"scenario.duration": 20.0}), runs=8)
    return {"lyapunov_per_s": rates, "nudged": list(script.PERTURBED),
            "predictability": ident}


def plot(results: dict, path: Path) -> None:
    import matplotlib  # only when drawing

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the backend is chosen

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    for label, r in results.items():
        dt = [1000 * s["timestep_s"] for s in r["steps"]]
        line, = ax.plot(dt, [s["episodes_per_stance"] for s in r["steps"]], "o-", label=label)
        bx.plot(dt, [s["median_peak_touchdown_force_n"] / 1000 for s in r["steps"]], "o-",
                color=line.get_color(), label=label)
        bx.plot(dt, [s["median_peak_touchdown_force_n"] / 1000 for s in r["free_runs"]], "x:",
                color=line.get_color())
    ax.set_yscale("log")
    ax.set_ylabel("contact episodes per stance")
    bx.set_ylabel("median peak touchdown force (kN); x: free runs")
    for a in (ax, bx):
        a.set_xscale("log", base=2)
        a.set_xticks([0.0625, 0.125, 0.25], ["0.0625", "0.125", "0.25"])
        a.set_xlabel("physics step (ms)")
        a.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.suptitle("Open loop, 5 s, replayed at each step: does the toe's contact converge?")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0, help="s of open loop")
    parser.add_argument("--no-chaos", action="store_true",
                        help="skip the Lyapunov exponent and predictability (3 minutes)")
    parser.add_argument("--out", type=Path,
                        default=ROOT / "docs/analysis/contact_convergence.json")
    parser.add_argument("--figure", type=Path,
                        default=ROOT / "docs/figures/contact_convergence.png")
    args = parser.parse_args()
    results = {}
    for label, over in CONTACTS.items():
        results[label] = {"overrides": over, **measure(over, args.duration)}
        print(label, json.dumps(results[label]["spread"]), flush=True)
        if not args.no_chaos and label != "continuous over 1 mm, 0.7 ms floor":
            results[label]["chaos"] = chaos(over)
            c = results[label]["chaos"]
            print("  Lyapunov", c["lyapunov_per_s"], "/s; linear stride-map residual",
                  c["predictability"]["models"][0]["residual_share"], flush=True)
    args.out.write_text(json.dumps({"command": "python scripts/docs/contact_convergence.py",
                                    "duration_s": args.duration, "contacts": results},
                                   indent=1) + "\n")
    plot(results, args.figure)
    print(f"wrote {args.out} and {args.figure}")


if __name__ == "__main__":
    main()
