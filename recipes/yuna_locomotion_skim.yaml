# Yuna locomotion whose teacher also pays swing_skim: the speed of each foot the re-stepped reference swings while
# the foot is near the floor (stance_slip's other half; with stance_slip alone the swings skimmed the floor and
# made about half the walks' foot slip). Seeds 1-3 (docs/tracking.md, "Session 28"): joint / yaw / slip +18.1 /
# +31.0 / +16.2 % on whole clips, +25.7 / +42.3 / +41.2 % live; not the default (slip misses 17.5 % by 1.3).
name: yuna_locomotion_skim
description: G1 human motion → Yuna locomotion, re-stepped references, stance_slip and swing_skim
extends: yuna_locomotion.yaml
track:
  rewards:
    swing_skim: {weight: -0.5, sigma: 0.025}
