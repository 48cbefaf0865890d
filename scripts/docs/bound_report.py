"""The bound controller against its rows, each group in one batch on the default floor
from the `bound` scenario's start; writes docs/bound/report.json, docs/bound/tracking.png
(for --out report_NAME.json: tracking_NAME.png) and prints one line per run.

    python scripts/docs/bound_report.py [--groups period tracking slopes shoves starts
        standstill model limits] [--copies 8] [--eps 1e-9]
        [--set FIELD=VALUE ...] [--out docs/bound/report.json]
    python scripts/docs/bound_report.py --tables      # docs/bound.md's tables, from the JSON

Groups:
  period    constant commands 0.5, 1.0, 1.5, 2.0, 2.5 m/s on flat ground, 60 s;
  tracking  the paper's schedule (12 s) and steps 1.0→2.5, 2.5→1.0, 0.5→2.0 at 6 s;
  slopes    +0.1 and −0.1 rad at 1.0, 1.5, 2.0 m/s for 30 s; the paper's schedule uphill;
  shoves    1.5 m/s with forward +0.5 and −0.5 m/s and upward 0.3 m/s at 10 s, 30 s;
  starts    16 random starts (initial speed 1.0–2.0 m/s, pitch rate −1 to 2 rad/s,
            seed 0, as scripts/tools/robustness.py) at 1.5 m/s, 60 s;
  ramp      the command ramped from 0.5 to 2.5 m/s over 20 s (bound.command_rate 0.1
            m/s² from a 0.5 m/s start), 24 s; each stride held to the ramp at its mid-time;
  standstill  from a standstill (scenario.initial_speed 0) to 1.0, 2.0 and 2.5 m/s, 20 s,
            strides from the 10th;
  model     1.5 m/s for 30 s with the robot off its nominal values, one at a time, the
            controller not told: body mass, leg masses and spring stiffness ±10 %,
            spring damping ±30 %; strides from the 10th;
  limits    1.0 to 2.5 m/s for 10 s: the share of control ticks at which each joint's
            torque is at the clip the schedule sets at the command, in swing and in
            stance.

The transient groups (tracking, ramp, standstill, shoves, model) run each case from
`--copies` starts whose speeds differ by k·eps (k = 0 … copies − 1, eps 1e-9 m/s, as
`bound_spread.py`): a step, a ramp, a shove or a model error meets the gait's
sensitive transient, and one start's count is that start's luck. A row's figures are
its plain start's (k = 0); its `copies` hold each start's status and count, which the
tables give as a range.

Per run: status, mean speed, the strides that count (from the 8th, or from the 4th
after a step, the 6th after a shove) and how many lie within ±5 % of the command, the
CVs of stride period and speed over those strides, the true-bound share, swing
strikes and the last one's time, median swing clearance, the shortest lower link,
peak toe penetration and the cost of transport.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from mjbound.metrics.counted import (RAMP_DURATION, RAMP_FROM, RAMP_RATE, RAMP_TO, after,
                                     around_step, at_mid_time, from_nth, outside, ramp_speed)

PAPER_SCHEDULE = "2.5@0,1.6@6.2"
GROUPS = ("period", "tracking", "ramp", "slopes", "shoves", "starts", "standstill",
          "model", "limits")
#: the groups run from nudged copies of each start (--copies): every row scored from
#: one plain start whose command moves or whose state is knocked off its orbit
NUDGED = ("tracking", "ramp", "standstill", "shoves", "model")


def _cv(x):
    return float(x.std() / x.mean()) if len(x) > 1 else None


def measure(result, command, counted_from, want_at=None) -> dict:
    """One run's row: counted_from(strides) -> the stride indices that count; want_at(t)
    the speed a stride is held to at its mid-time (default: its logged command)."""
    from mjbound.metrics.contact import strikes

    s, log, strides = result.summary, result.log, result.strides
    idx = counted_from(strides)
    speed = np.array([strides[i]["mean_speed_mps"] for i in idx])
    want = None if want_at is None else at_mid_time(strides, idx, want_at)
    within = ~outside(strides, idx, want)
    period = np.array([strides[i]["duration_s"] for i in idx])
    hits = strikes(log)
    return {"command": command, "status": s["status"], "t_end_s": round(s["t_end_s"], 3),
            "mean_speed_mps": s["mean_speed_mps"], "strides_counted": len(idx),
            "within_5pct": int(within.sum()),
            "mean_counted_mps": float(speed.mean()) if len(idx) else None,
            "period_cv": _cv(period), "speed_cv": _cv(speed),
            "bound_cycle_fraction": s["bound_cycle_fraction"],
            "swing_strikes": len(hits),
            "last_strike_s": max((h["t_start"] for h in hits), default=None),
            "median_swing_clearance_m": s["median_swing_clearance_m"],
            "min_lower_link_m": float(min(log["back_spring_length"].min(),
                                          log["front_spring_length"].min())),
            "max_toe_penetration_m": s.get("max_toe_penetration_m"),
            "cost_of_transport": s.get("cost_of_transport")}


def saturation(result, command: float) -> dict:
    """Share of ticks with each joint's torque at the clip the schedule sets at a
    constant command, by leg and mode (the torque the joint feels at the tick: with the
    PDs in the servos the motor's command is not the torque)."""
    from mjbound.control import bound_schedule
    from mjbound.robot.model import build_model, joint_torques

    schedule = bound_schedule.load("builtin")
    at_command = schedule.at(np.array([command]), result.config.scenario.incline)[0]
    clip = {joint: float(at_command[schedule.fields.index(f"{joint}_torque_limit")])
            for joint in ("hip", "knee")}
    log = result.log
    torque = joint_torques(build_model(result.config), log["qpos"], log["qvel"], log["ctrl"])
    out = {}
    for k, leg in enumerate(("back", "front")):
        stance = log["leg_mode"][:, k] == 1
        for j, (joint, limit) in enumerate((("hip", clip["hip"]), ("knee", clip["knee"]))):
            at = np.abs(torque[:, k, j]) >= limit - 1e-9
            out[f"{leg}_{joint}_stance"] = float(at[stance].mean()) if stance.any() else None
            out[f"{leg}_{joint}_swing"] = float(at[~stance].mean()) if (~stance).any() else None
    return out


def cases(group):
    """(label, command text, extra config values, counted_from, duration) per run."""
    if group == "period":
        return [(f"{v} m/s", repr(v), {"scenario.initial_speed": v}, from_nth(8), 60.0)
                for v in (0.5, 1.0, 1.5, 2.0, 2.5)]
    if group == "tracking":
        def step(label, command, start, at):
            return (label, command, {"scenario.initial_speed": start}, around_step(at), 12.0)

        return [step("paper's schedule", PAPER_SCHEDULE, 2.5, 6.2)] + [
            step(f"{a}→{b} at 6 s", f"{a}@0,{b}@6", a, 6.0)
            for a, b in ((1.0, 2.5), (2.5, 1.0), (0.5, 2.0))]
    if group == "slopes":
        out = [(f"{v} m/s at {inc:+.1f} rad", repr(v),
                {"scenario.initial_speed": v, "scenario.incline": inc}, from_nth(8), 30.0)
               for inc in (0.1, -0.1) for v in (1.0, 1.5, 2.0)]
        out.append(("paper's schedule at +0.1 rad", PAPER_SCHEDULE,
                    {"scenario.initial_speed": 2.5, "scenario.incline": 0.1},
                    from_nth(8), 12.0))
        return out
    if group == "shoves":
        return [(f"1.5 m/s, shove {lab}", "1.5",
                 {"scenario.initial_speed": 1.5, "scenario.push_time": 10.0, **push},
                 after(10.0, 6), 30.0)
                for lab, push in (("+0.5 m/s forward", {"scenario.push_speed": 0.5}),
                                  ("-0.5 m/s forward", {"scenario.push_speed": -0.5}),
                                  ("+0.3 m/s up", {"scenario.push_vertical_speed": 0.3}))]
    if group == "starts":
        rng = np.random.default_rng(0)
        draws = [(float(rng.uniform(1.0, 2.0)), float(rng.uniform(-1.0, 2.0)))
                 for _ in range(16)]
        return [(f"start v0={v:.2f} w0={w:.2f}", "1.5",
                 {"scenario.initial_speed": v, "scenario.initial_pitch_rate": w},
                 from_nth(8), 60.0) for v, w in draws]
    if group == "ramp":
        label = f"ramp {RAMP_FROM}→{RAMP_TO} m/s over {(RAMP_TO - RAMP_FROM) / RAMP_RATE:g} s"
        return [(label, repr(RAMP_TO),
                 {"scenario.initial_speed": RAMP_FROM, "bound.command_rate": RAMP_RATE},
                 from_nth(8), RAMP_DURATION)]
    if group == "standstill":
        return [(f"standstill to {v} m/s", repr(v), {"scenario.initial_speed": 0.0},
                 from_nth(10), 20.0) for v in (1.0, 2.0, 2.5)]
    if group == "model":
        from mjbound.config import RunConfig
        r = RunConfig().robot  # Table 2's robot, the nominal
        return [(f"1.5 m/s, {label} {sign:+.0%}", "1.5",
                 {"scenario.initial_speed": 1.5,
                  **{f"robot.{f}": getattr(r, f) * (1 + sign) for f in fields}},
                 from_nth(10), 30.0)
                for label, fields, size in (("body mass", ("body_mass",), 0.1),
                                            ("leg masses", ("thigh_mass", "shank_mass"), 0.1),
                                            ("spring stiffness", ("spring_k",), 0.1),
                                            ("spring damping", ("spring_damping",), 0.3))
                for sign in (size, -size)]
    if group == "limits":
        return [(f"{v} m/s", repr(v), {"scenario.initial_speed": v}, from_nth(8), 10.0)
                for v in (1.0, 1.5, 1.75, 2.0, 2.5)]
    raise ValueError(group)


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(results), 1, figsize=(7, 2.2 * len(results)), sharex=True)
    for ax, (label, r) in zip(np.atleast_1d(axes), results):
        st = r.strides
        t = [x["t_end"] for x in st]
        ax.plot(r.log["time"], r.log["speed_command"], "k--", lw=1, label="command")
        ax.plot(t, [x["mean_speed_mps"] for x in st], "o-", ms=3, label="stride speed")
        c = np.array(r.log["speed_command"])
        ax.fill_between(r.log["time"], 0.95 * c, 1.05 * c, color="0.85", label="±5 %")
        ax.set_ylabel("m/s")
        ax.set_title(label, fontsize=9)
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _f(x, fmt="{:.3f}"):
    return "—" if x is None else fmt.format(x)


