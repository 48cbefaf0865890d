"""The config's sections: frozen dataclasses of every field a run depends on.

Every field carries its unit, its source (the paper's table, or "ours" for what the
paper leaves open) and its valid range (`fields.spec`); searched values come from the
packaged presets (`presets`). `validate` checks a whole config.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from ..control import registry
from ..errors import ConfigError
from . import commands
from .fields import DEG, check
from .fields import spec as _f
from .presets import value as _preset
from .scenarios import SCENARIOS

_MASS_WHY = ("a body far lighter than the rest makes the equations of motion singular "
             "(MuJoCo refuses masses and inertias below 1e-15) and one far heavier is no "
             "legged robot")


@dataclass(frozen=True)
class RobotParams:
    """Physical parameters of the robot: Table 2 of the paper unless marked "ours"."""

    # Mass and inertia ranges: what MuJoCo compiles (robot/model.py apply_robot) and a
    # robot of this kind can be, 1/100 to 40x Table 2 or more; tests/test_config.py
    # builds the model at the ends.
    body_mass: float = _f(23.0, "kg", "Table 2 (mb)", 0.1, 1000.0, why=_MASS_WHY)
    thigh_mass: float = _f(0.85, "kg", "Table 2 (m1), one physical leg", 0.001, 100.0,
                           why=_MASS_WHY)
    shank_mass: float = _f(0.82, "kg", "Table 2 (m2), one physical leg", 0.001, 100.0,
                           why=_MASS_WHY)
    body_inertia: float = _f(
        1.091, "kg m^2", "Table 2 (I), pitch axis", 0.005, 1000.0,
        why="the trunk's principal inertias are 0.16 (roll), I (pitch) and I + 0.15 (yaw), "
            "and MuJoCo compiles only inertias that satisfy the triangle inequality "
            "roll + pitch >= yaw, i.e. I >= 0.005")
    thigh_inertia: float = _f(0.020, "kg m^2", "Table 2 (I1), one physical leg, about its CoM",
                              1e-6, 10.0, why=_MASS_WHY)
    shank_inertia: float = _f(0.019, "kg m^2", "Table 2 (I2), one physical leg, about the toe",
                              1e-6, 10.0, why=_MASS_WHY)
    hip_spacing: float = _f(0.8, "m", "Table 2 (2L), hip to hip", 0.1, 3.0)
    thigh_length: float = _f(0.325, "m", "Table 2 (l1)", 0.05, 1.0)
    shank_length: float = _f(0.325, "m", "Table 2 (l2), nominal lower-link length", 0.05, 1.0)
    friction: float = _f(0.35, "-", "Table 2 (mu), toe-ground Coulomb friction", 0.0, 5.0)
    spring_damping: float = _f(30.0, "N s/m", "Table 2 (b)", 0.0, 1e5)
    spring_k: float = _f(3600.0, "N/m", "Table 2 (k)", 0.0, 1e7, lo_open=True)
    spring_free_length: float = _f(
        _preset("default_gait", "robot.spring_free_length"),
        "m", "ours: l0, lower-link length at zero spring force (paper gives none)",
        0.1, 0.6)
    legs_per_lumped_leg: int = _f(
        2, "-", "ours: physical legs per sagittal leg; Table 2 masses are per physical leg, "
        "as the Lagrangian's (mb + 4 m1 + 4 m2) terms suggest", 1, 2)
    lower_link_min_length: float = _f(
        0.125, "m", "ours: the lower link's shortest length, where its spring's travel ends "
        "(a joint limit; the paper gives none)", 0.01, 0.6)
    hip_torque_limit: float = _f(
        150.0, "N m", "ours: the hips' actuator limit (actuatorfrcrange, servo and motor "
        "together; the paper gives none; the default gait's swing servo needs more than "
        "50: scripts/tools/actuator_limits.py)", 1.0, 1000.0)
    knee_torque_limit: float = _f(
        150.0, "N m", "ours: the knees' actuator limit (actuatorfrcrange, servo and motor "
        "together; the paper gives none)", 1.0, 1000.0)


@dataclass(frozen=True)
class GaitParams:
    """The open-loop bounding controller: the paper's torques and lift-off angles, our
    touchdown posture and servo."""

    back_hip_torque: float = _f(
        15.0, "N m", "paper (tau1), stance, sweeps the leg back", 0.0, 500.0)
    back_knee_torque: float = _f(30.0, "N m", "paper (tau2), stance, extends the knee", 0.0, 500.0)
    front_hip_torque: float = _f(
        25.0, "N m", "paper (tau3), stance, sweeps the leg back", 0.0, 500.0)
    front_knee_torque: float = _f(
        50.0, "N m", "paper (tau4), stance, extends the knee", 0.0, 500.0)
    back_liftoff_angle: float = _f(20 * DEG, "rad", "paper (20 deg): leg angle behind the hip "
                                   "at which stance ends", 0.0, 1.2)
    front_liftoff_angle: float = _f(25 * DEG, "rad", "paper (25 deg): leg angle behind the hip "
                                    "at which stance ends", 0.0, 1.2)
    back_touchdown_angle: float = _f(
        _preset("default_gait", "gait.back_touchdown_angle"),
        "rad", "ours (searched, preset default_gait): leg angle ahead of the hip "
                                     "at touchdown", -0.6, 0.8)
    front_touchdown_angle: float = _f(
        _preset("default_gait", "gait.front_touchdown_angle"),
        "rad", "ours (searched, preset default_gait): leg angle ahead of the hip "
                                      "at touchdown", -0.6, 0.8)
    back_touchdown_knee: float = _f(
        _preset("default_gait", "gait.back_touchdown_knee"),
        "rad", "ours (searched, preset default_gait): knee flexion at touchdown",
                                    0.0, 2.2)
    front_touchdown_knee: float = _f(
        _preset("default_gait", "gait.front_touchdown_knee"),
        "rad", "ours (searched, preset default_gait): knee flexion at touchdown",
                                     0.0, 2.2)
    back_swing_knee: float = _f(
        _preset("default_gait", "gait.back_swing_knee"),
        "rad", "ours: knee flexion early in the swing (toe "
                                "clearance)", 0.0, 2.2)
    front_swing_knee: float = _f(
        _preset("default_gait", "gait.front_swing_knee"),
        "rad", "ours: knee flexion early in the swing (toe "
                                 "clearance)", 0.0, 2.2)
    touchdown_frame: str = _f("gravity", "-", "ours: touchdown angles measured from the "
                              "vertical (gravity; on flat ground the same as ground), from "
                              "the ground normal (ground) or from the trunk normal (trunk)",
                              choices=("gravity", "ground", "trunk"))
    unload_knee: str = _f("fold", "-", "ours: the knee after the push: fold to swing_knee, "
                          "hold the touchdown flexion, or extend as in stance",
                          choices=("fold", "hold", "extend"))
    liftoff_frame: str = _f("ground", "-", "ours: the lift-off angles are leg angles from "
                            "the ground normal (ground) or from the trunk normal, i.e. "
                            "hip-joint readings (trunk)", choices=("ground", "trunk"))
    liftoff_on_touchdown: str = _f(
        "back", "-", "ours: end a leg's push when the other leg touches down, as the "
        "paper's phase sequence back stance, flight, front stance, flight implies: for both "
        "legs (on), only the back leg's push at the front touchdown (back), only the "
        "front's (front), or never (off: only at the lift-off angle or spring extension)",
        choices=("off", "on", "back", "front"))
    servo_frequency: float = _f(
        _preset("default_gait", "gait.servo_frequency"),
        "Hz", "ours: natural frequency of the flight-phase leg "
                                "servo (PD gains derive from it and the leg's inertia)", 0.5, 40.0)
    servo_damping_ratio: float = _f(0.9, "-", "ours: damping ratio of the flight servo",
                                    0.05, 3.0)
    touch_on: float = _f(20.0, "N", "ours: touch force above which a toe is in contact",
                         0.0, 1e4, lo_open=True)
    touch_off: float = _f(5.0, "N", "ours: touch force below which a toe has left the ground",
                          0.0, 1e4)
    min_stance: float = _f(0.04, "s", "ours: shortest stance accepted (gates sensor chatter)",
                           0.0, 1.0)
    min_flight: float = _f(0.04, "s", "ours: shortest flight accepted before a touchdown",
                           0.0, 1.0)
    touchdown_debounce: float = _f(0.0, "s", "ours: touch force must stay above touch_on "
                                   "this long to count (impact bounce)", 0.0, 0.1)
    liftoff_debounce: float = _f(0.010, "s", "ours: touch force must stay below touch_off "
                                 "this long to count (a sliding toe chatters)", 0.0, 0.1)
    touchdown_window: float = _f(
        _preset("default_gait", "gait.touchdown_window"),
        "rad", "ours: a touchdown counts only once the leg has "
                                 "swung within this angle of its touchdown angle", 0.0, 3.2)


@dataclass(frozen=True)
class SpeedGains:
    """Gains of the paper's foot-placement law (eqs. 8-9); the paper gives no values."""

    kp: float = _f(0.0, "m/m", "ours: position-error gain KP of eq. 9 (docs/tracking)", 0.0, 1.0)
    kd: float = _f(0.002, "m/(m/s)", "ours: speed-error gain KD of eq. 9, by trial (docs/tracking)",
                   0.0, 1.0)
    max_touchdown_angle: float = _f(0.6, "rad", "ours: eq. 9's touchdown angle is clipped to "
                                    "+-this (legs stay physical)", 0.05, 1.2)


