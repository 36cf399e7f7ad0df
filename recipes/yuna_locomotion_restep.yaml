# Yuna locomotion whose corrected references are re-stepped (src/xmorph/correct/restep.py): after the corrector
# network, the legs are rebuilt with a tripod gait clock under the reference's own root trajectory, so stance
# feet stay planted (the retargeted walks glide: 8–18 % of their foot-frames planted, docs/corrector.md
# "Re-stepping"). Legs the reference holds up (a raised or reaching limb) keep the reference's joints. Not the
# default: on six ablation pairs the teachers do not step like these references (docs/tracking.md, "Session 26").
name: yuna_locomotion_restep
description: G1 human motion → Yuna locomotion, corrected references re-stepped with a tripod gait
extends: yuna_locomotion.yaml
restep:
  enabled: true
