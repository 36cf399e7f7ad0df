# go2 loco-manipulation: the go2 locomotion recipe with the loco-manipulation retargeting spec
# (paper Table 5). The tracker settings are shared; override any section here.
name: go2_locomanip
extends: go2_locomotion.yaml
task: go2_locomanip
retarget:                        # ours, not in Table 6: the paw / gripper path must point the way the hand's does
  loss: {ee_direction: 10.0,     # (docs/retargeter.md, "Loco-manipulation: end-effector correlation")
         gait_sync: 0.0}         # go2_locomotion's timing term: not measured with loco-manipulation