@dataclass(frozen=True)
class TrackingGains:
    """The tracking speed controller (tracking.py): a gait library interpolated at the
    command (feedforward) and feedback on the filtered speed error; the paper has no
    such controller."""

    library: str = _f("builtin", "-", "ours: gait library, 'builtin' (the package's "
                      "control/gait_library.json) or a path")
    base: str = _f("library", "-", "ours: the robot and gait set-up a tracking run uses for "
                   "the fields its library's gaits were found on (the library file's 'base': "
                   "spring free length, servo frequency and the posture its gains refer to, "
                   "lift-off rule): the library's "
                   "(library) or this config's own (config)", choices=("library", "config"))
    command_rate: float = _f(_preset("tracking_gains", "tracking.command_rate"),
        "m/s^2", "ours: the library's feedforward follows the "
                             "command at most this fast (a step becomes a ramp)", 0.01, 100.0)
    speed_filter: float = _f(_preset("tracking_gains", "tracking.speed_filter"),
        "s", "ours: time constant of the low-pass filter on the "
                             "trunk's forward speed (about one stride)", 0.01, 5.0)
    angle_kv: float = _f(_preset("tracking_gains", "tracking.angle_kv"),
        "rad/(m/s)", "ours: feedback, touchdown angle added per m/s "
                         "of speed above the command (Raibert's k_v / l)", -1.0, 1.0)
    angle_ki: float = _f(_preset("tracking_gains", "tracking.angle_ki"),
        "rad/m", "ours: integral feedback, touchdown angle removed per "
                         "m of accumulated speed deficit", -1.0, 1.0)
    torque_kv: float = _f(_preset("tracking_gains", "tracking.torque_kv"),
        "1/(m/s)", "ours: feedback, relative stance-torque change "
                          "per m/s of speed below the command", -10.0, 10.0)
    torque_ki: float = _f(_preset("tracking_gains", "tracking.torque_ki"),
        "1/m", "ours: integral feedback, relative stance-torque "
                          "change per m of accumulated speed deficit", -10.0, 10.0)
    pitch_gain: float = _f(_preset("tracking_gains", "tracking.pitch_gain"),
        "N m/rad", "ours: stance hip torque per rad of trunk pitch "
                           "(the hips' reaction levels the trunk)", -200.0, 200.0)
    pitch_rate_gain: float = _f(_preset("tracking_gains", "tracking.pitch_rate_gain"),
        "N m s/rad", "ours: stance hip torque per rad/s of "
                                "trunk pitch rate (reaction damps the pitch)", -50.0, 50.0)
    back_touchdown_pitch_gain: float = _f(0.0, "rad/rad", "ours: the back leg's touchdown "
                                          "angle, set through its swing, adds this per rad "
                                          "of trunk pitch (continuous foot placement)",
                                          -3.0, 3.0)
    front_touchdown_pitch_gain: float = _f(0.0, "rad/rad", "ours: the same for the front "
                                           "leg", -3.0, 3.0)
    back_touchdown_pitch_rate_gain: float = _f(0.0, "rad/(rad/s)", "ours: the back leg's "
                                               "touchdown angle adds this per rad/s of trunk "
                                               "pitch rate", -1.0, 1.0)
    front_touchdown_pitch_rate_gain: float = _f(0.0, "rad/(rad/s)", "ours: the same for the "
                                                "front leg", -1.0, 1.0)
    back_thrust_gain: float = _f(0.0, "1/(m/s)", "ours: hop regulation, the back stance's "
                                 "knee torque is scaled by 1 + this (v_td + back_landing_speed), "
                                 "v_td the hip's velocity normal to the ground at touchdown",
                                 -5.0, 5.0)
    front_thrust_gain: float = _f(0.0, "1/(m/s)", "ours: the same for the front stance",
                                  -5.0, 5.0)
    back_landing_speed: float = _f(0.5, "m/s", "ours: the back hip's downward speed at "
                                   "touchdown that hop regulation aims at", 0.0, 3.0)
    front_landing_speed: float = _f(0.5, "m/s", "ours: the same for the front hip", 0.0, 3.0)
    integral_limit: float = _f(1.0, "m", "ours: clip of the accumulated speed deficit "
                               "(anti-windup)", 0.0, 10.0)
    torque_scale_limits: float = _f(2.0, "-", "ours: feedback keeps the stance torques "
                                    "within [1/this, this] times the library's", 1.0, 10.0)
    slope_compensation: float = _f(1.0, "-", "ours: share of the gravity component along "
                                   "the slope that the stance hips add as torque", 0.0, 3.0)


