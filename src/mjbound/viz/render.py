"""Headless rendering of a run's log: MP4 videos with an overlay, and filmstrips.

Everything is drawn from a log (log.npz) and the model its config builds, so any saved
run can be re-rendered. Frames are streamed to the encoder as they are rendered (no
video is held in memory). Call `mjbound.viz.gl.ensure()` before mujoco is imported; the
CLI does.

The camera is a free camera that follows the trunk (its height low-passed so the
view does not bounce with each hop) from the side, level; on an incline it follows
the trunk up the slope. There the endless tilted ground would show the slope only as
a tilted horizon, so it is drawn instead as a ramp (a long, narrow slab whose top is
the ground) standing on a level floor far below: the slope against a level horizon,
as in the paper's Fig. 9 (`VideoOptions.level`; the physics is untouched).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import imageio_ffmpeg
import mediapy
import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from ..config import stamp
from ..control.phase import FLIGHT, episodes
from ..control.phase import PHASE_NAMES as _CODES
from .render_options import QUALITY, RenderError, VideoOptions  # noqa: F401 (re-exported)
from .style import LEG_RGB

PHASE_NAMES = {code: name.replace("_", " ") for code, name in enumerate(_CODES)}
LEG_COLOURS = (LEG_RGB["back"], LEG_RGB["front"])
#: The level view of an incline (m): the ramp's half length and half width, its depth,
#: and how far the level floor lies below the ground under the trunk.
RAMP_HALF_LENGTH, RAMP_HALF_WIDTH, RAMP_DEPTH, FLOOR_DROP = 200.0, 0.35, 4.0, 3.0
RAMP_RGBA = (0.42, 0.40, 0.37, 1.0)


def incline_of(model: mujoco.MjModel) -> float:
    """The ground's slope (rad, uphill positive) from the "slope" body's quaternion."""
    q = model.body("slope").quat
    return float(2 * np.arctan2(-q[2], q[0]))

def smooth(t: np.ndarray, x: np.ndarray, tau: float) -> np.ndarray:
    """Causal first-order low-pass of x(t) with time constant tau (s)."""
    out = np.array(x, dtype=float, copy=True)
    for i in range(1, len(out)):
        a = min(1.0, (t[i] - t[i - 1]) / tau)
        out[i] = out[i - 1] + a * (out[i] - out[i - 1])
    return out


class Replayer:
    """Renders the robot at any time of a log, with an optional overlay."""

    def __init__(self, model: mujoco.MjModel, log: dict[str, np.ndarray], *,
                 options: VideoOptions = VideoOptions(), camera: str | None = None):
        options.check()
        self.model, self.log, self.options = model, log, options
        preset = QUALITY[options.quality]
        model.vis.quality.offsamples = preset["offsamples"]  # read when the context is made
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, options.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, options.height)
        self.data = mujoco.MjData(model)
        self.renderer = mujoco.Renderer(model, options.height, options.width)
        flags = self.renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = preset["shadow"]
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = preset["reflection"]
        self.camera = camera
        self.level = options.level and camera is None and abs(incline_of(model)) > 1e-9
        self._scene_option = mujoco.MjvOption()
        self._ground = model.geom("ground").id
        if self.level:  # the endless ground (alone in group 0) gives way to the ramp
            self._scene_option.geomgroup[model.geom_group[self._ground]] = 0
        self.free = mujoco.MjvCamera()
        self.free.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.free.azimuth, self.free.elevation = 90.0, -6.0
        self.free.distance = options.distance
        t = log["time"]
        self.trunk = model.body("trunk").id
        # The camera's target height and the overlay's speed are low-passed: the raw
        # signals bounce with every hop.
        self._qpos = log["qpos"]
        self._speed = smooth(t, log["com_vel"][:, 0], 0.25)
        self._height = smooth(t, log["qpos"][:, model.joint("rootz").qposadr[0]], 0.5)
        self._font = ImageFont.load_default(size=max(10, options.height // 30))

    def close(self) -> None:
        self.renderer.close()

    def __enter__(self) -> "Replayer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def index(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self.log["time"], t), 0, len(self.log["time"]) - 1))

    def frame(self, t: float) -> np.ndarray:
        """(height, width, 3) uint8 image of the robot at time t (s)."""
        times = self.log["time"]
        i = self.index(t)
        j = max(i - 1, 0)
        w = 0.0 if i == j else float(np.clip((t - times[j]) / (times[i] - times[j]), 0, 1))
        # Every joint is a hinge or slide, so linear interpolation of qpos is exact
        # enough between 5 ms samples (slow motion asks for in-between poses).
        self.data.qpos[:] = (1 - w) * self._qpos[j] + w * self._qpos[i]
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)  # a tracking camera follows subtree_com
        mujoco.mj_camlight(self.model, self.data)
        if self.camera is not None:
            self.renderer.update_scene(self.data, camera=self.camera)
        else:
            self._follow(i)
            self.renderer.update_scene(self.data, camera=self.free,
                                       scene_option=self._scene_option)
            if self.level:
                self._ramp()
        pixels = self.renderer.render()
        return self._overlay(pixels, i, t) if self.options.overlay else pixels

    def _follow(self, i: int) -> None:
        # Trunk position with a smoothed height, expressed in world coordinates.
        slope = self.model.body("slope").id
        rot, origin = self.data.xmat[slope].reshape(3, 3), self.data.xpos[slope]
        local = (self.data.xpos[self.trunk] - origin) @ rot
        # the level view aims a little lower, so that the ramp's sloping face is in frame
        drop = 0.2 if self.level else 0.05
        local[2] = self._height[i] + float(self.model.body("trunk").pos[2]) - drop
        self.free.lookat[:] = origin + rot @ local

    def _ramp(self) -> None:
        """Add the ramp (a solid slab, and a thin one on top carrying the ground's
        texture) and the level floor below the trunk to the scene."""
        slope = self.model.body("slope").id
        rot, origin = self.data.xmat[slope].reshape(3, 3), self.data.xpos[slope]
        along = ((self.data.xpos[self.trunk] - origin) @ rot)[0]
        under = origin + rot @ np.array([along, 0.0, 0.0])
        # centred in whole 100 m steps (the ground's texture repeats in whole metres), so
        # the texture stays put on the ground however far the robot runs
        centre = 100.0 * np.round(along / 100.0)
        grid = int(self.model.geom_matid[self._ground])
        half = RAMP_HALF_LENGTH
        pieces = (  # (type, half sizes, centre, orientation, material or None)
            (mujoco.mjtGeom.mjGEOM_BOX, (half, RAMP_HALF_WIDTH, RAMP_DEPTH / 2),
             origin + rot @ np.array([centre, 0.0, -RAMP_DEPTH / 2]), rot, None),
            (mujoco.mjtGeom.mjGEOM_BOX, (half, RAMP_HALF_WIDTH + 0.002, 0.004),
             origin + rot @ np.array([centre, 0.0, -0.003]), rot, grid),
            (mujoco.mjtGeom.mjGEOM_PLANE, (half, half, 1.0),
             np.array([100.0 * np.round(under[0] / 100.0), 0.0, under[2] - FLOOR_DROP]),
             np.eye(3), grid))
        scene = self.renderer.scene
        for kind, size, pos, mat, material in pieces:
            if scene.ngeom >= scene.maxgeom:
                return
            geom = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(geom, kind, np.array(size, float), pos, mat.flatten(),
                                np.array(RAMP_RGBA if material is None else (1, 1, 1, 1),
                                         np.float32))
            geom.matid = -1 if material is None else material
            geom.reflectance = 0.0  # a mirror would show the robot below the floor
            scene.ngeom += 1

    def _overlay(self, pixels: np.ndarray, i: int, t: float) -> np.ndarray:
        log, opt = self.log, self.options
        img = Image.fromarray(pixels)
        draw = ImageDraw.Draw(img, "RGBA")
        font, pad = self._font, max(4, opt.height // 60)
        line = font.size + pad // 2
        command = float(log["speed_command"][i]) if "speed_command" in log else float("nan")
        lines = [f"t = {t:5.2f} s" + (f"   (x{1 / opt.slowdown:.2g} speed)"
                                       if opt.slowdown != 1 else ""),
                 f"phase: {PHASE_NAMES.get(int(log['phase'][i]), '?')}",
                 f"speed {self._speed[i]:4.2f} m/s"
                 + (f"   command {command:4.2f} m/s" if np.isfinite(command) else "")]
        box_w = int(font.getlength(max(lines, key=len))) + 2 * pad
        draw.rectangle([0, 0, box_w, pad + line * len(lines)], fill=(0, 0, 0, 140))
        for k, text in enumerate(lines):
            draw.text((pad, pad // 2 + k * line), text, font=font, fill=(255, 255, 255))
        # Stance lamps: a leg's lamp is lit in its colour while its toe is on the ground.
        y0 = pad + line * len(lines) + pad
        for leg, name in enumerate(("BACK", "FRONT")):
            x0 = pad + leg * (4 * font.size + pad)
            on = bool(log["contact"][i, leg])
            fill = LEG_COLOURS[leg] + (230,) if on else (60, 60, 60, 160)
            draw.rounded_rectangle([x0, y0, x0 + 4 * font.size, y0 + line + pad // 2],
                                   radius=pad, fill=fill)
            draw.text((x0 + pad, y0 + pad // 4), name, font=font,
                      fill=(255, 255, 255) if on else (170, 170, 170))
        self._inset(draw, i, pad)
        return np.asarray(img)

    def _inset(self, draw: ImageDraw.ImageDraw, i: int, pad: int) -> None:
        """Speed (white) against command (yellow) over the last 3 s, bottom right."""
        opt, t = self.options, self.log["time"]
        w, h = opt.width // 3, opt.height // 6
        x0, y0 = opt.width - w - pad, opt.height - h - pad
        draw.rectangle([x0, y0, x0 + w, y0 + h], fill=(0, 0, 0, 140))
        lo = self.index(t[i] - 3.0)
        label_h = self._font.size + 4  # the label's band: no curve is drawn through it
        if i - lo < 2:
            return
        ts = t[lo:i + 1]
        v = self._speed[lo:i + 1]
        cmd = self.log.get("speed_command", np.full(len(t), np.nan))[lo:i + 1]
        top = max(3.0, float(np.nanmax(np.r_[v, cmd, 0.0])) * 1.1)
        px = lambda a: x0 + (a - (t[i] - 3.0)) / 3.0 * w  # noqa: E731
        py = lambda a: y0 + h - np.clip(a / top, 0, 1) * (h - label_h)  # noqa: E731
        if np.isfinite(cmd).any():
            draw.line(list(zip(px(ts), py(np.nan_to_num(cmd)))), fill=(255, 210, 60), width=2)
        draw.line(list(zip(px(ts), py(v))), fill=(255, 255, 255), width=2)
        draw.text((x0 + 4, y0 + 2), f"speed (0-{top:.1f} m/s)", font=self._font,
                  fill=(200, 200, 200))


def frame_times(log: dict[str, np.ndarray], options: VideoOptions,
                t_start: float | None = None, t_end: float | None = None) -> np.ndarray:
    """Simulation times of the video's frames."""
    t = log["time"]
    t0 = t[0] if t_start is None else max(t[0], t_start)
    t1 = t[-1] if t_end is None else min(t[-1], t_end)
    if not t1 > t0:
        raise RenderError(f"nothing to render between {t0:g} s and {t1:g} s")
    step = 1.0 / (options.fps * options.slowdown)
    return np.arange(t0, t1 + 1e-9, step)


