"""Bad input and faults, as a new user meets them: every command refuses what cannot
mean anything with its exit status (2 bad input, 3 the machine lacks something), one
line on stderr and no traceback, before any simulation (each case has a long duration,
so a case that started working would time out), and touches no file outside its
intended output. Also: a user's folder is never replaced, a torn sweep resumes
exactly, an interrupt ends in one line, and a killed run's leftovers are cleaned."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mjbound.cli import main

LONG = ["--duration", "3600"]
GRID = ["--grid", "robot.spring_k=3000:4000:2"]
CASE_TIMEOUT = 20  # s: a case that did not return at once has started simulating


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory) -> Path:
    """A short run folder, written once, copied into each case's folder."""
    out = tmp_path_factory.mktemp("source") / "runA"
    assert main(["run", "--duration", "0.3", "--out", str(out), "--quiet",
                 "--no-energetics"]) == 0
    return out


@pytest.fixture
def place(tmp_path, run_folder, monkeypatch) -> Path:
    """A working folder: a user's folder with a file in it, a file, a run folder, a
    folder that is not UTF-8 JSON, a corrupt sweep folder, a user's JSON file."""
    (tmp_path / "user").mkdir()
    (tmp_path / "user" / "keep.txt").write_text("the user's data\n")
    (tmp_path / "afile").write_text("a file\n")
    (tmp_path / "adir").mkdir()
    (tmp_path / "clip.mp4").mkdir()
    (tmp_path / "latin1.json").write_bytes(b'{"robot": {"body_mass": "\xe9"}}')
    (tmp_path / "broken.json").write_text('{"robot": {')
    (tmp_path / "mine.json").write_text('{"my": "settings"}\n')
    shutil.copytree(run_folder, tmp_path / "runA")
    # pictures of the user's: a video, a PNG, a folder of PNGs, a run folder given one
    (tmp_path / "holiday.mp4").write_bytes(b"the user's video")
    (tmp_path / "mine.png").write_bytes(b"the user's picture")
    (tmp_path / "mypngs").mkdir()
    (tmp_path / "mypngs" / "speed.png").write_bytes(b"the user's plot")
    shutil.copytree(run_folder, tmp_path / "runB")
    (tmp_path / "runB" / "speed.png").write_bytes(b"the user's plot")
    sweep = tmp_path / "oldsweep"
    sweep.mkdir()
    (sweep / "sweep.json").write_text('{"base": {"robot": ')  # torn by a crash
    (sweep / ".mjbound-run").write_text('{"written_by": "mjbound", "command": "sweep"}\n')
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _tree(root: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(root.rglob("*"))}


def _no_distributed(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed


def _refusing_scheduler(monkeypatch):
    distributed = pytest.importorskip("distributed")

    def refuse(address, timeout=None):
        raise OSError(f"Timed out trying to connect to {address} after {timeout} s")

    monkeypatch.setattr(distributed, "Client", refuse)


def _no_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)


