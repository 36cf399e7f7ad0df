# Yuna hexapod (HEBI Daisy, NUS MARMot lab), 18 DoF. Model: assets/yuna/yuna.xml, written from the
# published figures (the paper authors' yuna_new.xml kinematics, marmotlab yuna.urdf masses/limits).
# Legs: 1 front-left, 2 front-right, 3 mid-left, 4 mid-right, 5 back-left, 6 back-right.
name: yuna
description: Yuna hexapod (HEBI Daisy), 18 DoF
mjcf: assets/yuna/yuna.xml
root_body: base
parts:
  FL_leg: [1FL_base, 1FL_shoulder, 1FL_elbow]
  FR_leg: [2FR_base, 2FR_shoulder, 2FR_elbow]
  ML_leg: [3ML_base, 3ML_shoulder, 3ML_elbow]
  MR_leg: [4MR_base, 4MR_shoulder, 4MR_elbow]
  BL_leg: [5BL_base, 5BL_shoulder, 5BL_elbow]
  BR_leg: [6BR_base, 6BR_shoulder, 6BR_elbow]
feet: [foot_1FL_end, foot_2FR_end, foot_3ML_end, foot_4MR_end, foot_5BL_end, foot_6BR_end]
end_effectors:              # the front legs act as arms in loco-manipulation
  FL_tip: foot_1FL_end
  FR_tip: foot_2FR_end
nominal_base_height: 0.253                      # m, foot spheres (r 0.03) touching the floor
default_pose:                                   # legs straight down: elbows -pi/2 (left), +pi/2 (right)
  ".*_(base|shoulder)": 0.0
  "[135].._elbow": -1.5708
  "[246].._elbow": 1.5708
control:
  kp: 300.0                 # N·m/rad (the authors' Yuna position gains)
  kd: 1.0
  effort_limit: 60.0        # N·m, the URDF figure (hardware peaks: X8-9 ≈ 9, X8-16 ≈ 16 N·m)
  action_scale: 0.5         # the authors' hexapod position-mode scale
sim:
  dt: 0.005
  decimation: 4
  integrator: implicitfast                      # as mjlab / MuJoCo Playground
