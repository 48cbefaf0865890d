"""The stride-to-stride map as a per-stride controller would see it, identified from logs.

A per-stride speed controller decides, once per stride, the next touchdown angles from
the state it measures. How well any such controller can do is bounded by two figures
of the map from one back lift-off to the next:

* its *authority*: how much a stride's mean forward speed changes per radian of the
  touchdown angles chosen at the lift-off that starts it;
* its *predictability*: how much of the stride's mean speed a model of the state at
  that lift-off and the chosen angles explains (linear least squares, and k nearest
  neighbours as a check that owes nothing to a model's form). What it leaves is
  beyond the controller's reach: even a controller that knew the model exactly and
  could set the angles freely would see strides scatter by that much.

Samples come from open-loop runs with `scenario.touchdown_dither` (random angles drawn
at each back lift-off, recorded in the log's `touchdown_angle`), so both figures are
read from logs any run writes. Models are scored on runs they were not fitted on.

The map's branches: each stance ends by whichever of the controller's rules comes
first (the controller records which: `metrics.push_ends`); a gait that changes rule
from stride to stride hops between branches of the map, and only gaits that keep one rule are regular (docs/analysis).
Every run records the rules per stride (strides.csv `*_push_end`) and their
consistency (summary `push_end_consistency`).
"""

from __future__ import annotations

from math import erf, sqrt

import numpy as np

from .. import config as cfg
from ..control.base import SWING
from ..metrics.push_ends import push_ends
from ..metrics.summary import TRACKING_TOLERANCE
from ..robot.model import Layout, build_model
from ..sim.batch import run_batch
from ..sim.run import run


def liftoff_strides(log: dict[str, np.ndarray], *, rootx: int = 0, skip: int = 3
                    ) -> dict[str, np.ndarray]:
    """Samples of the lift-off-to-lift-off map from one log.

    Stride j runs from the j-th back lift-off (the back leg's controller mode turning
    to swing) to the next. Args: rootx, the forward position's column of qpos (dropped:
    the map does not depend on it); skip, strides left out at the start (the drop).

    Returns {"x": (n, nq - 1 + nv) state at the lift-off, "u": (n, 2) touchdown angles
    (back, front) chosen there, "speed": (n,) m/s mean forward speed of the centre of
    mass over the stride, "period": (n,) s, "t": (n,) s, when the stride starts}.
    """
    mode = log["leg_mode"][:, 0]
    lifts = np.flatnonzero((mode[1:] == SWING) & (mode[:-1] != SWING)) + 1
    lifts = lifts[skip:]
    if lifts.size < 2:
        empty = np.zeros((0,))
        return {"x": np.zeros((0, log["qpos"].shape[1] - 1 + log["qvel"].shape[1])),
                "u": np.zeros((0, 2)), "speed": empty, "period": empty, "t": empty}
    i0, i1 = lifts[:-1], lifts[1:]
    t = log["time"]
    keep = np.arange(log["qpos"].shape[1]) != rootx
    period = t[i1] - t[i0]
    return {"x": np.c_[log["qpos"][i0][:, keep], log["qvel"][i0]],
            "u": log["touchdown_angle"][i0].copy(),
            "speed": (log["com"][i1, 0] - log["com"][i0, 0]) / period,
            "period": period, "t": t[i0]}


ANGLE_SCALE = 0.05  # rad: a touchdown angle's weight against one standard deviation
#                    of a state coordinate in the nearest-neighbour distance


