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
    rpy: 0 0 0
    ixx: '0.010859200000000001'
    ixy: '0.000620048'
    ixz: '-3.74e-05'
    iyy: '0.0018004800000000001'
    iyz: '0.000500016'
    izz: '0.01066032'
  carpal:
    mass: '0.01414'
    com: 0 0 0
    rpy: 0 0 0
    ixx: '1.2726000000000001e-06'
    ixy: '0'
    ixz: '0'
    iyy: '1.2726000000000001e-06'
    iyz: '0'
    izz: '1.2726000000000001e-06'
  hand:
    mass: '0.656'
    com: -0.015380000000000001 0.016489999999999998 -0.028050000000000002
    rpy: 0 0 0
    ixx: '0.0014819040000000003'
    ixy: '-0.00038198880000000004'
    ixz: '6.73712e-05'
    iyy: '0.0009380800000000001'
    iyz: '0.0001447136'
    izz: '0.002200224'
  exo_base:
    mass: '0.14'
    com: -0.0526 -0.00037 -0.02291
    rpy: 0 0 0
    ixx: '6.7004e-05'
    ixy: '2.8000000000000003e-06'
    ixz: '9.1e-06'
    iyy: '0.00013599600000000002'
    iyz: '-1.9502000000000004e-06'
    izz: '0.00013700400000000003'
  pan:
    mass: '0.092'
    com: -0.0030800000000000003 -0.010539999999999999 0.019629999999999998
    rpy: 0 0 0
    ixx: '2.08564e-05'
    ixy: '-1.0258e-06'
    ixz: '-2.8667199999999996e-07'
    iyy: '1.68452e-05'
    iyz: '-9.090520000000001e-07'
    izz: '2.27976e-05'
  link1:
    mass: '0.028'
    com: 0.02042 0.048049999999999995 0
    rpy: 0 0 0
    ixx: '4.172e-05'
    ixy: '-5.4208e-06'
    ixz: '-8.0332e-06'
    iyy: '3.1192e-05'
    iyz: '-1.89784e-05'
    izz: '1.58816e-05'
  link2:
    mass: '0.032'
    com: 0.03456 0.06 0
    rpy: 0 0 0
    ixx: '6.9408e-05'
    ixy: '-4.8512e-06'
    ixz: '1.06176e-05'
    iyy: '5.9520000000000006e-05'
    iyz: '2.60416e-05'
    izz: '1.54016e-05'
  link3:
    mass: '0.012'
    com: 0.00906 0.00828 0
    rpy: 0 0 0
    ixx: '6.8184e-07'
    ixy: '2.4132e-07'
    ixz: '1.16988e-10'
    iyy: '1.956e-06'
    iyz: '-2.8272e-11'
    izz: '2.1312e-06'
  link4:
    mass: '0.018'
    com: 0.00172 -0.00449 -0.01065
    rpy: 0 0 0
    ixx: '2.8836e-06'
    ixy: '7.7436e-09'
    ixz: '-7.3962e-07'
    iyy: '2.6874e-06'
    iyz: '-4.2858e-07'
    izz: '2.9807999999999995e-06'
  link_joint:
    mass: '0.03'
    com: -0.00132 -0.01835 -0.00232
    rpy: 0 0 0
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
  forearm:
  - name: forearm_0
    shape: cylinder
    xyz: -0.0063 0.052500000000000005 -0.041
    rpy: -1.5707963267948966 0 0
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    radius: '0.022490000000000003'
    length: '0.035699999999999996'
  - name: forearm_1
    shape: cylinder
    xyz: -0.0063 0.017500000000000016 -0.041
    rpy: -1.5707963267948966 0 0
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    radius: '0.02483'
    length: '0.035699999999999996'
  - name: forearm_2
    shape: cylinder
    xyz: -0.0063 -0.017499999999999988 -0.041
    rpy: -1.5707963267948966 0 0
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    radius: '0.026390000000000004'
    length: '0.035699999999999996'
  - name: forearm_3
    shape: cylinder
    xyz: -0.0063 -0.05249999999999998 -0.041
    rpy: -1.5707963267948966 0 0
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    radius: '0.027170000000000003'
    length: '0.035699999999999996'
  - name: forearm_4
    shape: cylinder
    xyz: -0.0063 -0.08749999999999997 -0.041
    rpy: -1.5707963267948966 0 0
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    radius: '0.027950000000000006'
    length: '0.035699999999999996'
  - name: forearm_5
    shape: cylinder
    xyz: -0.0063 -0.12249999999999997 -0.041
    rpy: -1.5707963267948966 0 0
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    radius: '0.028730000000000006'
    length: '0.035699999999999996'
  - name: A1_pad
    shape: box
    xyz: 0 0 -0.01175
    rpy: 0 0 0
    material: tawex_pad
    rgba: 0.28 0.28 0.3 1.0
    size: 0.045 0.045 0.0225
  - name: A1_imu
    shape: box
    xyz: 0 0 0.0022500000000000003
    rpy: 0 0 0
    material: tawex_imu
    rgba: 0.1 0.62 0.3 1.0
    size: 0.02 0.016 0.0055
  - name: A1_axis_x
    shape: box
    xyz: 0.01 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    material: tawex_axis_x
    rgba: 0.9 0.1 0.1 1.0
    size: 0.002 0.002 0.02
  - name: A1_axis_y
    shape: box
    xyz: 0 0.01 0
    rpy: -1.5707963267948966 0 0
    material: tawex_axis_y
    rgba: 0.1 0.75 0.1 1.0
    size: 0.002 0.002 0.02
  - name: A1_axis_z
    shape: box
    xyz: 0 0 0.01
    rpy: 0 0 0
    material: tawex_axis_z
    rgba: 0.1 0.1 0.9 1.0
    size: 0.002 0.002 0.02
  carpal:
  - name: wrist_0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    radius: '0.0206804'
  hand:
  - name: palm
    shape: box
    size: 0.08 0.09 0.03
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    xyz: 0 -0.012999999999999998 -0.021
    rpy: 0 0 0
  - name: fingers
    shape: box
    size: 0.074 0.08199999999999999 0.02
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    xyz: 0 0.07100000000000001 -0.020000000000000004
    rpy: 0 0 0
  - name: thumb
    shape: box
    size: 0.021999999999999992 0.05500000000000001 0.022
    material: tawex_skin
    rgba: 0.93 0.72 0.58 1.0
    xyz: -0.047 -0.018499999999999996 -0.023
    rpy: 0 0 0
  - name: A2_pad
    shape: box
    xyz: 0 0 -0.0032500000000000003
    rpy: 0 0 0
    material: tawex_pad
    rgba: 0.28 0.28 0.3 1.0
    size: 0.045 0.04 0.0055
  - name: A2_imu
    shape: box
    xyz: 0 0 0.0022500000000000003
    rpy: 0 0 0
    material: tawex_imu
    rgba: 0.1 0.62 0.3 1.0
    size: 0.02 0.016 0.0055
  - name: A2_axis_x
    shape: box
    xyz: 0.01 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    material: tawex_axis_x
    rgba: 0.9 0.1 0.1 1.0
    size: 0.002 0.002 0.02
  - name: A2_axis_y
    shape: box
    xyz: 0 0.01 0
    rpy: -1.5707963267948966 0 0
    material: tawex_axis_y
    rgba: 0.1 0.75 0.1 1.0
    size: 0.002 0.002 0.02
  - name: A2_axis_z
    shape: box
    xyz: 0 0 0.01
    rpy: 0 0 0
    material: tawex_axis_z
    rgba: 0.1 0.1 0.9 1.0
    size: 0.002 0.002 0.02
  exo_base:
  - name: bar_0
    shape: box
    xyz: -0.034 0.006 0
    rpy: 0 -1.5707963267948966 -0.1746721990082397
    material: tawex_exo_bar
    rgba: 0.16 0.38 0.82 1.0
    size: 0.004 0.009 0.06905070600652828
  - name: actuator_1
    shape: cylinder
    xyz: -0.068 0.012 -0.008
    rpy: 0 0 0
    material: tawex_actuator
    rgba: 0.14 0.14 0.16 1.0
    radius: '0.012'
    length: '0.02'
  - name: E1_axis_x
    shape: box
    xyz: 0.01 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    material: tawex_axis_x
    rgba: 0.9 0.1 0.1 1.0
    size: 0.002 0.002 0.02
  - name: E1_axis_y
    shape: box
    xyz: 0 0.01 0
    rpy: -1.5707963267948966 0 0
    material: tawex_axis_y
    rgba: 0.1 0.75 0.1 1.0
    size: 0.002 0.002 0.02
  - name: E1_axis_z
    shape: box
    xyz: 0 0 0.01
    rpy: 0 0 0
    material: tawex_axis_z
    rgba: 0.1 0.1 0.9 1.0
    size: 0.002 0.002 0.02
  pan:
  - name: bar_1
    shape: box
    xyz: 0 0 0.01075
    rpy: 0 0 0
    material: tawex_exo_bar
    rgba: 0.16 0.38 0.82 1.0
    size: 0.004 0.009 0.0215
  - name: actuator_2
    shape: cylinder
    xyz: 0 0 0.0215
    rpy: 1.5707963267948966 0 1.5707963267948966
    material: tawex_actuator
    rgba: 0.14 0.14 0.16 1.0
    radius: '0.012'
    length: '0.02'
  link1:
  - name: bar_2
    shape: box
    xyz: 0 0.06 0
    rpy: -1.5707963267948966 0 0
    material: tawex_exo_bar
    rgba: 0.16 0.38 0.82 1.0
    size: 0.004 0.009 0.12
  link2:
  - name: bar_3
    shape: box
    xyz: 0 0.06 0
    rpy: -1.5707963267948966 0 0
    material: tawex_exo_bar
    rgba: 0.16 0.38 0.82 1.0
    size: 0.004 0.009 0.12
  - name: joint_3
    shape: cylinder
    xyz: 0 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    material: tawex_exo_joint
    rgba: 0.74 0.76 0.8 1.0
    radius: '0.0055'
    length: '0.014'
  link3:
  - name: bar_4
    shape: box
    xyz: 0 0.015 0
    rpy: -1.5707963267948966 0 0
    material: tawex_exo_bar
    rgba: 0.16 0.38 0.82 1.0
    size: 0.004 0.009 0.03
  - name: joint_4
    shape: cylinder
    xyz: 0 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    material: tawex_exo_joint
    rgba: 0.74 0.76 0.8 1.0
    radius: '0.0055'
    length: '0.014'
  link4:
  - name: bar_5
    shape: box
    xyz: 0.005 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    material: tawex_exo_bar
    rgba: 0.16 0.38 0.82 1.0
    size: 0.004 0.009 0.01
  - name: joint_5
    shape: cylinder
    xyz: 0 0 0
    rpy: -1.5707963267948966 0 0
    material: tawex_exo_joint
    rgba: 0.74 0.76 0.8 1.0
    radius: '0.0055'
    length: '0.014'
  link_joint:
  - name: bar_6
    shape: box
    xyz: 0 -0.015 -0.0025
    rpy: 3.141592653589793 -1.4056476493802699 -1.5707963267948966
    material: tawex_exo_bar
    rgba: 0.16 0.38 0.82 1.0
    size: 0.004 0.009 0.0304138126514911
  - name: joint_6
    shape: cylinder
    xyz: 0 0 0.005600000000000001
    rpy: 0 0 0
    material: tawex_exo_joint
    rgba: 0.74 0.76 0.8 1.0
    radius: '0.0055'
    length: '0.014'
  - name: E2_axis_x
    shape: box
    xyz: 0.01 -0.03 -0.005
    rpy: 1.5707963267948966 0 1.5707963267948966
    material: tawex_axis_x
    rgba: 0.9 0.1 0.1 1.0
    size: 0.002 0.002 0.02
  - name: E2_axis_y
    shape: box
    xyz: 0 -0.019999999999999997 -0.005
    rpy: -1.5707963267948966 0 0
    material: tawex_axis_y
    rgba: 0.1 0.75 0.1 1.0
    size: 0.002 0.002 0.02
  - name: E2_axis_z
    shape: box
    xyz: 0 -0.03 0.005
    rpy: 0 0 0
    material: tawex_axis_z
    rgba: 0.1 0.1 0.9 1.0
    size: 0.002 0.002 0.02
