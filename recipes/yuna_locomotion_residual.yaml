# Yuna locomotion with the tracker's action as a residual on the next reference frame (q* = q̂_{t+1} + s·a) instead of
# the paper's absolute joint targets. For joint accuracy: two seed pairs (docs/tracking.md, "Session 32") give the
# corrected-trained teachers a joint MAE of 5.30° on whole clips (yuna_locomotion: 6.81° on the same seeds), under the
# paper's 5.45°, but a yaw-rate error of 0.33 against 0.19 rad/s, foot slip 19.8 against 14.5 cm/s, and more falls
# (21 against 13 of 40). The raw-trained teachers gain as much, so the ablation's relative gains fall below the goals.
name: yuna_locomotion_residual
description: G1 human motion → Yuna locomotion, tracker actions residual on the reference
extends: yuna_locomotion.yaml
track:
  env:
    action_offset: reference
