# B2 + Z1 arm locomotion recipe. `track:` = tracking env + privileged PPO teacher (paper §3.4, App. D).
# Weights: Table 13 (B2-Z1 column); noise: Table 10; randomisation: Table 12 (B2-Z1). See docs/tracking.md.
name: b2_z1_locomotion
task: b2_z1_locomotion
extends: _base.yaml               # library / retarget / correct / causal settings and profiles shared by all recipes
track:
  robot: b2_z1
  references:
    source: synthetic
    kinds: [walk, trot, turn]
    clips_per_kind: 3
    clip_s: 12.0
    held_out: 0.2
  env:
    num_envs: 256
    episode_s: 10.0
    action_clip: 10.0
    observation_noise: false
    undesired_contact_bodies: [base_link, ".*_hip", ".*_thigh", "z1/link0[0-6]"]
  prior: {schedule: linear, iterations: 300}
  observations:
    policy:
      base_ang_vel: {noise: 0.8}
      projected_gravity: {noise: 0.12}
      joint_pos: {noise: 0.03}
      joint_vel: {noise: 3.0}
      last_action: null
      ref_joint_pos: {offsets: [0, 1]}
      ref_base_lin_vel: {offsets: [0, 1]}
      ref_base_ang_vel: {offsets: [0, 1]}
      ref_base_orientation: {offsets: [0, 1]}
    privileged:
      ref_window_joints: {term: ref_joint_pos, offsets: [-4, -2, 2, 4, 8]}
      ref_window_points: {term: ref_points, offsets: [0, 1, 4]}
      body_pos: null
      points_error: null
      base_height_error: null
      root_lin_vel: null
      joint_torque: {scale: 0.01}
      foot_contact: null
      motion_id: null
  rewards:                       # Table 13, B2-Z1
    leg_joint_pos_imitation: {term: joint_pos_imitation, weight: 0.5, sigma: 0.3, joints: [FL_leg, FR_leg, RL_leg, RR_leg]}
    arm_joint_pos_imitation: {term: joint_pos_imitation, weight: 2.0, sigma: 0.3, joints: [arm, gripper]}
    projected_gravity_imitation: {weight: 0.5, sigma: 0.3}
    foot_pos_imitation: {weight: 1.0, sigma: 0.1}
    ee_pos_imitation: {weight: 2.0, sigma: 0.1}
    lin_vel_xy: {weight: 2.0, sigma: 0.5}
    lin_vel_z: {weight: 0.75, sigma: 0.5}
    yaw_rate: {weight: 0.5, sigma: 0.5}
    base_height_error: -10.0
    foot_slip: -0.08
    impact: -0.005
    undesired_contacts: -3.0
    ang_vel_xy: -0.05
    leg_joint_acc: {term: joint_acc, weight: -2.5e-7, joints: [FL_leg, FR_leg, RL_leg, RR_leg]}
    arm_joint_acc: {term: joint_acc, weight: -5.0e-7, joints: [arm, gripper]}
    leg_joint_torque: {term: joint_torque_l2, weight: -1.0e-5, joints: [FL_leg, FR_leg, RL_leg, RR_leg]}
    arm_joint_torque: {term: joint_torque_l2, weight: -2.0e-5, joints: [arm, gripper]}
    leg_action_rate: {term: action_rate, weight: -0.01, joints: [FL_leg, FR_leg, RL_leg, RR_leg]}
    arm_action_rate: {term: action_rate, weight: -0.025, joints: [arm, gripper]}
    leg_action_smoothness: {term: action_smoothness, weight: -0.01, joints: [FL_leg, FR_leg, RL_leg, RR_leg]}
    arm_action_smoothness: {term: action_smoothness, weight: -0.025, joints: [arm, gripper]}
    leg_joint_limits: {term: joint_limits, weight: -2.0, joints: [FL_leg, FR_leg, RL_leg, RR_leg]}
    default_leg_pose: {term: default_pose, weight: -0.25e-3, joints: [FL_leg, FR_leg, RL_leg, RR_leg]}
    leg_distance: {weight: -1.5, min_distance: 0.15}
    foot_contact_force: {weight: -1.0e-4, max_force: 600.0}
  terminations:
    base_height: {threshold: 0.2}
    orientation: {threshold: 0.8}
    undesired_contact: null
    root_drift: {threshold: 1.0}
  randomisation:                 # Table 12, B2-Z1
    base_mass_scale: [0.9, 1.15]
    link_mass_scale: [0.85, 1.15]
    com_offset: {x: [-0.04, 0.04], y: [-0.03, 0.03], z: [-0.03, 0.03]}
    external_force: [-40, 40]
    external_torque: [-20, 20]
    force_interval_s: [1, 3]
    mount_body: "z1/"
    mount_offset: {x: [-0.003, 0.003], z: [-0.002, 0.002]}
    kp_scale: [0.85, 1.15]
    kd_scale: [0.85, 1.15]
  ppo: {steps_per_env: 24, iterations: 500, hidden: [512, 256, 128]}
  student: {history: 5}          # App. D: B2-Z1's student sees a flattened history of five observations
profiles:
  smoke:
    track:
      env: {num_envs: 16}
      ppo: {hidden: [64, 64], iterations: 2}
      prior: {iterations: 2}
      references: {minutes: 0.5}
      student: {hidden: [64, 64], iterations: 2}
  quick:
    track:
      env: {num_envs: 128}
      ppo: {hidden: [256, 128], iterations: 300, time_limit_s: 1800}
      prior: {iterations: 150}
