# G1 → Go2 loco-manipulation (paper Table 5): human legs → hind legs, human arms → front legs;
# the hands' paths are matched by the front paws.
name: go2_locomanip
family: loco_manip
source: g1
target: go2
correspondences:
  legs:
    source: [left_leg, right_leg]
    target: [RL_leg, RR_leg]
  left_arm:
    source: [left_arm]
    target: [FL_leg]
  right_arm:
    source: [right_arm]
    target: [FR_leg]
contacts:
  source: [left_toe, left_heel, right_toe, right_heel]
  target: [RL_foot, RR_foot]
end_effectors:
  - {source: left_hand, target: FL_paw}
  - {source: right_hand, target: FR_paw}
