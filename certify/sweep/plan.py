"""Sweep -> Plan: every point's resolved spec (the base with the point's values set) and its hash.

A point's hash is the sha256 of a canonical JSON of what decides its certificate: the tool's version, the
sweep's options and the resolved spec's data (every key, numbers as the exact fractions written, an integer
told from a decimal since the spec tells them apart) and, for a URDF arm, the sha256 of the robot file's
bytes. The same resolved spec under the same options and the same certify gives the same hash, in any sweep,
at any index: that is the cache's key (certify/sweep/cache.py), and two points of one sweep with the same
hash are computed once.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import os
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from typing import Any

from .. import __version__
from ..files import read_regular
from ..spec.load import read_yaml
from ..spec.ranges import URDF_MAX_BYTES
from .spec import Sweep, Value, parse_key, set_value, spec_text

__all__ = ["Plan", "Point", "canonical", "plan"]


@dataclass(frozen=True)
class Point:
    """One point: ``index`` from 1, its swept ``values`` ((key, value) pairs), the resolved spec's YAML
    ``text`` (a relative ``robot.file`` read from ``directory``, the base spec's folder) and its ``hash``."""

    index: int
    values: tuple[tuple[str, Value], ...]
    text: str
    directory: str
    hash: str

    @property
    def label(self) -> str:
        return f"point {self.index}"


@dataclass(frozen=True)
class Plan:
    """Every point of a sweep, in order (a grid's last key varies fastest)."""

    sweep: Sweep
    points: tuple[Point, ...]

    @property
    def unique(self) -> tuple[Point, ...]:
        """The first point of each hash: what is computed."""
        seen: dict[str, Point] = {}
        for p in self.points:
            seen.setdefault(p.hash, p)
        return tuple(seen.values())


def canonical(x: Any) -> Any:
    """Plain data as JSON that tells every type apart: "i:3" (an integer), "d:1/10" (a decimal, exactly),
    "s:text"; mappings with their keys sorted by json.dumps."""
    if isinstance(x, dict):
        return {canonical(k) if not isinstance(k, str) else f"s:{k}": canonical(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [canonical(v) for v in x]
    if x is None or isinstance(x, bool):
        return x
    if isinstance(x, int):
        return f"i:{x}"
    if isinstance(x, Decimal):
        return f"d:{Fraction(x)}" if x.is_finite() else f"d:{x}"
    return f"s:{x}"


def _files(data: Any, directory: str) -> dict[str, str]:
    """The sha256 of the robot file a URDF spec reads (its content decides the certificate, not its name)."""
    robot = data.get("robot") if isinstance(data, dict) else None
    name = robot.get("file") if isinstance(robot, dict) else None
    if not isinstance(name, str):
        return {}
    try:
        digest = hashlib.sha256(read_regular(os.path.join(directory, name), URDF_MAX_BYTES)).hexdigest()
    except (OSError, ValueError) as exc:  # the point's own run reports why it cannot be read
        digest = f"unreadable: {exc}"
    return {"robot.file": digest}


def point_hash(data: Any, directory: str, options: dict[str, Any]) -> str:
    """The cache key of one resolved spec's data (see the module)."""
    what = {"certify": __version__, "options": options, "spec": canonical(data),
            "files": _files(data, directory)}
    text = json.dumps(what, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def plan(sweep: Sweep) -> Plan:
    """Every point of ``sweep``: the base spec's data with the point's values set, as YAML, and its hash."""
    base = read_yaml(sweep.base_text, sweep.base)
    directory = os.path.dirname(sweep.base)
    if sweep.grid is not None:
        keys = [k for k, _ in sweep.grid]
        combos = [tuple(zip(keys, vs, strict=True)) for vs in itertools.product(*(v for _, v in sweep.grid))]
    else:
        combos = list(sweep.points or ())
    options = sweep.options.canonical()
    points = []
    for i, values in enumerate(combos, 1):
        data = copy.deepcopy(base)
        for key, value in values:
            set_value(data, parse_key(key), value)
        points.append(Point(i, values, spec_text(data), directory, point_hash(data, directory, options)))
    return Plan(sweep, tuple(points))
