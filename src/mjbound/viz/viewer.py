"""The live viewer: `mujoco.viewer.launch_passive` with the controller in the loop.

The simulation is paced to wall-clock time (never faster; if the machine is too slow
it runs as fast as it can and says so at the end). Keys:

* Space: pause / resume;
* Backspace: reset to the start;
* `=` or `+`, `-`: raise / lower the speed command by 0.1 m/s (a run with a speed
  command: `mjbound view --speed 1.0` runs the bound controller; the paper's open loop
  follows none).

On macOS, `launch_passive` needs the `mjpython` launcher that ships with mujoco:
`mjpython -m mjbound view ...`.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass

from ..config import RunConfig
from ..control.phase import PHASE_NAMES, phase_code
from ..errors import ViewerError
from ..sim.loop import Loop, SingleBackend
from ..sim.setup import prepare

KEY_SPACE, KEY_BACKSPACE = 32, 259
KEY_PLUS = (61, 334)  # '=' (and '+' with shift), keypad +
KEY_MINUS = (45, 333)  # '-', keypad -
SPEED_STEP = 0.1  # m/s per key press
SYNC_PERIOD = 1 / 60  # s of wall time between viewer syncs


def check_platform() -> None:
    if sys.platform == "darwin":
        import mujoco.viewer  # only here: on Linux it would need a display to import

        if getattr(mujoco.viewer, "_MJPYTHON", None) is None:
            raise ViewerError("on macOS the live viewer needs mujoco's mjpython launcher: "
                              "run `mjpython -m mjbound view ...` instead of `mjbound view`")
    elif sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                   or os.environ.get("WAYLAND_DISPLAY")):
        raise ViewerError("no display: the live viewer needs a screen (on a headless machine "
                          "run it under a virtual one: `xvfb-run -a mjbound view ...`)")


@dataclass
class _Keys:
    paused: bool = False
    reset: bool = False
    speed_delta: float = 0.0

    def __call__(self, key: int) -> None:
        if key == KEY_SPACE:
            self.paused = not self.paused
        elif key == KEY_BACKSPACE:
            self.reset = True
        elif key in KEY_PLUS:
            self.speed_delta += SPEED_STEP
        elif key in KEY_MINUS:
            self.speed_delta -= SPEED_STEP


def view(config: RunConfig, *, seconds: float | None = None) -> dict:
    """Run config live in the viewer until the window closes or `seconds` of wall time
    from its first frame.

    Returns a summary: {"sim_time_s", "wall_time_s", "ticks", "resets", "status",
    "reason", "real_time_factor"}.
    """
    check_platform()
    # mujoco.viewer needs a display and GLFW: imported only once check_platform has
    # found one, so that a headless machine gets the one-line ViewerError instead
    import mujoco
    import mujoco.viewer

    config, model = prepare(config)
    backend = SingleBackend(model)
    # The viewer runs past scenario.duration: the recorder is off, the loop open-ended.
    loop = Loop([config], backend, model, record=False)
    controller = loop.controller
    has_command = controller.uses_speed_command
    keys = _Keys()
    period = config.solver.control_period
    rootx_dof = model.joint("rootx").dofadr[0]

    def current_command() -> float:
        return float(controller.speed_command(backend.time)[0])

    ticks, resets, status, reason = 0, 0, "ok", ""
    with mujoco.viewer.launch_passive(model, backend.data, key_callback=keys,
                                      show_left_ui=False, show_right_ui=False) as handle:
        handle.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        handle.cam.fixedcamid = model.camera("track").id
        # the clock (`seconds`, the real-time factor) starts once the window shows the
        # robot: opening it can take seconds on a loaded machine's software GL
        handle.sync()
        wall0 = time.perf_counter()
        sim0, wall_sync, last_sync = backend.data.time, wall0, wall0
        while handle.is_running():
            now = time.perf_counter()
            if seconds is not None and now - wall0 >= seconds:
                break
            if keys.reset:
                with handle.lock():
                    loop.reset()
                keys.reset, resets, status, reason = False, resets + 1, "ok", ""
                sim0, wall_sync = backend.data.time, now
            if keys.speed_delta and has_command:
                controller.set_speed_command(max(0.0, current_command() + keys.speed_delta))
            keys.speed_delta = 0.0
            running = not keys.paused and status == "ok"
            # Advance the simulation to the wall clock, a tick at a time.
            if running:
                with handle.lock():
                    while backend.data.time - sim0 < now - wall_sync:
                        if not loop.tick():
                            status, reason = loop.outcome(0.0).status[0], loop.reasons[0]
                            break
                        ticks += 1
                        if time.perf_counter() - now > 0.1:  # too slow: never freeze the UI
                            break
            else:
                sim0, wall_sync = backend.data.time, now
            if now - last_sync >= SYNC_PERIOD:
                phase = PHASE_NAMES[int(phase_code(loop.detector.contact)[0])]
                command = (f"{current_command():.2f} m/s" if has_command
                           else "none (give --speed V for the bound controller)")
                left = "time\nphase\nspeed\ncommand\nkeys"
                right = (f"{backend.data.time:.2f} s" + ("  PAUSED" if keys.paused else "")
                         + f"\n{phase.replace('_', ' ')}"
                         + f"\n{backend.data.qvel[rootx_dof]:.2f} m/s"
                         + f"\n{command}"
                         + "\nspace pause, backspace reset"
                         + (", +/- speed" if has_command else ""))
                if status != "ok":
                    left += "\nstopped"
                    right += f"\n{status}: {reason}"
                handle.set_texts((None, mujoco.mjtGridPos.mjGRID_TOPLEFT, left, right))
                handle.sync()
                last_sync = now
            time.sleep(0.002)
    wall = time.perf_counter() - wall0
    # Exiting right after the viewer closes can crash or hang GLFW (seen under Xvfb):
    # give its thread a moment to finish.
    time.sleep(0.5)
    sim_time = ticks * period
    # simulated time over the wall time of the same span (the one reported, from the
    # first frame): pauses and a machine too slow for real time lower it
    return {"sim_time_s": sim_time, "wall_time_s": wall,
            "ticks": ticks, "resets": resets, "status": status, "reason": reason,
            "real_time_factor": sim_time / wall if wall > 0 else 0.0}
