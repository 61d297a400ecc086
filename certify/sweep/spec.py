"""SWEEP.yaml -> Sweep: a base spec, the keys to vary and their values, and the options of every point
(docs/sweep.md).

The sweep file is read as a spec is (`certify.spec.load.read_yaml`: one small UTF-8 YAML document, every
decimal kept exactly as written, no aliases bombs or duplicate keys) and validated strictly: unknown keys,
key paths that do not lead anywhere in the base spec, values that are not numbers are each a `SpecError`
naming the sweep file and the key path (``grid.robot.links[1].mass.rel``), like a spec's (exit 2). Whether a
point's values make a valid spec is not decided here: a point whose spec is invalid is reported in the
table, and the others run (certify/sweep/execute.py).
"""

from __future__ import annotations

import copy
import difflib
import os
import re
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Any

import yaml

from ..errors import SpecError
from ..files import IsFolder, NotRegular, TooLarge, read_regular
from ..spec import load_spec, parse_spec
from ..spec.load import MAX_BYTES, NAME, read_yaml
from ..spec.ranges import NAME_MAX

__all__ = ["MAX_POINTS", "Options", "Sweep", "Step", "load_sweep", "parse_key", "set_value", "spec_text"]

MAX_POINTS = 10_000  # points of one sweep (a grid's product): each is a whole certification
_TOP = ("name", "description", "base", "grid", "points", "options")
_OPTIONS = ("fast", "simulate", "tol", "budget")
_MAX_BUDGET = 10**9
_IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
_KEY = re.compile(rf"{_IDENT}(?:\[[0-9]+\])*(?:\.{_IDENT}(?:\[[0-9]+\])*)*")
_STEP = re.compile(rf"({_IDENT})|\[([0-9]+)\]")
_SPREAD = ("nominal", "rel", "abs", "range")  # the keys of an uncertain number written as a mapping
_FILE_KEYS = ("robot.file",)  # keys whose values are paths (relative to the sweep file), not numbers

Step = str | int  # a mapping key or a list index
Value = int | Decimal | str | tuple  # a number as written, a path, or a list of numbers


@dataclass(frozen=True)
class Options:
    """How every point runs: the command line's --fast, --no-simulate (``simulate`` False), --tol and
    --budget (None: the default for the arm's joint count)."""

    fast: bool = False
    simulate: bool | None = None
    tol: Decimal = Decimal("0.01")
    budget: int | None = None

    def canonical(self) -> dict[str, Any]:
        """The options as they enter a point's hash (certify/sweep/plan.py)."""
        return {"fast": self.fast, "simulate": self.simulate, "tol": str(self.tol), "budget": self.budget}


@dataclass(frozen=True)
class Sweep:
    """A validated SWEEP.yaml.

    file : the sweep file as given; name : the sweep's name (default the file's stem); base : the base
    spec's path (resolved against the sweep file's folder), base_text its YAML; keys : every swept key path
    in order of first appearance; grid : (key, values) pairs whose cartesian product is the points, or
    points : one tuple of (key, value) pairs per point (exactly one of grid and points is set); values are
    ints or Decimals as written, a path for ``robot.file`` (relative to the base spec's folder), or tuples
    of numbers.
    """

    file: str
    name: str
    description: str
    base: str
    base_text: str
    keys: tuple[str, ...]
    grid: tuple[tuple[str, tuple[Value, ...]], ...] | None
    points: tuple[tuple[tuple[str, Value], ...], ...] | None
    options: Options

    @property
    def count(self) -> int:
        """The number of points."""
        if self.points is not None:
            return len(self.points)
        n = 1
        for _, values in self.grid or ():
            n *= len(values)
        return n


class _Invalid(Exception):
    def __init__(self, path: str, message: str, value: object = ..., hint: str | None = None) -> None:
        super().__init__(path, message)
        self.path, self.message, self.value, self.hint = path, message, value, hint


def _shown(value: Any) -> Any:
    if isinstance(value, Decimal):
        return float(value) if value.is_finite() else str(value)
    if isinstance(value, (list, tuple)):
        return [_shown(v) for v in value]
    if isinstance(value, dict):
        return {_shown(k): _shown(v) for k, v in value.items()}
    return value


