"""Manipulator + operating set -> the constants of the Lemma (MATH.md section 2), sampled and then rigorous.

    constants.py            `Bound`, `Constants`, the betas of (13)
    operating_set.py        the joint box and the radii the constants hold over
    sampling.py, estimate.py  sampled constants (the best value seen; never a proof)
    rigorous.py             rigorous constants, assembled from the named evaluators below
    evaluators.py           what each constant's search evaluates on a box (through `Enclosures` only)
    directions.py           unit directions as cube-face patches (c_u, c'_u)
    feedforward.py, trajectory_constants.py, friction.py   the torque rows, v_d and lambda3, f_d f_s t_d
    jobs.py, branch_and_bound.py   the searches: budget, forked workers, best-first branch and bound
    verified.py, rounding.py  verified linear algebra and outward rounding of single numbers
"""

from .constants import Betas as Betas
from .constants import Bound as Bound
from .constants import Constants as Constants
from .estimate import estimate_constants as estimate_constants
from .operating_set import OperatingSet as OperatingSet
from .operating_set import operating_set as operating_set
from .sampling import Budget as Budget

__all__ = ["Betas", "Bound", "Constants", "estimate_constants", "OperatingSet", "operating_set", "Budget"]
