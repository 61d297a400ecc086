"""Constants + gains -> Theorem 1, Theorem 2 and the baseline of [6]."""

from .baseline import Baseline as Baseline
from .baseline import baseline as baseline
from .theorem1 import Theorem1 as Theorem1
from .theorem1 import theorem1 as theorem1
from .theorem2 import Theorem2 as Theorem2
from .theorem2 import applicability as applicability
from .theorem2 import theorem2 as theorem2

__all__ = ["Baseline", "baseline", "Theorem1", "theorem1", "Theorem2", "applicability", "theorem2"]