CASES = [
    # run: output paths, checked before the simulation
    ("run-out-user-folder", ["run", *LONG, "--out", "user"], 2, "not an mjbound run folder"),
    ("run-out-dot", ["run", *LONG, "--out", "."], 2, "is the current folder"),
    ("run-out-parent", ["run", *LONG, "--out", ".."], 2, "is the current folder or holds it"),
    ("run-out-file", ["run", *LONG, "--out", "afile"], 2, "exists and is not a folder"),
    ("run-out-proc", ["run", *LONG, "--out", "/proc/x"], 2, "cannot write in '/proc'"),
    ("run-out-empty", ["run", *LONG, "--out", ""], 2, "--out is empty"),
    ("run-video-proc", ["run", *LONG, "--video", "/proc/x/v.mp4"], 2, "cannot write"),
    ("run-video-folder", ["run", *LONG, "--video", "clip.mp4"], 2, "is a folder, not a file"),
    ("run-video-extension", ["run", *LONG, "--video", "v.avi"], 2, "must end in .mp4 or .gif"),
    ("run-figures-file", ["run", *LONG, "--figures", "afile"], 2, "exists and is not a folder"),
    ("run-figures-user", ["run", *LONG, "--figures", "user"], 2, "not an mjbound folder"),
    ("run-video-users-file", ["run", *LONG, "--video", "holiday.mp4"], 2,
     "'holiday.mp4' exists and was not written by mjbound"),
    ("run-filmstrip-users-file", ["run", *LONG, "--filmstrip", "mine.png"], 2,
     "'mine.png' exists and was not written by mjbound"),
    ("run-figures-users-pngs", ["run", *LONG, "--figures", "mypngs"], 2,
     "not an mjbound folder (it holds speed.png)"),
    ("run-figures-users-png-in-run", ["run", *LONG, "--figures", "runB"], 2,
     "holds pictures mjbound did not write (speed.png)"),
    ("run-filmstrip-proc", ["run", *LONG, "--filmstrip", "/proc/x/s.png"], 2, "cannot write"),
    ("run-filmstrip-extension", ["run", *LONG, "--filmstrip", "s.jpg"], 2, "must end in .png"),
    ("run-cycle-negative", ["run", *LONG, "--filmstrip", "s.png", "--cycle", "-1"], 2,
     "--cycle -1 must be >= 0"),
    # run: input files
    ("run-config-folder", ["run", *LONG, "--config", "adir"], 2, "is a folder, not a JSON file"),
    ("run-config-latin1", ["run", *LONG, "--config", "latin1.json"], 2, "not a UTF-8 text file"),
    ("run-config-broken", ["run", *LONG, "--config", "broken.json"], 2, "is not valid JSON"),
    ("run-config-missing", ["run", *LONG, "--config", "nope.json"], 2, "no such file"),
    # run: values
    ("run-range", ["run", *LONG, "--set", "robot.spring_k=-1"], 2, "is out of range"),
    ("run-nan", ["run", *LONG, "--set", "robot.spring_k=nan"], 2, "is not finite"),
    ("run-unknown-field", ["run", *LONG, "--set", "robot.bogus=1"], 2, "unknown config field"),
    ("run-inertia-triangle", ["run", *LONG, "--set", "robot.body_inertia=1e-9"], 2,
     "triangle inequality"),
    ("run-mass-tiny", ["run", *LONG, "--set", "robot.shank_mass=1e-16"], 2, "singular"),
    ("run-schedule", ["run", *LONG, "--controller", "tracking", "--speed", "2.5@1"], 2,
     "the first command must start at 0 s"),
    ("run-schedule-order", ["run", *LONG, "--controller", "tracking", "--speed",
                            "2.5@0,1.6@0"], 2, "times must increase"),
    ("run-duration-text", ["run", "--duration", "abc"], 2, "invalid float value"),
    # run: commands that cannot mean anything
    ("run-tracking-no-command", ["run", *LONG, "--controller", "tracking"], 2,
     "scenario.speed_command is empty"),
    ("run-tracking-empty-command", ["run", *LONG, "--controller", "tracking", "--speed", ""],
     2, "scenario.speed_command is empty"),
    ("run-paper-pd-no-command", ["run", *LONG, "--controller", "paper-pd"], 2,
     "scenario.speed_command is empty"),
    ("run-open-loop-command", ["run", *LONG, "--scenario", "open-loop", "--speed", "2.0"], 2,
     "would be ignored"),
    ("run-bound-empty-command", ["run", *LONG, "--controller", "bound", "--speed", ""], 2,
     "scenario.speed_command is empty"),
    ("run-speed-control-open-loop", ["run", *LONG, "--scenario", "speed-control",
                                     "--controller", "open-loop"], 2, "would be ignored"),
    # render and plot of a saved run
    ("render-nothing", ["render", "runA"], 2, "nothing to render"),
    ("render-not-a-run", ["render", "user", "--figures", "figs"], 2, "is not a run folder"),
    ("render-cycle-beyond", ["render", "runA", "--filmstrip", "s.png", "--cycle", "999"], 2,
     "--cycle 999: the run has"),
    ("render-figures-user", ["render", "runA", "--figures", "user"], 2, "not an mjbound folder"),
    ("render-figures-file", ["render", "runA", "--figures", "afile"], 2,
     "exists and is not a folder"),
    ("render-figures-dot", ["render", "runA", "--figures", "."], 2, "is the current folder"),
    ("render-video-extension", ["render", "runA", "--video", "v.mkv"], 2, "must end in"),
    ("render-video-proc", ["render", "runA", "--video", "/proc/x/v.mp4"], 2, "cannot write"),
    ("render-video-users-file", ["render", "runA", "--video", "holiday.mp4"], 2,
     "exists and was not written by mjbound"),
    ("render-filmstrip-users-file", ["render", "runA", "--filmstrip", "mine.png"], 2,
     "exists and was not written by mjbound"),
    ("render-figures-users-pngs", ["render", "runA", "--figures", "mypngs"], 2,
     "not an mjbound folder"),
    ("plot-beside-users-png", ["plot", "runB"], 2,
     "holds pictures mjbound did not write (speed.png)"),
    ("plot-out-users-pngs", ["plot", "runA", "--out", "mypngs"], 2, "not an mjbound folder"),
    ("plot-out-user", ["plot", "runA", "--out", "user"], 2, "not an mjbound folder"),
    ("plot-out-dot", ["plot", "runA", "--out", "."], 2, "is the current folder"),
    ("plot-out-file", ["plot", "runA", "--out", "afile"], 2, "exists and is not a folder"),
    ("plot-cycles-beyond", ["plot", "runA", "--cycles", "500,501"], 2, "the run has"),
    ("plot-not-a-run", ["plot", "user"], 2, "is not a run folder"),
    # sweep
    ("sweep-out-user", ["sweep", *LONG, *GRID, "--out", "user"], 2, "not an mjbound sweep"),
    ("sweep-out-dot", ["sweep", *LONG, *GRID, "--out", "."], 2, "is the current folder"),
    ("sweep-out-file", ["sweep", *LONG, *GRID, "--out", "afile"], 2, "is not a folder"),
    ("sweep-out-run-folder", ["sweep", *LONG, *GRID, "--out", "runA"], 2,
     "not an mjbound sweep"),
    ("sweep-json-corrupt", ["sweep", *LONG, *GRID, "--out", "oldsweep"], 2,
     "sweep.json is not valid JSON"),
    ("sweep-grid-rounds", ["sweep", *LONG, "--grid", "robot.legs_per_lumped_leg=1:2:3",
                           "--out", "s"], 2, "takes whole numbers"),
    ("sweep-samples-int", ["sweep", *LONG, "--grid", "robot.legs_per_lumped_leg=1:2",
                           "--samples", "3", "--out", "s"], 2, "whole-number field"),
    ("sweep-grid-malformed", ["sweep", *LONG, "--grid", "robot.spring_k=1:2", "--out", "s"], 2,
     "N must be a whole number"),
    ("sweep-plot-unknown", ["sweep", *LONG, *GRID, "--out", "s", "--plot", "bogus"], 2,
     "is not a numeric summary figure"),
    ("sweep-no-command", ["sweep", *LONG, *GRID, "--out", "s", "--controller", "tracking"], 2,
     "scenario.speed_command is empty"),
    ("sweep-no-dask", ["sweep", *LONG, *GRID, "--out", "s", "--scheduler",
                       "tcp://127.0.0.1:1"], 3, 'pip install "mjbound[distributed]"'),
    ("sweep-scheduler-unreachable", ["sweep", *LONG, *GRID, "--out", "s", "--scheduler",
                                     "tcp://127.0.0.1:1"], 2, "cannot connect"),
    # reproduce, calibrate, search-gait
    ("reproduce-out-user", ["reproduce", "--fast", "--out", "user"], 2,
     "not an mjbound reproduce folder"),
    ("reproduce-out-dot", ["reproduce", "--fast", "--out", "."], 2, "is the current folder"),
    ("reproduce-out-file", ["reproduce", "--fast", "--out", "afile"], 2,
     "exists and is not a folder"),
    ("calibrate-write-user-json", ["calibrate", *LONG, "--write", "mine.json"], 2,
     "is not an mjbound config or calibration file"),
    ("calibrate-write-folder", ["calibrate", *LONG, "--write", "user"], 2, "must end in .json"),
    ("calibrate-write-proc", ["calibrate", *LONG, "--write", "/proc/x/c.json"], 2,
     "cannot write"),
    ("search-write-user-json", ["search-gait", *LONG, "--write", "mine.json"], 2,
     "is not an mjbound config or calibration file"),
    # analysis, viewer, the rest
    ("periodic-no-command", ["analyze", "periodic", *LONG, "--controller", "tracking"], 2,
     "scenario.speed_command is empty"),
    ("periodic-inertia", ["analyze", "periodic", *LONG, "--set", "robot.body_inertia=1e-9"],
     2, "triangle inequality"),
    ("stride-map-runs", ["analyze", "stride-map", *LONG, "--runs", "1"], 2, "at least 2"),
    ("view-no-display", ["view", *LONG], 3, "no display"),
    ("view-seconds", ["view", *LONG, "--seconds", "-1"], 2, "must be positive"),
    ("validate-flag", ["validate", "--bogus"], 2, "unrecognized arguments"),
    ("fields-flag", ["fields", "--bogus"], 2, "unrecognized arguments"),
    ("no-command", [], 2, "required"),
]

