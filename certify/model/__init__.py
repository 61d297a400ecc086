"""Spec -> model: the arm's dynamics (M, Vm, G, F) and the desired trajectory."""

from .controller import control_torque as control_torque
from .parameters import ParameterBox as ParameterBox
from .parameters import parameter_box as parameter_box
from .planar import PlanarArm as PlanarArm
from .trajectory import DesiredTrajectory as DesiredTrajectory
from .trajectory import desired_trajectory as desired_trajectory

__all__ = [
    "control_torque","ParameterBox", "parameter_box", "PlanarArm", "DesiredTrajectory", "desired_trajectory"]