def ffmpeg_path() -> str:
    """The ffmpeg binary of the imageio-ffmpeg wheel (no system ffmpeg needed)."""
    return imageio_ffmpeg.get_ffmpeg_exe()


def write_video(model: mujoco.MjModel, log: dict[str, np.ndarray], path: str | Path, *,
                options: VideoOptions = VideoOptions(), camera: str | None = None,
                t_start: float | None = None, t_end: float | None = None,
                progress: Callable[[float], None] | None = None) -> dict:
    """Render the log to an MP4 at path (written to a temporary name, then moved).

    Returns {"path", "frames", "width", "height", "fps", "seconds"}.
    """
    options.check()
    times = frame_times(log, options, t_start, t_end)
    path = Path(path)
    if path.suffix.lower() not in (".mp4", ".gif"):
        raise RenderError(f"video path {str(path)!r} must end in .mp4 or .gif")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
    tmp.unlink(missing_ok=True)  # a killed render's leftover
    mediapy.set_ffmpeg(ffmpeg_path())
    writer = mediapy.VideoWriter(tmp, (options.height, options.width), fps=options.fps,
                                 codec="gif" if path.suffix.lower() == ".gif" else "h264",
                                 crf=23, ffmpeg_args=["-preset", "veryfast"])
    try:
        with Replayer(model, log, options=options, camera=camera) as rep:
            writer.__enter__()
            for k, t in enumerate(times):
                writer.add_image(rep.frame(float(t)))
                if progress is not None:
                    progress((k + 1) / len(times))
        writer.close()
        stamp.stamp(tmp)  # marks the video as mjbound's: a later run may replace it
        tmp.replace(path)
    except BaseException as exc:
        # An interrupt (Ctrl-C reaches ffmpeg too) must end as one interrupt, not as
        # ffmpeg's broken pipe on top of it: stop the encoder without reading its errors.
        interrupted = isinstance(exc, KeyboardInterrupt)
        try:
            _abandon(writer)
        except KeyboardInterrupt:
            interrupted = True
        tmp.unlink(missing_ok=True)
        if interrupted:
            raise KeyboardInterrupt from None
        raise
    return {"path": str(path), "frames": int(len(times)), "width": options.width,
            "height": options.height, "fps": options.fps,
            "seconds": float(len(times) / options.fps)}