def spread(row: dict) -> str:
    """A nudged row's copies as text: '; 8 starts: 11–14 of 17–19' (and how many did
    not run to the end); '' for a row of one start."""
    copies = row.get("copies")
    if not copies:
        return ""
    within = [c["within_5pct"] for c in copies]
    counted = [c["strides_counted"] for c in copies]
    span = lambda x: f"{min(x)}" if min(x) == max(x) else f"{min(x)}–{max(x)}"  # noqa: E731
    short = sum(c["status"] != "ok" for c in copies)
    return (f"; {len(copies)} starts: {span(within)} of {span(counted)}"
            + (f", {short} not ok" if short else ""))


def nudged(configs: list, copies: int, eps: float) -> list:
    """Each config, then its copies 1 … copies − 1 with the start speed k·eps higher."""
    from mjbound.config import replace

    return [c if k == 0 else replace(c, {"scenario.initial_speed":
                                         c.scenario.initial_speed + k * eps})
            for c in configs for k in range(copies)]


def tables(report: dict) -> str:
    """Markdown tables of a report's groups (docs/bound.md)."""
    out = []
    for group, rows in report.items():
        extra = " hips at their limit: stance / swing, back and front |" if group == "limits" else ""
        out += [f"**{group}**", "",
                "| run | status | mean speed | counted strides within ±5 % | period CV / speed CV "
                "| true bound | strikes (last) | clearance | shortest lower link | CoT |" + extra,
                "|---|---|---|---|---|---|---|---|---|---|" + ("---|" if extra else "")]
        for r in rows:
            last = "" if r["last_strike_s"] is None else f" ({r['last_strike_s']:.2f} s)"
            status = r["status"] + ("" if r["status"] == "ok" else f" at {r['t_end_s']:.1f} s")
            out.append(
                f"| {r['label']} | {status} | {_f(r['mean_speed_mps'])} | "
                f"{r['within_5pct']} of {r['strides_counted']}{spread(r)} | "
                f"{_f(r['period_cv'], '{:.4f}')} / {_f(r['speed_cv'], '{:.4f}')} | "
                f"{100 * r['bound_cycle_fraction']:.0f} % | {r['swing_strikes']}{last} | "
                f"{_f(r['median_swing_clearance_m'] and 1000 * r['median_swing_clearance_m'], '{:.0f} mm')} | "
                f"{_f(r['min_lower_link_m'], '{:.3f} m')} | {_f(r['cost_of_transport'], '{:.2f}')} |")
            if "at_limit" in r:
                a = r["at_limit"]
                out[-1] += (f" {_f(a['back_hip_stance'], '{:.0%}')} / "
                            f"{_f(a['back_hip_swing'], '{:.0%}')}, "
                            f"{_f(a['front_hip_stance'], '{:.0%}')} / "
                            f"{_f(a['front_hip_swing'], '{:.0%}')} |")
        out.append("")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--groups", nargs="+", choices=GROUPS, default=list(GROUPS))
    ap.add_argument("--tables", action="store_true",
                    help="print the markdown tables of --out and stop")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--copies", type=int, default=8,
                    help=f"starts per case of the groups {', '.join(NUDGED)} (default 8)")
    ap.add_argument("--eps", type=float, default=1e-9,
                    help="m/s between those starts' speeds (default 1e-9)")
    ap.add_argument("--out", default="docs/bound/report.json")
    args = ap.parse_args(argv)
    if args.copies < 1:
        print(f"--copies {args.copies}: must be at least 1", file=sys.stderr)
        return 2
    if not 0 < args.eps <= 1e-3:
        print(f"--eps {args.eps!r}: must lie in (0, 1e-3] m/s", file=sys.stderr)
        return 2
    if args.tables:
        with open(args.out) as fh:
            print(tables(json.load(fh)["groups"]))
        return 0
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir):
        print(f"--out {args.out!r}: no directory {out_dir!r}", file=sys.stderr)
        return 2
    from mjbound.config import RunConfig, apply_overrides, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.sim.batch import run_batch

    report = {}
    if os.path.exists(args.out):
        with open(args.out) as fh:
            report = json.load(fh).get("groups", {})
    for group in args.groups:
        runs = cases(group)
        configs = [apply_overrides(replace(RunConfig(), {
            **SCENARIOS["bound"], "scenario.speed_command": cmd, "scenario.duration": dur,
            **extra}), args.set) for _, cmd, extra, _, dur in runs]
        copies = args.copies if group in NUDGED else 1
        results = run_batch(nudged(configs, copies, args.eps), nthread=2, energetics=True)
        rows = []
        for n, (label, cmd, _, pick, _) in enumerate(runs):
            want_at = ramp_speed if group == "ramp" else None
            r = results[n * copies]
            measured = [measure(x, cmd, pick, want_at)
                        for x in results[n * copies:(n + 1) * copies]]
            row = {"label": label, **measured[0]}
            if copies > 1:
                row["copies"] = [{key: m[key] for key in ("status", "t_end_s", "within_5pct",
                                                         "strides_counted")}
                                 for m in measured]
            if group == "limits":
                row["at_limit"] = saturation(r, float(cmd))
            rows.append(row)
            print(group, json.dumps(row), flush=True)
        report[group] = rows
        if group == "tracking":
            # report.json's figure is tracking.png; report_<name>.json's tracking_<name>.png
            stem = os.path.splitext(os.path.basename(args.out))[0]
            plot([(x[0], results[n * copies]) for n, x in enumerate(runs)],
                 os.path.join(out_dir, stem.replace("report", "tracking", 1) + ".png"))
    tmp = args.out + ".tmp"
    with open(tmp, "w") as fh:
        json.dump({"command": " ".join(["python scripts/docs/bound_report.py"]
                                       + (argv if argv is not None else sys.argv[1:])),
                   "set": args.set, "groups": report}, fh, indent=1)
        fh.write("\n")
    os.replace(tmp, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
