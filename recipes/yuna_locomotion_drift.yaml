# Yuna locomotion whose teacher sees and is paid for where its base is, as the Go2 teacher is: the privileged
# observations gain the reference root in the base frame (root_pos_error) and a window of reference root
# velocities, and the rewards Table 13's Go2-only world_base_pos_imitation (its Go2 weight). Four seed pairs at
# 450 iterations (docs/tracking.md, "Session 25"): half the falls of yuna_locomotion_apex, the paper's setup it
# extends (the teachers keep up with the walks instead of ending by root_drift), but a smaller raw-vs-corrected
# gain in the ablation.
name: yuna_locomotion_drift
description: G1 human motion → Yuna locomotion, a teacher that observes and is rewarded for its base position
extends: yuna_locomotion_apex.yaml
track:
  observations:
    privileged:
      ref_window_vel: {term: ref_base_lin_vel, offsets: [-2, 2, 4, 8]}
      root_pos_error: null
  rewards:
    world_base_pos_imitation: {weight: 0.5, sigma: 0.3}
