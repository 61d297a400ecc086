"""certify: robustness certificates for the robust passivity-based tracking controller of Berghuis,
Nijmeijer and Löhnberg (1992).

The data flow is the folder structure: ``spec`` (YAML -> Spec) -> ``model`` (the Manipulator seam: M, Vm,
G, dG/dq and their enclosures) -> ``bounds`` (the Lemma's constants) -> ``synthesis`` (gains by SDP, the
baseline of [6]) -> ``theorems`` (Lemma (16), Theorems 1 and 2, the torque bound; synthesis ranks its
candidates with them, so it imports them) -> ``simulation`` -> ``report`` (from certificate.json);
``pipeline`` states the order, ``cli`` talks to the user.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("certify")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.1.0"

__all__ = ["__version__"]
