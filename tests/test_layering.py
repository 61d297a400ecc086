"""Imports point only upstream along spec -> model -> bounds -> synthesis -> theorems -> simulation -> report
(STYLE.md): a stage never reaches into a later one."""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "certify"
ORDER = ["errors", "workers", "spec", "model", "bounds", "synthesis", "theorems", "simulation", "report"]
TOP = {"pipeline", "certificate", "cli", "regenerate", "output", "replay", "__init__", "__main__"}


def _stage(module: str) -> str:
    return module.split(".")[1] if module.count(".") >= 1 else module


def _imports(path: Path) -> list[str]:
    mod_parts = ["certify", *path.relative_to(PKG).with_suffix("").parts]
    pkg_parts = mod_parts[:-1] if path.name != "__init__.py" else mod_parts[:-1]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg_parts[: len(pkg_parts) - node.level + 1]
                out.append(".".join(base + ([node.module] if node.module else [])))
            elif node.module and node.module.startswith("certify"):
                out.append(node.module)
        elif isinstance(node, ast.Import):
            out += [a.name for a in node.names if a.name.startswith("certify")]
    return out


def _violations(path: Path, here: str) -> list[str]:
    bad = []
    for target in _imports(path):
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
    """A model module importing synthesis is caught (parsed from a real module path, not imported)."""
    path = PKG / "model" / "planar.py"
    assert _violations(path, "model") == []
    assert _violations(PKG / "synthesis" / "search.py", "model")  # search.py imports bounds: above model
