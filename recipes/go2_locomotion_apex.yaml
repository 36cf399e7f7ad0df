# Go2 locomotion with the authors' tracker settings: their APEX Go2 servo gains (kp 20 / kd 0.5) and Table 13's
# rewards alone, without go2_locomotion's near_ground_slip term. Sessions 10-15 measured the ablation with these
# (docs/tracking.md): joint MAE and yaw rate improve, foot slip goes the wrong way, and the raw-trained teachers
# fall 2-5 s into the walks.
name: go2_locomotion_apex
description: G1 human motion → Go2 locomotion, the authors' servo gains and Table 13 rewards
extends: go2_locomotion.yaml
track:
  env:
    kp: 20.0
    kd: 0.5
  rewards:
    joint_pos_imitation: {weight: 1.0, sigma: 0.3}
    near_ground_slip: 0.0