def _b(name: str) -> float:
    return _preset("bound_gains", f"bound.{name}")


@dataclass(frozen=True)
class BoundGains:
    """The bound controller (control/bound.py), the default of every speed command: one
    stance-end rule, a latched thrust set by the hip's ballistic apex, neutral-point foot
    placement and a stance pitch servo, every mode change dated within its tick;
    searched values from the packaged preset, the builtin schedule's 1.0 m/s set
    (docs/bound.md). The paper has no such controller."""

    touchdown_knee: float = _f(_b("touchdown_knee"), "rad", "ours (searched): knee flexion "
                               "at touchdown, held through stance", 0.0, 2.5)
    swing_knee: float = _f(_b("swing_knee"), "rad", "ours (searched): knee fold in swing, "
                           "until the leg is within touchdown_window of its touchdown angle",
                           0.0, 2.8)
    touchdown_window: float = _f(_b("touchdown_window"), "rad", "ours (searched): a swing leg "
                                 "extends its knee, and a contact counts as touchdown, within "
                                 "this angle of the touchdown angle", 0.0, 3.2)
    min_swing: float = _f(_b("min_swing"), "s", "ours (searched): shortest swing before the "
                          "knee extends for landing", 0.0, 1.0)
    retract_time: float = _f(_b("retract_time"), "s", "ours (searched): after lift-off the hip "
                             "only damps for this long while the knee folds (the toe clears)",
                             0.0, 1.0)
    swing_hip_kp: float = _f(_b("swing_hip_kp"), "N m/rad", "ours (searched): swing hip "
                             "stiffness toward the touchdown posture", 0.0, 5000.0)
    swing_hip_kd: float = _f(10.0, "N m s/rad", "ours: swing hip damping", 0.0, 500.0)
    swing_hip_rate_gain: float = _f(0.0, "-", "ours: the swing hip's damping acts on its "
                                    "rate plus this times the pitch rate (its target turns "
                                    "with the trunk); 0: on its rate alone", 0.0, 2.0)
    swing_knee_kp: float = _f(_b("swing_knee_kp"), "N m/rad", "ours (searched): swing knee "
                              "stiffness", 0.0, 5000.0)
    swing_knee_kd: float = _f(8.0, "N m s/rad", "ours: swing knee damping", 0.0, 500.0)
    stance_knee_kp: float = _f(_b("stance_knee_kp"), "N m/rad", "ours (searched): stance knee "
                               "stiffness about its posture (thrust: the posture extends)",
                               0.0, 10000.0)
    stance_knee_kd: float = _f(10.0, "N m s/rad", "ours: stance knee damping", 0.0, 500.0)
    back_thrust: float = _f(_b("back_thrust"), "rad", "ours (searched): the back stance "
                            "knee's nominal extension while its spring extends (Raibert's "
                            "thrust)", 0.0, 2.5)
    front_thrust: float = _f(_b("front_thrust"), "rad", "ours (searched): the same for the "
                             "front stance", 0.0, 2.5)
    thrust_limit: float = _f(_b("thrust_limit"), "rad", "ours (searched): the thrust is "
                             "clipped to [0, this]", 0.0, 2.5)
    apex_height: float = _f(_b("apex_height"), "m", "ours (searched): the hip's ballistic "
                            "apex height the thrust regulates (hop energy)", 0.2, 1.5)
    apex_gain: float = _f(_b("apex_gain"), "rad/m", "ours (searched): thrust added per m of "
                          "apex below apex_height, set at each touchdown", 0.0, 50.0)
    speed_gain: float = _f(_b("speed_gain"), "m/(m/s)", "ours (searched): Raibert's k_v, toe "
                           "placed this far ahead of the neutral point per m/s above the "
                           "command", -1.0, 1.0)
    speed_filter: float = _f(0.15, "s", "ours: time constant of the forward-speed filter",
                             0.001, 5.0)
    stance_time_guess: float = _f(0.15, "s", "ours: the stance time the neutral point uses "
                                  "before a stance is measured", 0.01, 1.0)
    stance_time_filter: float = _f(0.3, "-", "ours: low-pass weight of each measured stance "
                                   "time in the neutral point's estimate", 0.0, 1.0)
    min_touchdown_angle: float = _f(-0.25, "rad", "ours: the placement is clipped below at "
                                    "this touchdown angle", -1.2, 1.2)
    max_touchdown_angle: float = _f(0.6, "rad", "ours: and above at this", -1.2, 1.2)
    min_stance: float = _f(0.04, "s", "ours: shortest stance before its end rule may act",
                           0.0, 1.0)
    stance_limit: float = _f(1.5, "-", "ours: a stance the spring has not ended ends after "
                             "this many of the leg's measured stance times (push_end "
                             "'overdue'); 0: never", 0.0, 10.0)
    pitch_kp: float = _f(_b("pitch_kp"), "N m/rad", "ours (searched): stance hip torque per "
                         "rad of trunk pitch (the reaction pitches the trunk back)",
                         -500.0, 500.0)
    pitch_kd: float = _f(_b("pitch_kd"), "N m s/rad", "ours (searched): stance hip torque per "
                         "rad/s of trunk pitch rate", -100.0, 100.0)
    back_sweep_torque: float = _f(_b("back_sweep_torque"), "N m", "ours (searched): the back "
                                  "stance hip's feed-forward torque (negative sweeps the leg "
                                  "back)", -200.0, 200.0)
    front_sweep_torque: float = _f(_b("front_sweep_torque"), "N m", "ours (searched): the same "
                                   "for the front stance hip", -200.0, 200.0)
    sweep_speed_gain: float = _f(_b("sweep_speed_gain"), "N m/(m/s)", "ours (searched): "
                                 "stance hip torque added per m/s of forward speed above the "
                                 "command (positive: a deficit sweeps the legs back harder)",
                                 -500.0, 500.0)
    sweep_integral_gain: float = _f(_b("sweep_integral_gain"), "N m/m", "ours (searched): "
                                    "stance hip torque added per m of accumulated speed "
                                    "excess (integral feedback)", -500.0, 500.0)
    speed_integral_limit: float = _f(0.12, "m", "ours: clip of the accumulated speed "
                                     "excess (anti-windup, so that a shove cannot wind it "
                                     "up; each schedule point sets the clip its search ran "
                                     "under: docs/bound.md)", 0.0, 10.0)
    schedule: str = _f("builtin", "-", "ours: gain schedule, 'builtin' "
                       "(control/bound_schedule.json), 'none' (the fields here, at every "
                       "command) or a path: the searched fields found for several commands "
                       "and inclines, interpolated at the ramped command and "
                       "scenario.incline; the fields it sets replace this section's")
    command_rate: float = _f(1.0, "m/s^2", "ours: the laws and the schedule follow the "
                             "command at most this fast, from the speed the run starts at "
                             "(a start away from the command, and a step, become a ramp)",
                             0.01, 100.0)
    hip_torque_limit: float = _f(150.0, "N m", "ours: the hips' torque this controller "
                                 "commands at most (the model's actuatorfrcrange, "
                                 "robot.hip_torque_limit, bounds it too); the builtin "
                                 "schedule's sets choose the limit they were searched "
                                 "under: 50 at 0.5 m/s, 150 from 1.0 m/s",
                                 1.0, 1000.0)
    knee_torque_limit: float = _f(150.0, "N m", "ours: the same for the knees; the builtin "
                                  "schedule's sets choose 100 at 0.5 m/s, 150 from "
                                  "1.0 m/s", 1.0, 1000.0)


