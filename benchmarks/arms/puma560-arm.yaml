# The PUMA 560's positioning arm (joints 1 to 3, standard DH) carrying its wrist and a payload of up to 2 kg:
# problems/puma560-payload.yaml's first three rows and links (Corke & Armstrong-Helouvry 1994 as the
# Robotics Toolbox tabulates them; link 3's inertia made consistent there, see its header), with the wrist
# (links 4-6: 0.82 + 0.34 + 0.09 = 1.25 kg) and the payload lumped into one rigid body at the wrist centre
# (d4 = 0.4318 m along z3), 1.25 to 3.25 kg, inertia of a 10 cm cube per kg. Theorem 2 does not apply (the
# trajectory keeps moving). Units: SI (m, kg, kg m^2, s, rad, N m, N m s/rad).
name: puma560-arm
description: PUMA 560 joints 1-3 (Corke & Armstrong-Helouvry 1994, rotor inertias) carrying its wrist and a 0-2 kg payload
robot:
  kind: dh
  convention: standard
  gravity: [0, 0, -9.81]
  joints:
  - {a: 0.0, d: 0.67183, alpha: 1.5707963267948966, limits: [-2.792527, 2.792527], armature: 0.78403}
  - {a: 0.4318, d: 0.0, alpha: 0.0, limits: [-0.785398, 3.926991], armature: 2.324815}
  - {a: 0.0203, d: 0.15005, alpha: -1.5707963267948966, limits: [-3.926991, 0.785398], armature: 0.576873}
  links:
  - mass: 0.0
    com: [0, 0, 0]
    inertia: {xx: 0.175, yy: 0.35, zz: 0.175}
  - mass: {nominal: 17.4, rel: 0.05}
    com: [-0.3638, 0.006, 0.2275]
    inertia: {xx: 0.13, yy: 0.524, zz: 0.539}
  - mass: {nominal: 4.8, rel: 0.05}
    com: [-0.0203, -0.0141, 0.070]
    inertia: {xx: 0.066, yy: 0.086, zz: 0.0200}
  payload:
    mass: [1.25, 3.25]
    com: [0, 0, 0.4318]
    inertia_per_kg: {xx: 0.00167, yy: 0.00167, zz: 0.00167}
  friction:
    viscous: [5.8018, 9.4969, 3.9804]
    disturbance: 0.1
trajectory:
  kind: sinusoid
  amplitude: [0.5, 0.3, 0.3]
  omega: [0.5, 0.6, 0.7]
  offset: [0.0, 0.785398, -3.141593]
controller:
  alpha_range: [0.1, 50.0]
  limits: {kp_max: 2000, kv_max: 400}
initial_error: 0.05
requirements: {tracking_error: 0.1}
simulation: {duration: 10.0, runs: 32, seed: 0}
