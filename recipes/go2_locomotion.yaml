# Go2 locomotion recipe. `track:` = the tracking env and privileged PPO teacher (paper §3.4, App. D).
# Weights: Table 13 (Go2 column) plus near_ground_slip, joint kernel σ 0.2; noise: Table 10; randomisation: Table 12.
# Servos kp 40 / kd 1.
# go2_locomotion_apex.yaml holds the authors' gains and Table 13 alone. See docs/tracking.md.
name: go2_locomotion
description: G1 human motion → Go2 locomotion, the whole X-Morph pipeline
task: go2_locomotion
extends: _base.yaml               # library / retarget / correct / causal settings and profiles shared by all recipes
track:
  robot: go2
  references:
    source: synth                # synth (xmorph.motion.synth: clean, zero stance slip) | synthetic (sinusoid test
                                 # gaits: kinds, clips_per_kind) | a folder of .npz clips (corrected references)
    behaviours: [trot, walk, turn_in_place, side_step, start_stop, stand]
    minutes: 5.0                 # synth: total reference time, clip_s per clip, behaviours round-robin
    clip_s: 10.0
    speed: [0.2, 0.7]            # synth: gait speeds as a fraction of each gait's limit
    held_out: 0.2                # per behaviour
  env:
    num_envs: 256
    episode_s: 10.0
    kp: 40.0                     # twice the authors' RL gains (APEX Go2: 20 / 0.5; recipes/go2_locomotion_apex.yaml):
    kd: 1.0                      # with theirs the raw-trained teachers fall 2-5 s into the walks
    action_clip: 10.0
    observation_noise: false     # the teacher sees clean observations
    undesired_contact_bodies: [base, ".*_hip", ".*_thigh"]
    init_noise: {root_pos: 0.02, root_yaw: 0.1, joint_pos: 0.05, joint_vel: 0.1, root_vel: 0.05}
    sampling: {bin_s: 1.0, uniform_ratio: 0.1, alpha: 0.01}
  prior:
    schedule: linear             # APEX decaying prior λ: 1 → 0
    iterations: 300
  observations:
    policy:                      # deployable
      base_ang_vel: {noise: 0.8}
      projected_gravity: {noise: 0.12}
      joint_pos: {noise: 0.03}
      joint_vel: {noise: 3.0}
      last_action: null
      ref_joint_pos: {offsets: [0, 1]}
      ref_base_lin_vel: {offsets: [0, 1]}
      ref_base_ang_vel: {offsets: [0, 1]}
      ref_base_orientation: {offsets: [0, 1]}
    privileged:                  # teacher only
      ref_window_joints: {term: ref_joint_pos, offsets: [-4, -2, 2, 4, 8, 12]}
      ref_window_vel: {term: ref_base_lin_vel, offsets: [-2, 2, 4, 8]}
      ref_window_points: {term: ref_points, offsets: [0, 1, 4]}
      body_pos: null
      points_error: null
      base_height_error: null
      root_pos_error: null
      root_lin_vel: null
      joint_torque: null
      foot_contact: null
      motion_id: null
  rewards:                       # Table 13, Go2
    joint_pos_imitation: {weight: 1.0, sigma: 0.2}   # Table 13: 0.3; 0.2 lifted the ablation's joint gain from
                                 # +15.3 % to +18.7 % (3 seeds, docs/tracking.md)
    projected_gravity_imitation: {weight: 0.5, sigma: 0.3}
    foot_pos_imitation: {weight: 1.0, sigma: 0.1}
    world_foot_pos_imitation: {weight: 0.75, sigma: 0.3}
    world_base_pos_imitation: {weight: 0.5, sigma: 0.3}
    lin_vel_xy: {weight: 1.5, sigma: 0.5}
    lin_vel_z: {weight: 0.5, sigma: 0.5}
    yaw_rate: {weight: 1.0, sigma: 0.5}
    base_height_error: -10.0
    foot_slip: -0.08
    near_ground_slip: {weight: -0.5, sigma: 0.025, speed_offset: 0.1}  # ours, not Table 13: Table 2's foot slip as a
                                 # reward; a foot near the floor stops or lifts clear (docs/tracking.md, "Reading foot slip")
    impact: -0.005
    airborne: -0.75
    undesired_contacts: -1.0
    ang_vel_xy: -0.05
    joint_acc: -2.5e-7
    joint_torque_l2: -1.0e-5
    action_rate: -0.01
    action_smoothness: -0.01
  terminations:
    base_height: {threshold: 0.15}
    orientation: {threshold: 0.8}
    undesired_contact: null
    root_drift: {threshold: 1.0}
  randomisation:                 # Table 12, Go2
    kp_scale: [0.9, 1.1]
    kd_scale: [0.9, 1.1]
    push_interval_s: [10, 15]
    push_lin_vel: {x: [-0.2, 0.2], y: [-0.2, 0.2]}
    push_ang_vel: {roll: [-0.15, 0.15], pitch: [-0.15, 0.15], yaw: [-0.2, 0.2]}
  ppo:
    steps_per_env: 24
    iterations: 500
    epochs: 5
    minibatches: 4
    lr: 1.0e-3
    hidden: [512, 256, 128]
    save_every: 50
  student:                       # deployable student (DAgger distillation): xmorph train tracker --stage student
    history: 1                   # current observation only (Yuna/Go2); B2-Z1: 5
    beta_iterations: 50
profiles:
  smoke:
    track:
      env: {num_envs: 16}
      ppo: {hidden: [64, 64], iterations: 2}
      prior: {iterations: 2}
      references: {minutes: 0.5}
      student: {hidden: [64, 64], iterations: 2}
  demo:                          # extends quick (recipes/_base.yaml): a 400-s teacher, a 2-minute student
    track:
      ppo: {time_limit_s: 400}
      prior: {iterations: 80}
      student: {iterations: 80, time_limit_s: 120}
  quick:
    track:                       # 1.8–3.3 s / iteration at 256 worlds on 2 shared cores; stops at 22 min
      env: {num_envs: 256}
      ppo: {hidden: [256, 128], iterations: 700, time_limit_s: 1320, threads: 1}
      prior: {iterations: 180}   # λ 1 → 0 over the first ~40 % (≈ 3 s/it when the CPU is shared), then λ = 0
      student: {hidden: [256, 128], iterations: 200, time_limit_s: 1200}
retarget:                        # ours, not Table 6 (docs/retargeter.md "Speed mapping", "Gait timing"):
  loss:
    dst_vmax_percentile: 90.0    # the Go2's top speed at its library's 90th percentile (99 made a 1.5 m/s Go2)
    gait_sync: 20.0              # the legs step when the human's feet do (stride-frequency ratio 0.47 → 1.02)
correct:                         # _base.yaml's corrector, changed to plant the feet (docs/corrector.md, "Hovering"):
  loss:
    scuffing: 0.0                # with it the corrected walks hovered (every foot up in 33 % of the held-out frames)
    skating: 5.0                 # feet level with the lowest one stop ...
    clearance: 500.0             # ... the moving ones lift ...
    preserve_root_vel_xy: 20.0   # ... and the root keeps its speed instead of moving in bursts between plants
  contact: {contact_reference: lowest_foot, contact_speed: 0.0}
  train: {epochs: 100}           # planted foot-frames of the walks: 20.6 % at 30 epochs, 26.8 % at 100 (raw: 3.5 %)
