"""How smooth is the return map? The width of its smooth pieces under each engine and
controller setting (docs/analysis/map_smoothness.json, quoted in docs/analysis/README.md).

    python scripts/docs/map_smoothness.py            # about 3 minutes on 2 cores
    python scripts/docs/map_smoothness.py --plot-only  # the figure from the stored JSON

Writes the JSON and docs/figures/map_smoothness.png.

At a gait's stored Newton iterate x (docs/analysis/periodic_<gait>.json), each column
i of the map's Jacobian is estimated by central differences with steps
eps * scale_i, eps = 1e-7 ... 1e-2. Below the first jump it crosses, a column does
not depend on eps; the smooth width of column i is the largest eps whose column
agrees with the eps = 1e-7 one within 1 %. A Newton step only lands where the
linearisation holds, so this width bounds how far any iterate can move towards a
fixed point in one step. Each gait runs on the hard floor (docs/analysis/hard_floor.json:
MuJoCo's impedance; the open loop with the hard floor's gait,
docs/analysis/hard_floor_gait.json; the regular slow gait with its file's own time
constant and step). Variants: MuJoCo's contact impedance and
`solver.contact_impedance=continuous`, the controller at its 5 ms tick or at every
physics step, and the three integrators.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco

ROOT = Path(__file__).resolve().parents[2]  # scripts/docs/ -> the repository
EPS = (1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2)
#: the set-up under every gait's config file: the hard floor and its open-loop gait
BASE = ROOT / "docs" / "analysis" / "hard_floor_gait.json"
GAITS = {  # name: (config file over BASE or None for BASE itself, stored Newton iterate)
    "regular_slow": ("docs/analysis/regular_slow_gait.json", "periodic_regular_slow.json"),
    "open_loop": (None, "periodic_open_loop.json"),
}
VARIANTS = {
    "default (rk4, MuJoCo contact, 5 ms tick)": {},
    "controller every physics step": {"solver.control_period": "step"},
    "integrator implicitfast": {"solver.integrator": "implicitfast"},
    "integrator euler": {"solver.integrator": "euler"},
    "continuous contact": {"solver.contact_impedance": "continuous"},
    "continuous contact, controller every step": {"solver.contact_impedance": "continuous",
                                                  "solver.control_period": "step"},
}


def smooth_widths(config: cfg.RunConfig, x: np.ndarray, mode: np.ndarray) -> np.ndarray:
    """(n,) per coordinate, the largest eps of EPS at which its column still agrees
    (None if x itself has no return)."""
    # here, not at the top: --help returns before mujoco loads
    from mjbound.analysis.periodic import Coordinates, return_map
    from mjbound.robot.model import build_model

    co = Coordinates(build_model(config))
    n = len(x)
    starts = [x]
    for eps in EPS:
        for i in range(n):
            d = np.zeros(n)
            d[i] = eps * co.scale[i]
            starts += [x + d, x - d]
    px, _ = return_map(config, np.array(starts), mode=mode)
    if not np.isfinite(px[0]).all():
        return None  # the variant moves the gait: x has no return with these modes
    cols = np.full((len(EPS), n, n), np.nan)
    for k, eps in enumerate(EPS):
        for i in range(n):
            a, b = px[1 + 2 * (k * n + i)], px[2 + 2 * (k * n + i)]
            cols[k, i] = (a - b) / (2 * eps)  # scaled input step, unscaled output
    widths = np.zeros(n)
    for i in range(n):
        ref = cols[0, i]
        for k in range(len(EPS)):
            if not (np.isfinite(cols[k, i]).all() and np.linalg.norm(cols[k, i] - ref)
                    <= 0.01 * max(np.linalg.norm(ref), 1e-12)):
                break
            widths[i] = EPS[k]
    return widths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "analysis" / "map_smoothness.json"))
    ap.add_argument("--figure", default=str(ROOT / "docs" / "figures" / "map_smoothness.png"))
    ap.add_argument("--plot-only", action="store_true", help="redraw the figure from --out")
    args = ap.parse_args(argv)
    if args.plot_only:
        plot(json.loads(Path(args.out).read_text()), args.figure)
        return 0
    out = {"eps": list(EPS), "command": "python scripts/docs/map_smoothness.py", "gaits": {}}
    for gait, (config_file, iterate) in GAITS.items():
        hard = cfg.load(BASE)
        base = cfg.load(ROOT / config_file, base=hard) if config_file else hard
        rep = json.loads((ROOT / "docs" / "analysis" / iterate).read_text())
        names = list(rep["fixed_point"])
        x = np.array([rep["fixed_point"][k] for k in names])
        mode = np.array(rep["section_modes"])
        rows = {}
        for label, over in VARIANTS.items():
            t0 = time.time()
            # "step": the gait's own physics step (the regular slow gait runs on the pad)
            over = {k: base.solver.timestep if v == "step" else v for k, v in over.items()}
            w = smooth_widths(cfg.replace(base, over), x, mode)
            if w is None:
                rows[label] = {"no_return": True}
                print(f"{gait:13s} {label:45s} no return from this iterate (the variant "
                      "changes the gait)", file=sys.stderr, flush=True)
                continue
            rows[label] = {"median_width": float(np.median(w)), "min_width": float(w.min()),
                           "columns_smooth_to_1e-4": int((w >= 1e-4).sum()),
                           "widths": dict(zip(names, w.tolist()))}
            print(f"{gait:13s} {label:45s} median {np.median(w):.0e}  min {w.min():.0e}  "
                  f"smooth to 1e-4: {(w >= 1e-4).sum():2d}/{len(w)}  ({time.time() - t0:.0f} s)",
                  file=sys.stderr, flush=True)
        out["gaits"][gait] = rows
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    plot(out, args.figure)
    return 0


def plot(out: dict, path: str) -> None:
    """Per variant and gait, every column's smooth width (dots) and their median (bar)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(VARIANTS)
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for g, (gait, rows) in enumerate(out["gaits"].items()):
        for k, label in enumerate(labels):
            row = rows.get(label, {})
            xpos = k + (g - 0.5) * 0.36
            if row.get("no_return"):
                ax.text(xpos, 2e-7, "no\nreturn", ha="center", va="bottom", fontsize=7)
                continue
            w = np.array(list(row["widths"].values()))
            ax.bar(xpos, np.median(w), width=0.34, color=f"C{g}", alpha=0.5,
                   label=gait.replace("_", " ") if k == 0 else None)
            jitter = np.linspace(-0.12, 0.12, len(w))
            ax.plot(xpos + jitter, np.maximum(w, 1e-8), ".", color=f"C{g}", ms=3)
    ax.set_yscale("log")
    ax.set_ylim(1e-7, 3e-2)
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels([t.replace(" (", "\n(").replace(", ", ",\n") for t in labels],
                       fontsize=7)
    ax.set_ylabel("smooth width (share of the coordinate's scale)")
    ax.set_title("Return map: how far a start can move before the map jumps "
                 "(per Jacobian column; bar = median)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
