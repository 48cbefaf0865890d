"""Options shared by the commands, and the config a run-like command's options
describe. Choices come from the registries (controllers, scenarios, render presets,
search spaces), never from lists written here.

Nothing here imports mujoco: rendering commands choose the GL backend first.
"""

from __future__ import annotations

import argparse
import shlex

from .. import config as cfg
from ..analysis.spaces import SPACES
from ..config.commands import parse
from ..config.scenarios import SCENARIOS, SPEED_SCENARIO, START_AT_COMMAND
from ..control import registry
from ..errors import RenderError, UsageError
from ..viz.render_options import QUALITY, VideoOptions


class Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as for every bad input
        raise UsageError(message)


def add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", choices=sorted(SCENARIOS),
                   help=f"experiment preset (default: open-loop; with --speed or "
                        f"--controller {SPEED_SCENARIO}: {SPEED_SCENARIO})")
    p.add_argument("--config", metavar="FILE", help="JSON config file (e.g. a summary.json)")
    p.add_argument("--duration", type=float, metavar="S", help="simulated seconds")
    p.add_argument("--incline", type=float, metavar="RAD",
                   help="ground slope in rad, uphill positive")
    p.add_argument("--controller", choices=registry.NAMES,
                   help="controller (default: the scenario's): "
                        + "; ".join(f"{n}: {registry.describe(n)}" for n in registry.NAMES))
    p.add_argument("--speed", metavar="CMD",
                   help="speed command: 2.0 (m/s) or a schedule 2.5@0,1.6@6.2 (SPEED@TIME); "
                        f"without --scenario and --controller it runs the {SPEED_SCENARIO} "
                        "controller from its start")
    p.add_argument("--set", action="append", metavar="SECTION.FIELD=VALUE",
                   help="override any config field, e.g. robot.spring_k=4000 (repeatable)")


def add_space_option(p: argparse.ArgumentParser, help: str) -> None:
    p.add_argument("--space", choices=tuple(SPACES), default="full", help=help)


def add_quality_option(p: argparse.ArgumentParser, help: str | None = None) -> None:
    p.add_argument("--quality", choices=tuple(QUALITY), default="standard", help=help)


def add_render_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--slowdown", type=float, default=1.0, metavar="X",
                   help="video plays X times slower than real time (default 1: real time)")
    p.add_argument("--fps", type=float, default=30.0, help="video frames per second")
    p.add_argument("--size", default="640x480", metavar="WxH", help="video size in pixels")
    add_quality_option(p, "render preset: fast (no shadows, reflections, anti-aliasing), "
                          "standard (reflections), high (everything; slow on software GL)")
    p.add_argument("--no-overlay", action="store_true",
                   help="no time/phase/speed overlay on the video")
    p.add_argument("--tilted-horizon", action="store_true",
                   help="on an incline, draw the ground as an endless tilted plane (the "
                        "slope shows as a tilted horizon) instead of a ramp against a level "
                        "horizon")


def add_output_render_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--video", metavar="PATH", help="render the run to an MP4 (or .gif)")
    p.add_argument("--filmstrip", metavar="PNG", help="snapshots across one cycle, one PNG")
    p.add_argument("--cycle", type=int, default=10,
                   help="cycle of the filmstrip (default 10, as the paper's Fig. 4)")
    p.add_argument("--figures", metavar="DIR", help="write the Figs. 4-6 style plots here")
    add_render_options(p)


def build_config(args: argparse.Namespace) -> cfg.RunConfig:
    """The RunConfig a run-like command's options describe: file, preset, flags, --set."""
    base = cfg.load(args.config) if getattr(args, "config", None) else cfg.RunConfig()
    scenario = scenario_of(args)
    values = dict(SCENARIOS[scenario])
    if args.duration is not None:
        values["scenario.duration"] = args.duration
    if args.incline is not None:
        values["scenario.incline"] = args.incline
    if args.controller is not None:
        values["scenario.controller"] = args.controller
    if args.speed is not None:
        values["scenario.speed_command"] = args.speed
        schedule = parse(args.speed)  # a bad command: its one line, here
        if scenario in START_AT_COMMAND and schedule is not None:
            # the start suits the command, within the start's range (a --set of
            # scenario.initial_speed wins)
            meta = cfg.Scenario.__dataclass_fields__["initial_speed"].metadata
            values["scenario.initial_speed"] = min(max(schedule.speeds[0], meta["lo"]),
                                                   meta["hi"])
    config = cfg.replace(base, values)
    return cfg.apply_overrides(config, args.set or [])


def scenario_of(args: argparse.Namespace) -> str:
    """The scenario a run-like command runs: --scenario, or with none given, the speed
    controller's where a speed command is given (and no other controller) or that
    controller is named, otherwise the paper's open loop."""
    if args.scenario is not None:
        return args.scenario
    speed = args.speed is not None and args.speed.strip() != ""
    if args.controller == SPEED_SCENARIO or (speed and args.controller is None):
        return SPEED_SCENARIO
    return "open-loop"


def config_from_args(args: str) -> cfg.RunConfig:
    """The config a run-like command's options ARGS (one shell-quoted string, e.g.
    "--scenario speed-control --speed 1.6") describe, for scripts that take them."""
    parser = Parser()
    add_run_options(parser)
    return build_config(parser.parse_args(shlex.split(args)))


def video_options(args: argparse.Namespace) -> VideoOptions:
    width, x, height = args.size.lower().partition("x")
    try:
        w, h = int(width), int(height)
    except ValueError:
        raise RenderError(f"--size {args.size!r} is not WIDTHxHEIGHT in pixels") from None
    if not x:
        raise RenderError(f"--size {args.size!r} is not WIDTHxHEIGHT in pixels")
    opt = VideoOptions(width=w, height=h, fps=args.fps, slowdown=args.slowdown,
                       quality=args.quality, overlay=not args.no_overlay,
                       level=not args.tilted_horizon)
    opt.check()
    return opt
