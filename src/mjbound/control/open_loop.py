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

from typing import Sequence

import numpy as np

from ..config import RunConfig
from ..robot.model import Layout, leg_offset
from .base import (
    PUSH_END_BIT,
    STANCE,
    SWING,
    UNLOAD,
    Controller,
    ControllerState,
    column,
    per_leg,
)
from .phase import PhaseDetector

_LIFTOFF_ANGLE, _SPRING_EXTENDED, _OTHER_TOUCHDOWN, _LEFT_GROUND, _SCUFF = (
    PUSH_END_BIT[k] for k in ("liftoff_angle", "spring_extended", "other_leg_touchdown",
                              "left_ground", "scuff"))


class OpenLoopController(Controller):
    """Constant stance torques, lift-off by angle, servo to a fixed touchdown posture."""

    name = "open-loop"

    def __init__(self, configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
        super().__init__(configs, layout, kp)
        self.hip_torque = per_leg(configs, "back_hip_torque", "front_hip_torque")
        self.knee_torque = per_leg(configs, "back_knee_torque", "front_knee_torque")
        self.liftoff_angle = per_leg(configs, "back_liftoff_angle", "front_liftoff_angle")
        self.touchdown_angle0 = per_leg(configs, "back_touchdown_angle", "front_touchdown_angle")
        self.touchdown_knee = per_leg(configs, "back_touchdown_knee", "front_touchdown_knee")
        self.swing_knee = per_leg(configs, "back_swing_knee", "front_swing_knee")
        col = lambda f: column(configs, f)  # noqa: E731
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
        self._pushes_ended = False
        return ControllerState.initial(time, detector.contact, self.touchdown_angle0)

    def reset_rows(self, ids, time, qpos, qvel, detector, state) -> None:
        # per simulation: its dither generator and its state rows (`_pushes_ended` only
        # says whether to clear push_end next tick, which is right for every row)
        for i in ids:
            self._rngs[i] = np.random.default_rng(self._dither_seeds[i])
        state.restart_rows(ids, time, detector.contact, self.touchdown_angle0)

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
        return q[:, :1] + q[:, 1:3] + leg_offset(knee, self.thigh, lower)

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
        # Which rule ended each push that ends now: a stance turning to unload (the
        # rules that hold, several at once possible), a stance lifting straight into
        # the air (left_ground), a swing meeting the ground early (scuff).
        ends = (stance & pushed) | (stance & airborne) | (swing & pushed)
        if ends.any():
            state.push_end[:] = np.where(
                swing, _SCUFF,
                np.where(airborne, _LEFT_GROUND,
                         _LIFTOFF_ANGLE * swept + _SPRING_EXTENDED * extended
                         + _OTHER_TOUCHDOWN * touchdown[:, ::-1])) * ends
        elif self._pushes_ended:
            state.push_end[:] = 0
        self._pushes_ended = bool(ends.any())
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
