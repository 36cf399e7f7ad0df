# Yuna locomotion with the authors' tracker settings: Table 13's rewards alone (no stance_slip or swing_skim, joint
# weight 1) on corrected references that are not re-stepped (`restep:` off). Sessions 17-25 measured the ablation with these
# (docs/tracking.md, "Session 25": four seed pairs, joint MAE +9.2 %, yaw rate +17.7 %, foot slip +20.8 %; most
# walks end by root_drift, and the corrected walks glide: 8-18 % of their foot-frames planted).
name: yuna_locomotion_apex
description: G1 human motion → Yuna locomotion, the authors' Table 13 rewards, references not re-stepped
extends: yuna_locomotion.yaml
restep:
  enabled: false
track:
  rewards:
    joint_pos_imitation: {weight: 1.0, sigma: 0.3}   # Table 13 (yuna_locomotion: 2.0)
    stance_slip: 0.0
    swing_skim: 0.0
