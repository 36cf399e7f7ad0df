# G1 → Yuna loco-manipulation (paper Table 5): human legs → the four middle/back support legs,
# human arms → the two front legs, whose tips follow the hands.
name: yuna_locomanip
family: loco_manip
source: g1
target: yuna
correspondences:
  legs:
    source: [left_leg, right_leg]
    target: [ML_leg, MR_leg, BL_leg, BR_leg]
  left_arm:
    source: [left_arm]
    target: [FL_leg]
  right_arm:
    source: [right_arm]
    target: [FR_leg]
contacts:
  source: [left_toe, left_heel, right_toe, right_heel]
  target: [foot_3ML_end, foot_4MR_end, foot_5BL_end, foot_6BR_end]
end_effectors:
  - {source: left_hand, target: FL_tip}
  - {source: right_hand, target: FR_tip}