def _standardiser(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    sd = x.std(axis=0)
    return x.mean(axis=0), np.where(sd > 0, sd, 1.0)


def design(x: np.ndarray, u: np.ndarray, x_mean: np.ndarray, x_scale: np.ndarray
           ) -> np.ndarray:
    """Regressors: 1, the standardised state, the angles u."""
    return np.hstack([np.ones((len(x), 1)), (x - x_mean) / x_scale, u])


def linear_model(train: dict[str, np.ndarray], ridge: float = 1e-6) -> dict[str, np.ndarray]:
    """Least squares speed = c0 + a . z + b . u, z the standardised state."""
    x_mean, x_scale = _standardiser(train["x"])
    a = design(train["x"], train["u"], x_mean, x_scale)
    # ridge keeps collinear state columns (the section fixes a combination) harmless
    coef = np.linalg.solve(a.T @ a + ridge * len(a) * np.eye(a.shape[1]), a.T @ train["speed"])
    return {"x_mean": x_mean, "x_scale": x_scale, "c0": coef[0], "a": coef[1:-2],
            "b": coef[-2:]}


def predict(model: dict[str, np.ndarray], x: np.ndarray, u: np.ndarray) -> np.ndarray:
    z = (x - model["x_mean"]) / model["x_scale"]
    return model["c0"] + z @ model["a"] + u @ model["b"]


def nearest_neighbours(train: dict[str, np.ndarray], x: np.ndarray, u: np.ndarray,
                       k: int = 5, chunk: int = 256) -> np.ndarray:
    """Mean speed of the k training strides nearest in (standardised state, angles)."""
    x_mean, x_scale = _standardiser(train["x"])
    ref = np.c_[(train["x"] - x_mean) / x_scale, train["u"] / ANGLE_SCALE]
    query = np.c_[(x - x_mean) / x_scale, u / ANGLE_SCALE]
    out = np.empty(len(query))
    for i in range(0, len(query), chunk):
        d = ((query[i:i + chunk, None, :] - ref[None]) ** 2).sum(axis=-1)
        nearest = np.argpartition(d, k - 1, axis=1)[:, :k]
        out[i:i + chunk] = train["speed"][nearest].mean(axis=1)
    return out


def fit(train: dict[str, np.ndarray], test: dict[str, np.ndarray], *,
        method: str = "linear", k: int = 5) -> dict[str, float]:
    """A model of a stride's mean speed from (x, u) fitted on `train`, scored on `test`
    (different runs): "linear" least squares or "neighbours" (k nearest).

    Returns the held-out residual's standard deviation (m/s) and its share of the mean
    speed, the share of variance explained on the held-out strides (r2), and for the
    linear model the authority: d speed / d angle (m/s per rad), back and front legs.
    """
    y = test["speed"]
    if method == "linear":
        model = linear_model(train)
        pred = predict(model, test["x"], test["u"])
        extra = {"parameters": int(model["a"].size + 3),
                 "authority_back_mps_per_rad": float(model["b"][0]),
                 "authority_front_mps_per_rad": float(model["b"][1])}
    elif method == "neighbours":
        pred = nearest_neighbours(train, test["x"], test["u"], k)
        extra = {"neighbours": k}
    else:
        raise ValueError(f"method {method!r}: choose linear or neighbours")
    resid = y - pred
    return {"method": method, "n_train": int(len(train["speed"])), "n_test": int(len(y)),
            **extra,
            "speed_mean_mps": float(y.mean()), "speed_std_mps": float(y.std()),
            "residual_std_mps": float(resid.std()),
            "residual_share": float(resid.std() / abs(y.mean())),
            "r2": float(1.0 - resid.var() / y.var()),
            "predicted": pred, "observed": y}


def identify(base, *, runs: int = 16, dither: float = 0.08, nthread: int = 0,
             progress=None) -> tuple[dict, list[dict], dict]:
    """Authority and predictability of `base`'s open-loop gait, from one batch of
    `runs` runs with `scenario.touchdown_dither = dither` (seeds 0..runs-1): even runs
    fit, odd runs score.

    Returns (report: runs, duration, dither, statuses, and per model ("linear",
    "neighbours") the `fit` figures plus `best_share_within_10pct`; the linear fits
    and the held-out predictions (fit's full output); the pooled training samples).
    """
    if runs < 2:
        raise cfg.ConfigError(f"runs = {runs} must be at least 2 (even runs fit, odd score)")
    if base.scenario.controller != "open-loop":
        raise cfg.ConfigError("the stride map is identified on the open-loop controller, "
                              f"got scenario.controller = {base.scenario.controller!r}")
    configs = [cfg.replace(base, {"scenario.touchdown_dither": dither,
                                  "scenario.dither_seed": s}) for s in range(runs)]
    results = run_batch(configs, nthread=nthread, progress=progress)
    rootx = Layout.of(build_model(configs[0])).rootx
    samples = [liftoff_strides(r.log, rootx=rootx) for r in results]
    train, test = pooled(samples[0::2]), pooled(samples[1::2])
    if len(train["speed"]) < 10 or len(test["speed"]) < 10:
        raise cfg.ConfigError(f"{len(train['speed'])} + {len(test['speed'])} strides are "
                              "too few to fit: run longer or more runs")
    fits = [fit(train, test, method="linear"), fit(train, test, method="neighbours")]
    status = [r.summary["status"] for r in results]
    report = {"runs": runs, "duration_s": base.scenario.duration, "dither_rad": dither,
              "statuses": {s: status.count(s) for s in sorted(set(status))},
              "models": [{k: v for k, v in f.items() if k not in ("predicted", "observed")}
                         | {"best_share_within_10pct": share_within(f["residual_share"],
                                                                    TRACKING_TOLERANCE)}
                         for f in fits]}
    return report, fits, train


def describe(model: dict) -> str:
    """One line for one of `identify`'s models: residual, r2, authority, best share."""
    auth = (f"; authority back {model['authority_back_mps_per_rad']:.2f}, front "
            f"{model['authority_front_mps_per_rad']:.2f} m/s per rad"
            if model["method"] == "linear" else "")
    return (f"{model['method']:10s} held-out residual {model['residual_std_mps']:.3f} m/s "
            f"({100 * model['residual_share']:.1f} % of {model['speed_mean_mps']:.2f} m/s), "
            f"r2 {model['r2']:.2f}{auth}; at best "
            f"{100 * model['best_share_within_10pct']:.0f} % of strides within 10 % of a "
            "command")


def pooled(samples: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """One sample set from several runs' `liftoff_strides`."""
    return {k: np.concatenate([s[k] for s in samples]) for k in samples[0]}


def share_within(residual_share: float, tolerance: float) -> float:
    """Share of strides within +-tolerance of their target if the residual is normal
    with that relative standard deviation: the best any per-stride controller built on
    the model can do."""
    return erf(tolerance / (residual_share * sqrt(2.0)))


def report(config, *, runs: int = 16, dither: float = 0.08, nthread: int = 0,
           progress=None) -> dict:
    """`identify`'s report for config plus "undithered": the plain run's status, speed,
    regularity and push ends (counted over the strides its summary's
    push_end_consistency covers)."""
    if not 0 < dither <= 0.3:
        raise cfg.ConfigError(f"dither = {dither!r} must be in (0, 0.3] rad")
    out, _, _ = identify(config, runs=runs, dither=dither, nthread=nthread,
                         progress=progress)
    plain = run(config)
    ends = push_ends(plain.log, after=plain.summary["t_end_s"] / 4)
    out["undithered"] = {k: plain.summary[k] for k in (
        "status", "mean_speed_mps", "stride_period_cv", "stride_speed_cv",
        "push_end_consistency")} | {"push_ends": ends}
    return out


def describe_undithered(undithered: dict) -> str:
    """One line on the undithered run of `report`."""
    u, ends = undithered, undithered["push_ends"]
    consistency = u["push_end_consistency"]
    return (f"without dither: {u['status']}, {u['mean_speed_mps']:.2f} m/s, push-end "
            f"consistency {'-' if consistency is None else f'{consistency:.2f}'} ("
            + "; ".join(f"{leg}: " + ", ".join(f"{k} {v}" for k, v in c.items()
                                               if v and k != "stances")
                        + f" of {c['stances']}" for leg, c in ends.items()) + ")")
