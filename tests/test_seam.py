"""The seam holds (STYLE.md: a second kind of robot is one new folder behind one interface): no stage after
the model imports an implementation of it. `certify.bounds`, `simulation`, `report`, `synthesis` and
`theorems` ask `certify.model.manipulator.Manipulator` and `certify.model.enclosures.Enclosures` only, and
in all of `certify/` only the factory (`certify/model/factory.py`) imports `certify.model.planar`. Parsed
with ast, as tests/test_layering.py does, never imported.
"""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "certify"
IMPLEMENTATIONS = ("certify.model.planar",)
STAGES = ("bounds", "simulation", "report", "synthesis", "theorems")
FACTORY = PKG / "model" / "factory.py"
IMPLEMENTATION_NAMES = {"PlanarArm", "PlanarLayout", "IntervalArm", "TrigForms"}


def _module_parts(path: Path) -> list[str]:
    return ["certify", *path.relative_to(PKG).with_suffix("").parts]


def _imported(tree: ast.AST, path: Path) -> list[str]:
    """Every module an import statement may load: ``from a import b`` names ``a`` and ``a.b`` (b may be a
    submodule: ``from . import planar``)."""
    package = _module_parts(path)[:-1]  # a module's package; an __init__.py's own ("__init__" dropped)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                up = package[: len(package) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            out.append(base)
            out += [f"{base}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            out += [a.name for a in node.names]
    return out


def _violations(source: str, path: Path) -> list[str]:
    """Imports of an implementation of the model, and uses of its class names, in one module's source."""
    tree = ast.parse(source)
    bad = [f"{path.relative_to(PKG)} imports {m}" for m in _imported(tree, path)
           if any(m == impl or m.startswith(impl + ".") for impl in IMPLEMENTATIONS)]
    for node in ast.walk(tree):
        name = node.id if isinstance(node, ast.Name) else getattr(node, "attr", None)
        if name in IMPLEMENTATION_NAMES:
            bad.append(f"{path.relative_to(PKG)} names {name}")
    return bad


def _inside_an_implementation(path: Path) -> bool:
    return any(path.is_relative_to(PKG.joinpath(*impl.split(".")[1:])) for impl in IMPLEMENTATIONS)


def test_no_stage_imports_an_implementation_of_the_model():
    checked = 0
    bad = []
    for stage in STAGES:
        for path in sorted((PKG / stage).rglob("*.py")):
            bad += _violations(path.read_text(), path)
            checked += 1
    assert checked >= 20  # the stages' modules were found
    assert not bad, "behind the seam: " + "; ".join(bad)


def test_only_the_factory_names_an_implementation():
    bad = []
    for path in sorted(PKG.rglob("*.py")):
        if path != FACTORY and not _inside_an_implementation(path):
            bad += _violations(path.read_text(), path)
    assert not bad, "only certify/model/factory.py may name an implementation: " + "; ".join(bad)


def test_the_check_can_fail():
    """The factory really imports the planar package (`from . import planar`, a relative submodule import),
    and a bounds module that reached for the planar layout would be caught, by import and by name."""
    assert _violations(FACTORY.read_text(), FACTORY)
    here = PKG / "bounds" / "rigorous.py"
    for source in (
        "from ..model.planar import PlanarArm\n",
        "from ..model.planar.regressor import M_coefficients\n",
        "import certify.model.planar.intervals\n",
        "from ..model import planar\n",
        "def f(arm):\n    return arm.layout if isinstance(arm, PlanarArm) else None\n",
    ):
        assert _violations(source, here), source
    assert _violations("from ..model.manipulator import Manipulator\n", here) == []
