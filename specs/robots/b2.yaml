# Unitree B2 quadruped (12 DoF). Model: assets/b2/b2.xml, written from the published figures
# (unitree_mujoco b2.xml): joint order FL, FR, RL, RR × (hip, thigh, calf).
name: b2
description: Unitree B2 quadruped, 12 DoF
mjcf: assets/b2/b2.xml
root_body: base_link
parts:
  FL_leg: [FL_hip_joint, FL_thigh_joint, FL_calf_joint]
  FR_leg: [FR_hip_joint, FR_thigh_joint, FR_calf_joint]
  RL_leg: [RL_hip_joint, RL_thigh_joint, RL_calf_joint]
  RR_leg: [RR_hip_joint, RR_thigh_joint, RR_calf_joint]
feet: [FL_foot, FR_foot, RL_foot, RR_foot]
end_effectors:
  FL_paw: FL_foot
  FR_paw: FR_foot
nominal_base_height: 0.5435                    # m, foot spheres (r 0.032) touching the floor
default_pose:
  ".*_hip_joint": 0.0
  ".*_thigh_joint": 0.8
  ".*_calf_joint": -1.5
control:
  kp: 1000.0                                    # N·m/rad: holds 83.5 kg (kp 500 still sags 3.3 cm)
  kd: 20.0
  effort_limit: {".*_hip_joint": 200.0, ".*_thigh_joint": 200.0, ".*_calf_joint": 300.0}   # N·m
  action_scale: 0.25
sim:
  dt: 0.005
  decimation: 4
  integrator: implicitfast                      # as mjlab / MuJoCo Playground
