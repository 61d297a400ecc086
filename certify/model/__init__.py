"""Spec -> model: the manipulator behind its seam (dynamics M, Vm, G, F; their interval enclosures; forward
kinematics; an independent Pinocchio model), the desired trajectory and controller (14).

    manipulator.py  `Manipulator`, the float face every stage asks
    enclosures.py   `Enclosures`, the interval face `certify.bounds` proves constants from
    parameters.py   `ParameterBox`, theta's names, groups, box and nominal (doubles and exact decimals)
    factory.py      `manipulator_for(robot)`: the implementation a spec's kind needs
    planar/         the n-link planar arm
    spatial/        DH arms: the float face from regressor dynamics (the interval face is to come)
"""

from .controller import control_torque as control_torque
from .enclosures import Enclosures as Enclosures
from .enclosures import TightForms as TightForms
from .factory import manipulator_for as manipulator_for
from .manipulator import Manipulator as Manipulator
from .parameters import ParameterBox as ParameterBox
from .trajectory import DesiredTrajectory as DesiredTrajectory
from .trajectory import desired_trajectory as desired_trajectory

__all__ = [
    "control_torque", "Enclosures", "TightForms", "manipulator_for", "Manipulator", "ParameterBox",
    "DesiredTrajectory", "desired_trajectory",
]
