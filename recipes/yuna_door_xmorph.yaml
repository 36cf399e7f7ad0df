# Yuna door opening with the prior from the X-Morph chain itself: a G1 push forward at chest height
# (synthesized on the G1) → the yuna_locomanip retargeter → its corrector, run when the task starts. The
# door has a closing spring and must be held open with the leg (hold_s), so a kick does not count; it
# stands where the chain's front-right leg goes (the retargeted push lifts the tip ~20 cm and moves it
# ~10 cm forward, to x ≈ 0.59 m). First train the chain:
#   xmorph run yuna_locomanip --profile quick --stages library,retarget_train,retarget,correct_train
# then: xmorph train task --recipe yuna_door_xmorph --prior none action shaping warmstart --seeds 3
name: yuna_door_xmorph
description: Yuna holds a spring-closed door open with its right front leg, prior from G1 → retarget → correct
extends: yuna_door.yaml
downstream:
  scene:
    pos: {x: [0.53, 0.55], y: [-0.17, -0.13]}     # the door frame (hinge); the leaf spans 0.4 m toward −y
    door: {width: 0.4, stiffness: 2.0}             # N·m/rad: a kicked door swings shut
  success: 0.15                  # rad
  hold_s: 0.5                    # s held open with the leg on the door
  reference:
    behaviour: reach             # on the G1 (the retargeter's source robot)
    params: {limb: right_hand, count: 1, x: 0.35, y: 0.0, z: -0.15}
    retarget: runs/yuna_locomanip-quick/retarget_train-*
    correct: runs/yuna_locomanip-quick/correct_train-*
