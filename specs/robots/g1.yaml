# Unitree G1 humanoid, 29 DoF: the source embodiment of every task. Model: assets/g1/g1.xml, written
# from the published figures (unitree_ros g1_29dof rev_1_0: official joint and effort limits).
name: g1
description: Unitree G1 humanoid, 29 DoF (source embodiment)
mjcf: assets/g1/g1.xml
root_body: pelvis
parts:
  left_leg: [left_hip_pitch_joint, left_hip_roll_joint, left_hip_yaw_joint, left_knee_joint,
             left_ankle_pitch_joint, left_ankle_roll_joint]
  right_leg: [right_hip_pitch_joint, right_hip_roll_joint, right_hip_yaw_joint, right_knee_joint,
              right_ankle_pitch_joint, right_ankle_roll_joint]
  waist: [waist_yaw_joint, waist_roll_joint, waist_pitch_joint]
  left_arm: [left_shoulder_pitch_joint, left_shoulder_roll_joint, left_shoulder_yaw_joint, left_elbow_joint,
             left_wrist_roll_joint, left_wrist_pitch_joint, left_wrist_yaw_joint]
  right_arm: [right_shoulder_pitch_joint, right_shoulder_roll_joint, right_shoulder_yaw_joint, right_elbow_joint,
              right_wrist_roll_joint, right_wrist_pitch_joint, right_wrist_yaw_joint]
feet: [left_toe, left_heel, right_toe, right_heel]
end_effectors:
  left_hand: left_hand
  right_hand: right_hand
  head: head
nominal_base_height: 0.7571                     # m, pelvis above the floor, soles touching it
default_pose:                                   # bent-knee stand (mjlab / BeyondMimic figures)
  ".*_hip_pitch_joint": -0.312
  ".*_knee_joint": 0.669
  ".*_ankle_pitch_joint": -0.363
  ".*_shoulder_pitch_joint": 0.2
  left_shoulder_roll_joint: 0.2
  right_shoulder_roll_joint: -0.2
  ".*_elbow_joint": 0.6
  ".*_(hip_roll|hip_yaw|ankle_roll|shoulder_yaw|wrist_roll|wrist_pitch|wrist_yaw)_joint": 0.0
  "waist_.*": 0.0
control:
  # Stand without a policy: the ankles need ≥150 (the mjlab armature rule gives 28 and falls in 1.5 s).
  kp: {".*_(hip_pitch|hip_roll|hip_yaw|knee)_joint": 250.0, waist_yaw_joint: 250.0,
       ".*_ankle_.*": 200.0, "waist_(roll|pitch)_joint": 200.0,
       ".*_(shoulder_pitch|shoulder_roll|shoulder_yaw|elbow|wrist_roll)_joint": 40.0, ".*_wrist_(pitch|yaw)_joint": 20.0}
  kd: {".*_(hip_pitch|hip_roll|hip_yaw|knee)_joint": 6.0, waist_yaw_joint: 6.0,
       ".*_ankle_.*": 5.0, "waist_(roll|pitch)_joint": 5.0,
       ".*_(shoulder_pitch|shoulder_roll|shoulder_yaw|elbow|wrist_roll)_joint": 2.0, ".*_wrist_(pitch|yaw)_joint": 1.0}
  action_scale: 0.25
sim:
  dt: 0.005
  decimation: 4
  integrator: implicitfast                      # as mjlab / MuJoCo Playground
