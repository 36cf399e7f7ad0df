# G1 → Yuna locomotion (paper Table 5): the human legs drive all six legs.
name: yuna_locomotion
family: locomotion
source: g1
target: yuna
correspondences:
  legs:
    source: [left_leg, right_leg]
    target: [FL_leg, FR_leg, ML_leg, MR_leg, BL_leg, BR_leg]
contacts:
  source: [left_toe, left_heel, right_toe, right_heel]
  target: [foot_1FL_end, foot_2FR_end, foot_3ML_end, foot_4MR_end, foot_5BL_end, foot_6BR_end]