def _abandon(writer) -> None:
    """Stop a mediapy VideoWriter's ffmpeg at once, raising nothing of its own."""
    proc = getattr(writer, "_proc", None)
    if proc is not None:
        for stream in (proc.stdin, proc.stderr):
            try:
                if stream is not None:
                    stream.close()
            except OSError:
                pass
        proc.kill()
        proc.wait()
        writer._proc = None
    for name in ("_popen", "_write_via_local_file"):
        context = getattr(writer, name, None)
        if context is not None:
            try:
                context.__exit__(None, None, None)
            except Exception:  # the encoder is gone: its errors say nothing new
                pass


def _strip_times(log: dict[str, np.ndarray], t_start: float, t_end: float,
                 count: int) -> np.ndarray:
    """`count` times evenly spaced over [t_start, t_end]; if none falls in a flight
    phase and the span has one, the time nearest the middle of its longest flight
    takes that middle, so that the strip shows the flight."""
    times = np.linspace(t_start, t_end, count)
    t, phase = log["time"], log["phase"]
    inside = (t >= t_start) & (t <= t_end)
    flying = inside & (phase == FLIGHT)
    if not flying.any() or flying[np.searchsorted(t, times).clip(0, t.size - 1)].any():
        return times
    starts, ends = episodes(flying)
    longest = int(np.argmax(ends - starts))
    middle = 0.5 * (t[starts[longest]] + t[ends[longest] - 1])
    times[np.argmin(np.abs(times[1:-1] - middle)) + 1] = middle
    return np.sort(times)


