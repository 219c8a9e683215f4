# template parameters consumed by urdf/xacro/*.urdf.xacro, generated with tawex_pin 0.1.0 from preset 'paper' (SI units). Do not edit.
format: tawex-template-params/1
preset: paper
identity:
  xyz: 0 0 0
  rpy: 0 0 0
bodies:
  forearm:
    mass: '1.76'
    com: -0.01361 -0.09518000000000001 -0.05404
    ixx: '0.010859200000000001'
    ixy: '0.000620048'
    ixz: '-3.74e-05'
    iyy: '0.0018004800000000001'
    iyz: '0.000500016'
    izz: '0.01066032'
  carpal:
    mass: '0.01414'
    com: 0 0 0
    ixx: '1.2726000000000001e-06'
    ixy: '0'
    ixz: '0'
    iyy: '1.2726000000000001e-06'
    iyz: '0'
    izz: '1.2726000000000001e-06'
  hand:
    mass: '0.656'
    com: -0.015380000000000001 0.016489999999999998 -0.028050000000000002
    ixx: '0.0014819040000000003'
    ixy: '-0.00038198880000000004'
    ixz: '6.73712e-05'
    iyy: '0.0009380800000000001'
    iyz: '0.0001447136'
    izz: '0.002200224'
  exo_base:
    mass: '0.14'
    com: -0.0526 -0.00037 -0.02291
    ixx: '6.7004e-05'
    ixy: '2.8000000000000003e-06'
    ixz: '9.1e-06'
    iyy: '0.00013599600000000002'
    iyz: '-1.9502000000000004e-06'
    izz: '0.00013700400000000003'
  pan:
    mass: '0.092'
    com: -0.0030800000000000003 -0.010539999999999999 0.019629999999999998
    ixx: '2.08564e-05'
    ixy: '-1.0258e-06'
    ixz: '-2.8667199999999996e-07'
    iyy: '1.68452e-05'
    iyz: '-9.090520000000001e-07'
    izz: '2.27976e-05'
  link1:
    mass: '0.028'
    com: 0.02042 0.048049999999999995 0
    ixx: '4.172e-05'
    ixy: '-5.4208e-06'
    ixz: '-8.0332e-06'
    iyy: '3.1192e-05'
    iyz: '-1.89784e-05'
    izz: '1.58816e-05'
  link2:
    mass: '0.032'
    com: 0.03456 0.06 0
    ixx: '6.9408e-05'
    ixy: '-4.8512e-06'
    ixz: '1.06176e-05'
    iyy: '5.9520000000000006e-05'
    iyz: '2.60416e-05'
    izz: '1.54016e-05'
  link3:
    mass: '0.012'
    com: 0.00906 0.00828 0
    ixx: '6.8184e-07'
    ixy: '2.4132e-07'
    ixz: '1.16988e-10'
    iyy: '1.956e-06'
    iyz: '-2.8272e-11'
    izz: '2.1312e-06'
  link4:
    mass: '0.018'
    com: 0.00172 -0.00449 -0.01065
    ixx: '2.8836e-06'
    ixy: '7.7436e-09'
    ixz: '-7.3962e-07'
    iyy: '2.6874e-06'
    iyz: '-4.2858e-07'
    izz: '2.9807999999999995e-06'
  link_joint:
    mass: '0.03'
    com: -0.00132 -0.01835 -0.00232
    ixx: '6.7799999999999995e-06'
    ixy: '4.6169999999999996e-07'
    ixz: '4.95e-14'
    iyy: '9.318e-06'
    iyz: '-1.9278e-13'
    izz: '1.5501e-05'
exo:
  joints:
  - name: exo_joint1
    xyz: -0.068 0.012 0
    rpy: 0 0 0
    axis: 0 0 1
    lower: '-3.141592653589793'
    upper: '3.141592653589793'
    effort: '1.5'
    velocity: '6.0'
    damping: '0.05'
  - name: exo_joint2
    xyz: 0 0 0.0215
    rpy: 0 0 0
    axis: 1 0 0
    lower: '-3.141592653589793'
    upper: '3.141592653589793'
    effort: '1.5'
    velocity: '6.0'
    damping: '0.05'
  - name: exo_joint3
    xyz: 0 0.12 0
    rpy: 0 0 0
    axis: 1 0 0
    lower: '-3.141592653589793'
    upper: '3.141592653589793'
    effort: '0'
    velocity: '6.0'
    damping: '0.05'
  - name: exo_joint4
    xyz: 0 0.12 0
    rpy: 0 0 0
    axis: 1 0 0
    lower: '-3.141592653589793'
    upper: '3.141592653589793'
    effort: '0'
    velocity: '6.0'
    damping: '0.05'
  - name: exo_joint5
    xyz: 0 0.03 0
    rpy: 0 0 0
    axis: 0 1 0
    lower: '-3.141592653589793'
    upper: '3.141592653589793'
    effort: '0'
    velocity: '6.0'
    damping: '0.05'
  - name: exo_joint6
    xyz: 0.01 0 0
    rpy: 0 0 0
    axis: 0 0 1
    lower: '-3.141592653589793'
    upper: '3.141592653589793'
    effort: '0'
    velocity: '6.0'
    damping: '0.05'
  T_7:
    xyz: 0 -0.03 -0.005
    rpy: 0 0 0
wrist:
  joints:
  - name: wrist_rz1
    xyz: -0.0063 0.07 -0.041
    rpy: 0 0 0
    axis: 0 0 1
    lower: '-0.7853981633974483'
    upper: '0.5235987755982988'
    effort: '0'
    velocity: '10.0'
    damping: '0'
  - name: wrist_rx1
    xyz: 0 0 0
    rpy: 0 0 0
    axis: 1 0 0
    lower: '-1.4835298641951802'
    upper: '1.4835298641951802'
    effort: '0'
    velocity: '10.0'
    damping: '0'
  - name: wrist_rz2
    xyz: 0 0 0
    rpy: 0 0 0
    axis: 0 0 1
    lower: '-0.7853981633974483'
    upper: '0.5235987755982988'
    effort: '0'
    velocity: '10.0'
    damping: '0'
  - name: wrist_rx2
    xyz: 0 0 0
    rpy: 0 0 0
    axis: 1 0 0
    lower: '-1.4835298641951802'
    upper: '1.4835298641951802'
    effort: '0'
    velocity: '10.0'
    damping: '0'
  T_S3:
    xyz: 0.001 0.062 0.028
    rpy: 0 0 0
base:
  forearm:
    xyz: 0 0 0
    rpy: 0 0 0
  exo:
    xyz: 0 0 0
    rpy: 0 0 0
visuals:
  forearm: []
  carpal: []
  hand: []
  exo_base: []
  pan: []
  link1: []
  link2: []
  link3: []
  link4: []
  link_joint: []
