# The Slotine-Li arm under its actuators' limits of 150 and 100 N m (problems/slotine-li-torque.yaml), its
# load's mass known ever less well: from +-10 % to +-80 % of its 2 kg (the shipped problem says +-25 %).
# Synthesis trades margin for torque until no gains within the limits keep every certified torque below
# them: where is that? Every point is the full run of `certify SPEC.yaml`. Run it with
# `certify sweep sweeps/slotine-li-torque-load.yaml` (output: sweeps/slotine-li-torque-load/; docs/sweep.md).
name: slotine-li-torque-load
description: Slotine and Li (1987) two-link arm under torque limits of 150 and 100 N m, its load mass uncertain by 10 % to 80 %, every point certified in full
base: ../problems/slotine-li-torque.yaml
grid:
  robot.links[1].mass.rel: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]
options:
  fast: false
  simulate: true
