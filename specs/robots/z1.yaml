# Unitree Z1 arm (6 DoF + gripper), fixed base. Model: assets/z1/z1.xml, written from the published
# figures (MuJoCo Menagerie z1.xml, unitree_ros z1_description).
name: z1
description: Unitree Z1 6-DoF arm with gripper, fixed base
mjcf: assets/z1/z1.xml
root_body: link00
parts:
  arm: [joint1, joint2, joint3, joint4, joint5, joint6]
  gripper: [jointGripper]
end_effectors:
  gripper: gripperStator
default_pose: {joint1: 0.0, joint2: 0.4, joint3: -0.4, joint4: 0.0, joint5: 0.0, joint6: 0.0, jointGripper: -0.1}
control:
  kp: {"joint[1-4]": 300.0, "joint[56]": 60.0, jointGripper: 20.0}   # unitree_ros controller values (joints 1-4)
  kd: {"joint[1-4]": 5.0, "joint[56]": 2.0, jointGripper: 1.0}
  effort_limit: {"joint[13-6]": 30.0, joint2: 60.0, jointGripper: 30.0}
  action_scale: 0.25
sim:
  dt: 0.005
  decimation: 4
  integrator: implicitfast                      # as mjlab / MuJoCo Playground