@dataclass(frozen=True)
class SolverOptions:
    """Numerical options of the engine and the control loop."""

    timestep: float = _f(0.00025, "s", "ours: physics step (two per floor time constant, "
                         "MuJoCo's minimum; the contact's convergence: mjbound validate; "
                         "docs/floor.md)",
                         1e-5, 0.01)
    control_period: float = _f(0.005, "s", "ours: controller tick (200 Hz; the servo itself "
                               "acts at every physics step), a multiple of timestep",
                               1e-5, 0.1)
    integrator: str = _f("rk4", "-", "ours: MuJoCo integrator (rk4 keeps momentum in flight; "
                         "docs/results.md)",
                         choices=("euler", "implicit", "implicitfast", "rk4"))
    contact_impedance: str = _f(
        "continuous", "-", "ours: contact (and by default joint-limit) impedance at zero distance: "
        "MuJoCo's default solimp (mujoco: 0.9 at zero distance; the toe chatters at the "
        "step's scale) or rising from zero over solver.contact_width (continuous: a toe's "
        "force grows from zero with its penetration and converges with the step; the foot "
        "pad, docs/analysis/foot_pad.json; docs/floor.md)",
        choices=("mujoco", "continuous"))
    limit_impedance: str = _f(
        "mujoco", "-", "ours: joint-limit impedance at zero distance: as the contacts' "
        "(contact: solver.contact_impedance), MuJoCo's default (mujoco) or continuous; the "
        "foot pad keeps MuJoCo's at the knees' and lower links' limits (docs/floor.md)",
        choices=("contact", "mujoco", "continuous"))
    contact_width: float = _f(0.002, "m", "ours: penetration over which a continuous contact's "
                              "impedance rises to 0.95 (the foot pad's soft layer)", 1e-5, 0.01)
    floor_timeconst: float = _f(0.0005, "s", "ours: time constant of the toe-ground contact "
                                "(solref, at least two timesteps; keeps the toes within 3 mm: "
                                "docs/floor.md)", 1e-4, 0.05)
    floor_dampratio: float = _f(1.0, "-", "ours: damping ratio of the toe-ground contact "
                                "(solref; 1 critical, no bounce)", 0.1, 5.0)
    impratio: float = _f(1.0, "-", "ours: MuJoCo's ratio of the friction's impedance to "
                         "the normal's (elliptic cones; opt.impratio): above 1 the foot "
                         "pad's loaded toe creeps less, though it still slides at the "
                         "friction cone's edge (docs/analysis/toe_slip.json; "
                         "docs/floor.md)", 1.0, 1000.0)


