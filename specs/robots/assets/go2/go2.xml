<mujoco model="go2">
  <!-- xmorph's own MJCF of the Unitree Go2 (12 DoF), primitive geometry only.
       Kinematics, joint limits, armature/damping/frictionloss, inertials, foot radius and effort limits are the
       published figures of the MuJoCo Menagerie go2.xml (Unitree, BSD-3-Clause); nothing else is taken from it.
       Joint order FL, FR, RL, RR (the Unitree SDK motor order is FR, FL, RR, RL). -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005"/>

  <default>
    <default class="go2">
      <joint axis="0 1 0" damping="2" armature="0.01" frictionloss="0.2"/>
      <geom mass="0" density="0"/>
      <position kp="20" kv="0.5" inheritrange="1" forcerange="-23.7 23.7"/>
      <site size="0.01" rgba="1 0.3 0.1 0.6" group="4"/>
      <default class="hip">
        <joint axis="1 0 0" range="-1.0472 1.0472"/>
        <position forcerange="-23.7 23.7"/>
      </default>
      <default class="front_thigh">
        <joint range="-1.5708 3.4907"/>
      </default>
      <default class="back_thigh">
        <joint range="-0.5236 4.5379"/>
      </default>
      <default class="calf">
        <joint range="-2.7227 -0.83776"/>
        <position forcerange="-45.43 45.43"/>
      </default>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="0" group="3" friction="0.6"/>
        <default class="foot">
          <geom type="sphere" size="0.022" pos="-0.002 0 -0.213" priority="1" friction="0.8 0.02 0.01"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="body" rgba="0.12 0.12 0.13 1"/>
    <material name="shell" rgba="0.85 0.86 0.88 1"/>
    <material name="joint" rgba="0.67 0.69 0.77 1"/>
    <material name="foot" rgba="0.05 0.05 0.05 1"/>
  </asset>

  <worldbody>
    <body name="base" pos="0 0 0.2884" childclass="go2">
      <inertial pos="0.021112 0 -0.005366" quat="-0.000543471 0.713435 -0.00173769 0.700719" mass="6.921" diaginertia="0.107027 0.0980771 0.0244531"/>
      <freejoint/>
      <geom class="visual" type="box" size="0.1881 0.04675 0.057" material="body"/>
      <geom class="visual" type="box" size="0.14 0.05 0.012" pos="-0.01 0 0.062" material="shell"/>
      <geom class="visual" type="cylinder" size="0.05 0.045" pos="0.285 0 0.01" material="body"/>
      <geom class="visual" type="sphere" size="0.047" pos="0.293 0 -0.06" material="body"/>
      <geom name="trunk" class="collision" type="box" size="0.1881 0.04675 0.057"/>
      <geom name="head" class="collision" type="cylinder" size="0.05 0.045" pos="0.285 0 0.01"/>
      <geom name="chin" class="collision" type="sphere" size="0.047" pos="0.293 0 -0.06"/>
      <site name="imu" pos="-0.02557 0 0.04232"/>
      <body name="FL_hip" pos="0.1934 0.0465 0">
        <inertial pos="-0.0054 0.00194 -0.000105" quat="0.497014 0.499245 0.505462 0.498237" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FL_hip_joint" class="hip"/>
        <geom class="visual" type="cylinder" size="0.04 0.03" quat="0.707107 0 0.707107 0" material="joint"/>
        <geom class="visual" type="cylinder" size="0.046 0.02" pos="0 0.08 0" quat="0.707107 0.707107 0 0" material="joint"/>
        <geom class="collision" type="cylinder" size="0.046 0.02" pos="0 0.08 0" quat="0.707107 0.707107 0 0"/>
        <body name="FL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FL_thigh_joint" class="front_thigh"/>
          <geom class="visual" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.213" material="shell"/>
          <geom class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622121 -0.141417" quat="0.710672 0.00154099 -0.00450087 0.703508" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="FL_calf_joint" class="calf"/>
            <geom class="visual" type="capsule" size="0.012" fromto="0 0 0 0.004 0 -0.195" material="body"/>
            <geom class="collision" type="capsule" size="0.012" fromto="0.004 0 -0.01 0.004 0 -0.185"/>
            <geom class="visual" type="sphere" size="0.022" pos="-0.002 0 -0.213" material="foot"/>
            <geom name="FL" class="foot"/>
            <site name="FL_foot" pos="-0.002 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.1934 -0.0465 0">
        <inertial pos="-0.0054 -0.00194 -0.000105" quat="0.498237 0.505462 0.499245 0.497014" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FR_hip_joint" class="hip"/>
        <geom class="visual" type="cylinder" size="0.04 0.03" quat="0.707107 0 0.707107 0" material="joint"/>
        <geom class="visual" type="cylinder" size="0.046 0.02" pos="0 -0.08 0" quat="0.707107 0.707107 0 0" material="joint"/>
        <geom class="collision" type="cylinder" size="0.046 0.02" pos="0 -0.08 0" quat="0.707107 0.707107 0 0"/>
        <body name="FR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FR_thigh_joint" class="front_thigh"/>
          <geom class="visual" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.213" material="shell"/>
          <geom class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622121 -0.141417" quat="0.703508 -0.00450087 0.00154099 0.710672" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="FR_calf_joint" class="calf"/>
            <geom class="visual" type="capsule" size="0.012" fromto="0 0 0 0.004 0 -0.195" material="body"/>
            <geom class="collision" type="capsule" size="0.012" fromto="0.004 0 -0.01 0.004 0 -0.185"/>
            <geom class="visual" type="sphere" size="0.022" pos="-0.002 0 -0.213" material="foot"/>
            <geom name="FR" class="foot"/>
            <site name="FR_foot" pos="-0.002 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1934 0.0465 0">
        <inertial pos="0.0054 0.00194 -0.000105" quat="0.505462 0.498237 0.497014 0.499245" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RL_hip_joint" class="hip"/>
        <geom class="visual" type="cylinder" size="0.04 0.03" quat="0.707107 0 0.707107 0" material="joint"/>
        <geom class="visual" type="cylinder" size="0.046 0.02" pos="0 0.08 0" quat="0.707107 0.707107 0 0" material="joint"/>
        <geom class="collision" type="cylinder" size="0.046 0.02" pos="0 0.08 0" quat="0.707107 0.707107 0 0"/>
        <body name="RL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RL_thigh_joint" class="back_thigh"/>
          <geom class="visual" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.213" material="shell"/>
          <geom class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622121 -0.141417" quat="0.710672 0.00154099 -0.00450087 0.703508" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="RL_calf_joint" class="calf"/>
            <geom class="visual" type="capsule" size="0.012" fromto="0 0 0 0.004 0 -0.195" material="body"/>
            <geom class="collision" type="capsule" size="0.012" fromto="0.004 0 -0.01 0.004 0 -0.185"/>
            <geom class="visual" type="sphere" size="0.022" pos="-0.002 0 -0.213" material="foot"/>
            <geom name="RL" class="foot"/>
            <site name="RL_foot" pos="-0.002 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1934 -0.0465 0">
        <inertial pos="0.0054 -0.00194 -0.000105" quat="0.499245 0.497014 0.498237 0.505462" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RR_hip_joint" class="hip"/>
        <geom class="visual" type="cylinder" size="0.04 0.03" quat="0.707107 0 0.707107 0" material="joint"/>
        <geom class="visual" type="cylinder" size="0.046 0.02" pos="0 -0.08 0" quat="0.707107 0.707107 0 0" material="joint"/>
        <geom class="collision" type="cylinder" size="0.046 0.02" pos="0 -0.08 0" quat="0.707107 0.707107 0 0"/>
        <body name="RR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RR_thigh_joint" class="back_thigh"/>
          <geom class="visual" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.213" material="shell"/>
          <geom class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622121 -0.141417" quat="0.703508 -0.00450087 0.00154099 0.710672" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="RR_calf_joint" class="calf"/>
            <geom class="visual" type="capsule" size="0.012" fromto="0 0 0 0.004 0 -0.195" material="body"/>
            <geom class="collision" type="capsule" size="0.012" fromto="0.004 0 -0.01 0.004 0 -0.185"/>
            <geom class="visual" type="sphere" size="0.022" pos="-0.002 0 -0.213" material="foot"/>
            <geom name="RR" class="foot"/>
            <site name="RR_foot" pos="-0.002 0 -0.213"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- PD gains kp 20, kv 0.5: the paper authors' Go2 gains (xmorph overwrites kp/kv/forcerange from the robot YAML).
       Pure PD at these gains sags ~9 cm at the home pose under gravity; kp >= 60 keeps the sag under 3 cm. -->
  <actuator>
    <position class="hip" name="FL_hip_joint" joint="FL_hip_joint"/>
    <position class="go2" name="FL_thigh_joint" joint="FL_thigh_joint"/>
    <position class="calf" name="FL_calf_joint" joint="FL_calf_joint"/>
    <position class="hip" name="FR_hip_joint" joint="FR_hip_joint"/>
    <position class="go2" name="FR_thigh_joint" joint="FR_thigh_joint"/>
    <position class="calf" name="FR_calf_joint" joint="FR_calf_joint"/>
    <position class="hip" name="RL_hip_joint" joint="RL_hip_joint"/>
    <position class="go2" name="RL_thigh_joint" joint="RL_thigh_joint"/>
    <position class="calf" name="RL_calf_joint" joint="RL_calf_joint"/>
    <position class="hip" name="RR_hip_joint" joint="RR_hip_joint"/>
    <position class="go2" name="RR_thigh_joint" joint="RR_thigh_joint"/>
    <position class="calf" name="RR_calf_joint" joint="RR_calf_joint"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.2884 1 0 0 0 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8" ctrl="0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8"/>
  </keyframe>
</mujoco>
