"""`mjbound validate`: the simulation against analytic results, as a table of rows
with tolerances. Every row is run by the tests; a row whose error exceeds its
tolerance fails them.

Rows: the ballistic flight of eqs. 2-3 (flat and on the 0.1 rad incline), the
spring-mass frequency of the legs standing vertically, energy conservation with
dampers and motors off, the energy bookkeeping of the gait, RK4's convergence order
before the first touchdown, the toe contact's convergence as the timestep halves, and
the gait's statistics as the timestep halves.
"""

from __future__ import annotations

import multiprocessing as mp
from dataclasses import asdict, dataclass
from typing import Callable, Sequence

import mujoco
import numpy as np

from .. import config as cfg
from .contact_convergence import FOOT_PAD, convergence
from ..errors import ignore_interrupts
from ..metrics.energy import mechanical_energy
from ..robot.model import GRAVITY, TOE_RADIUS, Layout, build_model
from ..sim.run import run

G = GRAVITY


@dataclass
class Row:
    name: str
    quantity: str
    measured: float
    expected: float
    error: float
    tolerance: float
    passed: bool = False

    def __post_init__(self) -> None:
        self.passed = bool(np.isfinite(self.error) and self.error <= self.tolerance)


def _parabola(t, y):
    coef = np.polyfit(t - t[0], y, 2)
    return 2 * coef[0], float(np.abs(np.polyval(coef, t - t[0]) - y).max())


def ballistic(incline: float) -> list[Row]:
    c = cfg.replace(cfg.RunConfig(), {"scenario.controller": "passive",
                                      "scenario.initial_height": 0.5, "scenario.duration": 0.25,
                                      "scenario.incline": incline,
                                      "scenario.initial_pitch_rate": 0.5})
    log = run(c).log
    t = log["time"]
    ax, _ = _parabola(t, log["com"][:, 0])
    az, _ = _parabola(t, log["com"][:, 1])
    name = f"ballistic flight, incline {incline:g} rad (eqs. 2-3)"
    return [Row(name, "CoM acceleration normal to ground (m/s^2)", az, -G * np.cos(incline),
                abs(az + G * np.cos(incline)) / G, 1e-3),
            Row(name, "CoM acceleration along ground (m/s^2)", ax, -G * np.sin(incline),
                abs(ax + G * np.sin(incline)) / G, 1e-3)]


def stance_frequency() -> list[Row]:
    """Both legs straight, vertical, held by their servos, standing on their springs
    with no damper: the trunk bounces at sqrt(2 k / m_sprung) (the toes, which carry
    the lower links' mass, stay on the ground)."""
    c = cfg.replace(cfg.RunConfig(), {"robot.spring_damping": 0.0})
    m = build_model(c)
    d = mujoco.MjData(m)
    layout = Layout.of(m)
    k = c.robot.spring_k
    sprung = float(sum(m.body_mass)) - 2 * float(m.body("back_shank").mass[0])
    static = sprung * G / (2 * k)
    rest = c.robot.spring_free_length - c.robot.shank_length
    for leg in ("back", "front"):
        d.joint(f"{leg}_spring").qpos = rest - static - 0.01  # 1 cm below equilibrium
    d.ctrl[layout.hip_servo] = 1.0
    d.ctrl[layout.knee_servo] = 1.0
    mujoco.mj_kinematics(m, d)
    # toes just touching: any start inside the floor is pushed out at the floor's own
    # time constant, which on a hard floor throws the robot off its toes
    d.qpos[layout.rootz] -= d.site_xpos[m.site("back_toe").id][2] - TOE_RADIUS
    mujoco.mj_forward(m, d)
    n = int(2.0 / m.opt.timestep)
    t, z, touch = np.zeros(n), np.zeros(n), np.zeros((n, 2))
    for i in range(n):
        mujoco.mj_step(m, d)
        t[i], z[i], touch[i] = d.time, d.qpos[layout.rootz], d.sensordata[layout.touch]
    s = n // 5
    zz = z[s:] - z[s:].mean()
    up = np.flatnonzero((zz[:-1] < 0) & (zz[1:] >= 0))
    crossings = t[s:][up] - zz[up] / (zz[up + 1] - zz[up]) * m.opt.timestep
    measured = 1.0 / np.diff(crossings).mean()
    expected = np.sqrt(2 * k / sprung) / (2 * np.pi)
    in_contact = bool((touch > 0).all())
    return [Row("spring-mass bounce of the standing legs", "frequency (Hz)", measured, expected,
                abs(measured / expected - 1) if in_contact else np.inf, 0.01)]