@dataclass(frozen=True)
class Scenario:
    """What is run: duration, ground, controller and start."""

    name: str = _f("open-loop", "-", "scenario preset (config.scenarios)",
                   choices=tuple(SCENARIOS))
    duration: float = _f(10.0, "s", "paper: 10 s runs", 0.0, 3600.0, lo_open=True)
    incline: float = _f(0.0, "rad", "paper: 0 or 0.1 rad; uphill positive", -0.4, 0.4)
    controller: str = _f("open-loop", "-", "controller, by its registered name "
                         "(mjbound.control.registry)", choices=registry.names)
    speed_command: str = _f("", "m/s", "forward-speed command: '' none, '2.0' constant, "
                            "'2.5@0,1.6@6.2' piecewise (SPEED@TIME, paper's schedule)")
    initial_speed: float = _f(1.5, "m/s", "ours: forward speed at t = 0 (Table 1 gives only "
                              "positions)", -5.0, 5.0)
    initial_pitch_rate: float = _f(1.0, "rad/s", "ours: pitch rate at t = 0, nose up positive, "
                                   "so that the back legs land first and a bound (not a "
                                   "pronk) starts", -10.0, 10.0)
    initial_height: float = _f(0.0, "m", "ours: drop height of the toes above the ground at "
                               "t = 0 (0: Table 1's start, toes on the ground)", 0.0, 1.0)
    initial_knee: float = _f(0.0, "rad", "ours: knee flexion at t = 0 (0: Table 1's pose, "
                             "straight legs 0.65 m; otherwise both knees flexed by this, the "
                             "legs vertical and the springs at their free length)", 0.0, 2.5)
    push_time: float = _f(0.0, "s", "ours: when a push (push_speed) is applied to the trunk",
                          0.0, 3600.0)
    push_speed: float = _f(0.0, "m/s", "ours: the push, a sudden change of the trunk's forward "
                           "velocity along the ground at push_time (0: no push)", -5.0, 5.0)
    push_vertical_speed: float = _f(0.0, "m/s", "ours: the push's change of the trunk's "
                                    "velocity normal to the ground", -5.0, 5.0)
    touchdown_dither: float = _f(0.0, "rad", "ours: system identification (open loop "
                                 "only): at each back lift-off both legs' next touchdown "
                                 "angles are drawn uniformly within +-this of their "
                                 "defaults (0: none)", 0.0, 0.3)
    dither_seed: int = _f(0, "-", "ours: seed of the touchdown dither (a config gives the "
                          "same draws alone or in a batch)", 0, 2 ** 31 - 1)
    max_pitch: float = _f(1.0, "rad", "ours: |pitch| beyond which the robot has fallen",
                          0.1, 3.2)
    min_height: float = _f(0.3, "m", "ours: trunk height above the ground below which the "
                           "robot has fallen", 0.0, 1.0)


