"""Figures like the paper's Figs. 4-6, from any run's log (log.npz).

Each function takes the log dict (`run.read_log`) and writes one PNG with the
matplotlib Agg backend (no display needed):

* `angles`: pitch, hip and knee angles and spring lengths against time, the gait
  phase shaded behind (the paper's Fig. 4, left);
* `phase_portraits`: angle against angular rate for two chosen cycles (Fig. 4, right);
* `positions`: body and toe positions and velocities along and normal to the ground
  (Fig. 5);
* `speed`: forward speed, per-stride mean speed and the command against time (Fig. 6).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..config.stamp import save_figure  # noqa: E402
from ..control.phase import DOUBLE_STANCE, FLIGHT  # noqa: E402
from ..metrics.contact import strikes  # noqa: E402
from ..metrics.energetics import replay  # noqa: E402
from ..metrics.strides import strides  # noqa: E402
from .style import LEG_HEX as LEG_COLOURS  # noqa: E402

PHASE_STYLE = {1: ("back stance", LEG_COLOURS["back"]), 2: ("front stance", LEG_COLOURS["front"]),
               DOUBLE_STANCE: ("double stance", "#9b59b6"), FLIGHT: ("flight", "#ffffff")}
FIGURES = ("angles", "phase_portraits", "positions", "speed")


def shade_phases(ax, log: dict[str, np.ndarray], alpha: float = 0.18) -> None:
    """Shade the background of ax by gait phase (fast: one fill per phase)."""
    t, phase = log["time"], log["phase"]
    trans = ax.get_xaxis_transform()
    for code, (label, colour) in PHASE_STYLE.items():
        if code == FLIGHT:
            continue
        ax.fill_between(t, 0, 1, where=phase == code, transform=trans, color=colour,
                        alpha=alpha, linewidth=0, step="post", label=label)


def _mark_strikes(ax, log: dict[str, np.ndarray]) -> None:
    """A cross at the toe's height where each swing strike begins (a ground contact
    the controller did not take for a touchdown, `metrics.contact.strikes`)."""
    found = strikes(log)
    t = log["time"]
    for leg, name in enumerate(("back", "front")):
        times = [s["t_start"] for s in found if s["leg"] == leg]
        if not times:
            continue
        i = np.searchsorted(t, times).clip(0, t.size - 1)
        ax.plot(t[i], log["toe"][i, leg, 1], "x", color=LEG_COLOURS[name], ms=7, mew=1.5,
                label=f"{name} swing strike ({len(times)})")


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():  # a long log's legends: the "best" place is wanted
        warnings.filterwarnings("ignore", message='Creating legend with loc="best"')
        save_figure(fig, path)
    plt.close(fig)
    return path


def _title(log) -> str:
    return f"{log['time'][-1] - log['time'][0]:.1f} s run"


def angles(log: dict[str, np.ndarray], path: str | Path, *, t_range=None) -> Path:
    t = log["time"]
    fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    axes[0].plot(t, log["pitch"], color="k", lw=1)
    axes[0].set_ylabel("pitch θ (rad)")
    for leg in ("back", "front"):
        axes[1].plot(t, log[f"{leg}_hip"], color=LEG_COLOURS[leg], lw=1, label=f"{leg} hip")
        axes[2].plot(t, log[f"{leg}_knee"], color=LEG_COLOURS[leg], lw=1, label=f"{leg} knee")
        axes[3].plot(t, log[f"{leg}_spring_length"], color=LEG_COLOURS[leg], lw=1,
                     label=f"{leg} l2")
    axes[1].set_ylabel("hip θ1, θ3 (rad)")
    axes[2].set_ylabel("knee θ2, θ4 (rad)")
    axes[3].set_ylabel("lower link l2 (m)")
    axes[3].set_xlabel("time (s)")
    for ax in axes:
        shade_phases(ax, log)
        ax.grid(alpha=0.3)
    for ax in axes[1:]:
        handles, labels = ax.get_legend_handles_labels()
        ax.legend(handles[:2], labels[:2], loc="upper right", fontsize=8)
    axes[0].legend(loc="upper right", fontsize=8, ncol=3, title="phase")
    if t_range is not None:
        axes[0].set_xlim(*t_range)
    fig.suptitle(f"Pitch and leg angles ({_title(log)}), phases shaded")
    fig.tight_layout()
    return _save(fig, path)


def _cycle_slice(log, rows, cycle: int) -> slice:
    r = rows[cycle]
    i0, i1 = np.searchsorted(log["time"], [r["t_start"], r["t_end"]])
    return slice(i0, i1 + 1)


def phase_portraits(log: dict[str, np.ndarray], path: str | Path,
                    cycles: tuple[int, int] | None = None) -> Path:
    """Angle against rate for two cycles (default: the paper's cycles 10 and 11, or the
    last two the run has)."""
    rows = strides(log)
    if len(rows) < 1:
        raise ValueError("phase portraits need at least one complete cycle in the log")
    if cycles is None:
        cycles = (10, 11) if len(rows) > 11 else (max(0, len(rows) - 2), len(rows) - 1)
    for c in cycles:
        if not 0 <= c < len(rows):
            raise ValueError(f"cycle {c} is not in the log: it has cycles 0 to {len(rows) - 1}")
    qpos, qvel = log["qpos"], log["qvel"]
    # qpos/qvel columns: rootx, rootz, rooty, then per leg hip, knee, spring.
    columns = {"pitch θ": 2, "back hip θ1": 3, "back knee θ2": 4, "front hip θ3": 6,
               "front knee θ4": 7}
    fig, axes = plt.subplots(1, len(columns), figsize=(15, 3.4))
    for ax, (label, col) in zip(axes, columns.items()):
        for c, style in zip(cycles, ("-", "--")):
            sl = _cycle_slice(log, rows, c)
            ax.plot(qpos[sl, col], qvel[sl, col], style, lw=1.2, label=f"cycle {c}")
            ax.plot(qpos[sl.start, col], qvel[sl.start, col], "o", ms=4, color="k")
        ax.set_xlabel(f"{label} (rad)")
        ax.set_ylabel("rate (rad/s)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"Phase portraits, cycles {cycles[0]} and {cycles[1]} (dot: back touchdown)")
    fig.tight_layout()
    return _save(fig, path)


def positions(log: dict[str, np.ndarray], path: str | Path, *, t_range=None) -> Path:
    t = log["time"]
    com, com_vel, toe = log["com"], log["com_vel"], log["toe"]
    toe_vel = np.gradient(toe, t, axis=0) if len(t) > 1 else np.zeros_like(toe)
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for k, (axis_name, unit) in enumerate((("x (along ground)", "m"), ("y (normal)", "m"))):
        ax_p, ax_v = axes[0, k], axes[1, k]
        ax_p.plot(t, com[:, k], color="k", lw=1.2, label="body CoM")
        ax_v.plot(t, com_vel[:, k], color="k", lw=1.0, label="body CoM")
        for leg, j in (("back", 0), ("front", 1)):
            ax_p.plot(t, toe[:, j, k], color=LEG_COLOURS[leg], lw=0.9, label=f"{leg} toe")
            ax_v.plot(t, toe_vel[:, j, k], color=LEG_COLOURS[leg], lw=0.6, alpha=0.7,
                      label=f"{leg} toe")
        if k == 1:
            _mark_strikes(ax_p, log)
        ax_p.set_ylabel(f"{axis_name} position ({unit})")
        ax_v.set_ylabel(f"{axis_name} velocity ({unit}/s)")
        ax_v.set_xlabel("time (s)")
        for ax in (ax_p, ax_v):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, loc="best")
            if t_range is not None:
                ax.set_xlim(*t_range)
    fig.suptitle(f"Body and toe positions and velocities ({_title(log)})")
    fig.tight_layout()
    return _save(fig, path)


def speed(log: dict[str, np.ndarray], path: str | Path) -> Path:
    t = log["time"]
    rows = strides(log)
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, log["com_vel"][:, 0], color="0.6", lw=0.7, label="CoM forward speed")
    if rows:
        edges = np.array([r["t_start"] for r in rows] + [rows[-1]["t_end"]])
        means = np.array([r["mean_speed_mps"] for r in rows])
        ax.stairs(means, edges, color="C0", lw=2, baseline=None, label="per-stride mean speed")
    if "speed_command" in log and np.isfinite(log["speed_command"]).any():
        ax.plot(t, log["speed_command"], color="C3", lw=1.5, ls="--", label="command")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("forward speed (m/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(f"Forward speed ({_title(log)})")
    fig.tight_layout()
    return _save(fig, path)


def plot_all(log: dict[str, np.ndarray], out: str | Path, prefix: str = "",
             cycles: tuple[int, int] | None = None) -> dict[str, Path]:
    """Every figure of the log into out/{prefix}{name}.png (phase portraits of
    `cycles`, default 10 and 11)."""
    out = Path(out)
    paths = {"angles": angles(log, out / f"{prefix}angles.png"),
             "positions": positions(log, out / f"{prefix}positions.png"),
             "speed": speed(log, out / f"{prefix}speed.png")}
    if strides(log):
        paths["phase_portraits"] = phase_portraits(log, out / f"{prefix}phase_portraits.png",
                                                   cycles)
    return paths


def energy(model, log: dict[str, np.ndarray], path: str | Path, substeps: int) -> Path:
    """Energy bookkeeping (metrics.energetics): cumulative works and the energy's parts."""
    r = replay(model, log, substeps)
    t, w = log["time"], r["work"]
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    ax.plot(t, w["actuator_positive"], label="actuator work, positive")
    ax.plot(t, w["actuator_negative"], label="actuator work, negative")
    ax.plot(t, w["damper"], label="spring dampers")
    ax.plot(t, w["constraint"], label="contacts and limits (impacts, friction)")
    balance = r["energy"] - r["energy"][0]
    ax.plot(t, balance, "k", lw=1.5, label="ΔE (mechanical)")
    ax.plot(t, sum(w.values()), "k:", lw=1.5, label="Σ work")
    ax.set_ylabel("cumulative energy (J)")
    ax.legend(fontsize=8, ncol=2)
    ax.grid(alpha=0.3)
    bx.plot(t, r["kinetic"], label="kinetic")
    bx.plot(t, r["gravity"] - r["gravity"][0], label="gravitational (from start)")
    bx.plot(t, r["spring"], label="leg springs")
    bx.set_ylabel("energy (J)")
    bx.set_xlabel("time (s)")
    bx.legend(fontsize=8)
    bx.grid(alpha=0.3)
    shade_phases(bx, log)
    fig.suptitle(f"Energetics ({_title(log)}): work in = change in energy + losses")
    fig.tight_layout()
    return _save(fig, path)