def energy_conservation() -> list[Row]:
    """Legs swinging and springs ringing in the air, no damper, no motor: kinetic plus
    gravitational plus spring energy stays constant. Any active constraint (a contact
    or a joint limit, whose soft constraint damps) voids the row, so the start keeps
    every joint inside its range (knees bent 1 rad)."""
    c = cfg.replace(cfg.RunConfig(), {"robot.spring_damping": 0.0, "solver.timestep": 0.0002})
    m = build_model(c)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    for leg in ("back", "front"):
        d.joint(f"{leg}_knee").qpos = 1.0
        d.joint(f"{leg}_knee").qvel = 1.0
        d.joint(f"{leg}_hip").qvel = -1.5
        d.joint(f"{leg}_spring").qpos = -0.03
    d.joint("rootz").qpos = 2.0
    d.joint("rootx").qvel = 1.5
    d.joint("rooty").qvel = 0.8
    qpos, qvel = [], []
    airborne = True
    for _ in range(int(0.4 / m.opt.timestep)):
        qpos.append(d.qpos.copy())
        qvel.append(d.qvel.copy())
        mujoco.mj_step(m, d)
        airborne = airborne and d.nefc == 0
    e = mechanical_energy(m, np.array(qpos), np.array(qvel))
    drift = float(np.abs(e - e[0]).max())
    return [Row("energy conservation, dampers and motors off (in flight)",
                "max |E - E0| / |E0|", drift, 0.0,
                drift / abs(e[0]) if airborne else np.inf, 1e-3)]


def energy_bookkeeping() -> list[Row]:
    s = run(cfg.RunConfig(), energetics=True).summary
    return [Row("energy bookkeeping of the default gait, 10 s",
                "|dE - (W_act + W_damp + W_contact)| / W_act+", s["energy_balance_error"], 0.0,
                s["energy_balance_error"], 0.01)]


#: How far the observed convergence order may be from RK4's 4.
ORDER_TOLERANCE = 0.5


#: Drop height of the convergence check's start (m): its 0.09 s window is a flight.
FIRST_FLIGHT_DROP = 0.05


def _first_flight(dt: float) -> np.ndarray:
    # the drop ends before the first touchdown: the floor's time constant (which must
    # span two steps) plays no part
    floor = max(cfg.RunConfig().solver.floor_timeconst, 2 * dt)
    c = cfg.replace(cfg.RunConfig(), {"solver.timestep": dt, "scenario.duration": 0.09,
                                      "solver.floor_timeconst": floor,
                                      "scenario.initial_height": FIRST_FLIGHT_DROP})
    return run(c).log["com"]


def convergence_order() -> list[Row]:
    """CoM over the first 0.09 s (the drop before the first touchdown, legs swinging
    under their servos) at dt, dt/2, dt/4: the differences shrink as dt^p, RK4's
    p = 4. (Contact events lower the order; after about 0.3 s the chaotic bound
    separates trajectories whatever the step, hence the statistics rows.)"""
    com = [_first_flight(dt) for dt in (0.001, 0.0005, 0.00025)]
    e1 = float(np.abs(com[0] - com[1]).max())
    e2 = float(np.abs(com[1] - com[2]).max())
    order = float(np.log2(e1 / e2)) if e2 > 0 else np.inf
    # the measured order against RK4's 4: within ORDER_TOLERANCE of it (the smooth
    # drop gives 4.0; a contact or a servo kink inside the window would show as less)
    return [Row("RK4 convergence, first flight (0.09 s)", "observed order log2(e(1)/e(0.5 ms))",
                order, 4.0, abs(order - 4.0), ORDER_TOLERANCE),
            Row("RK4 convergence, first flight (0.09 s)", "max CoM difference 0.5 vs 0.25 ms (m)",
                e2, 0.0,
                e2, 1e-6)]


#: The open loop replayed for the contact's convergence (s): about a dozen stances.
CONTACT_DURATION = 1.5
#: The deepest a toe may go into the ground (m).
MAX_PENETRATION = 0.003


