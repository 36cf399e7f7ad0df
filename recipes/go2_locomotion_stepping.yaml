# Go2 locomotion with teachers that step: go2_locomotion's whole chain, with servos twice as stiff as the authors'
# (their APEX Go2 gains are kp 20 / kd 0.5) and Table 2's foot slip as a reward term. With the authors' gains the
# raw-trained teachers fall 2-5 s into the walks and every tracker drags its swings under the 2.5 cm near-ground
# gate. With these two changes the teachers step: 3 seed pairs, joint MAE +17.6 %, yaw rate +54.5 %, foot slip +3.6 %
# (+20.7 % over the frames both ran), corrected-trained slip 19.7 cm/s (docs/tracking.md, "Reading foot slip").
# Not yet the default: the demo, the student and live teleop were measured with go2_locomotion.
name: go2_locomotion_stepping
description: G1 human motion → Go2 locomotion, stiffer servos and a near-ground slip reward
extends: go2_locomotion.yaml
track:
  env:
    kp: 40.0
    kd: 1.0
  rewards:
    near_ground_slip: {weight: -0.5, sigma: 0.025}   # Σ_feet exp(−(h/σ)²)·‖v_xy‖: stop a foot or lift it clear
