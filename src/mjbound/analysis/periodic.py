"""The bound as a periodic orbit: its Poincaré return map, fixed point and Floquet
multipliers.

Section: the back toe descending through `SECTION_HEIGHT` above the ground while
the back leg swings, just before each back touchdown (once per bounding cycle),
located within its tick by replaying the tick's physics steps. Coordinates: the state
there without the forward position (the map is invariant to it): 17 numbers
(`Coordinates.names`); the section fixes one combination of them, so one
multiplier is zero.

The map P(x) starts a run of the config's controller from x and the leg modes on the
section (a start that continues the gait: no minimum stance or flight time gates its
first events) and returns the state at the next crossing with the same modes, located
exactly by replaying the last tick's physics steps. The fixed point x* = P(x*) is
found by Newton's method (`newton`) with shortened and Levenberg-Marquardt-damped
steps on P(x) - x, with central-difference Jacobians, each one batch
(`mujoco.batch`) of 35 runs; the Floquet multipliers are the eigenvalues of the
Jacobian at x*: the orbit is stable when all lie inside the unit circle. Where Newton
does not converge, or the map is not smooth at `SMOOTH_STEP` of a scale about its
fixed point, the map's linear part is fitted by least squares over at least 200
perturbed strides instead (`regression`), with a bootstrap 95 % bound on the largest
|multiplier|, which must lie below 1 for the orbit to count as stable.

Caveats: the map is only piecewise smooth. An event is acted on at a control tick,
and with MuJoCo's contact impedance a loaded toe's force vanishes within one physics
step as it lets go, so the map jumps where an event moves across a tick or a step: on
the default gait its smooth pieces are 1e-5 of a coordinate's scale wide
(scripts/docs/map_smoothness.py, docs/analysis); the finite differences here (1e-6 of the
scale) are smaller than that, most of the time, but a Newton step is not. The control
ticks restart at the section. A controller that declares its memory (`memory_names`:
the bound controller's filters, estimates and integral) has it carried across the
section as further coordinates, so the map is the closed loop's; one without (the
tracking controller's filter and integral) restarts there, so for it the map is that
of a constant command with its integral reset.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import mujoco
import numpy as np

from .. import config as cfg
from ..robot.model import INTEGRATION_STATE, TOE_RADIUS, Layout, build_model
from ..sim.batch import run_batch
from ..sim.run import run
from ..sim.setup import prepare

SECTION_HEIGHT = 0.01  # m, back toe (its sphere's bottom) above the ground
#: Runs per batch of the return map: memory for one chunk's logs (about 3 MB a run)
CHUNK = 250
#: Typical size of a position (m or rad) and of a velocity (m/s or rad/s) coordinate:
#: the units of scaled steps, residuals and distances between states.
POSITION_SCALE, VELOCITY_SCALE = 0.01, 0.1


@dataclass
class Section:
    t: float
    qpos: np.ndarray
    qvel: np.ndarray
    mode: np.ndarray | None = None  # (2,) the legs' controller modes there
    memory: np.ndarray | None = None  # the controller's memory there (memory_names)


class Coordinates:
    """Reduced coordinates on the section for one model layout, and the controller's
    memory (its `memory_names`: filters, integrals, estimates) where it has one, so
    that the map is that of the closed loop's whole state."""

    def __init__(self, model, controller: type | None = None):
        ly = Layout.of(model)
        self.nq, self.nv = model.nq, model.nv
        self.q_keep = np.array([i for i in range(model.nq) if i != ly.rootx])
        self.v_keep = np.arange(model.nv)
        jnt_of_q = {int(model.jnt_qposadr[j]): model.joint(j).name for j in range(model.njnt)}
        jnt_of_v = {int(model.jnt_dofadr[j]): model.joint(j).name for j in range(model.njnt)}
        self.memory_names = tuple(getattr(controller, "memory_names", ()))
        self.memory_scales = np.array(getattr(controller, "memory_scales", ()), dtype=float)
        self.names = [f"q:{jnt_of_q[i]}" for i in self.q_keep] + \
                     [f"v:{jnt_of_v[i]}" for i in self.v_keep] + \
                     [f"memory:{m}" for m in self.memory_names]

    @classmethod
    def of(cls, config: cfg.RunConfig, model) -> "Coordinates":
        """The coordinates of a config's run: its model and its controller's memory."""
        from ..control import registry  # here: control modules load only when a map is built
        return cls(model, registry.get(config.scenario.controller))

    def reduce(self, qpos, qvel, memory=None) -> np.ndarray:
        mem = np.zeros(0) if not self.memory_names else np.asarray(memory, dtype=float)
        return np.r_[qpos[self.q_keep], qvel[self.v_keep], mem]

    def expand(self, x) -> tuple[np.ndarray, np.ndarray]:
        qpos, qvel = np.zeros(self.nq), np.zeros(self.nv)
        k = len(self.q_keep)
        qpos[self.q_keep] = x[:k]
        qvel[self.v_keep] = x[k:k + len(self.v_keep)]
        return qpos, qvel

    def memory_of(self, x) -> np.ndarray | None:
        """The controller-memory part of x (None without memory)."""
        if not self.memory_names:
            return None
        return np.asarray(x[len(self.q_keep) + len(self.v_keep):], dtype=float)

    @property
    def scale(self) -> np.ndarray:
        """Typical size of each coordinate (rad or m; rad/s or m/s; the memory's own) for
        steps and norms."""
        k = len(self.q_keep)
        return np.r_[np.full(k, POSITION_SCALE), np.full(len(self.v_keep), VELOCITY_SCALE),
                     self.memory_scales]