mujoco:
  boundmass: 1e-09
  boundinertia: 1e-12
collisions:
  forearm:
  - name: forearm_0
    shape: cylinder
    xyz: -0.0063 0.052500000000000005 -0.041
    rpy: -1.5707963267948966 0 0
    radius: '0.022490000000000003'
    length: '0.035699999999999996'
  - name: forearm_1
    shape: cylinder
    xyz: -0.0063 0.017500000000000016 -0.041
    rpy: -1.5707963267948966 0 0
    radius: '0.02483'
    length: '0.035699999999999996'
  - name: forearm_2
    shape: cylinder
    xyz: -0.0063 -0.017499999999999988 -0.041
    rpy: -1.5707963267948966 0 0
    radius: '0.026390000000000004'
    length: '0.035699999999999996'
  - name: forearm_3
    shape: cylinder
    xyz: -0.0063 -0.05249999999999998 -0.041
    rpy: -1.5707963267948966 0 0
    radius: '0.027170000000000003'
    length: '0.035699999999999996'
  - name: forearm_4
    shape: cylinder
    xyz: -0.0063 -0.08749999999999997 -0.041
    rpy: -1.5707963267948966 0 0
    radius: '0.027950000000000006'
    length: '0.035699999999999996'
  - name: forearm_5
    shape: cylinder
    xyz: -0.0063 -0.12249999999999997 -0.041
    rpy: -1.5707963267948966 0 0
    radius: '0.028730000000000006'
    length: '0.035699999999999996'
  carpal:
  - name: wrist_0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    radius: '0.0206804'
  hand:
  - name: palm
    shape: box
    xyz: 0 -0.012999999999999998 -0.021
    rpy: 0 0 0
    size: 0.08 0.09 0.03
  - name: fingers
    shape: box
    xyz: 0 0.07100000000000001 -0.020000000000000004
    rpy: 0 0 0
    size: 0.074 0.08199999999999999 0.02
  - name: thumb
    shape: box
    xyz: -0.047 -0.018499999999999996 -0.023
    rpy: 0 0 0
    size: 0.021999999999999992 0.05500000000000001 0.022
  exo_base:
  - name: capsule_bar_0
    shape: cylinder
    xyz: -0.034 0.006 0
    rpy: 0 -1.5707963267948966 -0.1746721990082397
    radius: '0.004924428900898052'
    length: '0.06905070600652828'
  - name: capsule_bar_0_end0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: capsule_bar_0_end1
    shape: sphere
    xyz: -0.068 0.012 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: actuator_1
    shape: cylinder
    xyz: -0.068 0.012 -0.008
    rpy: 0 0 0
    radius: '0.012'
    length: '0.02'
  pan:
  - name: capsule_bar_1
    shape: cylinder
    xyz: 0 0 0.01075
    rpy: 0 0 0
    radius: '0.004924428900898052'
    length: '0.0215'
  - name: capsule_bar_1_end0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: capsule_bar_1_end1
    shape: sphere
    xyz: 0 0 0.0215
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: actuator_2
    shape: cylinder
    xyz: 0 0 0.0215
    rpy: 1.5707963267948966 0 1.5707963267948966
    radius: '0.012'
    length: '0.02'
  link1:
  - name: capsule_bar_2
    shape: cylinder
    xyz: 0 0.06 0
    rpy: -1.5707963267948966 0 0
    radius: '0.004924428900898052'
    length: '0.12'
  - name: capsule_bar_2_end0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: capsule_bar_2_end1
    shape: sphere
    xyz: 0 0.12 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  link2:
  - name: capsule_bar_3
    shape: cylinder
    xyz: 0 0.06 0
    rpy: -1.5707963267948966 0 0
    radius: '0.004924428900898052'
    length: '0.12'
  - name: capsule_bar_3_end0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: capsule_bar_3_end1
    shape: sphere
    xyz: 0 0.12 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: joint_3
    shape: cylinder
    xyz: 0 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    radius: '0.0055'
    length: '0.014'
  link3:
  - name: capsule_bar_4
    shape: cylinder
    xyz: 0 0.015 0
    rpy: -1.5707963267948966 0 0
    radius: '0.004924428900898052'
    length: '0.03'
  - name: capsule_bar_4_end0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: capsule_bar_4_end1
    shape: sphere
    xyz: 0 0.03 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: joint_4
    shape: cylinder
    xyz: 0 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    radius: '0.0055'
    length: '0.014'
  link4:
  - name: capsule_bar_5
    shape: cylinder
    xyz: 0.005 0 0
    rpy: 1.5707963267948966 0 1.5707963267948966
    radius: '0.004924428900898052'
    length: '0.01'
  - name: capsule_bar_5_end0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: capsule_bar_5_end1
    shape: sphere
    xyz: 0.01 0 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: joint_5
    shape: cylinder
    xyz: 0 0 0
    rpy: -1.5707963267948966 0 0
    radius: '0.0055'
    length: '0.014'
  link_joint:
  - name: capsule_bar_6
    shape: cylinder
    xyz: 0 -0.015 -0.0025
    rpy: 3.141592653589793 -1.4056476493802699 -1.5707963267948966
    radius: '0.004924428900898052'
    length: '0.0304138126514911'
  - name: capsule_bar_6_end0
    shape: sphere
    xyz: 0 0 0
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: capsule_bar_6_end1
    shape: sphere
    xyz: 0 -0.03 -0.004999999999999999
    rpy: 0 0 0
    radius: '0.004924428900898052'
  - name: joint_6
    shape: cylinder
    xyz: 0 0 0.005600000000000001
    rpy: 0 0 0
    radius: '0.0055'
    length: '0.014'
