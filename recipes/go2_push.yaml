# Go2 box pushing with the right front paw as a downstream task learned from a transferred motion prior,
# with the from-scratch baseline. `xmorph train task --recipe go2_push --prior none|action|shaping|warmstart`.
name: go2_push
description: Go2 pushes a box forward with its right front paw (downstream task, prior vs scratch)
task: go2_locomanip
extends: _base.yaml
downstream:
  scene:
    object: box
    pos: {x: [0.27, 0.30], y: [-0.12, -0.08]}    # box centre (m, world), per world and reset
    box: {size: [0.1, 0.16, 0.1], mass: 0.3, friction: 0.5}
  limb: FR_paw
  success: 0.04                  # m pushed along +x
  reference:
    behaviour: reach
    seconds: 4.0
    params: {limb: FR_paw, count: 1, x: 0.2, y: 0.0, z: 0.1}
  priors:
    action: {schedule: linear, iterations: 25}
    shaping: {iterations: 25, rewards: {joint_pos_imitation: {weight: 1.0, sigma: 0.3},
                                        ee_pos_imitation: {weight: 2.0, sigma: 0.1}}}
    warmstart: {iterations: 25}
  train: {iterations: 40, seeds: 3}
  eval: {worlds: 32}
track:
  robot: go2
  references: {source: synthetic}
  env:
    num_envs: 64
    episode_s: 4.0
    undesired_contact_bodies: [base, ".*_thigh"]
    init_noise: {root_pos: 0.0, root_yaw: 0.05, joint_pos: 0.03, joint_vel: 0.0, root_vel: 0.0}
  prior: {schedule: constant, start: 0.0}
  observations:
    policy:
      base_ang_vel: null
      projected_gravity: null
      joint_pos: null
      joint_vel: null
      last_action: null
      ref_joint_pos: {offsets: [0, 1]}
      object_target_pos: null
      limb_to_target: null
      object_progress: null
    privileged:
      root_lin_vel: null
      foot_contact: null
  rewards:
    task_progress: 2.0
    limb_reach: {weight: 1.0, sigma: 0.1}
    limb_contact: 0.5
    task_success: 2.0
    undesired_contacts: -1.0
    ang_vel_xy: -0.05
    action_rate: -0.01
  terminations:
    orientation: {threshold: 0.8}
    undesired_contact: null
    root_drift: {threshold: 0.08}   # m from the reference's root: push with the limb, not by walking
  ppo: {steps_per_env: 24, hidden: [128, 128], threads: 1, save_every: 20}
profiles:
  smoke:
    downstream: {train: {iterations: 2, seeds: 1}, eval: {worlds: 4}, priors: {warmstart: {iterations: 2}}}
    track: {env: {num_envs: 8}, ppo: {hidden: [32, 32]}}
