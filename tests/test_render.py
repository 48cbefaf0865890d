"""Rendering: videos decode with the right frames, filmstrips and figures are real
images, the GL backend falls back and fails with a clear message."""

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from mjbound.config import RunConfig, replace
from mjbound.viz import gl
from mjbound.viz.render_options import RenderError, VideoOptions


@pytest.fixture(scope="module")
def short_run():
    from mjbound.sim.run import run

    config = replace(RunConfig(), {"scenario.duration": 1.5})
    return config, run(config)


def read_video(path):
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    frames = [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in reader]
    return meta, frames


def test_video_decodes_with_expected_frames_size_and_content(gl_backend, short_run, tmp_path):
    from mjbound.robot.model import build_model
    from mjbound.viz.render import frame_times, write_video

    config, result = short_run
    opt = VideoOptions(width=160, height=120, fps=10, quality="fast")
    info = write_video(build_model(config), result.log, tmp_path / "clip.mp4", options=opt)
    meta, frames = read_video(tmp_path / "clip.mp4")
    expected = len(frame_times(result.log, opt))
    assert info["frames"] == expected == len(frames) == 16  # 0 to 1.5 s at 10 fps
    assert meta["size"] == (160, 120)
    assert all(f.std() > 10 for f in frames)  # not blank
    # The robot moves: consecutive frames differ.
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 1
    assert not list(tmp_path.glob(".*partial*"))


def test_overlay_draws_on_the_frame(gl_backend, short_run):
    from mjbound.robot.model import build_model
    from mjbound.viz.render import Replayer

    config, result = short_run
    frames = {}
    for overlay in (True, False):
        opt = VideoOptions(width=160, height=120, quality="fast", overlay=overlay)
        with Replayer(build_model(config), result.log, options=opt) as rep:
            frames[overlay] = rep.frame(1.0).astype(int)
    corner = (slice(0, 30), slice(0, 60))
    assert np.abs(frames[True][corner] - frames[False][corner]).mean() > 5
    assert np.array_equal(frames[True][60:80, 20:40], frames[False][60:80, 20:40])


def test_slow_motion_renders_proportionally_more_frames(short_run):
    from mjbound.viz.render import frame_times

    _, result = short_run
    normal = frame_times(result.log, VideoOptions(fps=30))
    slow = frame_times(result.log, VideoOptions(fps=30, slowdown=4))
    assert len(slow) - 1 == 4 * (len(normal) - 1)
    assert slow[1] - slow[0] == pytest.approx(1 / 120)


@pytest.mark.parametrize("kwargs, message", [
    ({"slowdown": 0}, "slowdown 0 is out of range"),
    ({"width": 5}, "video size 5x480 is out of range"),
    ({"quality": "ultra"}, "quality 'ultra' is not valid"),
])
def test_bad_video_options_are_refused(kwargs, message):
    with pytest.raises(RenderError, match=message):
        VideoOptions(**kwargs).check()


def _first_row(frame: np.ndarray, column: int, below: int) -> int:
    """The first row from the top where blue minus red falls below `below` (the sky is
    bluish, the ground grey, the ramp's face brownish)."""
    d = frame[:, column, 2].astype(int) - frame[:, column, 0].astype(int)
    return int(np.argmax(d < below))


def test_an_incline_shows_its_slope_against_a_level_horizon(gl_backend):
    from mjbound.robot.model import build_model
    from mjbound.sim.run import run
    from mjbound.viz.render import Replayer

    result = run(replace(RunConfig(), {"scenario.incline": 0.1, "scenario.duration": 1.0}),
                 energetics=False)
    model = build_model(result.config)
    frames = {}
    for level in (True, False):
        with Replayer(model, result.log, options=VideoOptions(
                width=320, height=240, overlay=False, level=level)) as rep:
            frames[level] = rep.frame(0.8)
    left, right = 3, 316
    level = frames[True]
    # the horizon is level; the ramp's edge climbs to the right, about tan(0.1) per pixel
    assert abs(_first_row(level, left, 30) - _first_row(level, right, 30)) <= 1
    rise = _first_row(level, left, 0) - _first_row(level, right, 0)
    assert 0.06 * 313 < rise < 0.14 * 313, rise
    # the old view: the endless tilted ground, its horizon tilted
    tilted = frames[False]
    assert _first_row(tilted, left, 30) - _first_row(tilted, right, 30) > 0.06 * 313