def crossings(log: dict, model, *, after: float = 0.0, substeps: int | None = None
              ) -> list[Section]:
    """Section crossings of a log: the back toe descending through SECTION_HEIGHT
    while the back leg swings.

    With `substeps` (physics steps per logged tick) each crossing is located exactly:
    the tick before it is replayed from its recorded integration state, step by step,
    and the last step is shortened (secant on its length) to end on the section, so
    the state there is a smooth function of the run's start (the return map then has
    no kinks from interpolating between samples). Without it, linear interpolation
    between the samples."""
    t = log["time"]
    h = log["toe"][:, 0, 1] - TOE_RADIUS - SECTION_HEIGHT
    swinging = log["leg_mode"][:, 0] == 0
    out = []
    for i in np.flatnonzero((h[:-1] > 0) & (h[1:] <= 0)):
        if t[i] < after or not (swinging[i] and swinging[i + 1]):
            continue
        mode = log["leg_mode"][i].copy()
        memory = log["controller_memory"][i].copy() if "controller_memory" in log else None
        if substeps is not None:
            exact = _exact_crossing(model, log["state"][i], substeps)
            if exact is not None:
                out.append(Section(exact[0], exact[1], exact[2], mode, memory))
                continue
        w = h[i] / (h[i] - h[i + 1])
        q = (1 - w) * log["qpos"][i] + w * log["qpos"][i + 1]
        v = (1 - w) * log["qvel"][i] + w * log["qvel"][i + 1]
        out.append(Section(float((1 - w) * t[i] + w * t[i + 1]), q, v, mode, memory))
    return out


