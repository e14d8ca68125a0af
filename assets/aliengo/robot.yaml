# Unitree's Aliengo for gaitlab (about 20.6 kg against the A1's 12.5; thigh
# and calf 0.25 m against 0.2). Leg geometry and the base's centre of mass
# are read from the URDF.
name: aliengo
urdf: assets/aliengo/aliengo.urdf
motors: [FR_hip_joint, FR_upper_joint, FR_lower_joint,
         FL_hip_joint, FL_upper_joint, FL_lower_joint,
         RR_hip_joint, RR_upper_joint, RR_lower_joint,
         RL_hip_joint, RL_upper_joint, RL_lower_joint]
feet: [FR_toe, FL_toe, RR_toe, RL_toe]
# The A1's joint angles: the same shape of stance on 1.25x longer legs.
default_pose: [0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8]
# The A1's PD scaled by the mass ratio (20.6 / 12.5 = 1.65) and the
# torque limit of the URDF (effort 44.4 N m).
motor:
  kp: [132, 132, 132, 132, 132, 132, 132, 132, 132, 132, 132, 132]
  kd: [1.65, 3.3, 3.3, 1.65, 3.3, 3.3, 1.65, 3.3, 3.3, 1.65, 3.3, 3.3]
  torque_limit: 44.4
# The A1's 0.28 m scaled by the leg length (x 1.25).
start_height: 0.35
# The A1's nominal feet with x at the Aliengo's hips (0.2399 m against
# 0.183) and z scaled by the leg length.
nominal_feet:
  - [0.236, -0.15, -0.2875]
  - [0.236, 0.148, -0.2875]
  - [-0.236, -0.14, -0.2875]
  - [-0.236, 0.135, -0.2875]
