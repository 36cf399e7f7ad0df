# yuna loco-manipulation: the yuna locomotion recipe with the loco-manipulation retargeting spec
# (paper Table 5). The tracker settings are shared, re-stepping, stance_slip and swing_skim included (not measured on this
# task: a leg the reference holds up keeps its joints); override any section here.
name: yuna_locomanip
extends: yuna_locomotion.yaml
task: yuna_locomanip
retarget:                        # ours, not in Table 6: the paw / gripper path must point the way the hand's does
  loss: {ee_direction: 10.0}     # (docs/retargeter.md, "Loco-manipulation: end-effector correlation")
