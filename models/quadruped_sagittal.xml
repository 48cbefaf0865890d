<!--
  Sagittal-plane bounding quadruped with compliant legs, after
  K. Ganesh Kumar and P. M. Pathak, Robotics and Autonomous Systems 61 (2013) 221-228.

  Conventions (see models/README.md):
  * x points forward along the ground, z along the ground normal, y out of the page
    away from the side camera.  Every hinge turns about -y, so a positive angle is
    counter-clockwise in the side view: positive pitch is nose up, a positive hip angle
    swings the toe forward, a positive knee angle folds the shank (flexion).
  * The ground and the robot live in the static body "slope"; tilting it (the
    simulator sets body_quat at run time) tilts the ground, the planar root and the
    side camera together, so rootx/rootz are always along/normal to the ground.
  * Each sagittal leg lumps two physical legs: masses and inertias are twice Table 2's
    (mjbound.config.RobotParams.legs_per_lumped_leg); the simulator rewrites them from
    its configuration, these numbers are the defaults.
-->
<mujoco model="quadruped_sagittal">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.00025" integrator="RK4" cone="elliptic"/>

  <visual>
    <global offwidth="1280" offheight="720" azimuth="90" elevation="-10"/>
    <quality shadowsize="2048"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45"/>
  </visual>

  <default>
    <default class="robot">
      <joint damping="0" armature="0"/>
      <geom contype="0" conaffinity="0" group="1"/>
      <!-- actuatorfrcrange is the motor's torque limit: it clamps the sum of the joint's
           two actuators (feed-forward motor + switchable servo). -->
      <default class="hip">
        <joint type="hinge" axis="0 -1 0" range="-1.6 1.6" actuatorfrcrange="-150 150"/>
      </default>
      <default class="knee">
        <!-- 0 is a straight leg; the limit at 0 stops hyperextension. -->
        <joint type="hinge" axis="0 -1 0" range="0 2.4" solreflimit="0.004 1"
               actuatorfrcrange="-150 150"/>
      </default>
      <default class="spring">
        <!-- qpos is the lower link's extension beyond the nominal l2 = 0.325 m. -->
        <joint type="slide" axis="0 0 -1" stiffness="3600" damping="30" springref="0"
               range="-0.2 0.05" solreflimit="0.004 1"/>
      </default>
      <default class="visual">
        <geom type="capsule" density="0"/>
      </default>
      <default class="collision">
        <!-- priority 1 outranks the ground's 0: a contact with the ground takes the robot
             geom's solref, solimp, friction and condim whole (a toe's: the floor). -->
        <geom contype="2" conaffinity="1" group="3" density="0" priority="1"
              solimp="0.0001 0.95 0.002 0.5 2"/>
        <default class="foot">
          <geom type="sphere" size="0.015" friction="0.35 0.005 0.0001" condim="3"
                solref="0.0005 1" rgba="0.2 0.2 0.2 1" group="1"/>
        </default>
      </default>
      <default class="motor">
        <!-- Torque channel: stance torque, or the servo's feed-forward kp * target. -->
        <motor ctrlrange="-2000 2000"/>
      </default>
      <default class="servo">
        <!-- Switchable joint spring-damper: force = ctrl * (-kp q - kd qdot), ctrl in
             [0, 1]; with the motor's kp * target it is a PD servo evaluated at every
             physics step. kp and kd are rewritten from the gait configuration. -->
        <general gaintype="affine" gainprm="0 -100 -5" biastype="none" ctrlrange="0 1"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="64" height="64"
             rgb1="0.32 0.36 0.40" rgb2="0.24 0.27 0.30"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0.05"/>
    <material name="trunk" rgba="0.85 0.45 0.15 1"/>
    <material name="back_leg" rgba="0.2 0.45 0.8 1"/>
    <material name="front_leg" rgba="0.25 0.7 0.35 1"/>
    <texture name="skybox" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.85" rgb2="0.1 0.12 0.15"
             width="128" height="128"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 -4 6" dir="0 0.55 -0.8" directional="true"/>
    <body name="slope">
      <geom name="ground" type="plane" size="0 0 0.05" material="grid" friction="0.35 0.005 0.0001"
            contype="1" conaffinity="2" condim="3"/>
      <camera name="side" pos="2 -4.5 0.6" xyaxes="1 0 0 0 0.1 1" fovy="45"/>

      <body name="trunk" pos="0 0 0.665" childclass="robot">
        <camera name="track" mode="trackcom" pos="0 -2.6 0.15" xyaxes="1 0 0 0 0.05 1" fovy="50"/>
        <joint name="rootx" type="slide" axis="1 0 0"/>
        <joint name="rootz" type="slide" axis="0 0 1"/>
        <joint name="rooty" type="hinge" axis="0 -1 0"/>
        <inertial pos="0 0 0" mass="23" diaginertia="0.15 1.091 1.15"/>
        <geom name="trunk_visual" class="visual" type="box" size="0.45 0.1 0.05" material="trunk"/>
        <geom name="trunk_collision" class="collision" type="box" size="0.45 0.1 0.05"/>
        <site name="imu" pos="0 0 0" size="0.01"/>

        <body name="back_thigh" pos="-0.4 0 0">
          <joint name="back_hip" class="hip"/>
          <inertial pos="0 0 -0.1625" mass="1.7" diaginertia="0.04 0.04 0.004"/>
          <geom name="back_thigh_visual" class="visual" fromto="0 0 0 0 0 -0.325" size="0.025"
                material="back_leg"/>
          <geom name="back_knee_visual" class="visual" type="sphere" pos="0 0 -0.325" size="0.035"
                material="back_leg"/>
          <body name="back_shank" pos="0 0 -0.325">
            <joint name="back_knee" class="knee"/>
            <joint name="back_spring" class="spring"/>
            <inertial pos="0 0 -0.325" mass="1.64" diaginertia="0.038 0.038 0.004"/>
            <geom name="back_shank_visual" class="visual" fromto="0 0 0 0 0 -0.325" size="0.017"
                  material="back_leg"/>
            <geom name="back_toe" class="foot" pos="0 0 -0.325"/>
            <site name="back_toe" pos="0 0 -0.325" size="0.02"/>
          </body>
        </body>

        <body name="front_thigh" pos="0.4 0 0">
          <joint name="front_hip" class="hip"/>
          <inertial pos="0 0 -0.1625" mass="1.7" diaginertia="0.04 0.04 0.004"/>
          <geom name="front_thigh_visual" class="visual" fromto="0 0 0 0 0 -0.325" size="0.025"
                material="front_leg"/>
          <geom name="front_knee_visual" class="visual" type="sphere" pos="0 0 -0.325" size="0.035"
                material="front_leg"/>
          <body name="front_shank" pos="0 0 -0.325">
            <joint name="front_knee" class="knee"/>
            <joint name="front_spring" class="spring"/>
            <inertial pos="0 0 -0.325" mass="1.64" diaginertia="0.038 0.038 0.004"/>
            <geom name="front_shank_visual" class="visual" fromto="0 0 0 0 0 -0.325" size="0.017"
                  material="front_leg"/>
            <geom name="front_toe" class="foot" pos="0 0 -0.325"/>
            <site name="front_toe" pos="0 0 -0.325" size="0.02"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="back_hip" class="motor" joint="back_hip"/>
    <motor name="back_knee" class="motor" joint="back_knee"/>
    <motor name="front_hip" class="motor" joint="front_hip"/>
    <motor name="front_knee" class="motor" joint="front_knee"/>
    <general name="back_hip_servo" class="servo" joint="back_hip"/>
    <general name="back_knee_servo" class="servo" joint="back_knee"/>
    <general name="front_hip_servo" class="servo" joint="front_hip"/>
    <general name="front_knee_servo" class="servo" joint="front_knee"/>
  </actuator>

  <sensor>
    <touch name="back_touch" site="back_toe"/>
    <touch name="front_touch" site="front_toe"/>
  </sensor>

  <keyframe>
    <!-- Table 1: every angle zero, both legs 0.65 m, toes touching the ground. -->
    <key name="home" qpos="0 0 0  0 0 0  0 0 0" ctrl="0 0 0 0  0 0 0 0"/>
  </keyframe>
</mujoco>
