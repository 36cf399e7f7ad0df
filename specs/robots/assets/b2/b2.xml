<mujoco model="b2">
  <!-- xmorph's own MJCF of the Unitree B2 (12 DoF), primitive geometry only.
       Kinematics, joint limits, armature/damping, inertials (total 83.498 kg), foot radius and effort limits are the
       published figures of unitree_mujoco unitree_robots/b2/b2.xml (Unitree, BSD-3-Clause).
       Joint order FL, FR, RL, RR. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005"/>

  <default>
    <default class="b2">
      <joint axis="0 1 0" damping="1" armature="0.1"/>
      <geom mass="0" density="0"/>
      <position kp="1000" kv="20" inheritrange="1" forcerange="-200 200"/>
      <site size="0.01" rgba="1 0.3 0.1 0.6" group="4"/>
      <default class="hip">
        <joint axis="1 0 0" range="-0.87 0.87"/>
        <position forcerange="-200 200"/>
      </default>
      <default class="front_thigh">
        <joint range="-0.94 4.69"/>
      </default>
      <default class="back_thigh">
        <joint range="-0.94 4.69"/>
      </default>
      <default class="calf">
        <joint range="-2.82 -0.43"/>
        <position forcerange="-300 300"/>
      </default>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="0" group="3" friction="1"/>
        <default class="foot">
          <geom type="sphere" size="0.032" pos="0 8.6986e-05 -0.35" priority="1" friction="0.4 0.005 0.0001"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="body" rgba="0.55 0.56 0.58 1"/>
    <material name="shell" rgba="0.75 0.76 0.78 1"/>
    <material name="joint" rgba="0.2 0.2 0.22 1"/>
    <material name="foot" rgba="0.08 0.08 0.08 1"/>
  </asset>

  <worldbody>
    <body name="base_link" pos="0 0 0.5435" childclass="b2">
      <inertial pos="0.0212868 0.0045819 0.0106169" quat="0.00178111 0.675412 -0.000262894 0.737438" mass="40.8426" diaginertia="1.73786 1.66448 0.343734"/>
      <freejoint/>
      <geom class="visual" type="box" size="0.25 0.14 0.075" material="body"/>
      <geom class="visual" type="box" size="0.2 0.1 0.01" pos="0 0 0.083" material="shell"/>
      <geom class="visual" type="cylinder" size="0.076 0.08" pos="0.34218 0 0.15851" material="joint"/>
      <geom class="visual" type="box" size="0.02 0.06 0.07" pos="0.41 0 0.005" material="joint"/>
      <geom class="visual" type="box" size="0.0125 0.06 0.07" pos="-0.405 0 0.005" material="joint"/>
      <geom name="trunk" class="collision" type="box" size="0.25 0.14 0.075"/>
      <geom name="lidar" class="collision" type="cylinder" size="0.076 0.08" pos="0.34218 0 0.15851"/>
      <geom name="head" class="collision" type="box" size="0.02 0.06 0.07" pos="0.41 0 0.005"/>
      <geom name="tail" class="collision" type="box" size="0.0125 0.06 0.07" pos="-0.405 0 0.005"/>
      <site name="imu" pos="0 -0.02341 0.04927"/>
      <body name="FL_hip" pos="0.3285 0.072 0">
        <inertial pos="-0.00829923 -0.00998502 0.000235465" quat="0.525168 0.518964 0.477213 0.476595" mass="2.5294" diaginertia="0.00485541 0.00370618 0.00277182"/>
        <joint name="FL_hip_joint" class="hip"/>
        <geom class="visual" type="cylinder" size="0.06 0.05" quat="0.707107 0 0.707107 0" material="joint"/>
        <geom class="visual" type="cylinder" size="0.07 0.025" pos="0 0.12 0" quat="0.707107 0.707107 0 0" material="joint"/>
        <geom class="collision" type="cylinder" size="0.07 0.025" pos="0 0.12 0" quat="0.707107 0.707107 0 0"/>
        <body name="FL_thigh" pos="0 0.11973 0">
          <inertial pos="-0.00418663 -0.0366068 -0.0432737" quat="0.884916 0.0880602 -0.00896728 0.457262" mass="7.4554" diaginertia="0.085057 0.0842843 0.0112538"/>
          <joint name="FL_thigh_joint" class="front_thigh"/>
          <geom class="visual" type="capsule" size="0.032" fromto="0 0 0 -0.01 0 -0.33" material="shell"/>
          <geom class="collision" type="box" size="0.16 0.02225 0.027" pos="-0.025 0 -0.16" quat="0.707107 0 0.707107 0"/>
          <body name="FL_calf" pos="0 -8.6984e-05 -0.35">
            <inertial pos="0.0096848 1.25758e-05 -0.158987" quat="0.70753 -0.00625821 -0.00634277 0.706627" mass="0.679123" diaginertia="0.0162494 0.0161173 0.000398115"/>
            <joint name="FL_calf_joint" class="calf"/>
            <geom class="visual" type="capsule" size="0.02" fromto="0 0 0 0.02 0 -0.31" material="body"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.005 0 -0.02 0.02 0 -0.3"/>
            <geom class="visual" type="sphere" size="0.032" pos="0 8.6986e-05 -0.35" material="foot"/>
            <geom name="FL" class="foot"/>
            <site name="FL_foot" pos="0 8.6986e-05 -0.35"/>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.3285 -0.072 0">
        <inertial pos="-0.00829923 0.00998502 0.000235465" quat="0.476595 0.477213 0.518964 0.525168" mass="2.5294" diaginertia="0.00485541 0.00370618 0.00277182"/>
        <joint name="FR_hip_joint" class="hip"/>
        <geom class="visual" type="cylinder" size="0.06 0.05" quat="0.707107 0 0.707107 0" material="joint"/>
        <geom class="visual" type="cylinder" size="0.07 0.025" pos="0 -0.12 0" quat="0.707107 0.707107 0 0" material="joint"/>
        <geom class="collision" type="cylinder" size="0.07 0.025" pos="0 -0.12 0" quat="0.707107 0.707107 0 0"/>
        <body name="FR_thigh" pos="0 -0.11973 0">
          <inertial pos="-0.00418663 0.0366068 -0.0432737" quat="0.457262 -0.00896728 0.0880602 0.884916" mass="7.4554" diaginertia="0.085057 0.0842843 0.0112538"/>
          <joint name="FR_thigh_joint" class="front_thigh"/>
          <geom class="visual" type="capsule" size="0.032" fromto="0 0 0 -0.01 0 -0.33" material="shell"/>
          <geom class="collision" type="box" size="0.16 0.02225 0.027" pos="-0.025 0 -0.16" quat="0.707107 0 0.707107 0"/>
          <body name="FR_calf" pos="0 8.6986e-05 -0.35">
            <inertial pos="0.0096848 0 -0.158987" quat="0.707079 -0.00630052 -0.00630052 0.707079" mass="0.679123" diaginertia="0.0162494 0.0161173 0.000398115"/>
            <joint name="FR_calf_joint" class="calf"/>
            <geom class="visual" type="capsule" size="0.02" fromto="0 0 0 0.02 0 -0.31" material="body"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.005 0 -0.02 0.02 0 -0.3"/>
            <geom class="visual" type="sphere" size="0.032" pos="0 8.6986e-05 -0.35" material="foot"/>
            <geom name="FR" class="foot"/>
            <site name="FR_foot" pos="0 8.6986e-05 -0.35"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.3285 0.072 0">
        <inertial pos="0.00829923 -0.00998502 0.000235465" quat="0.477213 0.476595 0.525168 0.518964" mass="2.5294" diaginertia="0.00485541 0.00370618 0.00277182"/>
        <joint name="RL_hip_joint" class="hip"/>
        <geom class="visual" type="cylinder" size="0.06 0.05" quat="0.707107 0 0.707107 0" material="joint"/>
        <geom class="visual" type="cylinder" size="0.07 0.025" pos="0 0.12 0" quat="0.707107 0.707107 0 0" material="joint"/>
        <geom class="collision" type="cylinder" size="0.07 0.025" pos="0 0.12 0" quat="0.707107 0.707107 0 0"/>
        <body name="RL_thigh" pos="0 0.11973 0">
          <inertial pos="-0.00418663 -0.0366068 -0.0432737" quat="0.884916 0.0880602 -0.00896728 0.457262" mass="7.4554" diaginertia="0.085057 0.0842843 0.0112538"/>
          <joint name="RL_thigh_joint" class="back_thigh"/>
          <geom class="visual" type="capsule" size="0.032" fromto="0 0 0 -0.01 0 -0.33" material="shell"/>
          <geom class="collision" type="box" size="0.16 0.02225 0.027" pos="-0.025 0 -0.16" quat="0.707107 0 0.707107 0"/>
          <body name="RL_calf" pos="0 -8.6984e-05 -0.35">
            <inertial pos="0.0096848 1.25758e-05 -0.158987" quat="0.70753 -0.00625821 -0.00634277 0.706627" mass="0.679123" diaginertia="0.0162494 0.0161173 0.000398115"/>
            <joint name="RL_calf_joint" class="calf"/>
            <geom class="visual" type="capsule" size="0.02" fromto="0 0 0 0.02 0 -0.31" material="body"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.005 0 -0.02 0.02 0 -0.3"/>
            <geom class="visual" type="sphere" size="0.032" pos="0 8.6986e-05 -0.35" material="foot"/>
            <geom name="RL" class="foot"/>
            <site name="RL_foot" pos="0 8.6986e-05 -0.35"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.3285 -0.072 0">
        <inertial pos="0.00829923 -0.00825992 0.000235465" quat="0.524846 0.53164 0.469132 0.470967" mass="2.5294" diaginertia="0.0048658 0.00378576 0.00284106"/>
        <joint name="RR_hip_joint" class="hip"/>
        <geom class="visual" type="cylinder" size="0.06 0.05" quat="0.707107 0 0.707107 0" material="joint"/>
        <geom class="visual" type="cylinder" size="0.07 0.025" pos="0 -0.12 0" quat="0.707107 0.707107 0 0" material="joint"/>
        <geom class="collision" type="cylinder" size="0.07 0.025" pos="0 -0.12 0" quat="0.707107 0.707107 0 0"/>
        <body name="RR_thigh" pos="0 -0.11973 0">
          <inertial pos="-0.00418663 0.0366068 -0.0432737" quat="0.457262 -0.00896728 0.0880602 0.884916" mass="7.4554" diaginertia="0.085057 0.0842843 0.0112538"/>
          <joint name="RR_thigh_joint" class="back_thigh"/>
          <geom class="visual" type="capsule" size="0.032" fromto="0 0 0 -0.01 0 -0.33" material="shell"/>
          <geom class="collision" type="box" size="0.16 0.02225 0.027" pos="-0.025 0 -0.16" quat="0.707107 0 0.707107 0"/>
          <body name="RR_calf" pos="0 8.6986e-05 -0.35">
            <inertial pos="0.0096848 -1.25756e-05 -0.158987" quat="0.706627 -0.00634277 -0.00625821 0.70753" mass="0.679123" diaginertia="0.0162494 0.0161173 0.000398115"/>
            <joint name="RR_calf_joint" class="calf"/>
            <geom class="visual" type="capsule" size="0.02" fromto="0 0 0 0.02 0 -0.31" material="body"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.005 0 -0.02 0.02 0 -0.3"/>
            <geom class="visual" type="sphere" size="0.032" pos="0 8.6986e-05 -0.35" material="foot"/>
            <geom name="RR" class="foot"/>
            <site name="RR_foot" pos="0 8.6986e-05 -0.35"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- PD gains kp 1000, kv 20: chosen to hold the 83.5 kg standing pose (sag ~1.4 cm); xmorph overwrites
       kp/kv/forcerange from the robot YAML. Effort limits: hip/thigh 200, calf 300 N m (unitree_mujoco b2.xml). -->
  <actuator>
    <position class="hip" name="FL_hip_joint" joint="FL_hip_joint"/>
    <position class="b2" name="FL_thigh_joint" joint="FL_thigh_joint"/>
    <position class="calf" name="FL_calf_joint" joint="FL_calf_joint"/>
    <position class="hip" name="FR_hip_joint" joint="FR_hip_joint"/>
    <position class="b2" name="FR_thigh_joint" joint="FR_thigh_joint"/>
    <position class="calf" name="FR_calf_joint" joint="FR_calf_joint"/>
    <position class="hip" name="RL_hip_joint" joint="RL_hip_joint"/>
    <position class="b2" name="RL_thigh_joint" joint="RL_thigh_joint"/>
    <position class="calf" name="RL_calf_joint" joint="RL_calf_joint"/>
    <position class="hip" name="RR_hip_joint" joint="RR_hip_joint"/>
    <position class="b2" name="RR_thigh_joint" joint="RR_thigh_joint"/>
    <position class="calf" name="RR_calf_joint" joint="RR_calf_joint"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.5435 1 0 0 0 0 0.8 -1.5 0 0.8 -1.5 0 0.8 -1.5 0 0.8 -1.5" ctrl="0 0.8 -1.5 0 0.8 -1.5 0 0.8 -1.5 0 0.8 -1.5"/>
  </keyframe>
</mujoco>
