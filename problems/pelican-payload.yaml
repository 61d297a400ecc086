# yaml-language-server: $schema=../certify/schemas/spec.schema.json
# The Pelican, the two-link direct-drive arm of CICESE (Ensenada, Mexico) that R. Kelly, V. Santibanez and
# A. Loria use throughout "Control of Robot Manipulators in Joint Space" (Springer, 2005): links of 0.26 m,
# masses 6.5225 kg and 2.0458 kg, centres of mass 0.0983 m and 0.0229 m along the links, inertias about the
# centres of mass 0.1213 kg m^2 and 0.01616 kg m^2, in a vertical plane; its direct-drive motors deliver at
# most 150 N m (shoulder) and 15 N m (elbow). The book measures the angles from the downward vertical; here
# q_1 is measured from the +x axis, so the book's q = 0 (hanging down) is q = [-pi/2, 0].
# Ours, not the book's: a 1 kg payload at the tip known to +-20 % (what the controller does not know), the
# sinusoid about the hanging pose, the gain caps, and no friction model (the book's dynamic model, which
# this one is, has none). Units: SI (m, kg, kg m^2, s, rad, N m).
name: pelican-payload
description: Pelican direct-drive two-link arm (Kelly, Santibanez, Loria 2005), 1 kg payload +-20 %, actuator limits 150 / 15 N m

robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: 0.26, mass: 6.5225, com: 0.0983, inertia: 0.1213}
    - {length: 0.26, mass: 2.0458, com: 0.0229, inertia: 0.01616}
  payload: {mass: {nominal: 1.0, rel: 0.2}}

trajectory:
  kind: sinusoid
  amplitude: [0.5, 0.5]
  omega: [1.0, 1.0]
  phase: [0.0, 1.5708]
  offset: [-1.5708, 0.0]

controller:
  alpha_range: [0.1, 50.0]
  limits:
    kp_max: 2000
    kv_max: 400
    torque: [150, 15]      # the Pelican's actuator limits (N m), over every state the certificate allows

initial_error: 0.01

requirements:
  tracking_error: 0.01

simulation:
  duration: 10.0
  runs: 64
  seed: 0
