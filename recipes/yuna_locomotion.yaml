# Yuna hexapod locomotion recipe. `track:` = tracking env + privileged PPO teacher (paper §3.4, App. D).
# Weights: Table 13 (Yuna column) + stance_slip; noise: Table 10; randomisation: Table 11. See docs/tracking.md.
# Ours, not the paper's: the corrected references are re-stepped (`restep:`, docs/corrector.md "Re-stepping"), the
# teacher pays stance_slip and swing_skim, and joint_pos_imitation weighs 2 (Table 13: 1). Four seed pairs
# (docs/tracking.md, "Session 31"; raw- vs corrected-trained on the re-stepped held-out references): joint MAE
# +62.6 %, yaw rate +28.5 %, foot slip +83.1 % (seed 2's raw-trained teacher collapsed; seeds 1, 3, 4: +27.9 /
# +18.6 / +16.7 %); when a teacher that falls behind keeps tracking, as on the live stream: +58.3 / +36.5 / +78.6 %.
# The corrected-trained teachers: joint MAE 6.66° (8.08° at weight 1, sessions 28-29), 25 falls of 80 (35).
# yuna_locomotion_apex keeps the paper's setup (+9.2 / +17.7 / +20.8 %, live +5.1 / +22.4 / +26.1 %).
name: yuna_locomotion
task: yuna_locomotion
extends: _base.yaml               # library / retarget / correct / causal settings and profiles shared by all recipes
restep:                          # rebuild the corrected references' legs with a tripod gait clock: planted stance feet
  enabled: true
track:
  robot: yuna
  references:
    source: synth                # synth (xmorph.motion.synth: clean, zero stance slip) | synthetic (sinusoid test
                                 # gaits: kinds, clips_per_kind) | a folder of .npz clips (corrected references)
    behaviours: [tripod, trot, walk, turn_in_place, side_step, start_stop, stand]
    minutes: 5.0                 # synth: total reference time, clip_s per clip, behaviours round-robin
    clip_s: 10.0
    speed: [0.2, 0.7]            # synth: gait speeds as a fraction of each gait's limit
    held_out: 0.2                # per behaviour
  env:
    num_envs: 256
    episode_s: 10.0
    kp: 100.0                    # the authors' Yuna RL position gain (yuna_rough: Kp 100). At the spec's Kp 300,
    kd: 2.0                      # exploration noise (std 0.2) costs 13x more joint_acc penalty (see NOTES.md)
    action_clip: 10.0
    observation_noise: false
    undesired_contact_bodies: [base, "base_.*_shoulder"]
  prior: {schedule: linear, iterations: 300}
  observations:
    policy:                      # deployable; the student gets a one-step preview (current + next frame)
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
      joint_torque: {scale: 0.02}
      foot_contact: null
      motion_id: null
  rewards:                       # Table 13, Yuna (but joint_pos_imitation)
    joint_pos_imitation: {weight: 2.0, sigma: 0.3}   # ours: Table 13 has 1.0 (joint MAE 8.08 → 6.66°, session 31)
    projected_gravity_imitation: {weight: 0.5, sigma: 0.3}
    ee_pos_imitation: {weight: 2.0, sigma: 0.1}
    lin_vel_xy: {weight: 1.5, sigma: 0.5}
    yaw_rate: {weight: 1.0, sigma: 0.5}
    base_height_error: -10.0
    foot_slip: -0.08
    impact: -0.005
    undesired_contacts: -1.0
    ang_vel_xy: -0.05
    joint_acc: -2.5e-7
    joint_torque_l2: -1.0e-5
    action_rate: -0.02
    action_smoothness: -0.05
    stance_slip: {weight: -0.5}  # ours: the speed of every foot the re-stepped reference plants (the teachers skated)
    swing_skim: {weight: -0.5, sigma: 0.025}  # ours: the speed of every foot it swings that skims the floor
  terminations:
    base_height: {threshold: 0.15}
    orientation: {threshold: 0.8}
    undesired_contact: null
    root_drift: {threshold: 1.0}
  randomisation:                 # Table 11 (one sliding friction in MuJoCo: the static range)
    friction: [0.3, 1.0]
    base_mass_offset: [-1.0, 2.0]
    link_mass_scale: [0.8, 1.2]
    com_offset: {x: [-0.05, 0.05], y: [-0.05, 0.05], z: [-0.05, 0.05]}
    kp_scale: [0.8, 1.2]
    kd_scale: [0.8, 1.2]
    push_interval_s: [8, 12]
    push_lin_vel: {x: [-0.5, 0.5], y: [-0.5, 0.5]}
    push_ang_vel: {roll: [-0.4, 0.4], pitch: [-0.4, 0.4], yaw: [-0.4, 0.4]}
  ppo: {steps_per_env: 24, iterations: 500, hidden: [512, 256, 128]}
profiles:
  smoke:
    track:
      env: {num_envs: 16}
      ppo: {hidden: [64, 64], iterations: 2}
      prior: {iterations: 2}
      references: {minutes: 0.5}
      student: {hidden: [64, 64], iterations: 2}
  quick:                         # this CPU (2 shared cores): one torch thread, stops at 22 min
    track:
      env: {num_envs: 256}
      # init_std 0.2 (× action scale 0.5 = 0.1 rad): at Kp 300 exploration noise of std 0.3 already makes the
      # Table 13 joint_acc/torque/slip penalties outweigh the imitation terms (reward/step < 0: falling pays)
      ppo: {hidden: [256, 128], iterations: 700, time_limit_s: 1320, threads: 1, init_std: 0.2}
      prior: {iterations: 180}
    ablation: {iterations: 450}  # ≈ 22 min per Yuna pair on 2 cores (a Yuna iteration costs more than a Go2 one)
correct:                         # _base.yaml's corrector without scuffing: with it the corrected walks hovered (every foot
  loss: {scuffing: 0.0}          # up in 34 % of the held-out frames, 0.6 % without; docs/corrector.md, "Hovering")
