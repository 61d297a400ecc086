"""Constants + limits -> gains: cvxpy SDPs (Clarabel), the alpha search, the independent re-check."""

from .recheck import Recheck as Recheck
from .search import AlphaPoint as AlphaPoint
from .search import Design as Design
from .search import TorqueCheck as TorqueCheck
from .search import best_alpha_for_gains as best_alpha_for_gains
from .search import evaluate_design as evaluate_design
from .search import synthesize as synthesize

__all__ = ["AlphaPoint", "Design", "Recheck", "TorqueCheck", "best_alpha_for_gains", "evaluate_design", "synthesize"]
