# Yuna door opening (paper §4.1, Fig. 4) as a downstream task learned from a transferred motion prior, with
# the from-scratch baseline the paper left out. `xmorph train task --recipe yuna_door --prior none|action|
# shaping|warmstart --seeds 3`, then `xmorph eval task runs/yuna_door_task`. See docs/downstream.md.
name: yuna_door
description: Yuna pushes a hinged door open with its right front leg (downstream task, prior vs scratch)
task: yuna_locomanip
extends: _base.yaml
downstream:
  scene:
    object: door                 # a leaf on a vertical hinge at its left edge; closed it faces the robot
    pos: {x: [0.66, 0.70], y: [-0.03, 0.03]}     # the door frame's placement (m, world), per world and reset
    door: {width: 0.5, height: 0.45, mass: 1.0, damping: 1.0, friction: 0.3, handle_height: 0.08,
           handle_from_edge: 0.12}
  limb: FR_tip                   # the right front leg pushes the handle
  success: 0.2                   # rad: the door is open
  reference:                     # the prior's robot reference (a synthesized reach: the fallback, see docs)
    behaviour: reach
    seconds: 4.0
    params: {limb: FR_tip, count: 1, x: 0.3, y: 0.0, z: 0.1}
  priors:
    action: {schedule: linear, iterations: 25}
    shaping: {iterations: 25, rewards: {joint_pos_imitation: {weight: 1.0, sigma: 0.3},
                                        ee_pos_imitation: {weight: 2.0, sigma: 0.1}}}
    warmstart: {iterations: 25}
  train: {iterations: 40, seeds: 3}
  eval: {worlds: 32}
track:
  robot: yuna
  references: {source: synthetic}   # unused: the task env follows downstream.reference
  env:
    num_envs: 64
    episode_s: 4.0
    undesired_contact_bodies: [base]
    init_noise: {root_pos: 0.0, root_yaw: 0.05, joint_pos: 0.03, joint_vel: 0.0, root_vel: 0.0}
  prior: {schedule: constant, start: 0.0}   # λ = 0; --prior action uses downstream.priors.action
  observations:
    policy:
      base_ang_vel: null
      projected_gravity: null
      joint_pos: null
      joint_vel: null
      last_action: null
      ref_joint_pos: {offsets: [0, 1]}     # the reference (a clock for every variant; the prior's target)
      object_target_pos: null
      limb_to_target: null
      object_progress: null
    privileged:
      root_lin_vel: null
      foot_contact: null
  rewards:
    task_progress: 2.0
    limb_reach: {weight: 1.0, sigma: 0.15}
    limb_contact: 0.5
    task_success: 2.0
    undesired_contacts: -1.0
    ang_vel_xy: -0.05
    action_rate: -0.01
  terminations:
    orientation: {threshold: 0.8}
    undesired_contact: null
    root_drift: {threshold: 0.2}    # m from the reference's root (0.08 ended every exploring episode in ~20 steps)
  ppo: {steps_per_env: 24, hidden: [128, 128], threads: 1, init_std: 0.2, save_every: 20}
profiles:
  smoke:
    downstream: {train: {iterations: 2, seeds: 1}, eval: {worlds: 4}, priors: {warmstart: {iterations: 2}}}
    track: {env: {num_envs: 8}, ppo: {hidden: [32, 32]}}
