# tawex_pin preset "authors-code": the geometry as coded in the authors' public MATLAB code
# (VibRoLab-Group/Multibody-Analysis-of-Tremor-Alleviating-Wrist-Exoskeleton,
# TAWE/ControlFiles/SystemParameters.m and the kinematics files; numbers only).
# Differences from Table 1: d_z,2 = 21.5 mm placed before the joint-1 rotation (equivalent);
# joint 6 at (10, 0, -25) mm from joint 5; E2 at (-5, -30, 1) mm from joint 6, then rotated by
# +10 deg about z (R_7): that frame is what the authors' end fixture welds to the hand-IMU frame
# ArmIMU2, which follows the last wrist rotation with NO rotation (R_S3 = I, Eq. 31), so the
# closure is T(L6) T(d_7) R_z(+10 deg) = T(A2). d_S1 x = -6.28 mm; d_S3 = -R_z(-10 deg)
# (11.76, -60.87, -27.98) mm, to the metre digits below (the formula, not the paper's rounding).
# Inertial data in the coded frames: the hand's is in ArmIMU2Adjust = ArmIMU2 rotated by -10 deg
# about z (inertia.hand.frame), the frame that only carries the hand's mesh and inertia.
# Identification inputs of this preset (Theta, d_w) are those of A2 = ArmIMU2 in A1 = ArmIMU1,
# i.e. the two IMU frames of the authors' code.
# Units: lengths [m], angles [rad], torque [N m].
name: authors-code
exo:
  d_1: [-0.0686, 0.012, 0.0215]
  d_2: [0.0, 0.0, 0.0]
  d_3: [0.0, 0.12, 0.0]
  d_4: [0.0, 0.12, 0.0]
  d_5: [0.0, 0.03, 0.0]
  d_6: [0.01, 0.0, -0.025]
  d_7: [-0.005, -0.03, 0.001]
  R_1: identity
  R_7: {rpy_deg: [0.0, 0.0, 10.0]}
  torque_limit: 1.5
wrist:
  c_a: 0.0
  d_S1: [-0.00628, 0.070, -0.041]
  d_S2: [0.0, 0.0, 0.0]
  d_S3: [-0.0010113746008375175, 0.061987350495216205, 0.02798]
  R_S1: identity
  R_S2: identity
  R_S3: identity
dynamics:
  # Authors' code: gravity [m/s^2] along -z; viscous damping [SI] on wrist, exo joints and bases;
  # constraint stabilisation ("soft constraint factor") [1/s]; human PD of Eq. 29 [N m/rad, N m s/rad].
  gravity: 9.8067
  damping_wrist: 0.05
  damping_exo: 0.05
  damping_base: 0.05
  baumgarte: 100.0
  human_stiffness: 25.0
  human_damping: 25.0
inertia:
  # Source: VibRoLab-Group/Multibody-Analysis-of-Tremor-Alleviating-Wrist-Exoskeleton,
  # TAWE/ControlFiles/SystemParameters.m (numbers only; see shared facts sheet).
  # mass [kg]; com_mm [mm] in the body frame; i_per_mass = (Ixx, Ixy, Ixz, Iyy, Iyz, Izz)/m [m^2]
  # about the COM, axes of the body frame (tensor entries, URDF sign convention).
  forearm:    {mass: 1.760,   com_mm: [-13.61, -95.18, -54.04], i_per_mass: [6.170e-3, 3.523e-4, -2.125e-5, 1.023e-3, 2.841e-4, 6.057e-3]}
  carpal:     {mass: 0.01414, com_mm: [0.0, 0.0, 0.0],          i_per_mass: [9.0e-5, 0.0, 0.0, 9.0e-5, 0.0, 9.0e-5]}
  hand:       {mass: 0.656,   com_mm: [-15.38, 16.49, -28.05],  i_per_mass: [2.259e-3, -5.823e-4, 1.027e-4, 1.430e-3, 2.206e-4, 3.354e-3], frame: {rpy_deg: [0.0, 0.0, -10.0]}}
  exo_base:   {mass: 0.140,   com_mm: [-52.60, -0.37, -22.91],  i_per_mass: [4.786e-4, 2.000e-5, 6.500e-5, 9.714e-4, -1.393e-5, 9.786e-4]}
  pan:        {mass: 0.092,   com_mm: [-3.08, -10.54, -1.87],   i_per_mass: [2.267e-4, -1.115e-5, -3.116e-6, 1.831e-4, -9.881e-6, 2.478e-4]}
  link1:      {mass: 0.028,   com_mm: [20.42, 48.05, 0.0],      i_per_mass: [1.490e-3, -1.936e-4, -2.869e-4, 1.114e-3, -6.778e-4, 5.672e-4]}
  link2:      {mass: 0.032,   com_mm: [34.56, 60.0, 0.0],       i_per_mass: [2.169e-3, -1.516e-4, 3.318e-4, 1.860e-3, 8.138e-4, 4.813e-4]}
  link3:      {mass: 0.012,   com_mm: [9.06, 8.28, 0.0],        i_per_mass: [5.682e-5, 2.011e-5, 9.749e-9, 1.630e-4, -2.356e-9, 1.776e-4]}
  link4:      {mass: 0.018,   com_mm: [1.72, -4.49, -10.65],    i_per_mass: [1.602e-4, 4.302e-7, -4.109e-5, 1.493e-4, -2.381e-5, 1.656e-4]}
  link_joint: {mass: 0.030,   com_mm: [-1.32, -18.35, -2.32],   i_per_mass: [2.260e-4, 1.539e-5, 1.650e-12, 3.106e-4, -6.426e-12, 5.167e-4]}
