<!-- Yuna hexapod (HEBI "Daisy" X-Series kit, NUS MARMot lab), written for xmorph from the published figures.

  Kinematics (body offsets, quats, joint axes) and the leg masses/inertias: the paper authors' Yuna MJCF
  (Maker-Rat/morph yuna_new.xml): per leg 0.79 + 0.977 + 0.462 = 2.229 kg (base actuator + bracket, shoulder
  actuator + upper tube, elbow actuator side + lower tube + foot).
  Chassis: yuna_new.xml gives no inertial for it; mass 5.0 kg and COM (0.05, 0, 0.075) from HEBI daisyChassis.hrdf;
  its inertia is that of the authors' primitive chassis geoms (box 0.16 x 0.15 x 0.18 m and six tubes) rescaled to
  5.0 kg (assumption; no published chassis inertia). Total mass 18.37 kg. (marmotlab yuna.urdf, a different
  model with a 0.2375 / 0.1875 m hip circle, weighs 30.18 kg incl. a 0.56 kg RealSense; not used.)
  Joint limits: marmotlab yuna.urdf (base +-1.5708, shoulder +-1.5708, elbow +-3.1415; yuna_new.xml has +-3.14
  placeholders). HEBI safety limits (makeDaisySafetyLimits.m) are tighter but written in HEBI's joint sign
  convention: base +-pi/2, shoulder [-pi/2, pi/4] left / [-pi/4, pi/2] right, elbow [-pi, 0] left / [0, pi] right.
  Effort: 60 N m placeholder as in the URDF; the hardware peaks are lower (X8-9 ~9 N m base/elbow, X8-16 ~16 N m
  shoulder). Joint damping 0.1 and friction 0.2 from the URDF dynamics tags; no armature figure.
  PD gains (viewer defaults only; the robot YAML is the source of truth): Kp 300 (the authors' value), Kv 1.
  Foot: sphere r 0.03 (URDF collision sphere) centred on the foot point, elbow-tube frame (0.3255, 0, 0.02);
  sites foot_<leg>_end sit at that centre. Legs: 1 front-left, 2 front-right, 3 mid-left, 4 mid-right, 5 back-left,
  6 back-right; joint order per leg base, shoulder, elbow. Home: base = shoulder = 0, elbow -pi/2 (left legs) /
  +pi/2 (right legs), which points the lower legs straight down in this model. -->
<mujoco model="yuna">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005"/>

  <default>
    <default class="yuna">
      <joint damping="0.1" frictionloss="0.2"/>
      <geom density="0" mass="0"/>
      <site size="0.01" group="4" rgba="1 0 0 1"/>
      <position kp="300" kv="1" forcerange="-60 60" inheritrange="1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" material="black"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="0" group="3" rgba="0.2 0.6 0.2 0.3"/>
      </default>
      <default class="foot">
        <geom contype="1" conaffinity="0" group="3" condim="3" friction="1 0.005 0.0001" rgba="0.2 0.6 0.2 0.5"/>
        <site size="0.01" rgba="0 0 1 1"/>
      </default>
      <default class="base">
        <joint range="-1.5708 1.5708"/>
      </default>
      <default class="shoulder">
        <joint range="-1.5708 1.5708"/>
      </default>
      <default class="elbow">
        <joint range="-3.1415 3.1415"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="black" rgba="0.1 0.1 0.1 1"/>
    <material name="red" rgba="0.91 0.43 0.218 1"/>
    <material name="dark" rgba="0.2 0.2 0.2 1"/>
  </asset>

  <worldbody>
    <body name="base" pos="0 0 0.2530" childclass="yuna">
      <inertial pos="0.05 0 0.075" mass="5.0" diaginertia="0.02735 0.03107 0.02813"/>
      <freejoint name="root"/>
      <geom class="visual" type="box" size="0.08 0.075 0.09" pos="0 0 0.06"/>
      <geom class="collision" name="chassis_collision" type="box" size="0.08 0.075 0.09" pos="0 0 0.06"/>
      <geom class="visual" type="cylinder" size="0.0158 0.063" pos="0.1209 -0.06985 -0.02" quat="0.68303 0.183012 0.682998 -0.183003"/>
      <geom class="visual" type="cylinder" size="0.0158 0.063" pos="0.1209 0.06985 -0.02" quat="0.68303 -0.183012 0.682998 0.183003"/>
      <geom class="visual" type="cylinder" size="0.0158 0.063" pos="-0.1209 0.06985 -0.02" quat="0.68303 0.183012 0.682998 -0.183003"/>
      <geom class="visual" type="cylinder" size="0.0158 0.063" pos="-0.1209 -0.06985 -0.02" quat="0.68303 -0.183012 0.682998 0.183003"/>
      <geom class="visual" type="cylinder" size="0.0158 0.038" pos="0 0.1147 -0.02" quat="0.500023 0.5 0.5 -0.499977"/>
      <geom class="visual" type="cylinder" size="0.0158 0.038" pos="0 -0.1147 -0.02" quat="0.500023 0.5 0.5 -0.499977"/>
      <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="0.225166 0.13 0.0225" quat="0.965926 0 0 0.25882" material="red"/>
      <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="0.225166 -0.13 0.0225" quat="0.965926 0 0 -0.25882" material="red"/>
      <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="-8.81569e-07 0.24 0.0225" quat="0.707105 0 0 0.707108" material="red"/>
      <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="-8.81569e-07 -0.24 0.0225" quat="0.707105 0 0 -0.707108" material="red"/>
      <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="-0.225167 0.129999 0.0225" quat="0.258816 0 0 0.965927" material="red"/>
      <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="-0.225167 -0.129999 0.0225" quat="0.258816 0 0 -0.965927" material="red"/>
      <body name="base_1FL_shoulder" pos="0.225166 0.13 0.0475" quat="0.965926 0 0 0.25882">
        <inertial pos="0.025037 0.000167526 0.019435" quat="-0.245347 0.741975 0.26607 0.564344" mass="0.79" diaginertia="0.00101903 0.000877696 0.000606846"/>
        <joint name="1FL_base" class="base" axis="0 0 1"/>
        <geom class="visual" type="box" size="0.0375 0.0225 0.055" pos="0 -0.0225 0.055" material="red"/>
        <body name="shoulder_1FL_tube" pos="0 0.025 0.0550003" quat="0.707109 -0.707105 0 0">
          <inertial pos="0.079914 0.0219432 0.211241" quat="0.682659 -0.198291 -0.120964 0.692838" mass="0.977" diaginertia="0.0339682 0.0309709 0.00340561"/>
          <joint name="1FL_shoulder" class="shoulder" axis="0 0 1"/>
          <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
          <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="0.325 0 -0.0225" material="red"/>
          <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.3125 0 0.02"/>
          <body name="elbow_1FL_tube" pos="0.325 -1.26046e-07 -0.0475" quat="1.32679e-06 1 0 0">
            <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00523745 0.00523745 0.0003204"/>
            <joint name="1FL_elbow" class="elbow" axis="0 0 1"/>
            <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
            <geom class="visual" type="sphere" size="0.03" pos="0.3255 0 0.02" material="dark"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.29 0 0.02"/>
            <geom class="foot" name="foot_1FL" type="sphere" size="0.03" pos="0.3255 0 0.02"/>
            <site name="foot_1FL_end" class="foot" pos="0.3255 0 0.02"/>
          </body>
        </body>
      </body>
      <body name="base_2FR_shoulder" pos="0.225166 -0.13 0.0475" quat="0.965926 0 0 -0.25882">
        <inertial pos="0.0164411 -0.0249092 0.0244779" quat="0.487469 0.615384 -0.357621 0.505751" mass="0.79" diaginertia="0.00124422 0.00111171 0.000599401"/>
        <joint name="2FR_base" class="base" axis="0 0 1"/>
        <geom class="visual" type="box" size="0.0375 0.0225 0.055" pos="0 0.0225 0.055" material="red"/>
        <body name="shoulder_2FR_tube" pos="0 -0.025 0.0550003" quat="0.707109 0.707105 0 0">
          <inertial pos="0.079914 0.0219432 0.211241" quat="0.682659 -0.198291 -0.120964 0.692838" mass="0.977" diaginertia="0.0339682 0.0309709 0.00340561"/>
          <joint name="2FR_shoulder" class="shoulder" axis="0 0 1"/>
          <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
          <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="0.325 0 -0.0225" material="red"/>
          <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.3125 0 0.02"/>
          <body name="elbow_2FR_tube" pos="0.325 -1.26046e-07 -0.0475" quat="1.32679e-06 1 0 0">
            <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00523745 0.00523745 0.0003204"/>
            <joint name="2FR_elbow" class="elbow" axis="0 0 1"/>
            <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
            <geom class="visual" type="sphere" size="0.03" pos="0.3255 0 0.02" material="dark"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.29 0 0.02"/>
            <geom class="foot" name="foot_2FR" type="sphere" size="0.03" pos="0.3255 0 0.02"/>
            <site name="foot_2FR_end" class="foot" pos="0.3255 0 0.02"/>
          </body>
        </body>
      </body>
      <body name="base_3ML_shoulder" pos="-8.81569e-07 0.24 0.0475" quat="0.707105 0 0 0.707108">
        <inertial pos="0.025037 0.000167526 0.019435" quat="-0.245347 0.741975 0.26607 0.564344" mass="0.79" diaginertia="0.00101903 0.000877696 0.000606846"/>
        <joint name="3ML_base" class="base" axis="0 0 1"/>
        <geom class="visual" type="box" size="0.0375 0.0225 0.055" pos="0 -0.0225 0.055" material="red"/>
        <body name="shoulder_3ML_tube" pos="0 0.025 0.0550003" quat="0.707109 -0.707105 0 0">
          <inertial pos="0.079914 0.0219432 0.211241" quat="0.682659 -0.198291 -0.120964 0.692838" mass="0.977" diaginertia="0.0339682 0.0309709 0.00340561"/>
          <joint name="3ML_shoulder" class="shoulder" axis="0 0 1"/>
          <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
          <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="0.325 0 -0.0225" material="red"/>
          <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.3125 0 0.02"/>
          <body name="elbow_3ML_tube" pos="0.325 -1.26046e-07 -0.0475" quat="1.32679e-06 1 0 0">
            <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00523745 0.00523745 0.0003204"/>
            <joint name="3ML_elbow" class="elbow" axis="0 0 1"/>
            <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
            <geom class="visual" type="sphere" size="0.03" pos="0.3255 0 0.02" material="dark"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.29 0 0.02"/>
            <geom class="foot" name="foot_3ML" type="sphere" size="0.03" pos="0.3255 0 0.02"/>
            <site name="foot_3ML_end" class="foot" pos="0.3255 0 0.02"/>
          </body>
        </body>
      </body>
      <body name="base_4MR_shoulder" pos="-8.81569e-07 -0.24 0.0475" quat="0.707105 0 0 -0.707108">
        <inertial pos="0.0164411 -0.0249092 0.0244779" quat="0.487469 0.615384 -0.357621 0.505751" mass="0.79" diaginertia="0.00124422 0.00111171 0.000599401"/>
        <joint name="4MR_base" class="base" axis="0 0 1"/>
        <geom class="visual" type="box" size="0.0375 0.0225 0.055" pos="0 0.0225 0.055" material="red"/>
        <body name="shoulder_4MR_tube" pos="0 -0.025 0.0550003" quat="0.707109 0.707105 0 0">
          <inertial pos="0.079914 0.0219432 0.211241" quat="0.682659 -0.198291 -0.120964 0.692838" mass="0.977" diaginertia="0.0339682 0.0309709 0.00340561"/>
          <joint name="4MR_shoulder" class="shoulder" axis="0 0 1"/>
          <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
          <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="0.325 0 -0.0225" material="red"/>
          <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.3125 0 0.02"/>
          <body name="elbow_4MR_tube" pos="0.325 -1.26046e-07 -0.0475" quat="1.32679e-06 1 0 0">
            <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00523745 0.00523745 0.0003204"/>
            <joint name="4MR_elbow" class="elbow" axis="0 0 1"/>
            <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
            <geom class="visual" type="sphere" size="0.03" pos="0.3255 0 0.02" material="dark"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.29 0 0.02"/>
            <geom class="foot" name="foot_4MR" type="sphere" size="0.03" pos="0.3255 0 0.02"/>
            <site name="foot_4MR_end" class="foot" pos="0.3255 0 0.02"/>
          </body>
        </body>
      </body>
      <body name="base_5BL_shoulder" pos="-0.225167 0.129999 0.0475" quat="0.258816 0 0 0.965927">
        <inertial pos="0.025037 0.000167526 0.019435" quat="-0.245347 0.741975 0.26607 0.564344" mass="0.79" diaginertia="0.00101903 0.000877696 0.000606846"/>
        <joint name="5BL_base" class="base" axis="0 0 1"/>
        <geom class="visual" type="box" size="0.0375 0.0225 0.055" pos="0 -0.0225 0.055" material="red"/>
        <body name="shoulder_5BL_tube" pos="0 0.025 0.0550003" quat="0.707109 -0.707105 0 0">
          <inertial pos="0.079914 0.0219432 0.211241" quat="0.682659 -0.198291 -0.120964 0.692838" mass="0.977" diaginertia="0.0339682 0.0309709 0.00340561"/>
          <joint name="5BL_shoulder" class="shoulder" axis="0 0 1"/>
          <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
          <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="0.325 0 -0.0225" material="red"/>
          <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.3125 0 0.02"/>
          <body name="elbow_5BL_tube" pos="0.325 -1.26046e-07 -0.0475" quat="1.32679e-06 1 0 0">
            <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00523745 0.00523745 0.0003204"/>
            <joint name="5BL_elbow" class="elbow" axis="0 0 1"/>
            <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
            <geom class="visual" type="sphere" size="0.03" pos="0.3255 0 0.02" material="dark"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.29 0 0.02"/>
            <geom class="foot" name="foot_5BL" type="sphere" size="0.03" pos="0.3255 0 0.02"/>
            <site name="foot_5BL_end" class="foot" pos="0.3255 0 0.02"/>
          </body>
        </body>
      </body>
      <body name="base_6BR_shoulder" pos="-0.225167 -0.129999 0.0475" quat="0.258816 0 0 -0.965927">
        <inertial pos="0.0164411 -0.0249092 0.0244779" quat="0.487469 0.615384 -0.357621 0.505751" mass="0.79" diaginertia="0.00124422 0.00111171 0.000599401"/>
        <joint name="6BR_base" class="base" axis="0 0 1"/>
        <geom class="visual" type="box" size="0.0375 0.0225 0.055" pos="0 0.0225 0.055" material="red"/>
        <body name="shoulder_6BR_tube" pos="0 -0.025 0.0550003" quat="0.707109 0.707105 0 0">
          <inertial pos="0.079914 0.0219432 0.211241" quat="0.682659 -0.198291 -0.120964 0.692838" mass="0.977" diaginertia="0.0339682 0.0309709 0.00340561"/>
          <joint name="6BR_shoulder" class="shoulder" axis="0 0 1"/>
          <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
          <geom class="visual" type="box" size="0.0375 0.055 0.0225" pos="0.325 0 -0.0225" material="red"/>
          <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.3125 0 0.02"/>
          <body name="elbow_6BR_tube" pos="0.325 -1.26046e-07 -0.0475" quat="1.32679e-06 1 0 0">
            <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00523745 0.00523745 0.0003204"/>
            <joint name="6BR_elbow" class="elbow" axis="0 0 1"/>
            <geom class="visual" type="cylinder" size="0.016 0.1498" pos="0.1625 0 0.02" quat="0.707107 0 0.707107 0"/>
            <geom class="visual" type="sphere" size="0.03" pos="0.3255 0 0.02" material="dark"/>
            <geom class="collision" type="capsule" size="0.016" fromto="0.0125 0 0.02 0.29 0 0.02"/>
            <geom class="foot" name="foot_6BR" type="sphere" size="0.03" pos="0.3255 0 0.02"/>
            <site name="foot_6BR_end" class="foot" pos="0.3255 0 0.02"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="1FL_base" joint="1FL_base" class="yuna"/>
    <position name="1FL_shoulder" joint="1FL_shoulder" class="yuna"/>
    <position name="1FL_elbow" joint="1FL_elbow" class="yuna"/>
    <position name="2FR_base" joint="2FR_base" class="yuna"/>
    <position name="2FR_shoulder" joint="2FR_shoulder" class="yuna"/>
    <position name="2FR_elbow" joint="2FR_elbow" class="yuna"/>
    <position name="3ML_base" joint="3ML_base" class="yuna"/>
    <position name="3ML_shoulder" joint="3ML_shoulder" class="yuna"/>
    <position name="3ML_elbow" joint="3ML_elbow" class="yuna"/>
    <position name="4MR_base" joint="4MR_base" class="yuna"/>
    <position name="4MR_shoulder" joint="4MR_shoulder" class="yuna"/>
    <position name="4MR_elbow" joint="4MR_elbow" class="yuna"/>
    <position name="5BL_base" joint="5BL_base" class="yuna"/>
    <position name="5BL_shoulder" joint="5BL_shoulder" class="yuna"/>
    <position name="5BL_elbow" joint="5BL_elbow" class="yuna"/>
    <position name="6BR_base" joint="6BR_base" class="yuna"/>
    <position name="6BR_shoulder" joint="6BR_shoulder" class="yuna"/>
    <position name="6BR_elbow" joint="6BR_elbow" class="yuna"/>
  </actuator>

  <keyframe>
    <!-- standing pose of the lab's legged_gym config; base height puts the foot spheres on z = 0 -->
    <key name="home" qpos="0 0 0.2530 1 0 0 0 0 0 -1.5708 0 0 1.5708 0 0 -1.5708 0 0 1.5708 0 0 -1.5708 0 0 1.5708" ctrl="0 0 -1.5708 0 0 1.5708 0 0 -1.5708 0 0 1.5708 0 0 -1.5708 0 0 1.5708"/>
  </keyframe>
</mujoco>