def test_filmstrip_is_one_png_of_nonblank_tiles(gl_backend, short_run, tmp_path):
    from mjbound.robot.model import build_model
    from mjbound.viz.render import filmstrip

    config, result = short_run
    row = result.strides[1]
    info = filmstrip(build_model(config), result.log, tmp_path / "strip.png",
                     t_start=row["t_start"], t_end=row["t_end"], count=5, width=120,
                     height=100, quality="fast")
    img = np.asarray(Image.open(tmp_path / "strip.png").convert("RGB"))
    assert img.shape == (100, 5 * 120 + 4 * 4, 3) == (info["height"], info["width"], 3)
    tiles = [img[:, k * 124:k * 124 + 120] for k in range(5)]
    assert all(t.std() > 10 for t in tiles)
    assert info["times"][0] == pytest.approx(row["t_start"])


def test_every_figure_is_written_and_not_blank(tmp_path):
    from mjbound.sim.run import run
    from mjbound.viz import figures

    result = run(replace(RunConfig(), {"scenario.duration": 3.0,
                                       "scenario.controller": "bound",
                                       "scenario.speed_command": "1.4",
                                       "scenario.initial_speed": 1.4}))
    paths = figures.plot_all(result.log, tmp_path)
    assert set(paths) == set(figures.FIGURES)
    for path in paths.values():
        img = np.asarray(Image.open(path).convert("L"), dtype=float)
        assert img.shape[0] > 200 and img.shape[1] > 400
        assert img.std() > 5, path  # has content, not a blank canvas


def test_phase_portrait_refuses_a_cycle_not_in_the_log(short_run, tmp_path):
    from mjbound.viz import figures

    _, result = short_run
    with pytest.raises(ValueError, match="cycle 99 is not in the log"):
        figures.phase_portraits(result.log, tmp_path / "p.png", cycles=(0, 99))


def test_backend_falls_back_from_egl_to_osmesa():
    tried = []

    def probe(backend):
        tried.append(backend)
        return backend == "osmesa", "no EGL display" if backend == "egl" else ""

    assert gl.choose(env={}, probe_fn=probe) == "osmesa"
    assert tried == ["egl", "osmesa"]


def test_no_backend_names_what_to_install():
    with pytest.raises(gl.GLError) as err:
        gl.choose(env={}, probe_fn=lambda b: (False, f"{b} missing"))
    msg = str(err.value)
    assert "egl: egl missing" in msg and "osmesa: osmesa missing" in msg
    assert "libegl1" in msg and "libosmesa6" in msg


def test_users_backend_is_honoured_not_replaced():
    tried = []

    def probe(backend):
        tried.append(backend)
        return False, "cannot open"

    with pytest.raises(gl.GLError, match="MUJOCO_GL=osmesa cannot render here.*libosmesa6"):
        gl.choose(env={"MUJOCO_GL": "osmesa"}, probe_fn=probe)
    assert tried == ["osmesa"]  # EGL was not tried behind the user's back
    assert gl.choose(env={"MUJOCO_GL": "EGL"}, probe_fn=lambda b: (b == "egl", "")) == "egl"


def test_real_probe_rejects_an_unknown_backend():
    ok, why = gl.probe("bogus")
    assert not ok and "bogus" in why


def test_cli_without_a_working_backend_exits_3_with_one_line(tmp_path):
    video = tmp_path / "clip.mp4"
    proc = subprocess.run([sys.executable, "-m", "mjbound", "run", "--duration", "0.5",
                           "--video", str(video)], capture_output=True, text=True,
                          env={**os.environ, "MUJOCO_GL": "bogus"})
    assert proc.returncode == 3
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "MUJOCO_GL=bogus cannot render here" in lines[0]
    assert not video.exists()


def test_render_command_rerenders_a_saved_run(gl_backend, tmp_path):
    from mjbound.cli import main

    run_dir = tmp_path / "run"
    assert main(["run", "--duration", "1", "--out", str(run_dir), "--quiet"]) == 0
    assert main(["render", str(run_dir), "--video", str(tmp_path / "v.mp4"), "--size",
                 "96x64", "--fps", "8", "--quality", "fast", "--filmstrip",
                 str(tmp_path / "s.png"), "--cycle", "0", "--quiet"]) == 0
    _, frames = read_video(tmp_path / "v.mp4")
    assert len(frames) == 9 and frames[0].shape == (64, 96, 3)
    assert Image.open(tmp_path / "s.png").size[1] == 320


