<mujoco model="tiny_quad">
  <!-- A toy 8-DoF quadruped for docs/adding-a-robot.md: hip pitch + knee per leg, primitive geometry. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast"/>
  <default>
    <joint damping="0.1" armature="0.005"/>
    <geom contype="1" conaffinity="0" density="0" friction="0.8"/>
  </default>
  <worldbody>
    <body name="torso" pos="0 0 0.25">
      <freejoint/>
      <inertial pos="0 0 0" mass="2.0" diaginertia="0.004 0.01 0.012"/>
      <geom type="box" size="0.18 0.06 0.03" rgba="0.6 0.6 0.6 1"/>
      <body name="FL_thigh" pos="0.15 0.08 0">
        <joint name="FL_hip" axis="0 1 0" range="-1.2 1.2"/>
        <inertial pos="0 0 -0.06" mass="0.3" diaginertia="0.0004 0.0004 0.00005"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.015" rgba="0.3 0.5 0.8 1"/>
        <body name="FL_shin" pos="0 0 -0.12">
          <joint name="FL_knee" axis="0 1 0" range="-2.4 -0.2"/>
          <inertial pos="0 0 -0.06" mass="0.15" diaginertia="0.0002 0.0002 0.00002"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.012" rgba="0.8 0.5 0.3 1"/>
          <body name="FL_toe" pos="0 0 -0.12">
            <inertial pos="0 0 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
            <geom type="sphere" size="0.015" rgba="0.1 0.1 0.1 1"/>
          </body>
        </body>
      </body>
      <body name="FR_thigh" pos="0.15 -0.08 0">
        <joint name="FR_hip" axis="0 1 0" range="-1.2 1.2"/>
        <inertial pos="0 0 -0.06" mass="0.3" diaginertia="0.0004 0.0004 0.00005"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.015" rgba="0.3 0.5 0.8 1"/>
        <body name="FR_shin" pos="0 0 -0.12">
          <joint name="FR_knee" axis="0 1 0" range="-2.4 -0.2"/>
          <inertial pos="0 0 -0.06" mass="0.15" diaginertia="0.0002 0.0002 0.00002"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.012" rgba="0.8 0.5 0.3 1"/>
          <body name="FR_toe" pos="0 0 -0.12">
            <inertial pos="0 0 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
            <geom type="sphere" size="0.015" rgba="0.1 0.1 0.1 1"/>
          </body>
        </body>
      </body>
      <body name="HL_thigh" pos="-0.15 0.08 0">
        <joint name="HL_hip" axis="0 1 0" range="-1.2 1.2"/>
        <inertial pos="0 0 -0.06" mass="0.3" diaginertia="0.0004 0.0004 0.00005"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.015" rgba="0.3 0.5 0.8 1"/>
        <body name="HL_shin" pos="0 0 -0.12">
          <joint name="HL_knee" axis="0 1 0" range="-2.4 -0.2"/>
          <inertial pos="0 0 -0.06" mass="0.15" diaginertia="0.0002 0.0002 0.00002"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.012" rgba="0.8 0.5 0.3 1"/>
          <body name="HL_toe" pos="0 0 -0.12">
            <inertial pos="0 0 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
            <geom type="sphere" size="0.015" rgba="0.1 0.1 0.1 1"/>
          </body>
        </body>
      </body>
      <body name="HR_thigh" pos="-0.15 -0.08 0">
        <joint name="HR_hip" axis="0 1 0" range="-1.2 1.2"/>
        <inertial pos="0 0 -0.06" mass="0.3" diaginertia="0.0004 0.0004 0.00005"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.015" rgba="0.3 0.5 0.8 1"/>
        <body name="HR_shin" pos="0 0 -0.12">
          <joint name="HR_knee" axis="0 1 0" range="-2.4 -0.2"/>
          <inertial pos="0 0 -0.06" mass="0.15" diaginertia="0.0002 0.0002 0.00002"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.012" rgba="0.8 0.5 0.3 1"/>
          <body name="HR_toe" pos="0 0 -0.12">
            <inertial pos="0 0 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
            <geom type="sphere" size="0.015" rgba="0.1 0.1 0.1 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="FL_hip" joint="FL_hip" kp="30" kv="1" forcerange="-10 10"/>
    <position name="FL_knee" joint="FL_knee" kp="30" kv="1" forcerange="-10 10"/>
    <position name="FR_hip" joint="FR_hip" kp="30" kv="1" forcerange="-10 10"/>
    <position name="FR_knee" joint="FR_knee" kp="30" kv="1" forcerange="-10 10"/>
    <position name="HL_hip" joint="HL_hip" kp="30" kv="1" forcerange="-10 10"/>
    <position name="HL_knee" joint="HL_knee" kp="30" kv="1" forcerange="-10 10"/>
    <position name="HR_hip" joint="HR_hip" kp="30" kv="1" forcerange="-10 10"/>
    <position name="HR_knee" joint="HR_knee" kp="30" kv="1" forcerange="-10 10"/>
  </actuator>
  <keyframe>
    <key name="home" qpos="0 0 0.2 1 0 0 0 0.6 -1.2 0.6 -1.2 0.6 -1.2 0.6 -1.2" ctrl="0.6 -1.2 0.6 -1.2 0.6 -1.2 0.6 -1.2"/>
  </keyframe>
</mujoco>
