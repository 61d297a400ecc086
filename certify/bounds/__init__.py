"""Model + operating set -> the constants of the Lemma (sampled now; rigorous enclosures next) and the
Lemma's inequalities in verified arithmetic."""

from .constants import Betas as Betas
from .constants import Bound as Bound
from .constants import Constants as Constants
from .estimate import estimate_constants as estimate_constants
from .operating_set import OperatingSet as OperatingSet
from .operating_set import operating_set as operating_set
from .sampling import Budget as Budget

__all__ = ["Betas", "Bound", "Constants", "estimate_constants", "OperatingSet", "operating_set", "Budget"]
