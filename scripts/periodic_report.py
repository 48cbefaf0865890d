"""Rerun every return-map analysis quoted in docs/analysis/README.md and the figure of
the map's jumps (docs/figures/return_map_jumps.png).

    python scripts/periodic_report.py            # about 5 minutes on 2 cores

Writes docs/analysis/periodic_<name>.json (the `mjbound analyze periodic --json`
report of each gait, plus the command that reproduces it) and the figure: the
residual |P(x) - x| along a line through the regular gait's last Newton iterate, and
how far apart two runs end 50 ms after starts 1e-3 of a coordinate step apart, at the
default and at half the timestep (for where the jumps come from, measured, see
scripts/map_smoothness.py).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mjbound import config as cfg  # noqa: E402
from mjbound.sim.batch import run_batch  # noqa: E402
from mjbound.cli import config_from_args  # noqa: E402
from mjbound.robot.model import build_model  # noqa: E402
from mjbound.analysis.periodic import Coordinates, find_periodic, return_map  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "analysis"
LIBRARY = json.loads((ROOT / "src" / "mjbound" / "gait_library.json").read_text())
FAST = {k: v for e in LIBRARY["entries"] if e["name"] == "fast" for k, v in e["values"].items()}
CASES = {
    "open_loop": "",
    "open_loop_fine_step": "--set solver.timestep=0.000125",
    "tracking_1.6": "--scenario speed-control --speed 1.6",
    # the library's gaits were found on its base set-up (session 2's gait)
    "library_fast": "--config docs/gait_search/session2_default.json "
                    + " ".join(f"--set {k}={v}" for k, v in FAST.items()),
    "regular_slow": "--config docs/analysis/regular_slow_gait.json",
}


def config_of(args: str) -> cfg.RunConfig:
    """The config `mjbound analyze periodic ARGS` would analyse."""
    return config_from_args(args)


def analyse(name: str, args: str) -> dict:
    rep = find_periodic(config_of(args), iterations=15)
    rep["command"] = f"mjbound analyze periodic --iterations 15 {args} --json".replace("  ", " ")
    (OUT / f"periodic_{name}.json").write_text(json.dumps(rep, indent=1))
    mags = sorted((abs(complex(*m)) for m in rep["floquet_multipliers"]), reverse=True)
    print(f"{name}: residual {rep['residual_history'][0]:.3g} -> {rep['residual']:.3g} "
          f"in {rep['iterations']}, period {rep['stride_period_s']:.3f} s, "
          f"|lambda| {', '.join(f'{m:.2f}' for m in mags[:3])}", file=sys.stderr)
    return rep


def jumps_figure(rep: dict, args: str, path: Path) -> None:
    c = config_of(args)
    co = Coordinates(build_model(c))
    x = np.array([rep["fixed_point"][n] for n in co.names])
    mode = np.array(rep["section_modes"])
    px, _ = return_map(c, x[None], mode=mode)
    direction = px[0] - x
    s = np.linspace(-1.0, 1.0, 161)
    xs = x + s[:, None] * direction
    pxs, _ = return_map(c, xs, mode=mode)
    res = np.linalg.norm((pxs - xs) / co.scale, axis=1)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    a.plot(s, res, ".-", ms=3)
    a.set_xlabel("s, start x* + s (P(x*) - x*)")
    a.set_ylabel("scaled residual |P(x) - x|")
    a.set_title("regular gait: the return map along a line")
    rng = np.random.default_rng(0)
    step = rng.normal(size=len(x)) * co.scale * 1e-3
    t = np.linspace(0, 1, 201)
    for ts in (c.solver.timestep, c.solver.timestep / 2):
        cc = cfg.replace(c, {"solver.timestep": ts, "scenario.duration": 0.05})
        rs = run_batch([cc] * len(t), initial=[(*co.expand(x + u * step), mode) for u in t])
        q = np.array([r.log["qpos"][-1] for r in rs])
        dq = np.abs(np.diff(q, axis=0)).max(axis=1)
        b.semilogy(t[1:], dq, label=f"timestep {ts * 1e3:g} ms (largest {dq.max():.1e})")
    b.set_xlabel("u, start x* + u dx (|dx| ~ 1e-3 of each coordinate scale)")
    b.set_ylabel("max |q_{k+1} - q_k| 50 ms later (m or rad)")
    b.set_title("neighbouring starts: smooth except at a few jumps")
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> int:
    reports = {name: analyse(name, args) for name, args in CASES.items()}
    jumps_figure(reports["regular_slow"], CASES["regular_slow"],
                 ROOT / "docs" / "figures" / "return_map_jumps.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
