"""The paper's open-loop bounding controller, as array code over a batch axis.

Per leg (index 0 back, 1 front) the controller is in one of three modes:

* STANCE starts when the phase detector reports a touchdown and the leg has swung to
  within `touchdown_window` of its touchdown angle; the hip then gets the paper's
  constant torque sweeping the leg back (tau1, tau3) and the knee the paper's
  constant torque extending it (tau2, tau4);
* UNLOAD starts when the leg angle passes the paper's lift-off angle behind the hip
  (from the ground normal, or at the hip joint with `gait.liftoff_frame=trunk`), or
  when the leg spring has extended back to its free length (the lift-off event of
  the paper's spring-leg stance model), or when the other leg touches down (per
  `gait.liftoff_on_touchdown`; default: the back leg at the front touchdown), or when
  a swinging toe scuffs the ground before it is within the touchdown window: the torques stop, the hip goes limp and
  the knee folds, until the toe leaves the ground, so that a leg never swings forward
  while it carries the body;
* SWING (flight) starts when the toe leaves the ground: a PD servo brings the leg to
  the touchdown posture, the leg angle `touchdown_angle` ahead of the vertical (the ground
  normal with `gait.touchdown_frame=ground`)
  and the knee flexed by `touchdown_knee`; until the leg is within
  `touchdown_window` of that angle the knee is folded to `swing_knee` so that the
  toe clears the ground.

Leg angle phi: the angle of the hip-to-toe line from the ground normal, positive with
the toe ahead of the hip, so phi = pitch + hip + gamma(knee, lower-link length).

Each joint has two actuators: a torque motor and a switchable spring-damper servo
(model.py). The controller sets, per tick, the servo's switch s in {0, 1} and the
motor's torque u; the joint then feels u - s (kp q + kd qdot) at every physics step,
so the servo is exact between ticks and the ticks can be slow. In swing
u = kp * target, in stance u = the paper's torque.

The controller reads state arrays and returns actuator commands; it never steps the
simulation, so `mujoco.batch` and a single MjData drive it alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .config import RunConfig
from .model import Layout
from .phase import PhaseDetector
from .speed import batch_command, batch_integral, parse, stack

#: Leg modes of the controller.
SWING, STANCE, UNLOAD = 0, 1, 2


def leg_offset(knee: np.ndarray, thigh: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """Angle gamma (rad) of the hip-to-toe line from the thigh, for a knee flexion."""
    return np.arctan2(lower * np.sin(knee), thigh + lower * np.cos(knee))


def _per_leg(configs: Sequence[RunConfig], back: str, front: str,
             section: str = "gait") -> np.ndarray:
    """(nsim, 2) [back, front] values of a pair of per-leg fields of one config section."""
    return np.array([[getattr(getattr(c, section), back), getattr(getattr(c, section), front)]
                     for c in configs])


@dataclass
class ControllerState:
    """Mutable per-simulation controller state; arrays lead with nsim.

    mode: (nsim, 2) int8, per leg SWING (0), STANCE (1) or UNLOAD (2).
    t_switch: (nsim, 2) s, when that mode last changed.
    touchdown_angle: (nsim, 2) rad, the touchdown angle the swing servo aims at (a
      speed controller rewrites it each flight).
    """

    mode: np.ndarray
    t_switch: np.ndarray
    touchdown_angle: np.ndarray


class OpenLoopController:
    """Constant stance torques, lift-off by angle, servo to a fixed touchdown posture."""

    def __init__(self, configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
        """Args:
          configs: one RunConfig per simulation (nsim).
          layout: the model's named addresses.
          kp: (nsim, 2, 2) N m/rad, each simulation's servo stiffness [leg, (hip, knee)]
            as its model holds it (`model.servo_gains`).
        """
        self.layout = layout
        self.nsim = len(configs)
        self.hip_torque = _per_leg(configs, "back_hip_torque", "front_hip_torque")
        self.knee_torque = _per_leg(configs, "back_knee_torque", "front_knee_torque")
        self.liftoff_angle = _per_leg(configs, "back_liftoff_angle", "front_liftoff_angle")
        self.touchdown_angle0 = _per_leg(configs, "back_touchdown_angle", "front_touchdown_angle")
        self.touchdown_knee = _per_leg(configs, "back_touchdown_knee", "front_touchdown_knee")
        self.swing_knee = _per_leg(configs, "back_swing_knee", "front_swing_knee")
        col = lambda f: np.array([[f(c)] for c in configs], dtype=float)  # noqa: E731
        self.thigh = col(lambda c: c.robot.thigh_length)
        self.lower0 = col(lambda c: c.robot.shank_length)
        self.window = col(lambda c: c.gait.touchdown_window)
        self.kp_hip, self.kp_knee = kp[:, :, 0], kp[:, :, 1]
        # The hip aims so that the *unfolded* leg (knee at touchdown flexion, spring at
        # rest) meets the ground at the touchdown angle.
        free_lower = col(lambda c: c.robot.spring_free_length)
        self.touchdown_offset = leg_offset(self.touchdown_knee, self.thigh, free_lower)
        self._ctrl = np.zeros((self.nsim, layout.nu))
        # Precomputed views and signs for the per-tick path.
        self._columns = np.r_[layout.pitch, layout.hip, layout.knee, layout.spring]
        self._minus_liftoff = -self.liftoff_angle
        self._rest_extension = free_lower - self.lower0
        self._spring_dof = layout.spring_dof
        self._pitch_weight = col(lambda c: float(c.gait.touchdown_frame != "trunk"))
        self._liftoff_pitch = col(lambda c: float(c.gait.liftoff_frame == "trunk"))
        # In the gravity frame a touchdown angle is measured from the vertical: uphill
        # (incline > 0) the vertical leans back from the ground normal by the incline.
        self._frame_shift = col(lambda c: -c.scenario.incline
                                if c.gait.touchdown_frame == "gravity" else 0.0)
        self._unload_extends = col(lambda c: c.gait.unload_knee == "extend").astype(bool)
        self._unload_holds = col(lambda c: c.gait.unload_knee == "hold").astype(bool)
        self._yield_to_other = np.array([[c.gait.liftoff_on_touchdown in ("on", "back"),
                                          c.gait.liftoff_on_touchdown in ("on", "front")]
                                         for c in configs])
        self._hip_stance, self._knee_stance = -self.hip_torque, -self.knee_torque
        self._hip_act, self._knee_act = layout.hip_act, layout.knee_act
        self._hip_servo, self._knee_servo = layout.hip_servo, layout.knee_servo
        self._dither = col(lambda c: c.scenario.touchdown_dither)
        self._dithering = self._dither[:, 0] > 0
        self._any_dither = bool(self._dithering.any())  # skips the per-tick check
        self._dither_seeds = [c.scenario.dither_seed for c in configs]
        self._rngs = None

    def reset(self, time: np.ndarray, detector: PhaseDetector) -> ControllerState:
        # one generator per simulation, seeded by its own config: a batch draws what
        # each of its configs draws alone
        self._rngs = [np.random.default_rng(s) for s in self._dither_seeds]
        return ControllerState(mode=np.where(detector.contact, STANCE, SWING).astype(np.int8),
                               t_switch=np.repeat(time[:, None], 2, axis=1),
                               touchdown_angle=self.touchdown_angle0.copy())

    def place_feet(self, time: np.ndarray, qpos: np.ndarray, qvel: np.ndarray,
                   lifted: np.ndarray, state: ControllerState) -> None:
        """Choose touchdown angles for the legs that just lifted off ((nsim, 2) bool).

        Open loop keeps them fixed, or with `scenario.touchdown_dither` draws both legs'
        next angles at each back lift-off (an identification input, `stride_map`);
        speed controllers override this.
        """
        if not self._any_dither:
            return
        for i in np.flatnonzero(lifted[:, 0] & self._dithering):
            draw = self._rngs[i].uniform(-1.0, 1.0, 2)
            state.touchdown_angle[i] = self.touchdown_angle0[i] + self._dither[i, 0] * draw

    def leg_angle(self, qpos: np.ndarray) -> np.ndarray:
        """(nsim, 2) rad, leg angles phi from (nsim, nq) qpos."""
        return self._leg_angle(qpos[:, self._columns])

    def _leg_angle(self, q: np.ndarray) -> np.ndarray:
        lower = self.lower0 + q[:, 5:7]
        knee = q[:, 3:5]
        return q[:, :1] + q[:, 1:3] + np.arctan2(lower * np.sin(knee),
                                                  self.thigh + lower * np.cos(knee))

    def __call__(self, time: np.ndarray, qpos: np.ndarray, qvel: np.ndarray,
                 detector: PhaseDetector, state: ControllerState) -> np.ndarray:
        """Actuator commands for one control tick.

        Args:
          time: (nsim,) s.
          qpos: (nsim, nq), qvel: (nsim, nv), the current state.
          detector: the phase detector, already updated for this tick.
          state: the controller state, updated in place.

        Returns:
          (nsim, nu) actuator commands, a buffer reused across calls.
        """
        q = qpos[:, self._columns]  # one gather: pitch, hips, knees, springs
        phi = self._leg_angle(q)
        mode = state.mode
        swing, stance = mode == SWING, mode == STANCE
        since = time[:, None] - state.t_switch
        td = state.touchdown_angle + self._frame_shift  # from the ground normal
        near = phi >= td - self.window
        landed = swing & detector.contact & (since >= detector.min_flight)
        touchdown = landed & near
        # The push ends at the paper's lift-off angle, or when the leg spring is back at
        # its free length and still extending (the lift-off event of the paper's stance
        # model; otherwise the knee torque keeps the unsprung toe pressed down). A toe
        # that scuffs the ground short of its touchdown angle unloads too: a loaded toe
        # is never dragged forward.
        extended = (q[:, 5:7] >= self._rest_extension) & (qvel[:, self._spring_dof] > 0)
        swept = phi - self._liftoff_pitch * q[:, :1] <= self._minus_liftoff
        pushed = ((stance & (swept | extended)
                   & (since >= detector.min_stance)) | (landed & ~near)
                  | (stance & self._yield_to_other & touchdown[:, ::-1]))
        airborne = ~swing & ~detector.contact
        # Priority: touchdown, then lift-off into the air, then the end of the push.
        np.putmask(mode, pushed, UNLOAD)
        np.putmask(mode, airborne, SWING)
        np.putmask(mode, touchdown, STANCE)
        # copyto broadcasts time per simulation (putmask would cycle through its values)
        np.copyto(state.t_switch, time[:, None], where=touchdown | airborne | pushed)
        self.place_feet(time, qpos, qvel, airborne, state)
        stance, swing = mode == STANCE, mode == SWING

        td = state.touchdown_angle + self._frame_shift  # place_feet may have moved it
        hip_target = td - self._pitch_weight * q[:, :1] - self.touchdown_offset
        knee_target = np.where(swing & near, self.touchdown_knee, self.swing_knee)
        ctrl = self._ctrl
        # Stance: the hip sweeps the leg back (negative), the knee extends (negative).
        ctrl[:, self._hip_act] = np.where(stance, self._hip_stance, swing * self.kp_hip * hip_target)
        # Unload: the knee folds (servo to swing_knee), holds the touchdown flexion, or
        # keeps extending like in stance (gait.unload_knee).
        pushing = stance | (self._unload_extends & (mode == UNLOAD))
        knee_target = np.where(self._unload_holds & (mode == UNLOAD), self.touchdown_knee,
                               knee_target)
        ctrl[:, self._knee_act] = np.where(pushing, self._knee_stance, self.kp_knee * knee_target)
        ctrl[:, self._knee_servo] = ~pushing
        ctrl[:, self._hip_servo] = swing
        return ctrl


class PaperPDController(OpenLoopController):
    """The paper's speed control: eq. 9 sets each leg's next touchdown angle at lift-off.

    sin(phi_td,n+1) = sin(phi_td,n) - (KP / l) (x_d - x_a) - (KD / l) (xdot_d - xdot_a)

    with x_d the integral of the commanded speed, x_a and xdot_a the trunk's position
    and speed along the ground, and l the leg's hip-to-toe length in the touchdown
    posture. The paper writes the corrections with a plus sign and says that a robot
    slower than desired gets a smaller touchdown angle; our angles are positive ahead
    of the hip (braking), so the signs here do what the paper's words say. The sine is
    clipped to the asin domain and the angle to +-speed.max_touchdown_angle.
    """

    def __init__(self, configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
        super().__init__(configs, layout, kp)
        col = lambda f: np.array([[f(c)] for c in configs], dtype=float)  # noqa: E731
        self.gain_p, self.gain_d = col(lambda c: c.speed.kp), col(lambda c: c.speed.kd)
        self.max_angle = col(lambda c: c.speed.max_touchdown_angle)
        free = col(lambda c: c.robot.spring_free_length)
        self.leg_length = np.sqrt(self.thigh ** 2 + free ** 2
                                  + 2 * self.thigh * free * np.cos(self.touchdown_knee))
        self.command_times, self.command_speeds = stack(
            [parse(c.scenario.speed_command, name="scenario.speed_command") for c in configs])
        self._rootx, self._rootx_dof = layout.rootx, layout.rootx_dof
        self._x0 = None

    def reset(self, time: np.ndarray, detector: PhaseDetector) -> ControllerState:
        self._x0 = None
        return super().reset(time, detector)

    def place_feet(self, time, qpos, qvel, lifted, state) -> None:
        if self._x0 is None:
            self._x0 = qpos[:, self._rootx].copy()
        if not lifted.any():
            return
        x_err = (self._x0 + batch_integral(self.command_times, self.command_speeds, time)
                 - qpos[:, self._rootx])[:, None]
        v_err = (batch_command(self.command_times, self.command_speeds, time)
                 - qvel[:, self._rootx_dof])[:, None]
        sine = (np.sin(state.touchdown_angle)
                - (self.gain_p * x_err + self.gain_d * v_err) / self.leg_length)
        new = np.clip(np.arcsin(np.clip(sine, -1.0, 1.0)), -self.max_angle, self.max_angle)
        np.copyto(state.touchdown_angle, new, where=lifted)


class PassiveController(OpenLoopController):
    """Zero torque on every motor: for validation (energy, drops), not a gait."""

    def __call__(self, time, qpos, qvel, detector, state) -> np.ndarray:
        return np.zeros_like(self._ctrl)


def _tracking():
    from .tracking import TrackingController  # tracking.py builds on this module

    return TrackingController


CONTROLLERS = {"open-loop": lambda: OpenLoopController, "paper-pd": lambda: PaperPDController,
               "tracking": _tracking, "passive": lambda: PassiveController}


def make_controller(configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
    """The controller all configs name (a batch runs one controller kind)."""
    kinds = {c.scenario.controller for c in configs}
    if len(kinds) != 1:
        raise ValueError(f"one batch runs one controller kind, got {sorted(kinds)}")
    return CONTROLLERS[kinds.pop()]()(configs, layout, kp)
