"""Rerun every return-map analysis quoted in docs/analysis/README.md and the figure of
the map's jumps (docs/figures/return_map_jumps.png).

    python scripts/docs/periodic_report.py            # about 2 minutes on 2 cores
    python scripts/docs/periodic_report.py --case open_loop --out-dir /tmp/periodic

Writes docs/analysis/periodic_<name>.json (the `mjbound analyze periodic --json`
report of each gait, plus the command that reproduces it) and the figure: the
residual |P(x) - x| along a line through the regular gait's last Newton iterate, and
how far apart two runs end 50 ms after starts 1e-3 of a coordinate step apart, at the
default and at half the timestep (for where the jumps come from, measured, see
scripts/docs/map_smoothness.py). The figure is drawn when the regular_slow case is
among those run. Every case runs on the hard floor (docs/analysis/hard_floor.json:
MuJoCo's impedance, 0.7 ms at a 0.25 ms step; the open loop with the hard floor's gait,
docs/analysis/hard_floor_gait.json), or where its config file sets the floor's time
constant and step, on those with the hard floor's impedance.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # scripts/docs/ -> the repository
HARD_FLOOR_GAIT = "docs/analysis/hard_floor_gait.json"  # the hard floor and its open-loop gait
#: name -> `mjbound analyze periodic` options; "{fast}" stands for `--set` options with
#: the gait library's `fast` entry, "{hard_floor}" for `--set` options with the hard
#: floor's fields that the case's config file does not set
CASES = {
    "open_loop": f"--config {HARD_FLOOR_GAIT}",
    "open_loop_fine_step": f"--config {HARD_FLOOR_GAIT} --set solver.timestep=0.000125",
    # the tracking controller takes its gait from its library (tracking.base)
    "tracking_1.6": "--config docs/analysis/hard_floor.json --controller tracking --speed 1.6 "
                    "--duration 12",
    # the library's gaits were found on its base set-up, the first searched gait's
    "library_fast": "--config docs/gait_search/first_search_gait.json {hard_floor} {fast}",
    "regular_slow": "--config docs/analysis/regular_slow_gait.json {hard_floor}",
}


def fast_options() -> str:
    """`--set` options holding the builtin gait library's `fast` entry."""
    from mjbound.control.gait_library import BUILTIN

    library = json.loads(BUILTIN.read_text())
    fast = next(e for e in library["entries"] if e["name"] == "fast")
    return " ".join(f"--set {k}={v}" for k, v in fast["values"].items())


def hard_floor_options(options: str) -> str:
    """`--set` options holding the hard floor's fields (HARD_FLOOR) that the config file
    named in OPTIONS (`--config FILE`, from the repository) does not set."""
    import shlex

    from mjbound.analysis.contact_convergence import HARD_FLOOR

    words = shlex.split(options)
    data = json.loads((ROOT / words[words.index("--config") + 1]).read_text())
    data = data.get("config", data)
    own = {f"{section}.{name}" for section, fields in data.items() for name in fields}
    return " ".join(f"--set {k}={v}" for k, v in HARD_FLOOR.items() if k not in own)


def analyse(name: str, args: str, out_dir: Path) -> dict:
    # here, not at the top: --help returns before mujoco loads
    from mjbound.analysis.periodic import find_periodic
    from mjbound.cli import config_from_args

    rep = find_periodic(config_from_args(args), iterations=15)
    rep["command"] = f"mjbound analyze periodic --iterations 15 {args} --json".replace("  ", " ")
    (out_dir / f"periodic_{name}.json").write_text(json.dumps(rep, indent=1))
    if not rep["residual_history"]:
        print(f"{name}: no return from the start point", file=sys.stderr)
        return rep
    mags = sorted((abs(complex(*m)) for m in rep["floquet_multipliers"]), reverse=True)
    print(f"{name}: residual {rep['residual_history'][0]:.3g} -> {rep['residual']:.3g} "
          f"in {rep['iterations']}, period {rep['stride_period_s']:.3f} s, "
          f"|lambda| {', '.join(f'{m:.2f}' for m in mags[:3])}", file=sys.stderr)
    return rep


def jumps_figure(rep: dict, args: str, path: Path) -> None:
    # here, not at the top: --help returns before mujoco and matplotlib load
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from mjbound import config as cfg
    from mjbound.analysis.periodic import Coordinates, return_map
    from mjbound.cli import config_from_args
    from mjbound.robot.model import build_model
    from mjbound.sim.batch import run_batch

    c = config_from_args(args)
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", action="append", choices=tuple(CASES),
                    help="run only this case (repeatable; default: all)")
    ap.add_argument("--out-dir", default=str(ROOT / "docs" / "analysis"),
                    help="where the periodic_<name>.json reports go")
    ap.add_argument("--figure", default=str(ROOT / "docs" / "figures" / "return_map_jumps.png"))
    args = ap.parse_args(argv)
    out_dir, figure = Path(args.out_dir).resolve(), Path(args.figure).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    # the cases name their config files from the repository, as their stored commands do
    os.chdir(ROOT)
    names = args.case or list(CASES)
    cases = {n: CASES[n].format(
        fast=fast_options() if "{fast}" in CASES[n] else "",
        hard_floor=hard_floor_options(CASES[n]) if "{hard_floor}" in CASES[n] else "")
        for n in names}
    reports = {name: analyse(name, options, out_dir) for name, options in cases.items()}
    if "regular_slow" in reports:
        jumps_figure(reports["regular_slow"], cases["regular_slow"], figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
