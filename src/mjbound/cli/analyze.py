"""`mjbound analyze periodic|stride-map|friction` and `mjbound validate`: gait analysis
and the simulation against analytic results. Library modules load inside the handlers,
after the input checks."""

from __future__ import annotations

import argparse
import json
import math

from ..errors import UsageError
from .options import add_run_options, build_config
from .progress import Progress


def _magnitudes(mags: list[float]) -> str:
    return ("Floquet multipliers |lambda|: " + ", ".join(f"{m:.3g}" for m in mags[:6])
            + (" ..." if len(mags) > 6 else ""))


def _periodic_lines(report: dict) -> list[str]:
    mags = sorted((abs(complex(*m)) for m in report["floquet_multipliers"]), reverse=True)
    check = report["jacobian_check"]
    if report["method"] == "regression":
        fit = report["regression"]
        residual, history = report["residual"], report["residual_history"]
        return [
            f"Newton: residual {history[-1] if history else float('nan'):.3g} "
            f"after {report['iterations']} iterations; {check['columns_agreeing']} of "
            f"{check['columns']} Jacobian columns agree at {check['relative_step']:g} of a "
            "scale: the map is fitted instead",
            f"regression over {fit['samples']} perturbed strides (spread "
            f"{fit['spread_of_scale']:g} of a scale, misfit {fit['misfit']:.3g}): fixed point "
            + ("NOT " if not report["converged"] else "") + "found, residual "
            + ("none (no return)" if residual is None else f"{residual:.3g}")
            + f"; stride period {report['stride_period_s']:.3f} s",
            _magnitudes(mags) + f"; largest {mags[0]:.3g}, 95 % bound "
            f"{report['max_abs_multiplier_upper95']:.3g}",
            "stable" if report["stable"] else
            "not shown stable (the 95 % bound of the largest |lambda| is not below 1, or "
            "no fixed point)",
        ]
    if report["stable"] is None:
        largest = f"{mags[0]:.3g}" if mags else "none"
        verdict = ("stability unknown: no fixed point, so no Floquet multipliers of one "
                   f"(the last iterate's largest |lambda| is {largest})")
    else:
        verdict = ("stable" if report["stable"] else
                   "unstable (a multiplier outside the unit circle)")
    residual, period = report["residual"], report["stride_period_s"]
    return [
        f"fixed point {'found' if report['converged'] else 'NOT found'} after "
        f"{report['iterations']} Newton iterations, residual "
        + ("none (the section was not reached again)" if residual is None else f"{residual:.3g}")
        + ("" if period is None else f"; stride period {period:.3f} s"),
        _magnitudes(mags),
        verdict,
        f"Jacobian at {check['relative_step']:g} of a scale: {check['columns_agreeing']} of "
        f"{check['columns']} columns agree" + (
            "" if check["columns_agreeing"] == check["columns"] else
            f" (the map jumps within {check['relative_step']:g} of a scale of this point)"),
    ]


def _stride_map(args: argparse.Namespace) -> int:
    if not 0 < args.dither <= 0.3:
        raise UsageError(f"--dither {args.dither!r} must be in (0, 0.3] rad")
    if args.runs < 2:
        raise UsageError(f"--runs {args.runs} must be at least 2 (even runs fit, odd score)")
    config = build_config(args)
    from ..analysis.stride_map import (  # loads mujoco
        describe,
        describe_undithered,
        report,
    )

    with Progress(f"stride map, {args.runs} runs", enabled=not args.json) as bar:
        out = report(config, runs=args.runs, dither=args.dither, nthread=args.threads,
                     progress=bar.update)
    if args.json:
        print(json.dumps(out))
        return 0
    for m in out["models"]:
        print(describe(m))
    print(describe_undithered(out["undithered"]))
    return 0


