# Unitree Go2 quadruped (12 DoF). Model: assets/go2/go2.xml, written from the published figures
# (MuJoCo Menagerie / unitree_mujoco): joint order FL, FR, RL, RR × (hip, thigh, calf).
name: go2
description: Unitree Go2 quadruped, 12 DoF, 15.2 kg
mjcf: assets/go2/go2.xml
root_body: base
parts:
  FL_leg: [FL_hip_joint, FL_thigh_joint, FL_calf_joint]
  FR_leg: [FR_hip_joint, FR_thigh_joint, FR_calf_joint]
  RL_leg: [RL_hip_joint, RL_thigh_joint, RL_calf_joint]
  RR_leg: [RR_hip_joint, RR_thigh_joint, RR_calf_joint]
feet: [FL_foot, FR_foot, RL_foot, RR_foot]     # sites at the foot-sphere centres (radius 0.022 m)
end_effectors:                                  # front paws act as hands in loco-manipulation
  FL_paw: FL_foot
  FR_paw: FR_foot
nominal_base_height: 0.2884                     # m, base origin above the floor, foot spheres touching it
default_pose:
  ".*_hip_joint": 0.0
  ".*_thigh_joint": 0.9
  ".*_calf_joint": -1.8
control:
  # Gains that hold the standing pose (2.4 cm sag at kp 60; the authors' RL gains 20 / 0.5 sag 9 cm
  # without a policy). A tracking recipe may override them.
  kp: 60.0                                      # N·m/rad
  kd: 2.0                                       # N·m·s/rad
  effort_limit: {".*_hip_joint": 23.7, ".*_thigh_joint": 23.7, ".*_calf_joint": 45.43}   # N·m
  action_scale: 0.25                            # rad per unit action
sim:
  dt: 0.005                                     # s, physics step
  decimation: 4                                 # 50 Hz control
  integrator: implicitfast                      # as mjlab / MuJoCo Playground
