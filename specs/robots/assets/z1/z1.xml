<mujoco model="z1">
  <!-- xmorph's own MJCF of the Unitree Z1 arm (6 DoF + gripper, fixed base), primitive geometry only.
       Link offsets, joint axes and limits, joint damping/friction, link inertials and effort limits are the published
       figures of MuJoCo Menagerie unitree_z1 (z1.xml, z1_gripper.xml) and unitree_ros z1_description (Unitree, BSD-3-Clause).
       Gripper: gripperStator is fixed 0.051 m along link06 x (its inertial from unitree_ros const.xacro), gripperMover
       hinges about y 0.049 m further on (jointGripper, [-1.51844, 0], 0 = closed; mover inertial from z1_gripper.xml).
       The end-effector point is the gripperStator body origin (the end-effector point of the paper's B2-Z1 pairs).
       Jaw shapes are drawn, not published. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast"/>

  <default>
    <default class="z1">
      <joint damping="1" frictionloss="1"/>
      <geom mass="0" density="0"/>
      <position kp="300" kv="5" inheritrange="1" forcerange="-30 30"/>
      <site size="0.01" rgba="1 0.3 0.1 0.6" group="4"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" material="metal"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="0" group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="metal" rgba="0.78 0.79 0.81 1"/>
    <material name="dark" rgba="0.12 0.12 0.13 1"/>
  </asset>

  <worldbody>
    <body name="link00" childclass="z1">
      <inertial pos="-0.00334984 -0.00013615 0.0249584" quat="-0.00692194 0.682592 0.00133293 0.730766" mass="0.472475"
        diaginertia="0.000531375 0.000415207 0.000378658"/>
      <geom class="visual" type="cylinder" size="0.0325 0.0255" pos="0 0 0.0255" material="dark"/>
      <geom class="collision" type="cylinder" size="0.0325 0.0255" pos="0 0 0.0255"/>
      <body name="link01" pos="0 0 0.0585">
        <inertial pos="2.47e-06 -0.00025198 0.0231717" quat="0.708578 0.705633 0.000281462 -0.000355927" mass="0.673326"
          diaginertia="0.00128328 0.000839362 0.000719308"/>
        <joint name="joint1" axis="0 0 1" range="-2.61799 2.61799"/>
        <geom class="visual" type="cylinder" size="0.03 0.0225" pos="0 0 0.0225"/>
        <body name="link02" pos="0 0 0.045">
          <inertial pos="-0.110126 0.00240029 0.00158266" quat="0.00748058 0.707092 -0.0114473 0.70699" mass="1.19132"
            diaginertia="0.0246612 0.0243113 0.00100468"/>
          <joint name="joint2" axis="0 1 0" range="0 2.96706" damping="2" frictionloss="2"/>
          <geom class="visual" type="cylinder" size="0.0325 0.051" quat="0.707107 0.707107 0 0" material="dark"/>
          <geom class="visual" type="capsule" size="0.0225" fromto="-0.045 0 0 -0.305 0 0"/>
          <geom class="visual" type="cylinder" size="0.0325 0.0255" pos="-0.35 0 0" quat="0.707107 0.707107 0 0" material="dark"/>
          <geom class="collision" type="cylinder" size="0.0325 0.051" quat="0.707107 0.707107 0 0"/>
          <geom class="collision" type="cylinder" size="0.0225 0.1175" pos="-0.1625 0 0" quat="0.707107 0 0.707107 0"/>
          <geom class="collision" type="cylinder" size="0.0325 0.0255" pos="-0.35 0 0" quat="0.707107 0.707107 0 0"/>
          <body name="link03" pos="-0.35 0 0">
            <inertial pos="0.106092 -0.00541815 0.0347638" quat="0.540557 0.443575 0.426319 0.573839" mass="0.839409"
              diaginertia="0.00954365 0.00938711 0.000558432"/>
            <joint name="joint3" axis="0 1 0" range="-2.87979 0"/>
            <geom class="visual" type="capsule" size="0.02" fromto="0.02 0 0.02 0.07 0 0.055"/>
            <geom class="visual" type="capsule" size="0.02" fromto="0.07 0 0.055 0.19 0 0.055"/>
            <geom class="visual" type="cylinder" size="0.0325 0.0295" pos="0.2205 0 0.055" quat="0.707107 0.707107 0 0" material="dark"/>
            <geom class="collision" type="cylinder" size="0.02 0.058" pos="0.128 0 0.055" quat="0.707107 0 0.707107 0"/>
            <geom class="collision" type="cylinder" size="0.0325 0.0295" pos="0.2205 0 0.055" quat="0.707107 0.707107 0 0"/>
            <body name="link04" pos="0.218 0 0.057">
              <inertial pos="0.0436668 0.00364738 -0.00170192" quat="0.0390835 0.726445 -0.0526787 0.684087" mass="0.564046"
                diaginertia="0.000981656 0.00094053 0.000302655"/>
              <joint name="joint4" axis="0 1 0" range="-1.51844 1.51844"/>
              <geom class="visual" type="capsule" size="0.022" fromto="0.015 0 0 0.05 0 0"/>
              <geom class="visual" type="cylinder" size="0.0325 0.0335" pos="0.072 0 0" material="dark"/>
              <geom class="collision" type="cylinder" size="0.0325 0.0335" pos="0.072 0 0"/>
              <body name="link05" pos="0.07 0 0">
                <inertial pos="0.0312153 0 0.00646316" quat="0.462205 0.535209 0.53785 0.45895" mass="0.389385"
                  diaginertia="0.000558961 0.000547317 0.000167332"/>
                <joint name="joint5" axis="0 0 1" range="-1.3439 1.3439"/>
                <geom class="visual" type="capsule" size="0.024" fromto="0.01 0 0 0.04 0 0"/>
                <body name="link06" pos="0.0492 0 0">
                  <inertial pos="0.0241569 -0.00017355 -0.00143876" quat="0.998779 0.0457735 -0.00663717 0.0173548" mass="0.288758"
                    diaginertia="0.00018333 0.000147464 0.000146786"/>
                  <joint name="joint6" axis="1 0 0" range="-2.79253 2.79253"/>
                  <geom class="visual" type="cylinder" size="0.0325 0.0255" pos="0.0255 0 0" quat="0.707107 0 0.707107 0" material="dark"/>
                  <geom class="collision" type="cylinder" size="0.0325 0.0255" pos="0.0255 0 0" quat="0.707107 0 0.707107 0"/>
                  <body name="gripperStator" pos="0.051 0 0">
                    <inertial pos="0.04764427 -0.00035819 -0.00249162" mass="0.52603655"
                      fullinertia="0.00038683 0.00068614 0.00066293 -0.00000359 0.00007662 0.00000209"/>
                    <geom class="visual" type="box" size="0.026 0.03 0.03" pos="0.026 0 0"/>
                    <geom class="visual" type="box" size="0.045 0.012 0.006" pos="0.094 0 -0.016" material="dark"/>
                    <geom class="collision" type="box" size="0.026 0.03 0.03" pos="0.026 0 0"/>
                    <geom class="collision" type="box" size="0.045 0.012 0.006" pos="0.094 0 -0.016"/>
                    <body name="gripperMover" pos="0.049 0 0">
                      <inertial pos="0.0132063 0.00476708 0.00380534" quat="0.0631093 0.669067 -0.0615783 0.737953" mass="0.276213"
                        diaginertia="0.000359044 0.000270888 0.000172378"/>
                      <joint name="jointGripper" axis="0 1 0" range="-1.51844 0"/>
                      <geom class="visual" type="box" size="0.045 0.012 0.006" pos="0.045 0 0.004" material="dark"/>
                      <geom class="collision" type="box" size="0.045 0.012 0.006" pos="0.045 0 0.004"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- PD gains (xmorph overwrites kp/kv/forcerange from the robot YAML): joints 1-4 kp 300 kv 5 (unitree_ros z1 robot_control.yaml),
       joints 5-6 kp 60 kv 2 and gripper kp 20 kv 1 (tiny wrist/gripper inertias: 7.7e-4 and 3.2e-4 kg m2, which is also why the
       integrator is implicitfast). Effort limits 30 N m, joint2 60 N m (unitree_ros torqueMax). -->
  <actuator>
    <position name="joint1" joint="joint1" class="z1"/>
    <position name="joint2" joint="joint2" class="z1" forcerange="-60 60"/>
    <position name="joint3" joint="joint3" class="z1"/>
    <position name="joint4" joint="joint4" class="z1"/>
    <position name="joint5" joint="joint5" class="z1" kp="60" kv="2"/>
    <position name="joint6" joint="joint6" class="z1" kp="60" kv="2"/>
    <position name="jointGripper" joint="jointGripper" class="z1" kp="20" kv="1"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0.4 -0.4 0 0 0 -0.1" ctrl="0 0.4 -0.4 0 0 0 -0.1"/>
  </keyframe>
</mujoco>
