# The Slotine-Li arm of problems/slotine-li-2link.yaml with its load's mass known ever less well: from +-5 %
# to +-50 % of its 2 kg (the shipped problem says +-25 %). Every point is the full run of `certify SPEC.yaml`
# (rigorous constants, synthesized gains, Theorems 1 and 2, the campaign): where does the certificate, and
# the requirement ||E|| <= 0.05 rad, stop holding? Run it with `certify sweep sweeps/slotine-li-load.yaml`
# (output: sweeps/slotine-li-load/; docs/sweep.md).
name: slotine-li-load
description: Slotine and Li (1987) two-link arm, its load mass uncertain by 5 % to 50 %, every point certified in full
base: ../problems/slotine-li-2link.yaml
grid:
  robot.links[1].mass.rel: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
options:
  fast: false
  simulate: true
