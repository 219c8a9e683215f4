# generated with tawex_pin 0.1.0 from preset 'paper'; format tawex-closures/1 (docs/urdf.md). Do not edit.
format: tawex-closures/1
preset: paper
closures:
- name: fixture_base
  type: weld6d
  frame1: A1
  frame2: E1
  placement1: &id001
    xyz:
    - 0.0
    - 0.0
    - 0.0
    rpy:
    - 0.0
    - 0.0
    - 0.0
  placement2: *id001
  active_by_default: true
  note: 'Eq. 3/10: E1 = A1 (exo base IMU fixed to the forearm pad)'
- name: fixture_end
  type: weld6d
  frame1: A2
  frame2: E2
  placement1: *id001
  placement2: *id001
  active_by_default: true
  note: 'Eq. 3/10: E2 = A2 (exo end fixed to the hand pad)'
- name: forearm_hold
  type: weld6d
  frame1: world
  frame2: A1
  placement1: *id001
  placement2: *id001
  active_by_default: false
  note: 'third constraint of the authors'' simulations: forearm held in place'
couplings:
- name: wrist
  type: linear
  coordinates:
  - theta_rud
  - theta_fe
  joints:
  - wrist_rz1
  - wrist_rx1
  - wrist_rz2
  - wrist_rx2
  matrix:
  - - 1.0
    - 0.0
  - - 0.0
    - 0.0
  - - 0.0
    - 0.0
  - - 0.0
    - 1.0
  coordinate_damping:
  - 0.05
  - 0.05
  note: 'Eq. 33: q_joints = matrix @ [theta_rud, theta_fe], c_a = 0.0'
base_damping: 0.05
