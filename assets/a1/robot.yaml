# The Unitree A1 for gaitlab: what the simulation, the FTG and the env need
# beyond the URDF. Leg geometry (hip positions, thigh offset, thigh and calf
# lengths) and the base's centre of mass are read from the URDF.
name: a1
urdf: assets/a1/a1.urdf
# Motor order: FR, FL, RR, RL; each abduction (hip), hip (upper), knee (lower).
motors: [FR_hip_joint, FR_upper_joint, FR_lower_joint,
         FL_hip_joint, FL_upper_joint, FL_lower_joint,
         RR_hip_joint, RR_upper_joint, RR_lower_joint,
         RL_hip_joint, RL_upper_joint, RL_lower_joint]
feet: [FR_toe, FL_toe, RR_toe, RL_toe]
# Standing pose [abduction, hip, knee] per leg (ETG-RL's A1 init pose).
default_pose: [0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8]
# The PD ETG-RL drives the A1 with (motion_imitation: kp 100, no limit).
motor:
  kp: [80, 80, 80, 80, 80, 80, 80, 80, 80, 80, 80, 80]
  kd: [1, 2, 2, 1, 2, 2, 1, 2, 2, 1, 2, 2]
  torque_limit: 33.5
# Start height of the base, m (ETG-RL: 0.28; motion_imitation: 0.32).
start_height: 0.28
# The FTG's nominal feet (FR, FL, RR, RL) from the base's centre of mass, m
# (ETG-RL's A1 values).
nominal_feet:
  - [0.18, -0.15, -0.23]
  - [0.18, 0.148, -0.23]
  - [-0.18, -0.14, -0.23]
  - [-0.18, 0.135, -0.23]
