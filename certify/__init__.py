"""certify: robustness certificates for the robust passivity-based tracking controller of Berghuis,
Nijmeijer and Löhnberg (1992).

The data flow is the folder structure: ``spec`` (YAML -> Spec) -> ``model`` (M, Vm, G, F) -> ``bounds``
(the Lemma's constants) -> ``synthesis`` (gains by SDP) -> ``theorems`` (Theorems 1, 2, baseline of [6]) ->
``simulation`` -> ``report``; ``pipeline`` states the order, ``cli`` talks to the user.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("certify")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.1.0"

__all__ = ["__version__"]
