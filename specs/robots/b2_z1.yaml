# B2 carrying a Z1 arm on its back: a composition, built with dm_control.mjcf (no hand-merged XML).
# Everything not given here (parts, feet, gains, default pose, sim) is inherited from b2.yaml and
# z1.yaml; the arm's names are prefixed "z1/". Mount pose as in the paper authors' B2-Z1 model.
name: b2_z1
description: Unitree B2 with a Z1 arm mounted on its back
compose:
  base: b2
  mounts:
    - robot: z1
      body: base_link          # body of the base robot carrying the arm
      pos: [0.142, 0.0, 0.14]  # m, in the base_link frame
      quat: [1, 0, 0, 0]       # w, x, y, z
      prefix: z1
      name: arm_mount
