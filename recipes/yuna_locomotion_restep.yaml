# Yuna locomotion whose corrected references are re-stepped (src/xmorph/correct/restep.py): after the corrector
# network, the legs are rebuilt with a tripod gait clock under the reference's own root trajectory, so stance
# feet stay planted (the retargeted walks glide: 8–18 % of their foot-frames planted, docs/corrector.md
# "Re-stepping"). Legs the reference holds up (a raised or reaching limb) keep the reference's joints.
# The teacher pays stance_slip: the speed of every foot the reference plants, touching the floor or not. With the
# paper's rewards alone the teachers skated on these references (docs/tracking.md, "Session 26"); with it, three
# seed pairs meet the joint-MAE gain and two the yaw-rate gain, foot slip not (docs/tracking.md, "Session 27").
# Not the default yet.
name: yuna_locomotion_restep
description: G1 human motion → Yuna locomotion, corrected references re-stepped with a tripod gait
extends: yuna_locomotion.yaml
restep:
  enabled: true
track:
  rewards:
    stance_slip: {weight: -0.5}
