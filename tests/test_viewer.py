"""The live viewer: runs under a virtual screen, refuses to start without one."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from mjbound.viz.viewer import _Keys


def test_view_runs_for_three_seconds_under_xvfb():
    if shutil.which("xvfb-run") is None:
        if os.environ.get("MJBOUND_REQUIRE_XVFB") == "1":
            pytest.fail("xvfb-run is not installed (CI installs the xvfb package)")
        pytest.skip("xvfb-run is not installed")
    proc = subprocess.run(["xvfb-run", "-a", sys.executable, "-m", "mjbound", "view",
                           "--seconds", "3", "--json", "--speed", "1.4"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    assert summary["status"] == "ok", summary
    assert summary["ticks"] > 20, summary  # the controller ran in the loop
    assert 2.5 < summary["wall_time_s"] < 20, summary
    # the real-time factor is what the summary's own times say, and pacing to the wall
    # clock never runs ahead of real time
    assert summary["real_time_factor"] == pytest.approx(
        summary["sim_time_s"] / summary["wall_time_s"])
    assert 0 < summary["real_time_factor"] <= 1.05


def test_view_without_a_display_says_how_to_get_one():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, "-m", "mjbound", "view", "--seconds", "1"],
                          capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 3
    assert "xvfb-run -a mjbound view" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_keys_pause_reset_and_change_the_speed_command():
    keys = _Keys()
    keys(32)
    assert keys.paused
    keys(32)
    assert not keys.paused
    keys(259)
    assert keys.reset
    keys(61)
    keys(61)
    keys(45)
    assert keys.speed_delta == pytest.approx(0.1)


def test_constant_command_replaces_a_schedule():
    from mjbound.config import RunConfig, replace
    from mjbound.config.commands import batch_command
    from mjbound.robot.model import Layout, build_model, servo_gains
    from mjbound.sim.setup import make_controller

    config = replace(RunConfig(), {"scenario.controller": "bound",
                                   "scenario.speed_command": "2.5@0,1.6@6.2"})
    model = build_model(config)
    ctrl = make_controller([config], Layout.of(model), servo_gains(model)[0][None])
    assert ctrl.uses_speed_command
    assert ctrl.speed_command(np.array([7.0]))[0] == 1.6  # the schedule's second segment
    ctrl.set_speed_command(1.2)
    for t in (0.0, 7.0, 100.0):
        assert ctrl.speed_command(np.array([t]))[0] == 1.2
        assert batch_command(ctrl.command_times, ctrl.command_speeds, np.array([t]))[0] == 1.2
    open_loop = make_controller([RunConfig()], Layout.of(model), servo_gains(model)[0][None])
    assert not open_loop.uses_speed_command
    assert np.isnan(open_loop.speed_command(np.array([0.0]))[0])
    with pytest.raises(TypeError, match="open-loop controller follows no speed command"):
        open_loop.set_speed_command(1.2)


def test_macos_without_mjpython_is_told_to_use_it(monkeypatch):
    import mujoco.viewer

    from mjbound.viz import viewer

    monkeypatch.setattr(viewer.sys, "platform", "darwin")
    monkeypatch.setattr(mujoco.viewer, "_MJPYTHON", None, raising=False)
    with pytest.raises(viewer.ViewerError, match="mjpython -m mjbound view"):
        viewer.check_platform()
