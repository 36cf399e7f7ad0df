# G1 → B2-Z1 locomotion (paper Table 5): the human legs drive the four legs; the arm holds its pose.
name: b2_z1_locomotion
family: locomotion
source: g1
target: b2_z1
correspondences:
  legs:
    source: [left_leg, right_leg]
    target: [FL_leg, FR_leg, RL_leg, RR_leg]
contacts:
  source: [left_toe, left_heel, right_toe, right_heel]
  target: [FL_foot, FR_foot, RL_foot, RR_foot]