def contact_convergence(duration: float = CONTACT_DURATION) -> list[Row]:
    """The default open loop on the foot pad, its ticks replayed at the default step,
    its half and its quarter (analysis.contact_convergence): each stance's contact
    episodes and the median peak touchdown force agree within 10 %, and no toe goes
    deeper than 3 mm."""
    c = cfg.replace(cfg.RunConfig(), {"scenario.duration": duration, **FOOT_PAD})
    r = convergence(c)
    ok = r["status"] == "ok"
    steps = " / ".join(f"{s['timestep_s'] * 1e3:g}" for s in r["steps"])
    name = f"foot pad convergence, {duration:g} s, {steps} ms"
    finest = r["steps"][-1]
    deepest = max(s["max_penetration_m"] for s in r["steps"])
    return [Row(name, "contact episodes per stance (max spread)",
                r["steps"][0]["episodes_per_stance"], finest["episodes_per_stance"],
                r["spread"]["episodes_per_stance"] if ok else np.inf, 0.10),
            Row(name, "median peak touchdown force, N (max spread)",
                r["steps"][0]["median_peak_touchdown_force_n"],
                finest["median_peak_touchdown_force_n"],
                r["spread"]["median_peak_touchdown_force_n"] if ok else np.inf, 0.10),
            Row(name, "peak toe penetration / 3 mm", deepest, MAX_PENETRATION,
                deepest / MAX_PENETRATION if ok else np.inf, 1.0)]


#: Forward speeds at t = 0 of the gait-statistics ensemble (m/s). A single run of the
#: chaotic bound is a sample: its 60 s stride frequency moves by 3-4 % from start to
#: start at one timestep, so one run per step would measure the start, not the step.
STATISTICS_STARTS = (1.2, 1.4, 1.5, 1.6, 1.8, 2.0)
STATISTICS_DURATION = 60.0


def _long(job: tuple[float, float, float]) -> dict:
    dt, v0, duration = job
    c = cfg.replace(cfg.RunConfig(), {"solver.timestep": dt,
                                      "scenario.duration": duration,
                                      "scenario.initial_speed": v0})
    s = run(c, energetics=False).summary
    return {k: s[k] for k in ("status", "mean_speed_mps", "stride_frequency_hz")}


CHECKS: tuple[Callable[[], list[Row]], ...] = (
    lambda: ballistic(0.0), lambda: ballistic(0.1), stance_frequency, energy_conservation,
    energy_bookkeeping, convergence_order, contact_convergence)


def validate(workers: int = 2, progress: Callable[[float], None] | None = None, *,
             starts: Sequence[float] = STATISTICS_STARTS,
             duration: float = STATISTICS_DURATION) -> list[Row]:
    """Every row; `starts` and `duration` set the gait-statistics ensemble (the
    defaults are the row of record; the test suite runs a shorter one)."""
    rows: list[Row] = []
    dt = cfg.RunConfig().solver.timestep
    steps = (dt, dt / 2)
    jobs = [(h, v0, duration) for h in steps for v0 in starts]
    with mp.get_context("spawn").Pool(max(1, workers), initializer=ignore_interrupts) as pool:
        pending = pool.map_async(_long, jobs)  # the slow rows, in parallel
        for k, check in enumerate(CHECKS):
            rows += check()
            if progress is not None:
                progress((k + 1) / (len(CHECKS) + 1))
        done = pending.get()
    n = len(starts)
    coarse, fine = done[:n], done[n:]
    ok = all(r["status"] == "ok" for r in done)
    name = (f"gait statistics, {n} starts x {duration:g} s, "
            f"{steps[0] * 1e3:g} vs {steps[1] * 1e3:g} ms")
    if not ok:  # a fallen run has no statistics of the whole duration to compare
        name += f" ({sum(r['status'] != 'ok' for r in done)} of {len(done)} runs fell)"
    for key, label in (("mean_speed_mps", "mean speed (m/s)"),
                       ("stride_frequency_hz", "stride frequency (Hz)")):
        a = float(np.mean([r[key] for r in coarse]))
        b = float(np.mean([r[key] for r in fine]))
        rows.append(Row(name, label, a, b, abs(a / b - 1) if ok else np.inf, 0.03))
    if progress is not None:
        progress(1.0)
    return rows


def table(rows: list[Row]) -> str:
    head = f"{'check':58s} {'quantity':46s} {'measured':>12s} {'expected':>12s} " \
           f"{'error':>10s} {'tolerance':>10s}  result"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r.name:58s} {r.quantity:46s} {r.measured:12.6g} {r.expected:12.6g} "
                     f"{r.error:10.3g} {r.tolerance:10.3g}  {'pass' if r.passed else 'FAIL'}")
    return "\n".join(lines)


def as_dicts(rows: list[Row]) -> list[dict]:
    return [asdict(r) for r in rows]
