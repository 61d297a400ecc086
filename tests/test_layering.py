"""Imports point only upstream along spec -> model -> bounds -> theorems -> synthesis -> simulation -> report
(STYLE.md): a stage never reaches into a later one.

The theorems come before synthesis. Given gains, they are the proof (Lemma (16), Theorems 1 and 2, the
torque bound); synthesis searches for the gains the theorems rate best (it ranks designs by Theorem 1, and
its torque fixed point needs Theorem 1's envelope), so it calls them, never the other way round. The
pipeline still runs bounds -> synthesis -> theorems: the order of the work is not the order of the imports.

``sweep`` (certify sweep) sits with the orchestrators above every stage: it runs the pipeline at each point
and draws its page with the reports' style, so it imports from them all, and no stage imports it.
"""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "certify"
ORDER = [
    "errors", "files", "progress", "workers", "cluster", "spec", "model", "bounds", "theorems", "synthesis",
    "simulation", "report",
]
TOP = {"pipeline", "certificate", "cli", "api", "regenerate", "output", "replay", "sweep", "__init__",
       "__main__"}


def _stage(module: str) -> str:
    return module.split(".")[1] if module.count(".") >= 1 else module


def _imports(path: Path, source: str | None = None) -> list[str]:
    """The certify modules ``path`` imports (``source``: parse this text as if it were the file's)."""
    mod_parts = ["certify", *path.relative_to(PKG).with_suffix("").parts]
    pkg_parts = mod_parts[:-1] if path.name != "__init__.py" else mod_parts[:-1]
    out = []
    for node in ast.walk(ast.parse(path.read_text() if source is None else source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg_parts[: len(pkg_parts) - node.level + 1]
                out.append(".".join(base + ([node.module] if node.module else [])))
            elif node.module and node.module.startswith("certify"):
                out.append(node.module)
        elif isinstance(node, ast.Import):
            out += [a.name for a in node.names if a.name.startswith("certify")]
    return out


def _violations(path: Path, here: str, source: str | None = None) -> list[str]:
    bad = []
    for target in _imports(path, source):
        there = _stage(target)
        if there == "certify" or there == "__init__":
            continue  # the package root: __version__
        if there in TOP or ORDER.index(there) > ORDER.index(here):
            bad.append(f"{path.relative_to(PKG)} imports {target}")
    return bad


def test_imports_point_upstream():
    bad = []
    for path in PKG.rglob("*.py"):
        here = path.relative_to(PKG).parts[0].removesuffix(".py")
        if here not in TOP:
            bad += _violations(path, here)
    assert not bad, "imports pointing downstream: " + "; ".join(bad)


def test_the_check_can_fail():
    """Downstream imports are caught (sources parsed at real module paths, never imported)."""
    model = PKG / "model" / "__init__.py"
    assert _violations(model, "model") == []
    assert _violations(model, "model", "from ..synthesis import Design\n")  # the model reaching downstream
    assert _violations(PKG / "synthesis" / "search.py", "model")  # search.py imports bounds: above model
    # theorem2.py as it was before the theorems moved upstream (it took a synthesis Design): now caught
    theorem2 = PKG / "theorems" / "theorem2.py"
    assert _violations(theorem2, "theorems") == []
    assert _violations(theorem2, "theorems", "from ..synthesis.search import Design\n")
    # the allowed direction: synthesis rates its designs with the theorems
    search = PKG / "synthesis" / "search.py"
    assert _violations(search, "synthesis") == []
    assert _violations(search, "synthesis", "from ..theorems import theorem1\n") == []