@dataclass(frozen=True)
class RunConfig:
    """Everything one simulation depends on; equal configs give bit-identical logs."""

    robot: RobotParams = field(default_factory=RobotParams)
    gait: GaitParams = field(default_factory=GaitParams)
    speed: SpeedGains = field(default_factory=SpeedGains)
    tracking: TrackingGains = field(default_factory=TrackingGains)
    bound: BoundGains = field(default_factory=BoundGains)
    solver: SolverOptions = field(default_factory=SolverOptions)
    scenario: Scenario = field(default_factory=Scenario)

    def __post_init__(self) -> None:
        validate(self)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return dataclasses.asdict(self)

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return int(round(self.solver.control_period / self.solver.timestep))


SECTIONS = {f.name: f.type for f in dataclasses.fields(RunConfig)}


def validate(config: RunConfig) -> None:
    """Raise ConfigError naming the first field whose value is invalid."""
    for section in SECTIONS:
        obj = getattr(config, section)
        for f in dataclasses.fields(obj):
            check(section, f, getattr(obj, f.name))
    ratio = config.solver.control_period / config.solver.timestep
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigError(f"solver.control_period = {config.solver.control_period!r} must be a "
                          f"whole multiple of solver.timestep = {config.solver.timestep!r}")
    commands.parse(config.scenario.speed_command, name="scenario.speed_command")
    if config.scenario.touchdown_dither > 0 and config.scenario.controller != "open-loop":
        raise ConfigError(f"scenario.touchdown_dither = {config.scenario.touchdown_dither!r} "
                          "needs scenario.controller = 'open-loop' (the speed controllers "
                          f"choose the touchdown angles), got {config.scenario.controller!r}")
    if config.solver.floor_timeconst < 2 * config.solver.timestep - 1e-12:
        raise ConfigError(f"solver.floor_timeconst = {config.solver.floor_timeconst!r} must be at "
                          f"least two timesteps (2 x solver.timestep = "
                          f"{2 * config.solver.timestep!r} s): MuJoCo would raise it to that")
    if config.robot.lower_link_min_length >= config.robot.spring_free_length:
        raise ConfigError(f"robot.lower_link_min_length = {config.robot.lower_link_min_length!r} "
                          "must be below robot.spring_free_length = "
                          f"{config.robot.spring_free_length!r} (the spring needs travel)")
    if config.gait.touch_off > config.gait.touch_on:
        raise ConfigError(f"gait.touch_off = {config.gait.touch_off!r} must not exceed "
                          f"gait.touch_on = {config.gait.touch_on!r} (hysteresis)")
