# tawex_pin preset "paper": Table 1 and Eq. 31-33 of Wang & Barry (J. Biomech. Eng. 2020)
# with the choices of shared/reference/conventions.md (R_1 = R_7 = I, no joint zero offsets).
# Units: lengths [m], angles [rad], rotations as 'identity' or {rpy_deg: [...]} / {matrix: ...},
# torque [N m]. Inertial data: the authors' code in the Table 1 frames (the pan COM moved by
# d_z,2 = 21.5 mm into L1; the link-joint and hand numbers are used as given although the code's
# frames differ by 25 mm / -10 deg there: an approximation of a few mm and degrees).
name: paper
exo:
  d_1: [-0.068, 0.012, 0.0]     # E1 -> L1 [m]
  d_2: [0.0, 0.0, 0.0215]       # L1 -> L2 [m] (d_z,2)
  d_3: [0.0, 0.12, 0.0]         # L2 -> L3 [m] (d_y,3)
  d_4: [0.0, 0.12, 0.0]         # L3 -> L4 [m] (d_y,4)
  d_5: [0.0, 0.03, 0.0]         # L4 -> L5 [m] (d_y,5)
  d_6: [0.01, 0.0, 0.0]         # L5 -> L6 [m] (d_x,6)
  d_7: [0.0, -0.03, -0.005]     # L6 -> E2 [m]
  R_1: identity
  R_7: identity
  torque_limit: 1.5             # [N m] Dynamixel XL-430
wrist:
  c_a: 0.0                      # [-] 0 = RUD-FE, 1 = FE-RUD
  d_S1: [-0.0063, 0.070, -0.041]  # [m] Eq. 32
  d_S2: [0.0, 0.0, 0.0]           # [m]
  d_S3: [0.001, 0.062, 0.028]     # [m]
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
  hand:       {mass: 0.656,   com_mm: [-15.38, 16.49, -28.05],  i_per_mass: [2.259e-3, -5.823e-4, 1.027e-4, 1.430e-3, 2.206e-4, 3.354e-3]}
  exo_base:   {mass: 0.140,   com_mm: [-52.60, -0.37, -22.91],  i_per_mass: [4.786e-4, 2.000e-5, 6.500e-5, 9.714e-4, -1.393e-5, 9.786e-4]}
  pan:        {mass: 0.092,   com_mm: [-3.08, -10.54, 19.63],   i_per_mass: [2.267e-4, -1.115e-5, -3.116e-6, 1.831e-4, -9.881e-6, 2.478e-4]}
  link1:      {mass: 0.028,   com_mm: [20.42, 48.05, 0.0],      i_per_mass: [1.490e-3, -1.936e-4, -2.869e-4, 1.114e-3, -6.778e-4, 5.672e-4]}
  link2:      {mass: 0.032,   com_mm: [34.56, 60.0, 0.0],       i_per_mass: [2.169e-3, -1.516e-4, 3.318e-4, 1.860e-3, 8.138e-4, 4.813e-4]}
  link3:      {mass: 0.012,   com_mm: [9.06, 8.28, 0.0],        i_per_mass: [5.682e-5, 2.011e-5, 9.749e-9, 1.630e-4, -2.356e-9, 1.776e-4]}
  link4:      {mass: 0.018,   com_mm: [1.72, -4.49, -10.65],    i_per_mass: [1.602e-4, 4.302e-7, -4.109e-5, 1.493e-4, -2.381e-5, 1.656e-4]}
  link_joint: {mass: 0.030,   com_mm: [-1.32, -18.35, -2.32],   i_per_mass: [2.260e-4, 1.539e-5, 1.650e-12, 3.106e-4, -6.426e-12, 5.167e-4]}