def _exact_crossing(model, state: np.ndarray, substeps: int):
    """(t, qpos, qvel) where the back toe's height reaches the section within the
    tick that starts at `state`, or None if it does not in the replay."""
    data = mujoco.MjData(model)
    slope, toe = model.body("slope").id, model.site("back_toe").id

    def height() -> float:
        mujoco.mj_kinematics(model, data)
        rot, origin = data.xmat[slope].reshape(3, 3), data.xpos[slope]
        return float(((data.site_xpos[toe] - origin) @ rot)[2]) - TOE_RADIUS - SECTION_HEIGHT

    def load(st):
        mujoco.mj_setState(model, data, st, INTEGRATION_STATE)

    dt = model.opt.timestep
    load(state)
    h0 = height()
    before = np.empty_like(state)
    try:
        for _ in range(substeps):
            mujoco.mj_getState(model, data, before, INTEGRATION_STATE)
            mujoco.mj_step(model, data)
            h1 = height()
            if h0 > 0 >= h1:
                break
            h0 = h1
        else:
            return None
        # secant on the length of the last step, from the bracket (0, h0), (dt, h1)
        a, fa, b, fb = 0.0, h0, dt, h1
        for _ in range(8):
            step = b - fb * (b - a) / (fb - fa)
            load(before)
            model.opt.timestep = step
            mujoco.mj_step(model, data)
            model.opt.timestep = dt
            fs = height()
            if abs(fs) < 1e-12:
                break
            a, fa, b, fb = b, fb, step, fs
        return float(data.time), data.qpos.copy(), data.qvel.copy()
    finally:
        model.opt.timestep = dt