def filmstrip(model: mujoco.MjModel, log: dict[str, np.ndarray], path: str | Path, *,
              t_start: float, t_end: float, count: int = 6, width: int = 320,
              height: int = 320, quality: str = "standard", level: bool = True) -> dict:
    """One PNG of `count` snapshots over [t_start, t_end] (one cycle), evenly spaced
    but for one moved into a flight phase if none falls there, each labelled with its
    time and phase, like the paper's Figs. 8-9."""
    if count < 2 or count > 24:
        raise RenderError(f"filmstrip count {count!r} is out of range: valid is [2, 24]")
    opt = VideoOptions(width=width, height=height, quality=quality, overlay=False,
                       distance=2.0, level=level)
    times = _strip_times(log, t_start, t_end, count)
    tiles = []
    with Replayer(model, log, options=opt) as rep:
        font = ImageFont.load_default(size=max(10, height // 16))
        for t in times:
            img = Image.fromarray(rep.frame(float(t)))
            draw = ImageDraw.Draw(img, "RGBA")
            i = rep.index(float(t))
            label = f"{t:.2f} s  {PHASE_NAMES.get(int(log['phase'][i]), '')}"
            draw.rectangle([0, 0, width, font.size + 8], fill=(0, 0, 0, 150))
            draw.text((4, 3), label, font=font, fill=(255, 255, 255))
            tiles.append(np.asarray(img))
    gap = np.full((height, 4, 3), 255, np.uint8)
    strip = np.concatenate(sum(([tile, gap] for tile in tiles), [])[:-1], axis=1)
    path = Path(path)
    stamp.save_image(Image.fromarray(strip), path)
    return {"path": str(path), "times": [float(t) for t in times], "width": strip.shape[1],
            "height": strip.shape[0]}
