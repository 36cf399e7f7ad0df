<!-- Unitree G1 humanoid, 29 DoF (rev 1.0), written for xmorph from the published figures.

  Kinematics (body offsets, joint axes), masses and inertias (COM pos/quat, diaginertia), joint limits and
  effort limits: Unitree g1_29dof_rev_1_0 (unitree_ros, BSD-3; rev_1_0 = official limits). Effort limits are
  the MJCF actuatorfrcrange figures (ankle and waist roll/pitch: 50 N m; the URDF lists 35 N m there).
  Armature: reflected rotor inertia of the G1 motors as used by mjlab / BeyondMimic
  (7520-14: 0.01017752, 7520-22: 0.025101925, 5020: 0.003609725, 4010: 0.00425; ankles and waist roll/pitch are
  driven by two 5020 motors, so twice the 5020 value). Joint damping 0.05 and friction loss 0.2 (wrist pitch/yaw
  0.1), as in unitree_mujoco g1_29dof.xml.
  PD gains (viewer defaults only; the robot YAML is the source of truth): tuned so that the bare model stands
  still in the home pose (hip/knee 250/6, ankle 200/5, waist roll/pitch 200/5, waist yaw 250/6, arms 40/2,
  wrist pitch/yaw 20/1). The mjlab rule Kp = J w^2, Kd = 2 zeta J w (w = 10 Hz * 2 pi, zeta = 2; e.g. knee 99/6.3,
  ankle 28.5/1.8) is meant for a policy in the loop and lets the passive model fall forward.
  Geometry is primitive (no meshes). Foot sole: box x -0.06..0.14, y +-0.035, bottom at z = -0.035 in
  ankle_roll_link (the official model's contact points are spheres r 0.005 at x -0.05 / 0.12, y +-0.025..0.03,
  z -0.03; mjlab's foot capsules span x -0.064..0.142).
  Sites: imu (pelvis IMU), imu_torso, head (torso_link + (0, 0, 0.4), the head point of the paper authors' FK),
  left/right_foot (sole centre), _toe / _heel (sole, front / rear contact-point line), left/right_hand
  (rubber-hand origin, wrist_yaw_link + (0.0415, +-0.003, 0)).
  Joint order: left leg 6, right leg 6, waist yaw/roll/pitch, left arm 7, right arm 7. -->
<mujoco model="g1">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005"/>

  <default>
    <default class="g1">
      <joint damping="0.05"/>
      <geom density="0" mass="0"/>
      <site size="0.01" group="4" rgba="1 0 0 1"/>
      <position inheritrange="1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" material="silver"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="0" group="3" rgba="0.2 0.6 0.2 0.3" condim="3" friction="1 0.005 0.0001"/>
      </default>
      <default class="contact">
        <site size="0.008" rgba="0 0 1 1"/>
      </default>
      <default class="m7520_14">
        <joint armature="0.01017752" frictionloss="0.2"/>
        <position kp="250" kv="6" forcerange="-88 88"/>
      </default>
      <default class="m7520_22">
        <joint armature="0.025101925" frictionloss="0.2"/>
        <position kp="250" kv="6" forcerange="-139 139"/>
      </default>
      <default class="m5020">
        <joint armature="0.003609725" frictionloss="0.2"/>
        <position kp="40" kv="2" forcerange="-25 25"/>
      </default>
      <default class="m4010">
        <joint armature="0.00425" frictionloss="0.1"/>
        <position kp="20" kv="1" forcerange="-5 5"/>
      </default>
      <default class="ankle">
        <joint armature="0.00721945" frictionloss="0.2"/>
        <position kp="200" kv="5" forcerange="-50 50"/>
      </default>
      <default class="waist">
        <joint armature="0.00721945" frictionloss="0.2"/>
        <position kp="200" kv="5" forcerange="-50 50"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="silver" rgba="0.7 0.7 0.7 1"/>
    <material name="dark" rgba="0.2 0.2 0.2 1"/>
  </asset>

  <worldbody>
    <body name="pelvis" pos="0 0 0.793" childclass="g1">
      <inertial pos="0 0 -0.07605" quat="1 0 -0.000399148 0" mass="3.813" diaginertia="0.010549 0.0093089 0.0079184"/>
      <freejoint name="floating_base_joint"/>
      <geom class="visual" type="box" size="0.05 0.09 0.05" pos="0 0 -0.07" material="dark"/>
      <geom class="collision" name="pelvis_collision" type="sphere" size="0.07" pos="0 0 -0.08"/>
      <site name="imu" pos="0.04525 0 -0.08339"/>
      <body name="left_hip_pitch_link" pos="0 0.064452 -0.1027">
        <inertial pos="0.002741 0.047791 -0.02606" quat="0.954862 0.293964 0.0302556 0.030122" mass="1.35" diaginertia="0.00181517 0.00153422 0.00116212"/>
        <joint name="left_hip_pitch_joint" class="m7520_14" axis="0 1 0" range="-2.5307 2.8798"/>
        <geom class="visual" type="capsule" size="0.035" fromto="0 0 0 0 0.052 -0.03" material="dark"/>
        <body name="left_hip_roll_link" pos="0 0.052 -0.030465" quat="0.996179 0 -0.0873386 0">
          <inertial pos="0.029812 -0.001045 -0.087934" quat="0.977808 -1.97119e-05 0.205576 -0.0403793" mass="1.52" diaginertia="0.00254986 0.00241169 0.00148755"/>
          <joint name="left_hip_roll_joint" class="m7520_22" axis="1 0 0" range="-0.5236 2.9671"/>
          <geom class="visual" type="capsule" size="0.045" fromto="0.02 0 0 0.02 0 -0.09"/>
          <geom class="collision" name="left_hip_roll_collision" type="capsule" size="0.06" fromto="0.02 0 0 0.02 0 -0.08"/>
          <body name="left_hip_yaw_link" pos="0.025001 0 -0.12412">
            <inertial pos="-0.057709 -0.010981 -0.15078" quat="0.600598 0.15832 0.223482 0.751181" mass="1.702" diaginertia="0.00776166 0.00717575 0.00160139"/>
            <joint name="left_hip_yaw_joint" class="m7520_14" axis="0 0 1" range="-2.7576 2.7576"/>
            <geom class="visual" type="capsule" size="0.05" fromto="0 0 -0.02 -0.07 0.002 -0.17"/>
            <geom class="collision" name="left_hip_yaw_thigh_collision" type="capsule" size="0.055" fromto="0 0 -0.03 -0.06 0 -0.17"/>
            <body name="left_knee_link" pos="-0.078273 0.0021489 -0.17734" quat="0.996179 0 0.0873386 0">
              <inertial pos="0.005457 0.003964 -0.12074" quat="0.923418 -0.0327699 0.0158246 0.382067" mass="1.932" diaginertia="0.0113804 0.0112778 0.00146458"/>
              <joint name="left_knee_joint" class="m7520_22" axis="0 1 0" range="-0.087267 2.8798"/>
              <geom class="visual" type="capsule" size="0.04" fromto="0.01 0 0 0.005 0 -0.29"/>
              <geom class="collision" name="left_knee_shin_collision" type="capsule" size="0.045" fromto="0.01 0 0 0.01 0 -0.15"/>
              <geom class="collision" name="left_knee_brace_collision" type="capsule" size="0.03" fromto="0.01 0 -0.2 0.01 0 -0.28"/>
              <body name="left_ankle_pitch_link" pos="0 -9.4445e-05 -0.30001">
                <inertial pos="-0.007269 0 0.011137" quat="0.603053 0.369225 0.369225 0.603053" mass="0.074" diaginertia="1.89e-05 1.40805e-05 6.9195e-06"/>
                <joint name="left_ankle_pitch_joint" class="ankle" axis="0 1 0" range="-0.87267 0.5236"/>
                <geom class="visual" type="cylinder" size="0.02 0.025" quat="0.707107 0.707107 0 0"/>
                <body name="left_ankle_roll_link" pos="0 0 -0.017558">
                  <inertial pos="0.026505 0 -0.016425" quat="-0.000481092 0.728482 -0.000618967 0.685065" mass="0.608" diaginertia="0.00167218 0.0016161 0.000217621"/>
                  <joint name="left_ankle_roll_joint" class="ankle" axis="1 0 0" range="-0.2618 0.2618"/>
                  <geom class="visual" type="box" size="0.1 0.035 0.01" pos="0.04 0 -0.025" material="dark"/>
                  <geom class="collision" name="left_foot_collision" type="box" size="0.1 0.035 0.01" pos="0.04 0 -0.025"/>
                  <site name="left_foot" class="contact" pos="0.04 0 -0.035"/>
                  <site name="left_toe" class="contact" pos="0.12 0 -0.035"/>
                  <site name="left_heel" class="contact" pos="-0.05 0 -0.035"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_pitch_link" pos="0 -0.064452 -0.1027">
        <inertial pos="0.002741 -0.047791 -0.02606" quat="0.954862 -0.293964 0.0302556 -0.030122" mass="1.35" diaginertia="0.00181517 0.00153422 0.00116212"/>
        <joint name="right_hip_pitch_joint" class="m7520_14" axis="0 1 0" range="-2.5307 2.8798"/>
        <geom class="visual" type="capsule" size="0.035" fromto="0 0 0 0 -0.052 -0.03" material="dark"/>
        <body name="right_hip_roll_link" pos="0 -0.052 -0.030465" quat="0.996179 0 -0.0873386 0">
          <inertial pos="0.029812 0.001045 -0.087934" quat="0.977808 1.97119e-05 0.205576 0.0403793" mass="1.52" diaginertia="0.00254986 0.00241169 0.00148755"/>
          <joint name="right_hip_roll_joint" class="m7520_22" axis="1 0 0" range="-2.9671 0.5236"/>
          <geom class="visual" type="capsule" size="0.045" fromto="0.02 0 0 0.02 0 -0.09"/>
          <geom class="collision" name="right_hip_roll_collision" type="capsule" size="0.06" fromto="0.02 0 0 0.02 0 -0.08"/>
          <body name="right_hip_yaw_link" pos="0.025001 0 -0.12412">
            <inertial pos="-0.057709 0.010981 -0.15078" quat="0.751181 0.223482 0.15832 0.600598" mass="1.702" diaginertia="0.00776166 0.00717575 0.00160139"/>
            <joint name="right_hip_yaw_joint" class="m7520_14" axis="0 0 1" range="-2.7576 2.7576"/>
            <geom class="visual" type="capsule" size="0.05" fromto="0 0 -0.02 -0.07 -0.002 -0.17"/>
            <geom class="collision" name="right_hip_yaw_thigh_collision" type="capsule" size="0.055" fromto="0 0 -0.03 -0.06 0 -0.17"/>
            <body name="right_knee_link" pos="-0.078273 -0.0021489 -0.17734" quat="0.996179 0 0.0873386 0">
              <inertial pos="0.005457 -0.003964 -0.12074" quat="0.923439 0.0345276 0.0116333 -0.382012" mass="1.932" diaginertia="0.011374 0.0112843 0.00146452"/>
              <joint name="right_knee_joint" class="m7520_22" axis="0 1 0" range="-0.087267 2.8798"/>
              <geom class="visual" type="capsule" size="0.04" fromto="0.01 0 0 0.005 0 -0.29"/>
              <geom class="collision" name="right_knee_shin_collision" type="capsule" size="0.045" fromto="0.01 0 0 0.01 0 -0.15"/>
              <geom class="collision" name="right_knee_brace_collision" type="capsule" size="0.03" fromto="0.01 0 -0.2 0.01 0 -0.28"/>
              <body name="right_ankle_pitch_link" pos="0 9.4445e-05 -0.30001">
                <inertial pos="-0.007269 0 0.011137" quat="0.603053 0.369225 0.369225 0.603053" mass="0.074" diaginertia="1.89e-05 1.40805e-05 6.9195e-06"/>
                <joint name="right_ankle_pitch_joint" class="ankle" axis="0 1 0" range="-0.87267 0.5236"/>
                <geom class="visual" type="cylinder" size="0.02 0.025" quat="0.707107 0.707107 0 0"/>
                <body name="right_ankle_roll_link" pos="0 0 -0.017558">
                  <inertial pos="0.026505 0 -0.016425" quat="0.000481092 0.728482 0.000618967 0.685065" mass="0.608" diaginertia="0.00167218 0.0016161 0.000217621"/>
                  <joint name="right_ankle_roll_joint" class="ankle" axis="1 0 0" range="-0.2618 0.2618"/>
                  <geom class="visual" type="box" size="0.1 0.035 0.01" pos="0.04 0 -0.025" material="dark"/>
                  <geom class="collision" name="right_foot_collision" type="box" size="0.1 0.035 0.01" pos="0.04 0 -0.025"/>
                  <site name="right_foot" class="contact" pos="0.04 0 -0.035"/>
                  <site name="right_toe" class="contact" pos="0.12 0 -0.035"/>
                  <site name="right_heel" class="contact" pos="-0.05 0 -0.035"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="waist_yaw_link">
        <inertial pos="0.003494 0.000233 0.018034" quat="0.289697 0.591001 -0.337795 0.672821" mass="0.214" diaginertia="0.000163531 0.000107714 0.000102205"/>
        <joint name="waist_yaw_joint" class="m7520_14" axis="0 0 1" range="-2.618 2.618"/>
        <geom class="visual" type="cylinder" size="0.04 0.02" pos="0 0 0.02"/>
        <body name="waist_roll_link" pos="-0.0039635 0 0.044">
          <inertial pos="0 2.3e-05 0" quat="0.5 0.5 -0.5 0.5" mass="0.086" diaginertia="8.245e-06 7.079e-06 6.339e-06"/>
          <joint name="waist_roll_joint" class="waist" axis="1 0 0" range="-0.52 0.52"/>
          <geom class="visual" type="sphere" size="0.02"/>
          <body name="torso_link">
            <inertial pos="0.00203158 0.000339683 0.184568" quat="0.999803 -6.03319e-05 0.0198256 0.00131986" mass="7.818" diaginertia="0.121847 0.109825 0.0273735"/>
            <joint name="waist_pitch_joint" class="waist" axis="0 1 0" range="-0.52 0.52"/>
            <geom class="visual" type="box" size="0.07 0.1 0.13" pos="0 0 0.17"/>
            <geom class="visual" type="capsule" size="0.025" fromto="0 0 0.3 0 0 0.37" material="dark"/>
            <geom class="visual" type="sphere" size="0.06" pos="0 0 0.43" material="dark"/>
            <geom class="collision" name="torso_collision" type="capsule" size="0.09" fromto="0.01 0 0.08 0.01 0 0.2"/>
            <geom class="collision" name="head_collision" type="sphere" size="0.06" pos="0 0 0.43"/>
            <site name="imu_torso" pos="-0.03959 -0.00224 0.14792"/>
            <site name="head" pos="0 0 0.4"/>
            <body name="left_shoulder_pitch_link" pos="0.0039563 0.10022 0.24778" quat="0.990264 0.139201 1.38722e-05 -9.86868e-05">
              <inertial pos="0 0.035892 -0.011628" quat="0.654152 0.0130458 -0.326267 0.68225" mass="0.718" diaginertia="0.000465864 0.000432842 0.000406394"/>
              <joint name="left_shoulder_pitch_joint" class="m5020" axis="0 1 0" range="-3.0892 2.6704"/>
              <geom class="visual" type="cylinder" size="0.03 0.025" pos="0 0.04 -0.01" quat="0.707107 0.707107 0 0"/>
              <body name="left_shoulder_roll_link" pos="0 0.038 -0.013831" quat="0.990268 -0.139172 0 0">
                <inertial pos="-0.000227 0.00727 -0.063243" quat="0.701256 -0.0196223 -0.00710317 0.712604" mass="0.643" diaginertia="0.000691311 0.000618011 0.000388977"/>
                <joint name="left_shoulder_roll_joint" class="m5020" axis="1 0 0" range="-1.5882 2.2515"/>
                <geom class="visual" type="capsule" size="0.03" fromto="-0.004 0.006 -0.03 0 0.006 -0.09"/>
                <body name="left_shoulder_yaw_link" pos="0 0.00624 -0.1032">
                  <inertial pos="0.010773 -0.002949 -0.072009" quat="0.716879 -0.0964829 -0.0679942 0.687134" mass="0.734" diaginertia="0.00106187 0.00103217 0.000400661"/>
                  <joint name="left_shoulder_yaw_joint" class="m5020" axis="0 0 1" range="-2.618 2.618"/>
                  <geom class="visual" type="capsule" size="0.032" fromto="0 0 0.0 0.012 0 -0.075"/>
                  <geom class="collision" name="left_shoulder_yaw_collision" type="capsule" size="0.035" fromto="0 0 -0.08 0 0 0.05"/>
                  <body name="left_elbow_link" pos="0.015783 0 -0.080518">
                    <inertial pos="0.064956 0.004454 -0.010062" quat="0.541765 0.636132 0.388821 0.388129" mass="0.6" diaginertia="0.000443035 0.000421612 0.000259353"/>
                    <joint name="left_elbow_joint" class="m5020" axis="0 1 0" range="-1.0472 2.0944"/>
                    <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.09 0 -0.01"/>
                    <geom class="collision" name="left_elbow_collision" type="capsule" size="0.035" fromto="-0.01 0 -0.01 0.08 0 -0.01"/>
                    <body name="left_wrist_roll_link" pos="0.1 0.00188791 -0.01">
                      <inertial pos="0.0171394 0.000537591 4.8864e-07" quat="0.575338 0.411667 -0.574906 0.411094" mass="0.085445" diaginertia="5.48211e-05 4.96646e-05 3.57798e-05"/>
                      <joint name="left_wrist_roll_joint" class="m5020" axis="1 0 0" range="-1.97222 1.97222"/>
                      <geom class="visual" type="capsule" size="0.028" fromto="0 0 0 0.035 0 0"/>
                      <body name="left_wrist_pitch_link" pos="0.038 0 0">
                        <inertial pos="0.0229999 -0.00111685 -0.00111658" quat="0.249998 0.661363 0.293036 0.643608" mass="0.48405" diaginertia="0.000430353 0.000429873 0.000164648"/>
                        <joint name="left_wrist_pitch_joint" class="m4010" axis="0 1 0" range="-1.61443 1.61443"/>
                        <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.045 0 0"/>
                        <geom class="collision" name="left_wrist_pitch_collision" type="capsule" size="0.035" fromto="-0.01 0 0 0.06 0 0"/>
                        <body name="left_wrist_yaw_link" pos="0.046 0 0">
                          <inertial pos="0.0708244 0.000191745 0.00161742" quat="0.510571 0.526295 0.468078 0.493188" mass="0.254576" diaginertia="0.000646113 0.000559993 0.000147566"/>
                          <joint name="left_wrist_yaw_joint" class="m4010" axis="0 0 1" range="-1.61443 1.61443"/>
                          <geom class="visual" type="capsule" size="0.025" fromto="0.01 0 0 0.05 0.003 0" material="dark"/>
                          <geom class="visual" type="box" size="0.045 0.012 0.035" pos="0.09 0.003 0"/>
                          <geom class="collision" name="left_hand_collision" type="capsule" size="0.03" fromto="0.06 0.003 0 0.13 0.003 0"/>
                          <site name="left_hand" pos="0.0415 0.003 0"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
            <body name="right_shoulder_pitch_link" pos="0.0039563 -0.10021 0.24778" quat="0.990264 -0.139201 1.38722e-05 9.86868e-05">
              <inertial pos="0 -0.035892 -0.011628" quat="0.68225 -0.326267 0.0130458 0.654152" mass="0.718" diaginertia="0.000465864 0.000432842 0.000406394"/>
              <joint name="right_shoulder_pitch_joint" class="m5020" axis="0 1 0" range="-3.0892 2.6704"/>
              <geom class="visual" type="cylinder" size="0.03 0.025" pos="0 -0.04 -0.01" quat="0.707107 0.707107 0 0"/>
              <body name="right_shoulder_roll_link" pos="0 -0.038 -0.013831" quat="0.990268 0.139172 0 0">
                <inertial pos="-0.000227 -0.00727 -0.063243" quat="0.712604 -0.00710317 -0.0196223 0.701256" mass="0.643" diaginertia="0.000691311 0.000618011 0.000388977"/>
                <joint name="right_shoulder_roll_joint" class="m5020" axis="1 0 0" range="-2.2515 1.5882"/>
                <geom class="visual" type="capsule" size="0.03" fromto="-0.004 -0.006 -0.03 0 -0.006 -0.09"/>
                <body name="right_shoulder_yaw_link" pos="0 -0.00624 -0.1032">
                  <inertial pos="0.010773 0.002949 -0.072009" quat="0.687134 -0.0679942 -0.0964829 0.716879" mass="0.734" diaginertia="0.00106187 0.00103217 0.000400661"/>
                  <joint name="right_shoulder_yaw_joint" class="m5020" axis="0 0 1" range="-2.618 2.618"/>
                  <geom class="visual" type="capsule" size="0.032" fromto="0 0 0.0 0.012 0 -0.075"/>
                  <geom class="collision" name="right_shoulder_yaw_collision" type="capsule" size="0.035" fromto="0 0 -0.08 0 0 0.05"/>
                  <body name="right_elbow_link" pos="0.015783 0 -0.080518">
                    <inertial pos="0.064956 -0.004454 -0.010062" quat="0.388129 0.388821 0.636132 0.541765" mass="0.6" diaginertia="0.000443035 0.000421612 0.000259353"/>
                    <joint name="right_elbow_joint" class="m5020" axis="0 1 0" range="-1.0472 2.0944"/>
                    <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.09 0 -0.01"/>
                    <geom class="collision" name="right_elbow_collision" type="capsule" size="0.035" fromto="-0.01 0 -0.01 0.08 0 -0.01"/>
                    <body name="right_wrist_roll_link" pos="0.1 -0.00188791 -0.01">
                      <inertial pos="0.0171394 -0.000537591 4.8864e-07" quat="0.411667 0.575338 -0.411094 0.574906" mass="0.085445" diaginertia="5.48211e-05 4.96646e-05 3.57798e-05"/>
                      <joint name="right_wrist_roll_joint" class="m5020" axis="1 0 0" range="-1.97222 1.97222"/>
                      <geom class="visual" type="capsule" size="0.028" fromto="0 0 0 0.035 0 0"/>
                      <body name="right_wrist_pitch_link" pos="0.038 0 0">
                        <inertial pos="0.0229999 0.00111685 -0.00111658" quat="0.643608 0.293036 0.661363 0.249998" mass="0.48405" diaginertia="0.000430353 0.000429873 0.000164648"/>
                        <joint name="right_wrist_pitch_joint" class="m4010" axis="0 1 0" range="-1.61443 1.61443"/>
                        <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.045 0 0"/>
                        <geom class="collision" name="right_wrist_pitch_collision" type="capsule" size="0.035" fromto="-0.01 0 0 0.06 0 0"/>
                        <body name="right_wrist_yaw_link" pos="0.046 0 0">
                          <inertial pos="0.0708244 -0.000191745 0.00161742" quat="0.493188 0.468078 0.526295 0.510571" mass="0.254576" diaginertia="0.000646113 0.000559993 0.000147566"/>
                          <joint name="right_wrist_yaw_joint" class="m4010" axis="0 0 1" range="-1.61443 1.61443"/>
                          <geom class="visual" type="capsule" size="0.025" fromto="0.01 0 0 0.05 -0.003 0" material="dark"/>
                          <geom class="visual" type="box" size="0.045 0.012 0.035" pos="0.09 -0.003 0"/>
                          <geom class="collision" name="right_hand_collision" type="capsule" size="0.03" fromto="0.06 -0.003 0 0.13 -0.003 0"/>
                          <site name="right_hand" pos="0.0415 -0.003 0"/>
                        </body>
                      </body>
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

  <actuator>
    <position name="left_hip_pitch_joint" joint="left_hip_pitch_joint" class="m7520_14"/>
    <position name="left_hip_roll_joint" joint="left_hip_roll_joint" class="m7520_22"/>
    <position name="left_hip_yaw_joint" joint="left_hip_yaw_joint" class="m7520_14"/>
    <position name="left_knee_joint" joint="left_knee_joint" class="m7520_22"/>
    <position name="left_ankle_pitch_joint" joint="left_ankle_pitch_joint" class="ankle"/>
    <position name="left_ankle_roll_joint" joint="left_ankle_roll_joint" class="ankle"/>
    <position name="right_hip_pitch_joint" joint="right_hip_pitch_joint" class="m7520_14"/>
    <position name="right_hip_roll_joint" joint="right_hip_roll_joint" class="m7520_22"/>
    <position name="right_hip_yaw_joint" joint="right_hip_yaw_joint" class="m7520_14"/>
    <position name="right_knee_joint" joint="right_knee_joint" class="m7520_22"/>
    <position name="right_ankle_pitch_joint" joint="right_ankle_pitch_joint" class="ankle"/>
    <position name="right_ankle_roll_joint" joint="right_ankle_roll_joint" class="ankle"/>
    <position name="waist_yaw_joint" joint="waist_yaw_joint" class="m7520_14"/>
    <position name="waist_roll_joint" joint="waist_roll_joint" class="waist"/>
    <position name="waist_pitch_joint" joint="waist_pitch_joint" class="waist"/>
    <position name="left_shoulder_pitch_joint" joint="left_shoulder_pitch_joint" class="m5020"/>
    <position name="left_shoulder_roll_joint" joint="left_shoulder_roll_joint" class="m5020"/>
    <position name="left_shoulder_yaw_joint" joint="left_shoulder_yaw_joint" class="m5020"/>
    <position name="left_elbow_joint" joint="left_elbow_joint" class="m5020"/>
    <position name="left_wrist_roll_joint" joint="left_wrist_roll_joint" class="m5020"/>
    <position name="left_wrist_pitch_joint" joint="left_wrist_pitch_joint" class="m4010"/>
    <position name="left_wrist_yaw_joint" joint="left_wrist_yaw_joint" class="m4010"/>
    <position name="right_shoulder_pitch_joint" joint="right_shoulder_pitch_joint" class="m5020"/>
    <position name="right_shoulder_roll_joint" joint="right_shoulder_roll_joint" class="m5020"/>
    <position name="right_shoulder_yaw_joint" joint="right_shoulder_yaw_joint" class="m5020"/>
    <position name="right_elbow_joint" joint="right_elbow_joint" class="m5020"/>
    <position name="right_wrist_roll_joint" joint="right_wrist_roll_joint" class="m5020"/>
    <position name="right_wrist_pitch_joint" joint="right_wrist_pitch_joint" class="m4010"/>
    <position name="right_wrist_yaw_joint" joint="right_wrist_yaw_joint" class="m4010"/>
  </actuator>

  <keyframe>
    <!-- standing, knees slightly bent (mjlab / BeyondMimic G1 init pose); pelvis height puts the soles on z = 0 -->
    <key name="home" qpos="0 0 0.7571 1 0 0 0 -0.312 0 0 0.669 -0.363 0 -0.312 0 0 0.669 -0.363 0 0 0 0 0.2 0.2 0 0.6 0 0 0 0.2 -0.2 0 0.6 0 0 0" ctrl="-0.312 0 0 0.669 -0.363 0 -0.312 0 0 0.669 -0.363 0 0 0 0 0.2 0.2 0 0.6 0 0 0 0.2 -0.2 0 0.6 0 0 0"/>
  </keyframe>
</mujoco>