def return_map(config: cfg.RunConfig, xs: np.ndarray, *, horizon: float = 1.0,
               nthread: int = 0, mode: np.ndarray | None = None,
               progress: Callable[[float], None] | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """P(x) for each row of xs, and the return times (NaN where no return).

    mode: (2,) the leg modes on the section (the discrete part of the state; default:
    guessed from contact). A return whose modes differ from it is no return.
    progress: called with the batch's fraction done.

    The runs go in batches of at most `CHUNK`, each one's logs dropped once its
    crossings are read, so memory stays that of one chunk (a run's log is about 3 MB)
    whatever len(xs); a run's result does not depend on the batch it is in."""
    config, model = prepare(config)  # the model the runs below simulate
    co = Coordinates.of(config, model)
    c = cfg.replace(config, {"scenario.duration": horizon})
    px = np.full_like(xs, np.nan)
    times = np.full(len(xs), np.nan)
    for lo in range(0, len(xs), CHUNK):
        chunk = xs[lo:lo + CHUNK]
        initial = []
        for x in chunk:
            qpos, qvel = co.expand(x)
            initial.append((qpos, qvel, mode, co.memory_of(x)))
        done = (None if progress is None else
                lambda f, lo=lo, m=len(chunk): progress((lo + f * m) / len(xs)))
        results = run_batch([c] * len(chunk), nthread=nthread, initial=initial,
                            progress=done)
        for k, r in enumerate(results, start=lo):
            secs = crossings(r.log, model, after=0.05, substeps=c.substeps)
            if (secs and r.summary["status"] in ("ok",)
                    and (mode is None or np.array_equal(secs[0].mode, mode))):
                px[k] = co.reduce(secs[0].qpos, secs[0].qvel, secs[0].memory)
                times[k] = secs[0].t
        del results  # before the next chunk's runs, not after them
    return px, times


def start_point(config: cfg.RunConfig, *, settle: float = 2.0,
                duration: float = 30.0) -> tuple[np.ndarray, np.ndarray]:
    """The section state of the config's own run (after `settle` s, over `duration` s)
    that returns closest to itself one cycle later, with the same leg modes: Newton's
    start (x, modes)."""
    c = cfg.replace(config, {"scenario.duration": duration})
    r = run(c)
    model = build_model(r.config)
    co = Coordinates.of(r.config, model)
    secs = crossings(r.log, model, after=settle, substeps=r.config.substeps)
    if len(secs) < 2:
        raise cfg.ConfigError("the run crosses the section (back toe descending before "
                              "touchdown) fewer than twice: no cycle to analyse")
    x = np.array([co.reduce(s.qpos, s.qvel, s.memory) for s in secs])
    gaps = np.linalg.norm((x[1:] - x[:-1]) / co.scale, axis=1)
    same = np.array([np.array_equal(a.mode, b.mode) for a, b in zip(secs[:-1], secs[1:])])
    gaps[~same] = np.inf
    best = int(np.argmin(gaps))
    return x[best], secs[best].mode


def newton(step, x0: np.ndarray, scale: np.ndarray, *, iterations: int = 12,
           tol: float = 1e-6, rel_eps: float = 1e-6) -> dict:
    """Newton's method on P(x) - x for any batched map.

    step(xs) -> (P(xs), return times), rows NaN where there is no return. Each
    iteration evaluates x and its central-difference probes as one batch, then tries,
    one run each, Newton steps on the scaled residual f = (P(x) - x) / scale with
    A = J - I scaled, (A^T A + mu I) dz = -A^T f, first undamped and shortened (1 to
    1/32), then Levenberg-Marquardt-damped (mu = 0.1 .. 100): the first that lowers
    the residual is taken; none does, the search stops.

    Returns {x, residual_history, jacobian (at the last x evaluated), period,
    discontinuous_columns}.
    """
    x = np.asarray(x0, dtype=float)
    n = len(x)
    eps = rel_eps * scale
    history, jac, period, discontinuous = [], None, np.nan, 0
    for _ in range(iterations):
        px, times = step(np.vstack([x, x + np.diag(eps), x - np.diag(eps)]))
        if not np.isfinite(px[0]).all():
            break
        f0 = (px[0] - x) / scale
        residual = float(np.linalg.norm(f0))
        period = float(times[0])
        history.append(residual)
        jac, discontinuous = _jacobian(px[0], px[1:n + 1], px[n + 1:], eps)
        if residual < tol:
            break
        a_mat = (jac - np.eye(n)) * (1 / scale)[:, None] * scale[None, :]
        full = np.linalg.lstsq(a_mat, -f0, rcond=None)[0]
        trials = [full * 0.5 ** k for k in range(6)] + [
            np.linalg.solve(a_mat.T @ a_mat + mu * np.eye(n), -a_mat.T @ f0)
            for mu in (0.1, 1.0, 10.0, 100.0)]
        for dz in trials:
            trial = x + dz * scale
            pt, _ = step(trial[None])
            if np.isfinite(pt[0]).all() and np.linalg.norm((pt[0] - trial) / scale) < residual:
                x = trial
                break
        else:
            break
    return {"x": x, "residual_history": history, "jacobian": jac, "period": period,
            "discontinuous_columns": discontinuous}


def smooth_columns(step, x: np.ndarray, scale: np.ndarray, jac: np.ndarray | None, *,
                   rel_eps: float = 1e-4, rtol: float = 0.01) -> int:
    """How many of the Jacobian's columns central differences at a 100x larger step
    (rel_eps * scale) reproduce within rtol: all of them if the map is smooth that far
    around x, fewer where a probe crosses a jump (the residual and multipliers then
    describe a piece narrower than rel_eps * scale). One batch of 2n runs."""
    if jac is None:
        return 0
    n = len(x)
    eps = rel_eps * scale
    px, _ = step(np.vstack([x + np.diag(eps), x - np.diag(eps)]))
    agree = 0
    for i in range(n):
        col = (px[i] - px[n + i]) / (2 * eps[i])
        ref = jac[:, i]
        if np.isfinite(col).all() and (np.linalg.norm(col - ref)
                                       <= rtol * max(np.linalg.norm(ref), 1e-12)):
            agree += 1
    return agree


def multipliers_of(jac: np.ndarray | None) -> np.ndarray:
    """Eigenvalues of the map's Jacobian, largest modulus first."""
    if jac is None:
        return np.array([])
    mult = np.linalg.eigvals(jac)
    return mult[np.argsort(-np.abs(mult))]


def regression(step, x0: np.ndarray, scale: np.ndarray, *, samples: int = 200,
               spread: float = 0.2, seed: int = 0, resamples: int = 400,
               progress: Callable[[float], None] | None = None) -> dict:
    """The stride map's linear part, fitted by least squares over `samples` strides
    from starts x0 + dz * scale, dz ~ N(0, spread^2) per coordinate (one call of step),
    where the map is too rough for finite differences: P(x0 + dz s) = c + J dz s + noise.

    Returns {x (the fit's fixed point, evaluated once more), residual (its scaled
    |P(x) - x|), misfit (the fit's RMS scaled residual: the map's roughness at this
    spread), jacobian, multipliers, max_abs_multiplier_upper95 (the 95th percentile of
    the largest |multiplier| over `resamples` bootstrap refits), period, samples (the
    strides that returned)}. progress: passed to step for the perturbed strides' batch
    (step(xs, progress)), the bulk of the work."""
    x0 = np.asarray(x0, dtype=float)
    rng = np.random.default_rng(seed)
    dz = rng.normal(size=(samples, len(x0))) * spread
    px, times = step(x0 + dz * scale) if progress is None else step(x0 + dz * scale, progress)
    fit = fit_map(dz, px, x0, scale, rng=rng, resamples=resamples)
    x_star = x0 + fit["z_star"] * scale
    p_star, t_star = step(x_star[None])
    residual = (float(np.linalg.norm((p_star[0] - x_star) / scale))
                if np.isfinite(p_star[0]).all() else None)
    return {"x": x_star, "residual": residual, "misfit": fit["misfit"],
            "jacobian": fit["jacobian"],
            "max_abs_multiplier_upper95": fit["max_abs_multiplier_upper95"],
            "period": float(t_star[0]) if residual is not None else float(np.nanmean(times)),
            "samples": fit["samples"]}


def fit_map(dz: np.ndarray, px: np.ndarray, x0: np.ndarray, scale: np.ndarray, *,
            rng: np.random.Generator, resamples: int = 400) -> dict:
    """`regression`'s fit of strides already run: P(x0 + dz s) = px (rows NaN where a
    stride did not return). Returns {jacobian (unscaled), misfit, stride_misfit_median
    and stride_misfit_max (of the strides' own scaled misses), z_star (the fit's fixed
    point, scaled offsets from x0), max_abs_multiplier (the fit's),
    max_abs_multiplier_upper95 (over `resamples` bootstrap refits drawn from rng),
    samples}."""
    n = len(x0)
    ok = np.isfinite(px).all(axis=1)
    if ok.sum() <= n + 1:
        raise cfg.ConfigError(f"only {int(ok.sum())} of {len(px)} perturbed strides returned "
                              f"to the section: too few to fit the {n}-coordinate map "
                              "(the orbit is not attracting at this spread)")
    design = np.c_[np.ones(ok.sum()), dz[ok]]
    target = (px[ok] - x0) / scale
    coef, *_ = np.linalg.lstsq(design, target, rcond=None)
    squared = np.sum((design @ coef - target) ** 2, axis=1)
    misfit = float(np.sqrt(np.mean(squared)))
    off = np.sqrt(squared)  # each stride's own miss

    def linear_part(c):  # in the unscaled coordinates
        return (c[1:].T * scale[:, None]) / scale[None, :]

    jac = linear_part(coef)
    # fixed point of the fit: c + J dz = dz (scaled)
    z_star = np.linalg.lstsq(coef[1:].T - np.eye(n), -coef[0], rcond=None)[0]
    count = int(ok.sum())
    largest = np.empty(resamples)
    for k in range(resamples):
        pick = rng.choice(count, size=count)
        c, *_ = np.linalg.lstsq(design[pick], target[pick], rcond=None)
        largest[k] = np.abs(np.linalg.eigvals(linear_part(c))).max()
    return {"jacobian": jac, "misfit": misfit, "z_star": z_star,
            "stride_misfit_median": float(np.median(off)),
            "stride_misfit_max": float(off.max()),
            "max_abs_multiplier": float(np.abs(np.linalg.eigvals(jac)).max()),
            "max_abs_multiplier_upper95": float(np.percentile(largest, 95)),
            "samples": count}


#: The relative step (of each coordinate's scale) at which a converged Newton iterate's
#: Jacobian must be reproduced for Newton's multipliers to stand: below it the map is
#: taken as smooth; above it, it is fitted (`regression`).
SMOOTH_STEP = 1e-3
METHODS = ("auto", "newton", "regression")
#: Perturbed strides a regression fits by default: about 70 per unknown of a row of the
#: bound's 28-coordinate map. Its multipliers cluster near the largest (0.58-0.66 at
#: 2.0 m/s), and an eigenvalue of a cluster moves far more than the fit's coefficients,
#: so the bootstrap's 95 % bound needs many more strides than the estimate does: at
#: 2.0 m/s it ranged 0.75-1.11 over 600, 0.68-0.85 over 2000
#: (scripts/docs/regression_samples.py, docs/bound.md).
SAMPLES = 2000


def find_periodic(config: cfg.RunConfig, *, seed: int = 0, **options) -> dict:
    """The orbit's fixed point and Floquet multipliers. Newton's method on P(x) - x from
    x0 and its leg modes (default `start_point`); its multipliers stand where it
    converges and the map is smooth at `SMOOTH_STEP` of a scale about the fixed point
    (every Jacobian column reproduced). Otherwise (or with method "regression") the
    map is fitted over `samples` perturbed strides about Newton's last point
    (`regression`, its strides drawn with `seed`), and the orbit is stable only if the
    95 % bound of the largest |multiplier| is below 1. progress: called with the
    fraction of the regression's strides run (the bulk of a regression's time).
    options: those of `find_periodic_seeds`."""
    return find_periodic_seeds(config, (seed,), **options)[0]


def find_periodic_seeds(config: cfg.RunConfig, seeds: Sequence[int], *,
                        iterations: int = 12, tol: float = 1e-6,
                        x0: np.ndarray | None = None, mode: np.ndarray | None = None,
                        nthread: int = 0, method: str = "auto", samples: int = SAMPLES,
                        spread: float = 0.2,
                        progress: Callable[[float], None] | None = None) -> list[dict]:
    """`find_periodic` once per seed, in that order: the start, Newton's iterations and
    the smoothness check (the same runs whatever the seed) run once, and each seed's
    regression draws its own strides. Each report is the one `find_periodic` gives
    with that seed, bit for bit."""
    if method not in METHODS:
        raise cfg.ConfigError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    if samples < 200:
        raise cfg.ConfigError(f"samples = {samples!r}: the regression needs at least 200 "
                              "perturbed strides")
    config, model = prepare(config)
    co = Coordinates.of(config, model)
    if x0 is None:
        x0, mode = start_point(config)

    def step(xs, progress=None):
        return return_map(config, xs, nthread=nthread, mode=mode, progress=progress)

    sol = newton(step, np.asarray(x0, dtype=float), co.scale,
                 iterations=iterations if method != "regression" else 1, tol=tol)
    history = sol["residual_history"]
    agreeing = smooth_columns(step, sol["x"], co.scale, sol["jacobian"], rel_eps=SMOOTH_STEP)
    newton_ok = bool(history and history[-1] < tol)
    smooth = agreeing == len(sol["x"])
    use = ("newton" if method == "newton" or (method == "auto" and newton_ok and smooth)
           else "regression")
    reports = []
    for k, seed in enumerate(seeds):
        fit = None
        if use == "regression":
            share = (None if progress is None else
                     lambda f, k=k: progress((k + f) / len(seeds)))
            fit = regression(step, sol["x"], co.scale, samples=samples, spread=spread,
                             seed=seed, progress=share)
        reports.append(_report(co, sol, agreeing, newton_ok, mode, use, fit, spread, seed))
    return reports


def _report(co, sol, agreeing, newton_ok, mode, use, fit, spread, seed) -> dict:
    """`find_periodic`'s report from Newton's result and, for a regression, its fit."""
    history = sol["residual_history"]
    upper95 = None
    if use == "newton":
        x, jac, residual, converged = sol["x"], sol["jacobian"], \
            (history[-1] if history else None), newton_ok
        period = sol["period"]
    else:
        x, jac, residual, period = fit["x"], fit["jacobian"], fit["residual"], fit["period"]
        upper95 = fit["max_abs_multiplier_upper95"]
        # the fitted fixed point returns to itself within the map's roughness there
        converged = residual is not None and residual <= 3 * fit["misfit"]
    multipliers = multipliers_of(jac)
    largest = float(np.abs(multipliers).max()) if multipliers.size else None
    if use == "newton":
        # stability is a property of a fixed point: None (JSON null) when none was found
        stable = bool(multipliers.size and largest < 1.0) if converged else None
    else:
        stable = bool(converged and upper95 < 1.0)
    return {
        "method": use,
        "coordinates": co.names,
        "fixed_point": {name: float(v) for name, v in zip(co.names, x)},
        "residual": residual,
        "residual_history": history,
        "iterations": len(history),
        "converged": bool(converged),
        "floquet_multipliers": [[float(m.real), float(m.imag)] for m in multipliers],
        "max_abs_multiplier": largest,
        "max_abs_multiplier_upper95": upper95,
        "stable": stable,
        "stride_period_s": period,
        "section_modes": None if mode is None else [int(m) for m in mode],
        "discontinuous_columns": sol["discontinuous_columns"],
        # Newton's Jacobian (1e-6 steps) against one from SMOOTH_STEP steps: fewer than
        # all columns agreeing means the map jumps within that much of a scale
        "jacobian_check": {"relative_step": SMOOTH_STEP, "columns_agreeing": agreeing,
                           "columns": len(sol["x"])},
        "regression": None if fit is None else {
            "samples": fit["samples"], "spread_of_scale": spread, "misfit": fit["misfit"],
            "seed": seed},
    }


def scan(config: cfg.RunConfig, result: dict, *, coordinate: str = "q:rooty",
         offsets: np.ndarray | None = None, nthread: int = 0) -> dict:
    """The map along one coordinate around `find_periodic`'s last point: P(x) at
    offsets (in scales of the coordinate; default 41 within +-0.02) and the scaled
    residual and return time at each. Where the map jumps, the residual does."""
    config, model = prepare(config)
    co = Coordinates.of(config, model)
    x = np.array([result["fixed_point"][n] for n in co.names])
    j = co.names.index(coordinate)
    offsets = np.linspace(-0.02, 0.02, 41) if offsets is None else np.asarray(offsets)
    xs = x + np.outer(offsets * co.scale[j], np.eye(len(x))[j])
    px, times = return_map(config, xs, mode=np.array(result["section_modes"]),
                           nthread=nthread)
    return {"coordinate": coordinate, "offsets_of_scale": offsets.tolist(),
            "returns": (px - xs[len(xs) // 2]) / co.scale,
            "residual": np.linalg.norm((px - xs) / co.scale, axis=1).tolist(),
            "return_time_s": times.tolist()}


def _jacobian(p0, plus, minus, eps) -> tuple[np.ndarray, int]:
    """Finite-difference Jacobian from +- probes, robust to the map's jumps.

    The controller acts at control ticks, so a probe that moves an event across a tick
    jumps. Where the forward and backward differences agree (within 30 %) the central
    difference is used; where they do not, the smaller one (the side without the
    jump). Returns (J, number of columns that had a jump on one side).
    """
    n = len(eps)
    jac = np.zeros((n, n))
    jumps = 0
    for i in range(n):
        fwd = (plus[i] - p0) / eps[i]
        bwd = (p0 - minus[i]) / eps[i]
        if not (np.isfinite(fwd).all() and np.isfinite(bwd).all()):
            jac[:, i] = fwd if np.isfinite(fwd).all() else np.nan_to_num(bwd)
            jumps += 1
            continue
        nf, nb = np.linalg.norm(fwd), np.linalg.norm(bwd)
        if abs(nf - nb) <= 0.3 * max(nf, nb, 1e-12):
            jac[:, i] = 0.5 * (fwd + bwd)
        else:
            jac[:, i] = fwd if nf < nb else bwd
            jumps += 1
    return jac, jumps