def _friction(args: argparse.Namespace) -> int:
    config = build_config(args)
    if not 0 <= args.t_from < config.scenario.duration:
        raise UsageError(f"--from {args.t_from!r} must lie within the run's "
                         f"{config.scenario.duration:g} s")
    from ..analysis.friction import friction_summary, replay_toe_friction  # loads mujoco
    from ..sim.run import run

    with Progress("simulating", enabled=not args.json) as bar:
        result = run(config, progress=bar.update)
    steps = replay_toe_friction(result.config, result.log)
    friction = result.config.robot.friction
    legs = friction_summary(steps, result.log, friction, result.config.solver.timestep,
                            args.t_from)
    out = {"status": result.summary["status"], "t_end_s": result.summary["t_end_s"],
           "friction": friction, "cone_rad": math.atan(friction), "from_s": args.t_from,
           **legs}
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{out['status']}, {out['t_end_s']:.2f} s; the friction cone: atan({friction:g}) = "
          f"{out['cone_rad']:.3f} rad from the ground normal; from {args.t_from:g} s")
    for leg, row in legs.items():
        if not row["loaded_steps"]:
            print(f"{leg}: no loaded step")
            continue
        angle = row["touchdown_angle_rad"]
        landed = ("no stance ended" if angle is None else
                  f"touchdown at {angle['median']:.3f} rad (median; largest {angle['max']:.3f})"
                  f", {1000 * row['slide_per_stance_m']:.0f} mm slid a stance ({row['stances']} "
                  "stances)")
        print(f"{leg}: {landed}; {100 * row['share_at_edge']:.0f} % of {row['loaded_steps']} "
              f"loaded steps at the cone's edge, median sliding speed "
              f"{1000 * row['median_slip_mps']:.0f} mm/s")
    return 0


def cmd_analyze(args: argparse.Namespace) -> int:
    if args.what == "stride-map":
        return _stride_map(args)
    if args.what == "friction":
        return _friction(args)
    if args.iterations < 1:
        raise UsageError(f"--iterations {args.iterations} must be at least 1")
    if args.samples is not None and args.samples < 200:
        raise UsageError(f"--samples {args.samples} must be at least 200")
    if not 0 < args.spread <= 0.5:
        raise UsageError(f"--spread {args.spread!r} must be in (0, 0.5] of a scale")
    config = build_config(args)
    from ..analysis.periodic import SAMPLES, find_periodic  # loads mujoco: after the checks

    samples = SAMPLES if args.samples is None else args.samples
    with Progress(f"fitting the stride map over {samples} strides",
                  enabled=not args.json) as bar:
        report = find_periodic(config, iterations=args.iterations, nthread=args.threads,
                               method=args.method, samples=samples, spread=args.spread,
                               progress=bar.update)
    print(json.dumps(report) if args.json else "\n".join(_periodic_lines(report)))
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from ..analysis.validate import as_dicts, table, validate  # loads mujoco

    with Progress("validating", enabled=not args.json) as bar:
        rows = validate(progress=bar.update)
    failed = [r for r in rows if not r.passed]
    if args.json:
        print(json.dumps({"passed": not failed, "rows": as_dicts(rows)}))
    else:
        print(table(rows))
        print(f"{len(rows) - len(failed)} of {len(rows)} rows pass")
    return 1 if failed else 0


def add_commands(sub) -> None:
    p = sub.add_parser("analyze", help="gait analysis: `analyze periodic` (return map, "
                       "fixed point, Floquet multipliers), `analyze stride-map` (how far "
                       "a per-stride speed controller can reach; open loop), `analyze "
                       "friction` (the toes against the friction cone at every physics "
                       "step: touchdown angle, loaded steps at the cone's edge, slide)")
    p.add_argument("what", choices=("periodic", "stride-map", "friction"))
    add_run_options(p)
    p.add_argument("--iterations", type=int, default=8, help="Newton iterations (periodic)")
    p.add_argument("--method", choices=("auto", "newton", "regression"), default="auto",
                   help="periodic: newton's multipliers where it converges and the map is "
                        "smooth at 1e-3 of a scale, otherwise a least-squares fit over "
                        "perturbed strides (auto, the default); or either one")
    p.add_argument("--samples", type=int, default=None,
                   help="periodic, regression: perturbed strides fitted (at least 200; "
                        "2000 by default, about 70 per unknown of a row of the bound's "
                        "28-coordinate map: fewer widen the 95 %% bound)")
    p.add_argument("--spread", type=float, default=0.2,
                   help="periodic, regression: perturbation, of each coordinate's scale")
    p.add_argument("--runs", type=int, default=16,
                   help="stride-map: dithered runs, even ones fit, odd ones score")
    p.add_argument("--dither", type=float, default=0.08,
                   help="stride-map: touchdown-angle dither, rad (scenario.touchdown_dither)")
    p.add_argument("--from", dest="t_from", type=float, default=0.0,
                   help="friction: s, the steps and stances counted begin here")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("validate", help="the simulation against analytic results (exit 1 "
                       "if a row fails)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_validate)