def test_reproduce_writes_every_file_it_promises(gl_backend, tmp_path, capsys):
    from mjbound.cli import main
    from mjbound.experiments.reproduce import EXPERIMENTS, REGULAR_PERIOD_CV

    out = tmp_path / "renders"
    assert main(["reproduce", "--out", str(out), "--fast", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert json.loads((out / "reproduce.json").read_text()) == summary
    report = (out / "report.md").read_text()
    assert set(summary["experiments"]) == {e.name for e in EXPERIMENTS}
    for name, entry in summary["experiments"].items():
        assert (out / entry["run"] / "log.npz").is_file()
        for fname in entry["files"].values():
            assert (out / fname).stat().st_size > 1000, fname
            assert fname in report
    for name in ("flat_open_loop.mp4", "incline_open_loop.mp4",
                 "flat_open_loop_filmstrip.png", "incline_open_loop_filmstrip.png"):
        assert (out / name).is_file()
    assert "| Open loop, flat ground, 2 s | status |" in report
    assert (out / "survival_map.png").is_file() and summary["survival_map"]["points"] == 9
    assert (out / "survival_map" / "results.csv").is_file()
    sm = summary["survival_map"]
    assert (out / sm["regularity_figure"]).stat().st_size > 1000
    assert f"![regularity map]({sm['regularity_figure']})" in report
    # the regular runs are counted from the sweep's own results, and the report says so
    with open(out / "survival_map" / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == sm["points"] and sum(r["status"] == "ok" for r in rows) == sm["ok"]
    cvs = [float(r["stride_period_cv"]) for r in rows
           if r["status"] == "ok" and r["stride_period_cv"] not in ("", "None")]
    assert sm["regular"] == sum(cv < REGULAR_PERIOD_CV for cv in cvs)
    assert f"{sm['regular']} of them below {REGULAR_PERIOD_CV:g}" in report
    # no temporary folder left; the marker says mjbound wrote the folder (and may replace it)
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [".mjbound-run"]
    assert json.loads((out / ".mjbound-run").read_text())["command"] == "reproduce"
    # the speed-control rows state the command, the measured mean and each segment's share
    assert "| | speed command (m/s) | 2.5 from 0 s, 1.6 from 6.2 s | 2.5 from 0 s, 1.6 from " \
           "6.2 s; measured mean" in report
    assert "| | on command, 2.5 m/s from 0 s |" in report
    assert "Cost of transport: the actuators' positive work" in report
    assert "held" not in report
    # every picture carries mjbound's stamp, so the next reproduction may replace the folder
    from mjbound.config import paths, stamp

    pictures = [p for p in out.rglob("*") if p.suffix in (".png", ".mp4")]
    assert pictures and all(stamp.stamped(p) for p in pictures)
    assert paths.check_output_folder(out, paths.REPRODUCE_OUTPUTS) is True


def test_sweep_plots_name_their_axes_in_words_with_units():
    from mjbound.scale.sweep import FIGURE_LABELS, FIGURES, axis_label

    assert axis_label("t_end_s") == "time survived (s)"
    assert axis_label("stride_period_cv") == "stride period CV"
    assert axis_label("gait.back_touchdown_angle") == "back touchdown angle (rad)"
    assert set(FIGURES) - {"status", "reason"} <= set(FIGURE_LABELS)


def test_plot_command_takes_the_phase_portrait_cycles(tmp_path, capsys):
    from mjbound.cli import main

    run_dir = tmp_path / "run"
    assert main(["run", "--duration", "2", "--out", str(run_dir), "--quiet",
                 "--no-energetics"]) == 0
    assert main(["plot", str(run_dir), "--cycles", "1,2", "--out", str(tmp_path / "f"),
                 "--json"]) == 0
    written = json.loads(capsys.readouterr().out)
    assert set(written) == {"angles", "positions", "speed", "phase_portraits"}
    assert (tmp_path / "f" / "phase_portraits.png").stat().st_size > 1000
    assert main(["plot", str(run_dir), "--cycles", "1,99"]) == 2