SETUP = {"sweep-no-dask": _no_distributed, "sweep-scheduler-unreachable": _refusing_scheduler,
         "view-no-display": _no_display}


def _alarm(signum, frame):
    raise TimeoutError(f"the case did not return within {CASE_TIMEOUT} s: it started working")


@pytest.mark.parametrize("argv, code, message", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input_is_refused_in_one_line_before_any_work(request, place, monkeypatch,
                                                           capsys, argv, code, message):
    setup = SETUP.get(request.node.callspec.id)
    if setup is not None:
        setup(monkeypatch)
    before = _tree(place)
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_TIMEOUT)
    try:
        status = main(list(argv))
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert status == code, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("mjbound: error: ")
    if message is not None:
        assert message in lines[0], lines[0]
    assert _tree(place) == before  # nothing created, changed or removed
    assert (place / "user" / "keep.txt").read_text() == "the user's data\n"


def test_a_display_less_render_with_glx_exits_3_in_one_line(tmp_path, run_folder):
    """MUJOCO_GL=glx without a display: the GL probe fails (exit 3), not MuJoCo later."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = "glx"
    proc = subprocess.run([sys.executable, "-m", "mjbound", "run", *LONG, "--video", "v.mp4"],
                          cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=CASE_TIMEOUT * 3)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 3, proc.stderr
    assert len(lines) == 1 and "MUJOCO_GL=glx cannot render here" in lines[0], proc.stderr
    assert list(tmp_path.iterdir()) == []


# -- a user's folder survives every command that writes a folder ------------------------

SENTINEL = [
    ("run", ["run", "--duration", "0.2", "--out", "{target}"]),
    ("reproduce", ["reproduce", "--fast", "--out", "{target}"]),
    ("sweep", ["sweep", "--duration", "0.2", *GRID, "--out", "{target}"]),
    ("render", ["render", "{run}", "--figures", "{target}"]),
    ("plot", ["plot", "{run}", "--out", "{target}"]),
    ("calibrate", ["calibrate", "--duration", "0.2", "--write", "{target}/keep.json"]),
]


@pytest.mark.parametrize("argv", [s[1] for s in SENTINEL], ids=[s[0] for s in SENTINEL])
def test_a_users_folder_is_refused_and_its_file_kept(tmp_path, run_folder, monkeypatch,
                                                     capsys, argv):
    target = tmp_path / "mine"
    target.mkdir()
    keep = target / "keep.json"
    keep.write_text('{"notes": "mine"}\n')
    monkeypatch.chdir(tmp_path)
    fill = {"target": str(target), "run": str(run_folder)}
    assert main([a.format(**fill) for a in argv]) == 2
    assert keep.read_text() == '{"notes": "mine"}\n'
    assert sorted(p.name for p in target.iterdir()) == ["keep.json"]
    dot = [a.format(target=".", run=str(run_folder)) for a in argv]
    if "{target}/keep.json" not in argv:
        assert main(dot) == 2
        assert "is the current folder" in capsys.readouterr().err
        assert keep.read_text() == '{"notes": "mine"}\n'


def test_pictures_replace_only_what_mjbound_wrote(tmp_path, gl_backend, monkeypatch,
                                                  capsys):
    """--video, --filmstrip and --figures replace mjbound's own files (a second run
    writes over the first's) and refuse a user's (a sentinel file left as it was)."""
    monkeypatch.chdir(tmp_path)
    args = ["run", "--duration", "1", "--no-energetics", "--quiet", "--size", "64x48",
            "--fps", "10", "--cycle", "0"]
    outputs = ["--video", "v.mp4", "--filmstrip", "s.png", "--figures", "figs"]
    assert main([*args, *outputs]) == 0
    first = {p: (tmp_path / p).stat().st_mtime_ns for p in ("v.mp4", "s.png", "figs/speed.png")}
    assert main([*args, *outputs]) == 0  # its own files: replaced
    assert all((tmp_path / p).stat().st_mtime_ns != t for p, t in first.items())
    capsys.readouterr()
    sentinel = b"not mjbound's"
    for flag, name in (("--video", "v.mp4"), ("--filmstrip", "s.png"),
                       ("--figures", "figs/speed.png")):
        (tmp_path / name).write_bytes(sentinel)  # the user's file now, under that name
        before = _tree(tmp_path)
        value = "figs" if flag == "--figures" else name
        assert main([*args, flag, value]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and "mjbound" in lines[0] and name.split("/")[-1] in lines[0]
        assert _tree(tmp_path) == before and (tmp_path / name).read_bytes() == sentinel


def test_run_replaces_only_its_own_folder_and_says_so(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    args = ["run", "--duration", "0.2", "--no-energetics", "--out", "r"]
    assert main(args) == 0
    assert "replacing" not in capsys.readouterr().out
    marker = json.loads((tmp_path / "r" / ".mjbound-run").read_text())
    assert marker["command"] == "run"
    assert main(args) == 0
    assert "(replacing the earlier run there)" in capsys.readouterr().out
    # a run folder written before the marker existed is recognised by its files
    (tmp_path / "r" / ".mjbound-run").unlink()
    assert main(args) == 0
    # a run folder the user added a file to is theirs now
    (tmp_path / "r" / "notes.txt").write_text("mine")
    assert main(args) == 2
    assert (tmp_path / "r" / "notes.txt").read_text() == "mine"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_folders_get_the_users_umask(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    old = os.umask(0o027)
    try:
        assert main(["run", "--duration", "0.2", "--no-energetics", "--quiet", "--out",
                     "r"]) == 0
    finally:
        os.umask(old)
    assert (tmp_path / "r").stat().st_mode & 0o777 == 0o750


def test_a_killed_runs_leftovers_are_removed_by_the_next_run(tmp_path, run_folder, gl_backend,
                                                             monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    leftover = tmp_path / ".r.abcd_123"  # the temporary folder a killed write left
    shutil.copytree(run_folder, leftover)
    old = tmp_path / ".r.old.x1y2z3w4"
    shutil.copytree(run_folder, old)
    partial = tmp_path / ".v.partial.mp4"
    partial.write_bytes(b"half a video")
    user = tmp_path / ".r.notmine"  # not a name mjbound makes: kept
    user.mkdir()
    assert main(["run", "--duration", "0.2", "--no-energetics", "--quiet", "--out", "r"]) == 0
    assert not leftover.exists() and not old.exists() and user.is_dir()
    from mjbound.config import RunConfig
    from mjbound.robot.model import build_model
    from mjbound.sim.output import read_log
    from mjbound.viz.render import VideoOptions, write_video

    write_video(build_model(RunConfig()), read_log("r"), tmp_path / "v.mp4",
                options=VideoOptions(width=64, height=48, fps=5, quality="fast"))
    assert not partial.exists() and (tmp_path / "v.mp4").is_file()


def test_mujoco_writes_no_log_file_into_the_current_folder(tmp_path, monkeypatch):
    import mujoco
    import numpy as np

    import mjbound.robot  # noqa: F401 (switches MuJoCo's log off)

    monkeypatch.chdir(tmp_path)
    model = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><freejoint/><geom size='.1'/></body></worldbody></mujoco>")
    data = mujoco.MjData(model)
    data.qpos[0] = np.nan
    mujoco.mj_step(model, data)  # MuJoCo warns: an unstable state
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQPOS].number == 1
    assert list(tmp_path.iterdir()) == []


# -- a torn results.csv resumes to exactly the uninterrupted sweep's rows -----------------

def _rows(folder: Path) -> dict[str, dict]:
    with open(folder / "results.csv", newline="") as fh:
        return {r["index"]: r for r in csv.DictReader(fh)}


def test_a_torn_sweep_resumes_to_exactly_the_uninterrupted_rows(tmp_path, capsys):
    argv = ["sweep", "--duration", "0.3", "--grid", "robot.spring_k=3000:4200:4", "--chunk",
            "2", "--json", "--out"]
    assert main([*argv, str(tmp_path / "whole")]) == 0
    whole = _rows(tmp_path / "whole")
    assert len(whole) == 4
    torn = tmp_path / "torn"
    shutil.copytree(tmp_path / "whole", torn)
    lines = (torn / "results.csv").read_text().splitlines(keepends=True)
    # row 1 cut short and row 2 appended onto it (a crash mid-write, then a resume
    # that appended), row 3 cut in the middle of a number at the end of the file
    garbled = lines[2][: len(lines[2]) // 2] + lines[3]
    (torn / "results.csv").write_text(lines[0] + lines[1] + garbled + lines[4][:-8])
    capsys.readouterr()
    assert main([*argv, str(torn)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["reused"] == 1 and summary["computed"] == 3
    assert _rows(torn) == whole
    assert not (torn / "results.csv.partial").exists()


def test_a_sweep_that_cannot_start_leaves_no_folder(tmp_path, monkeypatch, capsys):
    _refusing_scheduler(monkeypatch)
    assert main(["sweep", *GRID, "--duration", "0.2", "--out", str(tmp_path / "s"),
                 "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert not (tmp_path / "s").exists()


# -- interrupts ---------------------------------------------------------------------------

def _default_sigint() -> None:
    """In the child: Ctrl-C acts as at a terminal even if this test run was started in
    the background, where a shell hands its jobs SIGINT ignored (and Python then keeps
    it ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _interrupt(argv: list[str], cwd: Path, ready) -> subprocess.CompletedProcess:
    """Start mjbound, wait until ready(), then Ctrl-C its whole process group (ffmpeg
    and workers too, as a terminal does)."""
    proc = subprocess.Popen([sys.executable, "-m", "mjbound", *argv], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=_default_sigint)
    deadline = time.monotonic() + 60
    while not ready() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


#: A run that never ends by itself: the passive robot settles on the ground and, with
#: no fall rule, keeps being simulated, so the interrupt lands in the simulation,
#: however fast the machine.
ENDLESS = [*LONG, "--controller", "passive", "--set", "scenario.max_pitch=3.2",
           "--set", "scenario.min_height=0"]


def test_an_interrupted_run_exits_130_in_one_line(tmp_path):
    start = time.monotonic()  # past the imports: the simulation is running
    proc = _interrupt(["run", *ENDLESS, "--out", "r"], tmp_path,
                      lambda: time.monotonic() - start > 2.5)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip().splitlines() == ["mjbound: interrupted"], proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_an_interrupted_video_exits_130_and_leaves_no_partial(tmp_path, gl_backend):
    # 3 s at a hundredth of real time: 9000 frames, far more than the interrupt waits
    long_run = tmp_path.parent / f"{tmp_path.name}_run"
    assert main(["run", "--duration", "3", "--out", str(long_run), "--quiet",
                 "--no-energetics"]) == 0
    partial = tmp_path / ".v.partial.mp4"
    proc = _interrupt(["render", str(long_run), "--video", "v.mp4", "--slowdown", "100",
                       "--size", "160x120", "--quality", "fast"], tmp_path, partial.exists)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip().splitlines() == ["mjbound: interrupted"], proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_json_output_is_written_whole_into_a_folder_it_makes(tmp_path):
    from mjbound.config.paths import check_output_file, write_json

    # the check accepts a path whose folder can be made; the write makes it
    out = check_output_file(tmp_path / "new" / "deeper" / "scan.json", "--out")
    write_json(out, {"rows": [1, 2]})
    assert json.loads(out.read_text()) == {"rows": [1, 2]}
    assert sorted(p.name for p in out.parent.iterdir()) == ["scan.json"]  # no .tmp left
