# G1 → B2-Z1 loco-manipulation (paper Table 5): legs → four legs, the human right arm → the Z1 arm,
# whose gripper follows the right hand.
name: b2_z1_locomanip
family: loco_manip
source: g1
target: b2_z1
correspondences:
  legs:
    source: [left_leg, right_leg]
    target: [FL_leg, FR_leg, RL_leg, RR_leg]
  right_arm:
    source: [right_arm]
    target: [arm, gripper]
contacts:
  source: [left_toe, left_heel, right_toe, right_heel]
  target: [FL_foot, FR_foot, RL_foot, RR_foot]
end_effectors:
  - {source: right_hand, target: gripper}