def parse_key(key: str) -> tuple[Step, ...]:
    """``robot.links[1].mass.rel`` -> ("robot", "links", 1, "mass", "rel"); ValueError if malformed."""
    if not isinstance(key, str) or not _KEY.fullmatch(key):
        raise ValueError(key)
    return tuple(m.group(1) if m.group(1) is not None else int(m.group(2)) for m in _STEP.finditer(key))


def _walk(data: Any, steps: tuple[Step, ...]) -> tuple[Any, Step]:
    """The container holding the last step, and that step; ``KeyError`` with the prefix that is missing."""
    node = data
    for i, step in enumerate(steps[:-1]):
        node = _child(node, step, steps[: i + 1], last=False)
    return node, steps[-1]


def _label(steps: tuple[Step, ...]) -> str:
    out = ""
    for s in steps:
        out += f"[{s}]" if isinstance(s, int) else (f".{s}" if out else s)
    return out


class _Missing(Exception):
    def __init__(self, where: str, why: str) -> None:
        super().__init__(where, why)
        self.where, self.why = where, why


def _child(node: Any, step: Step, prefix: tuple[Step, ...], last: bool) -> Any:
    here = _label(prefix[:-1]) or "the spec"
    if isinstance(step, int):
        if not isinstance(node, list):
            raise _Missing(_label(prefix), f"{here} is not a list, so it has no entry [{step}]")
        if step >= len(node):
            raise _Missing(_label(prefix), f"{here} has {len(node)} entries, numbered from 0")
        return node[step]
    if not isinstance(node, dict):
        raise _Missing(_label(prefix), f"{here} is not a mapping, so it has no key '{step}'")
    if step not in node:
        if last:
            return None
        close = difflib.get_close_matches(step, [k for k in node if isinstance(k, str)], n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise _Missing(_label(prefix), f"the base spec has no key '{step}' in {here}{hint}")
    return node[step]


def set_value(data: Any, steps: tuple[Step, ...], value: Any) -> None:
    """Set ``value`` at ``steps`` in the plain data of a spec, in place.

    The last key may be new in its mapping (a key the base leaves at its default). An uncertain number the
    base writes as a plain number (``mass: 1.0``) takes a spread: setting ``mass.rel`` makes it
    ``{nominal: 1.0, rel: value}``. `_Missing` (with the key path) where the path leads nowhere."""
    parent, last = _walk(data, steps)
    if len(steps) > 1 and isinstance(last, str) and last in _SPREAD and _is_number(parent):
        grand, key = _walk(data, steps[:-1])
        grand[key] = parent = {"nominal": parent}
    if isinstance(last, int):
        _child(parent, last, steps, last=True)
        parent[last] = value
    elif isinstance(parent, dict):
        parent[last] = value
    else:
        here = _label(steps[:-1]) or "the spec"
        raise _Missing(_label(steps), f"{here} is not a mapping, so it has no key '{last}'")


class _Dumper(yaml.SafeDumper):
    """YAML out of a spec's plain data: a Decimal as the decimal written, a tuple as a list."""


_Dumper.add_representer(Decimal, lambda d, x: d.represent_scalar("tag:yaml.org,2002:float", str(x)))
_Dumper.add_representer(tuple, lambda d, x: d.represent_list(list(x)))


def spec_text(data: Any) -> str:
    """The YAML of a spec's plain data (`certify.spec.load.read_yaml`'s), every number as it was written:
    read back, it is the same data."""
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=1000)


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, Decimal)) and not isinstance(x, bool)


def _number(node: Any, path: str) -> int | Decimal:
    if not _is_number(node) or (isinstance(node, Decimal) and not node.is_finite()):
        raise _Invalid(path, "expected a number (a value the key takes in the spec)", _shown(node),
                       hint="quoted numbers are text; write 0.1, not '0.1'")
    return node


def _value(node: Any, path: str, key: str, folder: str, base_folder: str) -> Value:
    """One value of a swept key: a number, a list of numbers, or for ``robot.file`` a path."""
    if key in _FILE_KEYS:
        if not isinstance(node, str) or not node or "\x00" in node:
            raise _Invalid(path, "expected the path of a robot file, relative to the sweep file", node)
        return os.path.relpath(os.path.join(folder, node), base_folder)
    if isinstance(node, list):
        if not node:
            raise _Invalid(path, "expected a number or a non-empty list of numbers", [])
        return tuple(_value(v, f"{path}[{i}]", key, folder, base_folder) if isinstance(v, list)
                     else _number(v, f"{path}[{i}]") for i, v in enumerate(node))
    return _number(node, path)


