# b2_z1 loco-manipulation: the b2_z1 locomotion recipe with the loco-manipulation retargeting spec
# (paper Table 5). The tracker settings are shared; override any section here.
name: b2_z1_locomanip
extends: b2_z1_locomotion.yaml
task: b2_z1_locomanip
retarget:                        # ours, not in Table 6: the paw / gripper path must point the way the hand's does
  loss: {ee_direction: 10.0}     # (docs/retargeter.md, "Loco-manipulation: end-effector correlation")
