"""Constants + limits -> gains: cvxpy SDPs (Clarabel), the alpha search, the independent re-check, and the
baseline of [6] (the same search under [6]'s restrictions). Designs are ranked by what `certify.theorems`
proves of them."""

from .baseline import Baseline as Baseline
from .baseline import baseline as baseline
from .baseline import limits_for_given as limits_for_given
from .recheck import Recheck as Recheck
from .search import AlphaPoint as AlphaPoint
from .search import Design as Design
from .search import best_alpha_for_gains as best_alpha_for_gains
from .search import evaluate_design as evaluate_design
from .search import synthesize as synthesize

__all__ = [
    "AlphaPoint", "Baseline", "Design", "Recheck", "baseline", "best_alpha_for_gains", "evaluate_design",
    "limits_for_given", "synthesize",
]
