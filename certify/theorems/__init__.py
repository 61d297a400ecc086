"""Constants + gains -> the proof: Lemma (16), Theorems 1 and 2 and the torque bound, in verified arithmetic.

Each is computed once and returned as one frozen dataclass that carries what it was proven from
(`Theorem1` its `Lemma`, `Theorem2` its conditions and its numbers at rest). Synthesis, downstream, searches
for the gains these rate best; certificate.json serialises them.
"""

from .lemma import GainSpectrum as GainSpectrum
from .lemma import Lemma as Lemma
from .lemma import gain_spectrum as gain_spectrum
from .lemma import lambda_max_upper as lambda_max_upper
from .lemma import lemma as lemma
from .theorem1 import Theorem1 as Theorem1
from .theorem1 import theorem1 as theorem1
from .theorem2 import Asymptotic as Asymptotic
from .theorem2 import Condition as Condition
from .theorem2 import ConditionId as ConditionId
from .theorem2 import Theorem2 as Theorem2
from .theorem2 import applicability as applicability
from .theorem2 import asymptotic as asymptotic
from .theorem2 import theorem2 as theorem2
from .torque import TorqueCheck as TorqueCheck
from .torque import torque_bound as torque_bound
from .torque import torque_check as torque_check

__all__ = [
    "GainSpectrum", "Lemma", "gain_spectrum", "lambda_max_upper", "lemma",
    "Theorem1", "theorem1",
    "Asymptotic", "Condition", "ConditionId", "Theorem2", "applicability", "asymptotic", "theorem2",
    "TorqueCheck", "torque_bound", "torque_check",
]