def _mapping(node: Any, path: str, allowed: tuple[str, ...]) -> dict:
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a mapping with keys {', '.join(allowed)}", _shown(node))
    for k in node:
        if k not in allowed:
            close = difflib.get_close_matches(str(k), allowed, n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"allowed keys: {', '.join(allowed)}"
            raise _Invalid(f"{path}.{k}" if path else str(k), f"unknown key '{k}'", hint=hint)
    return node


def _key(key: Any, path: str, base: Any) -> str:
    """A swept key path, checked against the base spec's data."""
    where = f"{path}.{key}" if isinstance(key, str) else path
    try:
        steps = parse_key(key)
    except ValueError:
        raise _Invalid(where, "expected a key path of the spec such as robot.links[1].mass.rel or "
                              "controller.limits.kp_max", key) from None
    try:
        set_value(copy.deepcopy(base), steps, Decimal(0))
    except _Missing as exc:
        raise _Invalid(where, f"no such key in the base spec: {exc.why}") from None
    if steps in (("name",),):
        raise _Invalid(where, "the name is the sweep's: every point keeps the base spec's")
    return key


def _options(node: Any, path: str) -> Options:
    m = _mapping(node, path, _OPTIONS)
    out: dict[str, Any] = {}
    for k in ("fast", "simulate"):
        v = m.get(k)
        if v is not None:
            if not isinstance(v, bool):
                raise _Invalid(f"{path}.{k}", "expected true or false", _shown(v))
            out[k] = v
    tol = m.get("tol")
    if tol is not None:
        if not _is_number(tol) or not (isinstance(tol, int) or tol.is_finite()) or not 0 < tol < 1:
            raise _Invalid(f"{path}.tol", "expected a relative gap with 0 < tol < 1 (0.01 is 1 %)",
                           _shown(tol))
        out["tol"] = Decimal(tol)
    budget = m.get("budget")
    if budget is not None:
        if isinstance(budget, bool) or not isinstance(budget, int) or not 1 <= budget <= _MAX_BUDGET:
            raise _Invalid(f"{path}.budget", f"expected a number of boxes per constant, an integer from 1 to "
                                             f"{_MAX_BUDGET}", _shown(budget))
        out["budget"] = budget
    return Options(**out)


def _check_known(keys: list[str], first: dict[str, Value], base_text: str, base_file: str,
                 where: dict[str, str]) -> None:
    """A key the base spec does not write (a default left out) must be one the spec knows: each is tried
    alone with its first value, and an 'unknown key' from the spec's loader is the sweep's error."""
    base = read_yaml(base_text, base_file)
    for key in keys:
        steps = parse_key(key)
        parent, last = _walk(base, steps)
        if isinstance(parent, dict) and last in parent:
            continue
        data = copy.deepcopy(base)
        set_value(data, steps, first[key])
        try:
            parse_spec(spec_text(data), base_file, os.path.dirname(base_file))
        except SpecError as exc:
            if exc.message.startswith("unknown key") and key.startswith(exc.path):
                raise _Invalid(where[key], f"the spec has no key {exc.path}: {exc.message}", hint=exc.hint) \
                    from None


def _sweep(data: Any, file: str) -> Sweep:
    if not isinstance(data, dict):
        raise _Invalid("", f"expected a mapping with keys {', '.join(_TOP)}", _shown(data))
    m = _mapping(data, "", _TOP)
    folder = os.path.dirname(file)
    name = m.get("name", Path(file).stem)
    if not isinstance(name, str) or not NAME.fullmatch(name) or len(name) > NAME_MAX:
        raise _Invalid("name", f"expected a name of 1 to {NAME_MAX} letters, digits, '-' and '_' (it names "
                               "the output folder)", _shown(name))
    description = m.get("description") or ""
    if not isinstance(description, str) or len(description) > 4096:
        raise _Invalid("description", "expected a text of at most 4096 characters", _shown(description))
    base_rel = m.get("base")
    if base_rel is None:
        raise _Invalid("base", "missing required key 'base': the spec the sweep starts from, relative to the "
                               "sweep file")
    if not isinstance(base_rel, str) or not base_rel or "\x00" in base_rel:
        raise _Invalid("base", "expected the path of a spec file, relative to the sweep file",
                       _shown(base_rel))
    base = os.path.normpath(os.path.join(folder, base_rel))
    try:
        load_spec(base)
    except SpecError as exc:
        raise _Invalid("base", f"the base spec is not valid: {exc}") from None
    base_text = read_regular(base, MAX_BYTES).decode("utf-8")
    base_data = read_yaml(base_text, base)
    base_folder = os.path.dirname(base)
    if ("grid" in m) == ("points" in m):
        raise _Invalid("", "expected either 'grid' (a cartesian product of values per key) or 'points' (a "
                           "list of points, each a mapping of keys to values), one of them")
    keys: list[str] = []
    where: dict[str, str] = {}
    first: dict[str, Value] = {}
    grid = points = None
    if "grid" in m:
        g = m["grid"]
        if not isinstance(g, dict) or not g:
            raise _Invalid("grid", "expected a mapping of key paths to lists of values", _shown(g))
        pairs = []
        for key, values in g.items():
            k = _key(key, "grid", base_data)
            path = f"grid.{k}"
            if not isinstance(values, list) or not values:
                raise _Invalid(path, "expected a non-empty list of values", _shown(values))
            vs = tuple(_value(v, f"{path}[{i}]", k, folder, base_folder) for i, v in enumerate(values))
            if len({(type(v), v) for v in vs}) < len(vs):
                raise _Invalid(path, "a value is listed twice: each point is computed once", _shown(values))
            pairs.append((k, vs))
            keys.append(k)
            where[k], first[k] = path, vs[0]
        grid = tuple(pairs)
    else:
        p = m["points"]
        if not isinstance(p, list) or not p:
            raise _Invalid("points", "expected a non-empty list of points, each a mapping of key paths to "
                                     "values", _shown(p))
        rows = []
        for i, point in enumerate(p):
            path = f"points[{i}]"
            if not isinstance(point, dict) or not point:
                raise _Invalid(path, "expected a mapping of key paths to values", _shown(point))
            row = []
            for key, value in point.items():
                k = _key(key, path, base_data)
                v = _value(value, f"{path}.{k}", k, folder, base_folder)
                row.append((k, v))
                if k not in where:
                    keys.append(k)
                    where[k], first[k] = f"{path}.{k}", v
            rows.append(tuple(row))
        points = tuple(rows)
    options = _options(m.get("options") or {}, "options")
    sweep = Sweep(file, name, description, base, base_text, tuple(keys), grid, points, options)
    if sweep.count > MAX_POINTS:
        raise _Invalid("grid", f"expected at most {MAX_POINTS} points, got {sweep.count}")
    _check_known(keys, first, base_text, base, where)
    return sweep


def load_sweep(path: str | os.PathLike[str]) -> Sweep:
    """Read and validate a SWEEP.yaml (docs/sweep.md).

    Raises
    ------
    SpecError : naming the sweep file and the key path (``grid.robot.links[1].mass.rel``) for every invalid
        input, the base spec's own error (under ``base``) included
    """
    file = os.fsdecode(path)
    try:
        raw = read_regular(path, MAX_BYTES)
    except IsFolder:
        raise SpecError(file, "", "cannot read the sweep: it is a folder, not a file") from None
    except NotRegular:
        raise SpecError(file, "", "cannot read the sweep: it is not a regular file") from None
    except TooLarge:
        raise SpecError(file, "", f"the file is larger than {MAX_BYTES} bytes (1 MiB)") from None
    except OSError as exc:
        raise SpecError(file, "", f"cannot read the sweep: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(file, "", f"the file is not UTF-8 text (byte {exc.start})") from None
    data = read_yaml(text, file)
    if data is None:
        raise SpecError(file, "", f"the sweep is empty: expected a mapping with keys {', '.join(_TOP)}")
    try:
        return _sweep(data, file)
    except _Invalid as exc:
        raise SpecError(file, exc.path, exc.message, exc.value, exc.hint) from None
