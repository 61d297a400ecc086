# planar3-coulomb with every centre of mass known to +-10 % and every length to +-5 % (issue 10's
# three-link target): `python benchmarks/constants_table.py --spec benchmarks/arms/three-com-length.yaml`
name: three-both
description: three-link arm in a vertical plane with Coulomb friction and joint limits
robot:
  kind: planar
  gravity: 9.81
  links:
  - length:
      nominal: 0.4
      range: [0.38, 0.42]
    mass: {nominal: 3.0, rel: 0.1}
    com:
      nominal: 0.2
      range: [0.18, 0.22]
    inertia: 0.04
  - length:
      nominal: 0.35
      range: [0.3325, 0.3675]
    mass: {nominal: 2.0, rel: 0.1}
    com:
      nominal: 0.175
      range: [0.1575, 0.1925]
    inertia: 0.0204
  - length:
      nominal: 0.25
      range: [0.2375, 0.2625]
    mass: {nominal: 1.0, rel: 0.1}
    com:
      nominal: 0.125
      range: [0.1125, 0.1375]
    inertia: 0.0052
  payload:
    mass: [0.0, 0.5]
  joint_limits:
  - [-2.6, 2.6]
  - [-2.6, 2.6]
  - [-2.6, 2.6]
  friction:
    viscous: [0.2, 0.2, 0.1]
    coulomb: [0.5, 0.3, 0.2]
    disturbance: 0.1
trajectory:
  kind: sinusoid
  amplitude: [0.6, 0.5, 0.4]
  omega: [0.8, 1.0, 1.2]
  offset: [0.3, 0.5, 0.2]
controller:
  alpha_range: [0.1, 50.0]
  limits: {kp_max: 600, kv_max: 150}
initial_error: 0.05
requirements: {tracking_error: 0.1}
simulation: {duration: 10.0, runs: 64, seed: 0}
