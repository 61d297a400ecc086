"""YAML -> Spec: read a spec file safely, validate it, and build the frozen dataclasses of `types.py`.

Two stages. `_read_yaml` turns text into plain Python data (dict, list, str, int, bool, None and
`decimal.Decimal` for every number with a fraction or an exponent, so ``0.1`` stays exactly 1/10), refusing
anything that is not one small, single, UTF-8 YAML document. The `_spec` family then walks that data with
a key path in hand and builds a `Spec`; every problem is a `SpecError` naming the file, the key path
(``robot.links[1].mass``), the value and what was expected (SPEC.md sections 1 and 2).

Conventions: an optional key whose value is ``null`` counts as absent. Numbers are decimal only (``1e-3``
is a number as in YAML 1.2; YAML 1.1's ``0x10``, ``0o7`` and ``1:30`` are text, so they are refused where a
number goes); a quoted number is text. Errors come in the order of the spec: a section's unknown keys, then
its entries in turn, a missing required key being reported when its turn comes.
"""

from __future__ import annotations

import contextvars
import dataclasses
import difflib
import hashlib
import itertools
import math
import os
import re
from collections.abc import Callable, Hashable, Sequence
from decimal import Decimal, InvalidOperation
from fractions import Fraction
from functools import partial
from typing import Any, ClassVar, Literal, TypeVar

import yaml

from certify.errors import SpecError
from certify.files import IsFolder, NotRegular, TooLarge, read_regular
from certify.spec import ranges as R
from certify.spec.ranges import Range
from certify.spec.types import (
    Body,
    BodyInertia,
    ControllerSpec,
    DHJoint,
    DHRobot,
    Friction,
    Limits,
    Link,
    Payload,
    PlanarRobot,
    PointToPoint,
    Requirements,
    SimulationSpec,
    Sinusoid,
    SpatialPayload,
    Spec,
    Trajectory,
    TrajectoryBounds,
    Uncertain,
    UrdfLink,
    UrdfRobot,
    Written,
)

__all__ = ["MAX_BYTES", "MAX_DEPTH", "MAX_LINKS", "MAX_NODES", "NAME", "load_spec", "parse_spec", "read_yaml"]

MAX_BYTES = 1 << 20  # a spec file may have at most 1 MiB
MAX_NODES = 100_000  # YAML nodes after expanding every alias (refuses "billion laughs")
MAX_DEPTH = 32  # nesting of sequences and mappings; a valid spec needs 5
MAX_LINKS = 7
_MAX_NUMBER_CHARS = 100  # no physical constant needs more digits; longer ones make Fractions slow
_BIG = Decimal("1e300")  # numbers are 0 or between 1e-300 and 1e300 in magnitude, so floats never overflow
_SMALL = Decimal("1e-300")

T = TypeVar("T")
Interval = tuple[Fraction, Fraction]


# ---------------------------------------------------------------------------------------------------------
# Stage 1: text -> plain data


class _Refused(yaml.MarkedYAMLError):
    """Valid YAML that the loader refuses on purpose (duplicate key, alias bomb, ...)."""

    def __init__(self, problem: str, mark: yaml.Mark | None) -> None:
        super().__init__(None, None, problem, mark)


_TAG = "tag:yaml.org,2002:"
# Numbers are decimal only: YAML 1.1's octal, hex and sexagesimal forms read as strings (and so are refused
# where a number is expected); exponents need no dot or sign (`1e-3`), as in YAML 1.2.
_INT_RE = re.compile(r"^[-+]?[0-9][0-9_]*$")
_FLOAT_RE = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*\.[0-9_]*|\.[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)?
          |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
          |[-+]?\.(?:inf|Inf|INF)
          |\.(?:nan|NaN|NAN))$""",
    re.VERBOSE,
)
_DECIMAL_TEXT = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")


def _scalar_text(loader: _Loader, node: yaml.Node) -> str:
    text = loader.construct_scalar(node).replace("_", "")
    if len(text) > _MAX_NUMBER_CHARS:
        raise _Refused(f"a number may have at most {_MAX_NUMBER_CHARS} characters", node.start_mark)
    return text


def _construct_int(loader: _Loader, node: yaml.Node) -> int:
    text = _scalar_text(loader, node)
    if not re.fullmatch(r"[-+]?[0-9]+", text):
        raise _Refused(f"expected a decimal integer, found {text!r}", node.start_mark)
    return int(text)


def _construct_float(loader: _Loader, node: yaml.Node) -> Decimal:
    """The exact decimal the user wrote; infinities and NaN too (refused later where numbers go)."""
    text = _scalar_text(loader, node)
    special = text.lower().lstrip("+")
    if special in (".inf", "-.inf", ".nan"):
        return Decimal(special.replace(".", ""))
    if not _DECIMAL_TEXT.fullmatch(text):
        raise _Refused(f"expected a decimal number, found {text!r}", node.start_mark)
    try:
        return Decimal(text)
    except InvalidOperation:
        # an exponent past what a Decimal can hold: refused where it stands (its key path)
        return _HugeNumber(text)


class _HugeNumber:
    """A decimal whose exponent no Decimal can hold (``1e99999999999999999999``): `_exact` refuses it with
    its key path, like any number beyond 1e300; anywhere else it is a value of the wrong type."""

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


def _resolvers() -> dict[str, list[tuple[str, re.Pattern[str]]]]:
    """SafeLoader's implicit resolvers, in the same order, with decimal-only numbers and no timestamps."""
    ours = {_TAG + "int": _INT_RE, _TAG + "float": _FLOAT_RE}
    return {
        first: [(tag, ours.get(tag, rx)) for tag, rx in entries if tag != _TAG + "timestamp"]
        for first, entries in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }


class _Loader(yaml.SafeLoader):
    """SafeLoader with exact decimals, no timestamps/binary/sets, and refusals for duplicate keys, recursive
    aliases, deep nesting and more than `MAX_NODES` nodes once aliases are expanded."""

    yaml_implicit_resolvers: ClassVar[dict[str, list[tuple[str, re.Pattern[str]]]]] = _resolvers()
    yaml_constructors: ClassVar[dict[str | None, Callable[..., Any]]] = {
        _TAG + "null": yaml.SafeLoader.construct_yaml_null,
        _TAG + "bool": yaml.SafeLoader.construct_yaml_bool,
        _TAG + "int": _construct_int,
        _TAG + "float": _construct_float,
        _TAG + "str": yaml.SafeLoader.construct_yaml_str,
        _TAG + "seq": yaml.SafeLoader.construct_yaml_seq,
        _TAG + "map": yaml.SafeLoader.construct_yaml_map,
        None: yaml.SafeLoader.construct_undefined,
    }

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self._expanded = 0  # nodes composed so far, counting an alias as the size of what it points to
        self._sizes: dict[yaml.Node, int] = {}  # expanded size of each finished anchored node
        self._depth = 0

    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            node = super().compose_node(parent, index)
            if node not in self._sizes:
                raise _Refused(
                    f"alias *{event.anchor} is inside the node it names (recursive)", event.start_mark
                )
            self._count(self._sizes[node], event.start_mark)
            return node
        if self._depth >= MAX_DEPTH:
            raise _Refused(f"nested more than {MAX_DEPTH} levels deep", event.start_mark)
        before = self._expanded
        self._count(1, event.start_mark)
        self._depth += 1
        node = super().compose_node(parent, index)
        self._depth -= 1
        if getattr(event, "anchor", None) is not None:
            self._sizes[node] = self._expanded - before
        return node

    def _count(self, nodes: int, mark: yaml.Mark) -> None:
        self._expanded += nodes
        if self._expanded > MAX_NODES:
            raise _Refused(
                f"more than {MAX_NODES} YAML nodes once aliases are expanded (an alias bomb?)", mark
            )

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict[Any, Any]:
        if isinstance(node, yaml.MappingNode):
            seen: set[Any] = set()
            for key_node, _ in node.value:
                if key_node.tag == _TAG + "merge":  # `<<: *base` may be overridden by explicit keys
                    continue
                key = self.construct_object(key_node, deep=deep)
                if isinstance(key, Hashable):  # unhashable keys are refused by SafeConstructor
                    if key in seen:
                        raise _Refused(f"duplicate key '{_brief(key)}'", key_node.start_mark)
                    seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _where(mark: yaml.Mark | None) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "an unknown place"


def _read_yaml(text: str, file: str) -> Any:
    """One YAML document as plain data; refuses with a `SpecError` at path ""."""
    if len(text) > MAX_BYTES or len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        raise SpecError(file, "", f"the spec is larger than {MAX_BYTES} bytes (1 MiB)")
    if "\x00" in text:
        raise SpecError(file, "", "the file contains NUL bytes: a spec is a UTF-8 text file")
    try:
        loader = _Loader(text)
        try:
            loader.get_event()  # STREAM-START
            if loader.check_event(yaml.StreamEndEvent):
                return None
            root = loader.compose_document()
            if not loader.check_event(yaml.StreamEndEvent):
                raise _Refused(
                    "expected a single YAML document, found another", loader.peek_event().start_mark
                )
            return loader.construct_document(root)
        finally:
            loader.dispose()
    except _Refused as exc:
        raise SpecError(file, "", f"{exc.problem} (at {_where(exc.problem_mark)})") from None
    except yaml.MarkedYAMLError as exc:
        message = f"invalid YAML at {_where(exc.problem_mark or exc.context_mark)}: {exc.problem}"
        if exc.context:
            message += f" ({exc.context} at {_where(exc.context_mark)})"
        raise SpecError(file, "", message) from None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        char = f"U+{exc.character:04X}" if isinstance(exc.character, int) else repr(exc.character)
        message = f"invalid character {char} at line {line}, column {column}: {exc.reason}"
        raise SpecError(file, "", message) from None
    except yaml.YAMLError as exc:
        raise SpecError(file, "", f"invalid YAML: {exc}") from None


# ---------------------------------------------------------------------------------------------------------
# Stage 2: plain data -> Spec


class _Invalid(Exception):
    """A validation failure at a key path; `parse_spec` adds the file name and raises a `SpecError`."""

    def __init__(self, path: str, message: str, value: object = ..., hint: str | None = None) -> None:
        super().__init__(path, message)
        self.path, self.message, self.value, self.hint = path, message, value, hint


def _shown(value: Any) -> Any:
    """The value as the user would write it: decimals become floats (for messages)."""
    if isinstance(value, Decimal):
        return float(value) if value.is_finite() and -_BIG <= value <= _BIG else str(value)
    if isinstance(value, list):
        return [_shown(item) for item in value]
    if isinstance(value, dict):
        return {_shown(key): _shown(item) for key, item in value.items()}
    return value


def _brief(key: object) -> str:
    """A mapping key for a path or message, cut short when long."""
    text = str(_shown(key))
    return text if len(text) <= 60 else text[:57] + "..."


def _key(path: str, key: object) -> str:
    return f"{path}.{key}" if path else str(key)


def _entries(n: int) -> str:
    return "1 entry" if n == 1 else f"{n} entries"


def _mapping(node: Any, path: str, allowed: Sequence[str], required: Sequence[str] = ()) -> dict[Any, Any]:
    """`node` as a mapping whose keys are all in `allowed` and include every `required` one."""
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a mapping with keys {', '.join(allowed)}", node)
    for key in node:
        if key not in allowed:
            close = difflib.get_close_matches(_brief(key), allowed, n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"allowed keys: {', '.join(allowed)}"
            raise _Invalid(_key(path, _brief(key)), f"unknown key '{_brief(key)}'", hint=hint)
    for key in required:
        if key not in node:
            raise _Invalid(_key(path, key), f"missing required key '{key}'")
    return node


def _required(m: dict[Any, Any], key: str, path: str) -> Any:
    """``m[key]``; a section's missing keys are reported in turn, after the problems of earlier keys."""
    if key not in m:
        raise _Invalid(_key(path, key), f"missing required key '{key}'")
    return m[key]


def _optional(m: dict[Any, Any], key: str, path: str, parse: Callable[[Any, str], T], default: T) -> T:
    """``parse(m[key])``, or `default` when the key is absent or null."""
    value = m.get(key)
    return default if value is None else parse(value, _key(path, key))


def _section(m: dict[Any, Any], key: str) -> Any:
    """An optional sub-mapping: absent or null reads as empty (anything else is checked by `_mapping`)."""
    value = m.get(key)
    return {} if value is None else value


# Sign-only ranges for numbers whose magnitude the general gate already limits (spreads, internal pairs).
_ANY = Range(-Fraction(_BIG), Fraction(_BIG))
_NONNEG = Range(Fraction(0), Fraction(_BIG))
_POSITIVE = Range(Fraction(0), Fraction(_BIG), open_lo=True)


def _expected(rng: Range) -> str:
    """"expected a positive number in [1e-06, 100] m" (the range only where it is physical)."""
    if rng.hi == _BIG and rng.lo in (0, -_BIG):
        return f"expected {rng.kind}"
    return f"expected {rng.kind} in {rng}"


def _exact(node: Any, path: str, rng: Range = _ANY) -> Fraction:
    """A number (not a bool) as the exact rational the user wrote, inside `rng` (`certify.spec.ranges`)."""
    expected = _expected(rng)
    if isinstance(node, _HugeNumber):
        raise _Invalid(path, f"{expected} of magnitude between 1e-300 and 1e300 (or 0)", node)
    if isinstance(node, bool) or not isinstance(node, int | Decimal):
        raise _Invalid(path, expected, node)
    if isinstance(node, Decimal) and not node.is_finite():
        raise _Invalid(path, f"{expected}, not infinity or NaN", node)
    if not -_BIG <= node <= _BIG or (node != 0 and -_SMALL < node < _SMALL):
        raise _Invalid(path, f"{expected} of magnitude between 1e-300 and 1e300 (or 0)", node)
    q = Fraction(node)
    if q not in rng:
        raise _Invalid(path, expected, node)
    return q


def _number(node: Any, path: str, rng: Range = _ANY) -> Written:
    """A number as the double the stages use, carrying the exact decimal written (`Written`)."""
    return Written(_exact(node, path, rng))


def _integer(node: Any, path: str, minimum: int, maximum: int) -> int:
    if isinstance(node, bool) or not isinstance(node, int) or not minimum <= node <= maximum:
        raise _Invalid(path, f"expected an integer >= {minimum} and <= {maximum}", node)
    return node


def _pair(node: Any, path: str, strict: bool, rng: Range = _ANY) -> Interval:
    """``[lo, hi]`` with lo < hi (`strict`) or lo <= hi, exact, both ends inside `rng`."""
    expected = f"expected [lo, hi] with lo {'<' if strict else '<='} hi"
    if not isinstance(node, list) or len(node) != 2:
        raise _Invalid(path, expected, node)
    lo, hi = _exact(node[0], f"{path}[0]", rng), _exact(node[1], f"{path}[1]", rng)
    if lo > hi or strict and lo == hi:
        raise _Invalid(path, expected, node)
    return lo, hi


_FORMS = (
    "write 1.5, [1.2, 1.8], {nominal: 1.5, range: [1.2, 1.8]}, {nominal: 1.5, rel: 0.2}"
    " or {nominal: 1.5, abs: 0.3}"
)


def _uncertain(node: Any, path: str, rng: Range = _ANY) -> Uncertain:
    """A possibly uncertain number in any form of SPEC.md section 1; its whole range must lie in `rng`."""
    spread, rel = None, None
    if isinstance(node, list):
        lo, hi = _pair(node, path, strict=False)
        nominal = (lo + hi) / 2
    elif isinstance(node, dict):
        m = _mapping(node, path, ("nominal", "range", "rel", "abs"), required=("nominal",))
        nominal = _exact(m["nominal"], _key(path, "nominal"))
        spreads = [key for key in ("range", "rel", "abs") if m.get(key) is not None]  # null: absent
        if len(spreads) > 1:
            raise _Invalid(path, "expected 'nominal' with only one of 'range', 'rel' or 'abs'", node)
        spread = spreads[0] if spreads else None
        lo = hi = nominal
        if spread == "range":
            lo, hi = _pair(m["range"], _key(path, "range"), strict=False)
            if not lo <= nominal <= hi:
                raise _Invalid(
                    _key(path, "nominal"), "expected a nominal value inside 'range'", _shown(m["nominal"])
                )
        elif spread == "rel":
            rel = _exact(m["rel"], _key(path, "rel"), _NONNEG)
            lo, hi = sorted((nominal * (1 - rel), nominal * (1 + rel)))
        elif spread == "abs":
            half = _exact(m["abs"], _key(path, "abs"), _NONNEG)
            lo, hi = nominal - half, nominal + half
    elif isinstance(node, bool) or not isinstance(node, int | Decimal | _HugeNumber):
        raise _Invalid(path, _expected(rng), node, hint=_FORMS)
    else:
        nominal = lo = hi = _exact(node, path, rng)
    if lo not in rng or hi not in rng:
        if lo == hi:
            raise _Invalid(path, _expected(rng), node)
        hint = None
        if spread == "rel" and rel > 1:
            hint = (f"rel is a fraction of the nominal value: rel: 0.1 is ±10 %, rel: {float(rel):g} is "
                    f"±{float(rel) * 100:g} %")
        raise _Invalid(path, f"{_expected(rng)} for every value it allows, but it allows "
                             f"[{float(lo):g}, {float(hi):g}]", node, hint=hint)
    return Uncertain(float(nominal), float(lo), float(hi), lo, hi, nominal)


def _vector(node: Any, path: str, n: int, item: Callable[[Any, str], T]) -> tuple[T, ...]:
    """A list of exactly `n` entries, one per joint, each parsed by `item`."""
    if not isinstance(node, list):
        raise _Invalid(path, f"expected a list of {_entries(n)}, one per joint", node)
    if len(node) != n:
        raise _Invalid(path, f"expected {_entries(n)}, one per joint", node)
    return tuple(item(entry, f"{path}[{i}]") for i, entry in enumerate(node))


def _choice(node: Any, path: str, choices: Sequence[str]) -> str:
    if not isinstance(node, str) or node not in choices:
        close = difflib.get_close_matches(node, choices, n=1) if isinstance(node, str) else []
        hint = f"did you mean '{close[0]}'?" if close else None
        raise _Invalid(path, f"expected one of: {', '.join(choices)}", node, hint)
    return node


def _kind(node: Any, path: str, kinds: Sequence[str]) -> str:
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a mapping with a 'kind' ({', '.join(kinds)})", node)
    if "kind" not in node:
        raise _Invalid(_key(path, "kind"), f"missing required key 'kind' (one of: {', '.join(kinds)})")
    return _choice(node["kind"], _key(path, "kind"), kinds)


def _matrix(node: Any, path: str, n: int) -> tuple[tuple[float, ...], ...]:
    """An (n, n) symmetric positive definite matrix of floats."""
    shape = f"expected a {n}x{n} matrix: a list of {n} rows of {n} numbers"
    if not isinstance(node, list) or len(node) != n:
        raise _Invalid(path, shape, node)
    for i, row in enumerate(node):
        if not isinstance(row, list) or len(row) != n:
            raise _Invalid(f"{path}[{i}]", shape, row)
    import numpy as np  # here, not at the top: refusing a spec without gains never waits for NumPy's import

    a = np.array(
        [[_number(x, f"{path}[{i}][{j}]", R.GAIN) for j, x in enumerate(row)] for i, row in enumerate(node)]
    )
    scale = float(np.max(np.abs(a)))
    for i, j in zip(*np.triu_indices(n, 1), strict=True):
        if abs(a[i, j] - a[j, i]) > 1e-12 * scale:
            raise _Invalid(
                path, f"expected a symmetric matrix: [{i}][{j}] is {a[i, j]:g} but [{j}][{i}] is {a[j, i]:g}"
            )
    try:
        with np.errstate(all="ignore"):
            smallest = float(np.linalg.eigvalsh(a).min())
    except np.linalg.LinAlgError:
        smallest = math.nan
    if not smallest > 0:
        raise _Invalid(
            path, f"expected a positive definite matrix (smallest eigenvalue {smallest:g})", _shown(node)
        )
    # a float eigenvalue of the written decimals
    if not smallest >= float(R.GAIN_MIN_EIGENVALUE) * (1 - 1e-9):
        raise _Invalid(
            path,
            "expected a positive definite matrix with smallest eigenvalue >= "
            f"{float(R.GAIN_MIN_EIGENVALUE):g} (it is {smallest:g}: a gain that small does nothing)",
            _shown(node),
        )
    return tuple(tuple(float(x) for x in row) for row in a)


def _floats(values: Sequence[Fraction]) -> tuple[Written, ...]:
    return tuple(Written(v) for v in values)


def _float_pair(pair: Interval) -> tuple[Written, Written]:
    return Written(pair[0]), Written(pair[1])


# Parsers of one field, all ``(node, path) -> value``.
def _in(rng: Range) -> Callable[[Any, str], float]:
    return partial(_number, rng=rng)


def _exact_in(rng: Range) -> Callable[[Any, str], Fraction]:
    return partial(_exact, rng=rng)


def _uncertain_in(rng: Range) -> Callable[[Any, str], Uncertain]:
    return partial(_uncertain, rng=rng)


_limit_pair = partial(_pair, strict=True, rng=R.ANGLE)
_box_pair = partial(_pair, strict=False, rng=R.ANGLE)


def _per_joint(n: int, item: Callable[[Any, str], T]) -> Callable[[Any, str], tuple[T, ...]]:
    return partial(_vector, n=n, item=item)


# -- sections ---------------------------------------------------------------------------------------------


def _link(node: Any, path: str) -> Link:
    keys = ("length", "mass", "com", "inertia")
    m = _mapping(node, path, keys, required=keys)
    com, com_path = m["com"], _key(path, "com")
    if isinstance(com, dict) and ("x" in com or "y" in com):  # {x, y}; otherwise one (uncertain) number
        c = _mapping(com, com_path, ("x", "y"), required=("x",))
        com_x = _uncertain(c["x"], _key(com_path, "x"), R.COM)
        com_y = _optional(c, "y", com_path, _uncertain_in(R.COM), Uncertain.exact(0))
    else:
        com_x, com_y = _uncertain(com, com_path, R.COM), Uncertain.exact(0)
    return Link(
        length=_uncertain(m["length"], _key(path, "length"), R.LENGTH),
        mass=_uncertain(m["mass"], _key(path, "mass"), R.MASS),
        com_x=com_x,
        com_y=com_y,
        inertia=_uncertain(m["inertia"], _key(path, "inertia"), R.INERTIA),
    )


def _payload(node: Any, path: str) -> Payload:
    m = _mapping(node, path, ("mass",), required=("mass",))
    return Payload(_uncertain(m["mass"], _key(path, "mass"), R.MASS))


def _friction(node: Any, path: str, n: int) -> Friction:
    m = _mapping(node, path, ("viscous", "coulomb", "disturbance"))
    return Friction(
        viscous=_optional(
            m, "viscous", path, _per_joint(n, _uncertain_in(R.VISCOUS)), (Uncertain.exact(0),) * n
        ),
        coulomb=_optional(m, "coulomb", path, _per_joint(n, _in(R.COULOMB)), (0.0,) * n),
        disturbance=_optional(m, "disturbance", path, _in(R.DISTURBANCE), 0.0),
    )


# -- spatial arms (SPEC.md section 2, "Spatial arms") ------------------------------------------------------

_MOMENTS = ("xx", "yy", "zz")
_PRODUCTS = ("xy", "xz", "yz")


def _xyz(node: Any, path: str) -> tuple[Uncertain, Uncertain, Uncertain]:
    """A centre of mass [x, y, z] in m, each entry possibly uncertain."""
    if not isinstance(node, list) or len(node) != 3:
        raise _Invalid(path, "expected [x, y, z]: three numbers in m (each may be uncertain)", node)
    x, y, z = (_uncertain(item, f"{path}[{i}]", R.COM) for i, item in enumerate(node))
    return x, y, z


def _psd3(A: list[list[Fraction]]) -> bool:
    """A symmetric 3x3 matrix of rationals is positive semidefinite: every principal minor is >= 0."""
    minors = [A[i][i] for i in range(3)]
    minors += [A[i][i] * A[j][j] - A[i][j] * A[j][i] for i, j in ((0, 1), (0, 2), (1, 2))]
    det = (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1])
           - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0])
           + A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]))
    return all(x >= 0 for x in minors) and det >= 0


def _check_consistent(inertia: BodyInertia, path: str) -> None:
    """Refuse an inertia that no rigid body has, anywhere in its box. Principal moments obeying the triangle
    inequality is ``(tr I / 2) 1 - I`` positive semidefinite (which makes I so too); that set is convex, so
    the box is inside it when its vertices are. Exact, on the decimals written."""
    names = _MOMENTS + _PRODUCTS
    ends = [(getattr(inertia, k).lo_exact, getattr(inertia, k).hi_exact) for k in names]
    for corner in itertools.product(*[(lo, hi) if lo != hi else (lo,) for lo, hi in ends]):
        xx, yy, zz, xy, xz, yz = corner
        h = (xx + yy + zz) / 2
        if not _psd3([[h - xx, -xy, -xz], [-xy, h - yy, -yz], [-xz, -yz, h - zz]]):
            uncertain = any(lo != hi for lo, hi in ends)
            at = " at " + ", ".join(f"{k} = {float(v):g}" for k, v in zip(names, corner, strict=True))
            raise _Invalid(
                path,
                f"physically inconsistent inertia{at if uncertain else ''}: no rigid body has it (each "
                "principal moment must be at most the sum of the other two, which also makes it positive "
                "semidefinite)",
                hint="a body whose inertia matters about one axis only may give each other axis half of it",
            )


def _body_inertia(node: Any, path: str) -> BodyInertia:
    """xx, yy, zz (required) and xy, xz, yz (default 0) about the centre of mass, kg m^2; consistent."""
    m = _mapping(node, path, _MOMENTS + _PRODUCTS, required=_MOMENTS)
    inertia = BodyInertia(
        **{k: _uncertain(m[k], _key(path, k), R.INERTIA) for k in _MOMENTS},
        **{k: _optional(m, k, path, _uncertain_in(R.PRODUCT_OF_INERTIA), Uncertain.exact(0))
           for k in _PRODUCTS},
    )
    _check_consistent(inertia, path)
    return inertia


_NO_INERTIA = BodyInertia(*(Uncertain.exact(0),) * 6)
_ORIGIN = (Uncertain.exact(0),) * 3


def _body(node: Any, path: str) -> Body:
    keys = ("mass", "com", "inertia")
    m = _mapping(node, path, keys, required=keys)
    return Body(
        mass=_uncertain(m["mass"], _key(path, "mass"), R.MASS),
        com=_xyz(m["com"], _key(path, "com")),
        inertia=_body_inertia(m["inertia"], _key(path, "inertia")),
    )


def _spatial_payload(node: Any, path: str) -> SpatialPayload:
    """mass (required), com (default the flange's origin), inertia or inertia_per_kg (default none)."""
    m = _mapping(node, path, ("mass", "com", "inertia", "inertia_per_kg"), required=("mass",))
    given = [k for k in ("inertia", "inertia_per_kg") if m.get(k) is not None]  # null reads as absent
    if len(given) == 2:
        raise _Invalid(path, "expected one of 'inertia' or 'inertia_per_kg', not both")
    per_kg = given == ["inertia_per_kg"]
    key = "inertia_per_kg" if per_kg else "inertia"
    return SpatialPayload(
        mass=_uncertain(m["mass"], _key(path, "mass"), R.MASS),
        com=_optional(m, "com", path, _xyz, _ORIGIN),
        inertia=_optional(m, key, path, _body_inertia, _NO_INERTIA),
        per_kg=per_kg,
    )


def _dh_joint(node: Any, path: str) -> tuple[DHJoint, Interval | None]:
    """One DH row and its exact limits."""
    keys = ("a", "d", "alpha", "offset", "limits", "armature")
    m = _mapping(node, path, keys, required=("a", "d", "alpha"))
    limits = _optional(m, "limits", path, _limit_pair, None)
    joint = DHJoint(
        a=_number(m["a"], _key(path, "a"), R.DH_LENGTH),
        d=_number(m["d"], _key(path, "d"), R.DH_LENGTH),
        alpha=_number(m["alpha"], _key(path, "alpha"), R.ANGLE),
        offset=_optional(m, "offset", path, _in(R.ANGLE), Written(Fraction(0))),
        limits=None if limits is None else _float_pair(limits),
        armature=_optional(m, "armature", path, _uncertain_in(R.INERTIA), Uncertain.exact(0)),
    )
    return joint, limits


def _gravity_vector(node: Any, path: str) -> tuple[Written, Written, Written]:
    if not isinstance(node, list) or len(node) != 3:
        raise _Invalid(path, "expected [gx, gy, gz] in m/s^2, in the base frame", node)
    g = [_number(x, f"{path}[{i}]", R.GRAVITY_COMPONENT) for i, x in enumerate(node)]
    if sum(x.exact ** 2 for x in g) > R.GRAVITY.hi ** 2:
        raise _Invalid(path, f"expected a gravity of magnitude at most {float(R.GRAVITY.hi):g} m/s^2", node)
    return g[0], g[1], g[2]


def _dh_robot(node: Any, path: str) -> tuple[DHRobot, tuple[Interval, ...] | None]:
    """A DH arm and its exact joint limits (a joint without limits: the whole range of angles)."""
    keys = ("kind", "convention", "gravity", "joints", "links", "payload", "friction")
    m = _mapping(node, path, keys)
    convention = _choice(_required(m, "convention", path), _key(path, "convention"), ("standard", "modified"))
    gravity = _gravity_vector(_required(m, "gravity", path), _key(path, "gravity"))
    rows, rows_path = _required(m, "joints", path), _key(path, "joints")
    if not isinstance(rows, list) or not 1 <= len(rows) <= MAX_LINKS:
        raise _Invalid(rows_path, f"expected a list of 1 to {MAX_LINKS} joints, base to tip", rows)
    parsed = [_dh_joint(row, f"{rows_path}[{i}]") for i, row in enumerate(rows)]
    n = len(parsed)
    links = _vector(_required(m, "links", path), _key(path, "links"), n, _body)
    robot = DHRobot(
        convention="standard" if convention == "standard" else "modified",
        gravity=gravity,
        joints=tuple(j for j, _ in parsed),
        links=links,
        payload=_optional(m, "payload", path, _spatial_payload, None),
        friction=_friction(_section(m, "friction"), _key(path, "friction"), n),
    )
    if all(lim is None for _, lim in parsed):
        return robot, None
    whole = (R.ANGLE.lo, R.ANGLE.hi)
    limits = tuple(whole if lim is None else lim for _, lim in parsed)
    return dataclasses.replace(robot, joint_limits=tuple(_float_pair(pair) for pair in limits)), limits


# -- URDF arms (SPEC.md section 2, "Spatial arms": kind urdf) ----------------------------------------------
#
# The file is read here, as XML (expat, the parser under xml.etree: no DTD, so no entity of any kind is
# expanded; at most `R.URDF_MAX_BYTES` and `R.URDF_MAX_ELEMENTS`), for what the spec checks and keeps
# exactly: the tree of links and joints, the actuated joints' types and limits, and each carried link's
# <inertial>. Pinocchio's parser then reads the same text, so that a file it refuses is refused here (exit 2),
# before any stage builds the chain from it (`certify.model.spatial.urdf`).

# the folder a relative robot.file is read from, for the spec `parse_spec` is reading
_DIRECTORY: contextvars.ContextVar[str] = contextvars.ContextVar("directory", default="")
_URDF_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_URDF_INERTIA = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")  # in BodyInertia's order xx, yy, zz, xy, xz, yz


@dataclasses.dataclass
class _Element:
    """One XML element: its tag, attributes, children and the line its start tag is on."""

    tag: str
    attrib: dict[str, str]
    line: int
    children: list[_Element] = dataclasses.field(default_factory=list)

    def find(self, tag: str) -> _Element | None:
        return next((c for c in self.children if c.tag == tag), None)


@dataclasses.dataclass(frozen=True)
class _UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    element: _Element


@dataclasses.dataclass(frozen=True)
class _UrdfTree:
    """The file's links (name -> element), joints (name -> joint) and each link's parent joint."""

    name: str
    links: dict[str, _Element]
    joints: dict[str, _UrdfJoint]
    parent_joint: dict[str, str]
    root: str


def _xml(data: bytes, name: str, path: str) -> _Element:
    """The root element of a UTF-8 XML document without a DTD."""
    from xml.parsers import expat

    parser = expat.ParserCreate(encoding="utf-8")
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[_Element] = []
    roots: list[_Element] = []
    count = 0

    def no_dtd(*_: Any) -> None:
        raise _Invalid(path, f"{name} has a document type declaration (<!DOCTYPE>, line "
                       f"{parser.CurrentLineNumber}): a URDF needs none, and entities are not expanded")

    def start(tag: str, attrib: dict[str, str]) -> None:
        nonlocal count
        count += 1
        if count > R.URDF_MAX_ELEMENTS:
            raise _Invalid(path, f"{name} has more than {R.URDF_MAX_ELEMENTS} XML elements")
        element = _Element(tag, attrib, parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(element)
        stack.append(element)

    parser.StartDoctypeDeclHandler = no_dtd
    parser.EntityDeclHandler = no_dtd
    parser.StartElementHandler = start
    parser.EndElementHandler = lambda tag: stack.pop()
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        raise _Invalid(path, f"{name} is not well-formed XML: {expat.ErrorString(exc.code)} (line "
                       f"{exc.lineno}, column {exc.offset + 1})") from None
    return roots[0]


def _urdf_bytes(node: Any, path: str, directory: str) -> tuple[str, bytes]:
    """The URDF file's path (relative to `directory`) and its bytes."""
    if not isinstance(node, str) or not node or "\x00" in node:
        raise _Invalid(path, "expected the URDF file's path, relative to the spec's folder", node)
    file = os.path.join(directory, node)
    try:
        return file, read_regular(file, R.URDF_MAX_BYTES)
    except IsFolder:
        raise _Invalid(path, f"cannot read the URDF {file}: it is a folder, not a file") from None
    except NotRegular:
        raise _Invalid(path, f"cannot read the URDF {file}: it is not a regular file (a pipe, socket or "
                       "device), which could block the read") from None
    except TooLarge:
        message = f"cannot read the URDF {file}: it is larger than {R.URDF_MAX_BYTES} bytes"
        raise _Invalid(path, message) from None
    except OSError as exc:
        raise _Invalid(path, f"cannot read the URDF {file}: {exc.strerror or exc}") from None


def _urdf_tree(root: _Element, name: str, path: str) -> _UrdfTree:
    """The links and joints of a URDF, checked to form one tree."""
    if root.tag != "robot":
        raise _Invalid(path, f"{name} is not a URDF: its root element is <{root.tag}>, not <robot>")
    if not root.attrib.get("name"):
        raise _Invalid(path, f"{name}, line {root.line}: the <robot> has no name")
    links: dict[str, _Element] = {}
    joints: dict[str, _UrdfJoint] = {}
    parent_joint: dict[str, str] = {}
    for e in root.children:
        if e.tag not in ("link", "joint"):
            continue
        label = e.attrib.get("name")
        where = f"{name}, line {e.line}"
        if not label:
            raise _Invalid(path, f"{where}: a <{e.tag}> without a name")
        if label in (links if e.tag == "link" else joints):
            raise _Invalid(path, f"{where}: a second <{e.tag}> named '{label}'")
        if e.tag == "link":
            links[label] = e
            continue
        kind = e.attrib.get("type")
        if kind not in _URDF_JOINT_TYPES:
            raise _Invalid(path, f"{where}: joint '{label}' has type {kind!r}, expected one of: "
                           f"{', '.join(_URDF_JOINT_TYPES)}")
        ends = [c.attrib.get("link") if c is not None else None for c in (e.find("parent"), e.find("child"))]
        if not all(ends):
            raise _Invalid(path, f"{where}: joint '{label}' needs <parent link=...> and <child link=...>")
        joints[label] = _UrdfJoint(label, kind, ends[0], ends[1], e)
    for j in joints.values():
        where = f"{name}, line {j.element.line}: joint '{j.name}'"
        for end in (j.parent, j.child):
            if end not in links:
                raise _Invalid(path, f"{where} names link '{end}', which the file does not have")
        if j.child in parent_joint:
            raise _Invalid(path, f"{where}: link '{j.child}' is already the child of joint "
                           f"'{parent_joint[j.child]}' (a URDF is a tree)")
        parent_joint[j.child] = j.name
    roots = [link for link in links if link not in parent_joint]
    if len(roots) != 1:
        found = ", ".join(f"'{r}'" for r in roots[:5]) if roots else "none (the joints form a loop)"
        raise _Invalid(path, f"{name} is not one tree of links: expected one link that no joint has as its "
                       f"child, found {found}")
    reached, todo = {roots[0]}, [roots[0]]
    children: dict[str, list[str]] = {}
    for j in joints.values():
        children.setdefault(j.parent, []).append(j.child)
    while todo:
        for c in children.get(todo.pop(), []):
            reached.add(c)
            todo.append(c)
    if len(reached) != len(links):
        lost = next(link for link in links if link not in reached)
        raise _Invalid(path, f"{name} is not one tree of links: link '{lost}' is not reached from "
                       f"'{roots[0]}' (the joints form a loop)")
    return _UrdfTree(root.attrib.get("name", ""), links, joints, parent_joint, roots[0])


def _xml_numbers(e: _Element, attr: str, count: int, where: str, rng: Range = _ANY,
                 default: str | None = None) -> list[Decimal]:
    """``count`` decimal numbers of attribute ``attr`` of ``e``, each in `rng`."""
    text = e.attrib.get(attr, default)
    at = f"{where}, <{e.tag} {attr}> (line {e.line})"
    if text is None:
        raise _Invalid("", f"{at}: missing")
    tokens = text.split()
    if len(tokens) != count or not all(_DECIMAL_TEXT.fullmatch(t) for t in tokens):
        raise _Invalid("", f"{at}: expected {count} decimal number{'s' if count > 1 else ''}")
    out = []
    for t in tokens:
        try:
            value = Decimal(t)
            _exact(value, "", rng)
        except InvalidOperation:
            raise _Invalid("", f"{at}: {t!r} is too large a number") from None
        except _Invalid as exc:
            raise _Invalid("", f"{at}: {exc.message}") from None
        out.append(value)
    return out


def _in_file(path: str, read: Callable[[], T]) -> T:
    """``read()``, its problems (raised at key path "") moved to the file's key path."""
    try:
        return read()
    except _Invalid as exc:
        if exc.path:
            raise
        raise _Invalid(path, exc.message, hint=exc.hint) from None


def _origin(e: _Element | None, where: str) -> tuple[list[Decimal], list[Decimal]]:
    """An <origin>'s xyz (m) and rpy (rad); absent: zeros."""
    o = None if e is None else e.find("origin")
    if o is None:
        return [Decimal(0)] * 3, [Decimal(0)] * 3
    return (_xml_numbers(o, "xyz", 3, where, R.DH_LENGTH, "0 0 0"),
            _xml_numbers(o, "rpy", 3, where, R.ANGLE, "0 0 0"))


def _check_urdf_joint(j: _UrdfJoint, name: str) -> None:
    """A joint's placement and, for a joint that moves, its axis: numbers Pinocchio can use."""
    where = f"{name}, joint '{j.name}'"
    _origin(j.element, where)
    limit = j.element.find("limit")
    if limit is None and j.type in ("revolute", "prismatic"):
        raise _Invalid("", f"{where} (line {j.element.line}): a {j.type} joint needs a <limit>")
    if limit is not None:
        for k in ("lower", "upper", "effort", "velocity"):
            _xml_numbers(limit, k, 1, where, default="0" if k in ("lower", "upper") else None)
    if j.type in ("revolute", "continuous", "prismatic"):
        axis = j.element.find("axis")
        if axis is not None:
            u = [Fraction(x) for x in _xml_numbers(axis, "xyz", 3, where, default="1 0 0")]
            if not Fraction(1, 10**6) <= sum(x * x for x in u) <= 10**6:
                raise _Invalid("", f"{where}, <axis xyz> (line {axis.line}): expected a direction of length "
                               "between 0.001 and 1000 (Pinocchio normalizes it)")


def _actuated(tree: _UrdfTree, names: list[str], file: str, path: str) -> tuple[dict[str, int | None],
                                                                              tuple[Interval, ...]]:
    """Each link's carrier (the index in `names` of the nearest actuated joint above it; None for the base)
    and the actuated joints' exact limits; the joints must be revolute with limits, base to tip in one
    serial chain."""
    joints_path = _key(path, "joints")
    index = {}
    for i, j in enumerate(names):
        p = f"{joints_path}[{i}]"
        if j not in tree.joints:
            close = difflib.get_close_matches(j, list(tree.joints), n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"its joints: {', '.join(tree.joints)}"
            raise _Invalid(p, f"joint '{j}' is not in {file}", hint=hint)
        if j in index:
            raise _Invalid(p, f"joint '{j}' is listed twice")
        index[j] = i
        kind = tree.joints[j].type
        if kind != "revolute":
            extra = " (unbounded: give it a <limit> and type revolute)" if kind == "continuous" else ""
            raise _Invalid(p, f"joint '{j}' is a {kind} joint{extra}: only revolute joints can be actuated")
    carrier: dict[str, int | None] = {tree.root: None}
    todo = [tree.root]
    below: dict[str, list[_UrdfJoint]] = {}
    for uj in tree.joints.values():
        below.setdefault(uj.parent, []).append(uj)
    while todo:
        link = todo.pop()
        for uj in below.get(link, []):
            carrier[uj.child] = index.get(uj.name, carrier[link])
            todo.append(uj.child)
    limits = []
    for i, j in enumerate(names):
        p, uj = f"{joints_path}[{i}]", tree.joints[j]
        above = carrier[uj.parent]
        if above != (i - 1 if i else None):
            if above is not None and above > i:
                raise _Invalid(p, f"joint '{j}' is carried by '{names[above]}', listed after it: list the "
                               "actuated joints base to tip")
            before = f"'{names[i - 1]}'" if i else "the base"
            raise _Invalid(p, f"joint '{j}' does not follow {before} in {file}: the actuated joints must "
                           "form a serial chain (every other joint is locked)")
        limit = uj.element.find("limit")
        where = f"{file}, joint '{j}'"
        if limit is None or "lower" not in limit.attrib or "upper" not in limit.attrib:
            raise _Invalid(p, f"joint '{j}' has no <limit lower=... upper=...> in {file}: its limits are the "
                           "box the bounds are taken over")
        lo, hi = (Fraction(_in_file(p, partial(_xml_numbers, limit, k, 1, where, R.ANGLE))[0])
                  for k in ("lower", "upper"))
        if not lo < hi:
            raise _Invalid(p, f"{where}, <limit> (line {limit.line}): expected lower < upper")
        limits.append((lo, hi))
    return carrier, tuple(limits)


def _rotated_com(xyz: list[Decimal], rpy: list[Decimal]) -> list[Decimal]:
    """The centre of mass along the <inertial> frame's axes, ``Rpy' xyz`` (xyz itself when rpy is 0)."""
    if not any(rpy):
        return list(xyz)
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rm = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
          [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
          [-sp, cp * sr, cp * cr]]
    v = [float(x) for x in xyz]
    return [Decimal(sum(Rm[a][b] * v[a] for a in range(3))) for b in range(3)]


def _about(node: Any, path: str, rng: Range, nominal: Decimal) -> Uncertain:
    """An uncertain number whose nominal, when not written, is the file's value (``{rel: 0.1}``,
    ``{abs: 0.01}``, ``{range: [lo, hi]}``); any other form of SPEC.md section 1 as written."""
    if isinstance(node, dict) and "nominal" not in node:
        if "range" in node:
            lo, hi = _pair(node["range"], _key(path, "range"), strict=False)
            if not lo <= Fraction(nominal) <= hi:
                raise _Invalid(_key(path, "range"), f"expected a range containing the file's value "
                               f"{float(nominal):g}", node["range"])
        node = {**node, "nominal": nominal}
    return _uncertain(node, path, rng)


def _exactly(value: Decimal, where: str, rng: Range) -> Uncertain:
    """A number of the file, exact, inside `rng`."""
    try:
        q = _exact(value, "", rng)
    except _Invalid as exc:
        raise _Invalid("", f"{where}: {exc.message}") from None
    return Uncertain(float(q), float(q), float(q), q, q, q)


def _spread(node: Any, keys: Sequence[str]) -> dict[str, Any]:
    """`node` given for every one of `keys`: a mapping of ``rel`` or ``abs`` applies to each."""
    if isinstance(node, dict) and node and set(node) <= {"rel", "abs"}:
        return dict.fromkeys(keys, node)
    return {}


def _urdf_link(tree: _UrdfTree, link: str, body: int, named: bool, spread: Any, file: str,
               path: str) -> UrdfLink:
    """A carried link's inertial from the file, with the spec's uncertainty on top when it is ``named`` in
    ``robot.uncertainty.links`` (``spread``: what is written there); consistent at every point of its box."""
    e, where = tree.links[link], f"{file}, link '{link}'"
    inertial = e.find("inertial")
    read = partial(_in_file, _key(path, "file"))
    moments = (R.INERTIA,) * 3 + (R.PRODUCT_OF_INERTIA,) * 3
    if inertial is None:
        mass, xyz, rpy, inertia = Decimal(0), [Decimal(0)] * 3, [Decimal(0)] * 3, [Decimal(0)] * 6
    else:
        m, i = inertial.find("mass"), inertial.find("inertia")
        if m is None or i is None:
            raise _Invalid(_key(path, "file"), f"{where}, <inertial> (line {inertial.line}): expected <mass> "
                           "and <inertia>")
        mass = read(partial(_xml_numbers, m, "value", 1, where, R.MASS))[0]
        xyz, rpy = read(partial(_origin, inertial, where))
        inertia = [read(partial(_xml_numbers, i, k, 1, where, rng))[0]
                   for k, rng in zip(_URDF_INERTIA, moments, strict=True)]
    com = _rotated_com(xyz, rpy)
    nominal = BodyInertia(*(_exactly(v, where, _ANY) for v in inertia))
    try:
        _check_consistent(nominal, "")
    except _Invalid as exc:
        raise _Invalid(_key(path, "file"), f"{where}: {exc.message}", hint=exc.hint) from None
    values = (_exactly(mass, where, _ANY),
              tuple(read(partial(_exactly, c, f"{where}, com[{k}]", R.COM)) for k, c in enumerate(com)))
    if not named:
        return UrdfLink(link, body, values[0], values[1], nominal, tuple(float(a) for a in rpy), False)
    lp = _key(_key(path, "uncertainty.links"), link)
    m = _mapping({} if spread is None else spread, lp, ("mass", "com", "inertia"))
    mass_u = _optional(m, "mass", lp, partial(_about, rng=R.MASS, nominal=mass), values[0])
    com_u = values[1]
    if m.get("com") is not None:
        node, cp = m["com"], _key(lp, "com")
        every = _spread(node, ("0", "1", "2"))
        if every:
            com_u = tuple(_about(node, cp, R.COM, c) for c in com)
        elif isinstance(node, list) and len(node) == 3:
            com_u = tuple(_about(x, f"{cp}[{k}]", R.COM, c)
                          for k, (x, c) in enumerate(zip(node, com, strict=True)))
        else:
            raise _Invalid(cp, "expected [x, y, z] (each an uncertain number, its nominal the file's) or "
                           "{rel: ...} or {abs: ...} for every component", node)
    inertia_u = nominal
    if m.get("inertia") is not None:
        node, ip = m["inertia"], _key(lp, "inertia")
        names = _MOMENTS + _PRODUCTS
        every = _spread(node, names)
        if not every:
            every = _mapping(node, ip, names)
            if not every:
                raise _Invalid(ip, "expected {rel: ...}, {abs: ...} or some of xx, yy, zz, xy, xz, yz")
        inertia_u = BodyInertia(*(
            getattr(nominal, k) if every.get(k) is None
            else _about(every[k], ip if every[k] is node else _key(ip, k), rng, v)
            for k, v, rng in zip(names, inertia, moments, strict=True)))
        _check_consistent(inertia_u, ip)
    return UrdfLink(link, body, mass_u, com_u, inertia_u, tuple(float(a) for a in rpy), True)


def _pinocchio_reads(text: str, file: str, path: str) -> None:
    """Pinocchio's URDF parser (urdfdom) reads the text: the model is built from it later."""
    try:
        import pinocchio as pin  # only a URDF spec waits for it

        pin.buildModelFromXML(text)
    except (RuntimeError, ValueError) as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else exc.__class__.__name__
        raise _Invalid(path, f"Pinocchio's URDF parser cannot read {file}: {message}") from None


def _urdf_robot(node: Any, path: str) -> tuple[UrdfRobot, tuple[Interval, ...]]:
    """A URDF arm and its exact joint limits (the file's, or the narrower ``joint_limits`` the spec gives);
    its file is read from `_DIRECTORY`."""
    keys = ("kind", "file", "flange", "joints", "joint_limits", "gravity", "armature", "uncertainty",
            "payload", "friction")
    m = _mapping(node, path, keys)
    file_path = _key(path, "file")
    file, data = _urdf_bytes(_required(m, "file", path), file_path, _DIRECTORY.get())
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _Invalid(file_path, f"{file} is not UTF-8 text (byte {exc.start})") from None
    tree = _in_file(file_path, partial(_urdf_tree, _xml(data, file, file_path), file, file_path))
    for uj in tree.joints.values():
        _in_file(file_path, partial(_check_urdf_joint, uj, file))
    names, joints_path = _required(m, "joints", path), _key(path, "joints")
    if not isinstance(names, list) or not 1 <= len(names) <= MAX_LINKS:
        raise _Invalid(joints_path, f"expected a list of 1 to {MAX_LINKS} joint names, base to tip", names)
    for i, j in enumerate(names):
        if not isinstance(j, str):
            raise _Invalid(f"{joints_path}[{i}]", "expected a joint name of the URDF", j)
    carrier, limits = _actuated(tree, names, file, path)
    n = len(names)
    narrowed = _optional(m, "joint_limits", path, _per_joint(n, _limit_pair), None)
    if narrowed is not None:  # a working range (a safety configuration's), inside the file's limits
        for i, ((lo, hi), (low, high)) in enumerate(zip(narrowed, limits, strict=True)):
            if lo < low or hi > high:
                raise _Invalid(f"{_key(path, 'joint_limits')}[{i}]",
                               f"[{float(lo):g}, {float(hi):g}] reaches beyond the limits of joint "
                               f"'{names[i]}' in {file}, [{float(low):g}, {float(high):g}]: joint_limits "
                               "narrows the file's range, never widens it")
        limits = narrowed
    flange = m.get("flange")
    if flange is None:
        flange = tree.joints[names[-1]].child
    elif not isinstance(flange, str) or flange not in tree.links:
        close = difflib.get_close_matches(flange, list(tree.links), n=1) if isinstance(flange, str) else []
        hint = f"did you mean '{close[0]}'?" if close else None
        raise _Invalid(_key(path, "flange"), f"expected the name of a link of {file} (the payload's frame)",
                       flange, hint)
    elif carrier[flange] != n - 1:
        raise _Invalid(_key(path, "flange"), f"link '{flange}' does not ride on the last actuated joint "
                       f"'{names[-1]}': the payload is fixed to the last body")
    gravity = _gravity_vector(_required(m, "gravity", path), _key(path, "gravity"))
    rotors = _per_joint(n, _uncertain_in(R.INERTIA))
    armature = _optional(m, "armature", path, rotors, (Uncertain.exact(0),) * n)
    u = _mapping(_section(m, "uncertainty"), _key(path, "uncertainty"), ("links",))
    written = _section(u, "links")
    links_path = _key(path, "uncertainty.links")
    if not isinstance(written, dict):
        raise _Invalid(links_path, "expected a mapping from link names to {mass, com, inertia}", written)
    for key in written:
        at = _key(links_path, _brief(key))
        if not isinstance(key, str) or key not in tree.links:
            close = difflib.get_close_matches(str(key), list(tree.links), n=1)
            raise _Invalid(at, f"link '{_brief(key)}' is not in {file}",
                           hint=f"did you mean '{close[0]}'?" if close else None)
        if carrier[key] is None:
            raise _Invalid(at, f"link '{key}' is fixed to the base (no actuated joint carries it): its "
                           "inertia does not enter the dynamics")
    links = tuple(_urdf_link(tree, link, carrier[link], link in written, written.get(link), file, path)
                  for link in tree.links
                  if carrier[link] is not None and (tree.links[link].find("inertial") is not None
                                                    or link in written))
    _pinocchio_reads(text, file, file_path)
    robot = UrdfRobot(
        file=file,
        xml=text,
        sha256=hashlib.sha256(data).hexdigest(),
        joints=tuple(names),
        flange=flange,
        gravity=gravity,
        armature=armature,
        links=links,
        payload=_optional(m, "payload", path, _spatial_payload, None),
        friction=_friction(_section(m, "friction"), _key(path, "friction"), n),
        joint_limits=tuple(_float_pair(lim) for lim in limits),
    )
    return robot, limits


def _robot(node: Any, path: str) -> tuple[PlanarRobot | DHRobot | UrdfRobot, tuple[Interval, ...] | None]:
    """The robot and its exact joint limits (to check the trajectory against)."""
    kind = _kind(node, path, ("planar", "dh", "urdf"))
    if kind == "dh":
        return _dh_robot(node, path)
    if kind == "urdf":
        return _urdf_robot(node, path)
    keys = ("kind", "gravity", "links", "payload", "joint_limits", "friction")
    m = _mapping(node, path, keys)
    gravity = _uncertain(_required(m, "gravity", path), _key(path, "gravity"), R.GRAVITY)
    links, links_path = _required(m, "links", path), _key(path, "links")
    if not isinstance(links, list) or not 1 <= len(links) <= MAX_LINKS:
        raise _Invalid(links_path, f"expected a list of 1 to {MAX_LINKS} links, base to tip", links)
    parsed = tuple(_link(link, f"{links_path}[{i}]") for i, link in enumerate(links))
    n = len(parsed)
    limits = _optional(m, "joint_limits", path, _per_joint(n, _limit_pair), None)
    robot = PlanarRobot(
        gravity=gravity,
        links=parsed,
        payload=_optional(m, "payload", path, _payload, None),
        joint_limits=None if limits is None else tuple(_float_pair(pair) for pair in limits),
        friction=_friction(_section(m, "friction"), _key(path, "friction"), n),
    )
    return robot, limits


def _trajectory(node: Any, path: str, n: int) -> tuple[Trajectory, tuple[Interval, ...]]:
    """The desired trajectory and, per joint, the exact range of angles it visits."""
    kind = _kind(node, path, ("sinusoid", "point-to-point", "bounds"))
    angles = _per_joint(n, _exact_in(R.ANGLE))
    zeros = (Fraction(0),) * n
    if kind == "sinusoid":
        keys = ("kind", "amplitude", "omega", "phase", "offset")
        m = _mapping(node, path, keys, required=("kind", "amplitude", "omega"))
        amplitude = angles(m["amplitude"], _key(path, "amplitude"))
        omega = _per_joint(n, _exact)(m["omega"], _key(path, "omega"))
        for i, (a, w) in enumerate(zip(amplitude, omega, strict=True)):
            if w not in R.OMEGA and not (a == 0 and w == 0):  # a joint at rest may say omega 0
                message = _expected(R.OMEGA) + (" where the amplitude is not 0" if w <= 0 else "")
                raise _Invalid(f"{path}.omega[{i}]", message, m["omega"][i])
        phase = _optional(m, "phase", path, _per_joint(n, _exact_in(R.PHASE)), zeros)
        offset = _optional(m, "offset", path, angles, zeros)
        sinusoid = Sinusoid(_floats(amplitude), _floats(omega), _floats(phase), _floats(offset))
        return sinusoid, tuple((o - abs(a), o + abs(a)) for o, a in zip(offset, amplitude, strict=True))
    if kind == "point-to-point":
        keys = ("kind", "start", "goal", "duration")
        m = _mapping(node, path, keys, required=keys)
        start, goal = angles(m["start"], _key(path, "start")), angles(m["goal"], _key(path, "goal"))
        move = PointToPoint(
            _floats(start), _floats(goal), _number(m["duration"], _key(path, "duration"), R.DURATION)
        )
        # The quintic is monotone, so it stays in the box spanned by start and goal.
        return move, tuple((min(s, g), max(s, g)) for s, g in zip(start, goal, strict=True))
    keys = ("kind", "velocity", "acceleration", "position")
    m = _mapping(node, path, keys, required=keys)
    box = _per_joint(n, _box_pair)(m["position"], _key(path, "position"))
    bounds = TrajectoryBounds(
        velocity=_number(m["velocity"], _key(path, "velocity"), R.VELOCITY),
        acceleration=_number(m["acceleration"], _key(path, "acceleration"), R.ACCELERATION),
        position=tuple(_float_pair(pair) for pair in box),
    )
    return bounds, box


def _limits_key(robot, i: int) -> str:
    """Where joint i's limits are written: a DH row's own ``limits``, else ``robot.joint_limits``."""
    return f"robot.joints[{i}].limits" if isinstance(robot, DHRobot) else f"robot.joint_limits[{i}]"


def _check_inside(visited: tuple[Interval, ...], limits: tuple[Interval, ...], path: str, robot) -> None:
    for i, ((lo, hi), (low, high)) in enumerate(zip(visited, limits, strict=True)):
        if lo < low or hi > high:
            raise _Invalid(
                path,
                f"joint {i + 1} leaves {_limits_key(robot, i)} = [{float(low):g}, {float(high):g}]: "
                f"the trajectory reaches [{float(lo):g}, {float(hi):g}]",
            )


def _limits(node: Any, path: str, n: int) -> Limits:
    m = _mapping(node, path, ("kp_max", "kv_max", "torque"))
    return Limits(
        kp_max=_optional(m, "kp_max", path, _in(R.GAIN_LIMIT), None),
        kv_max=_optional(m, "kv_max", path, _in(R.GAIN_LIMIT), None),
        torque=_optional(m, "torque", path, _per_joint(n, _in(R.TORQUE)), None),
    )


def _alpha_range(node: Any, path: str) -> tuple[float, float]:
    lo, hi = _pair(node, path, strict=True)
    if lo <= 0:
        raise _Invalid(path, "expected [lo, hi] with 0 < lo < hi", node)
    if lo not in R.ALPHA or hi not in R.ALPHA:
        raise _Invalid(path, f"expected [lo, hi] with both ends in {R.ALPHA}", node)
    return float(lo), float(hi)


def _gravity_at_goal(node: Any, path: str) -> Literal["model", "measured"]:
    return "model" if _choice(node, path, ("model", "measured")) == "model" else "measured"


def _controller(node: Any, path: str, n: int) -> ControllerSpec:
    keys = ("alpha", "alpha_range", "Kp", "Kv", "gravity_at_goal", "limits")
    m = _mapping(node, path, keys)
    matrix = partial(_matrix, n=n)
    kp, kv = _optional(m, "Kp", path, matrix, None), _optional(m, "Kv", path, matrix, None)
    if (kp is None) != (kv is None):
        given, missing = ("Kp", "Kv") if kv is None else ("Kv", "Kp")
        message = f"Kp and Kv are given together or not at all: {given} is given, {missing} is not"
        raise _Invalid(_key(path, missing), message)
    limits = _limits(_section(m, "limits"), _key(path, "limits"), n)
    for key in ("kp_max", "kv_max"):
        if kp is None and getattr(limits, key) is None:
            message = "required when Kp and Kv are not given: synthesis needs a gain limit"
            raise _Invalid(f"{path}.limits.{key}", message)
    return ControllerSpec(
        alpha=_optional(m, "alpha", path, _in(R.ALPHA), None),
        alpha_range=_optional(m, "alpha_range", path, _alpha_range, (0.1, 50.0)),
        Kp=kp,
        Kv=kv,
        gravity_at_goal=_optional(m, "gravity_at_goal", path, _gravity_at_goal, "model"),
        limits=limits,
    )


def _boolean(node: Any, path: str) -> bool:
    if not isinstance(node, bool):
        raise _Invalid(path, "expected true or false", node)
    return node


def _requirements(node: Any, path: str) -> Requirements:
    m = _mapping(node, path, ("tracking_error", "asymptotic"))
    return Requirements(
        tracking_error=_optional(m, "tracking_error", path, _in(R.TRACKING_ERROR), None),
        asymptotic=_optional(m, "asymptotic", path, _boolean, None),
    )


def _simulation(node: Any, path: str) -> SimulationSpec:
    m = _mapping(node, path, ("duration", "runs", "seed"))
    sim = SimulationSpec(
        duration=_optional(m, "duration", path, _in(R.SIM_DURATION), 10.0),
        runs=_optional(m, "runs", path, partial(_integer, minimum=R.SIM_RUNS[0], maximum=R.SIM_RUNS[1]), 32),
        seed=_optional(m, "seed", path, partial(_integer, minimum=0, maximum=R.SEED_MAX), 0),
    )
    if sim.runs * sim.duration > R.SIM_WORK:
        raise _Invalid(
            path,
            f"runs x duration = {sim.runs} x {sim.duration:g} s = {sim.runs * sim.duration:g} simulated "
            f"seconds exceeds the cap of {R.SIM_WORK} (about ten minutes of campaign on two cores)",
            hint="ask for fewer runs or a shorter duration",
        )
    return sim


_NAME = NAME = re.compile(r"[A-Za-z0-9_-]+")  # NAME: a sweep's name too
_TOP = ("name", "description", "robot", "trajectory", "controller", "initial_error", "requirements")
_TOP += ("simulation",)


def _spec(data: Any) -> Spec:
    if data is None:
        raise _Invalid("", f"the spec is empty: expected a mapping with keys {', '.join(_TOP)}")
    if not isinstance(data, dict):
        raise _Invalid("", f"expected a mapping at the top level, with keys {', '.join(_TOP)}", data)
    m = _mapping(data, "", _TOP)
    name = _required(m, "name", "")
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        hint = None if isinstance(name, str) else "write it in quotes"
        raise _Invalid("name", "expected a name of letters, digits, '-' and '_'", name, hint)
    if len(name) > R.NAME_MAX:
        raise _Invalid("name",
                       f"expected a name of at most {R.NAME_MAX} characters (it names the output folder)",
                       hint=f"it has {len(name)}")
    description = m.get("description")
    if description is not None and not isinstance(description, str):
        raise _Invalid("description", "expected a string", description)
    bad = next((c for c in description or "" if "\ud800" <= c <= "\udfff"), None)
    if bad is not None:  # a "\ud800" escape: not Unicode text, so it could never be written to a report
        raise _Invalid("description", f"expected Unicode text, found a lone surrogate U+{ord(bad):04X}")
    if description is not None and len(description) > R.DESCRIPTION_MAX:
        raise _Invalid("description", f"expected at most {R.DESCRIPTION_MAX} characters",
                       hint=f"it has {len(description)}; put long notes in a YAML comment")
    robot, joint_limits = _robot(_required(m, "robot", ""), "robot")
    trajectory, visited = _trajectory(_required(m, "trajectory", ""), "trajectory", robot.n)
    if joint_limits is not None:
        _check_inside(visited, joint_limits, "trajectory", robot)
    return Spec(
        name=name,
        description=description or "",
        robot=robot,
        trajectory=trajectory,
        controller=_controller(_section(m, "controller"), "controller", robot.n),
        initial_error=_optional(m, "initial_error", "", _in(R.INITIAL_ERROR), 0.0),
        requirements=_optional(m, "requirements", "", _requirements, Requirements()),
        simulation=_optional(m, "simulation", "", _simulation, SimulationSpec()),
    )


# ---------------------------------------------------------------------------------------------------------
# Public API


def parse_spec(text: str, file: str = "<string>", directory: str | os.PathLike[str] | None = None) -> Spec:
    """Validate a spec given as YAML text.

    Parameters
    ----------
    text : the YAML of one spec (SPEC.md section 2), at most 1 MiB
    file : the name used in error messages
    directory : the folder a relative ``robot.file`` (a URDF) is read from; by default the folder of
        `file` (the current one for a bare name or ``<string>``)

    Returns
    -------
    Spec : with ``source`` and ``sha256`` left empty (`load_spec` fills them)

    Raises
    ------
    SpecError : for every invalid input, naming `file`, the key path, the value and what was expected
    """
    data = _read_yaml(text, file)
    folder = os.path.dirname(file) if directory is None else os.fspath(directory)
    token = _DIRECTORY.set(folder)
    try:
        return _spec(data)
    except _Invalid as exc:
        raise SpecError(file, exc.path, exc.message, _shown(exc.value), exc.hint) from None
    finally:
        _DIRECTORY.reset(token)


def read_yaml(text: str, file: str = "<string>") -> Any:
    """One YAML document read as a spec is (stage 1 only): plain data, every number with a fraction or an
    exponent a `decimal.Decimal` of exactly what was written, the same size, alias and duplicate-key limits;
    for files that sit beside specs (a sweep, certify/sweep/spec.py). Raises `SpecError` at path ""."""
    return _read_yaml(text, file)


def load_spec(path: str | os.PathLike[str]) -> Spec:
    """Read and validate a spec file.

    Parameters
    ----------
    path : the spec's path; it is used as given in error messages and in ``Spec.source``

    Returns
    -------
    Spec : with ``source`` the path and ``sha256`` the hex SHA-256 of the file's bytes

    Raises
    ------
    SpecError : if the file is unreadable, larger than 1 MiB, not UTF-8 text, or an invalid spec
    """
    file = os.fsdecode(path)
    too_big = f"the file is larger than {MAX_BYTES} bytes (1 MiB): is it really a spec?"
    try:
        data = read_regular(path, MAX_BYTES)
    except IsFolder:
        raise SpecError(file, "", "cannot read the spec: it is a folder, not a file") from None
    except NotRegular:  # a pipe or a device could block the read forever
        raise SpecError(file, "", "cannot read the spec: it is not a regular file (a pipe, socket or "
                        "device), which could block the read") from None
    except TooLarge:
        raise SpecError(file, "", too_big) from None
    except OSError as exc:
        raise SpecError(file, "", f"cannot read the spec: {exc.strerror or exc}") from None
    if b"\x00" in data:
        raise SpecError(file, "", "the file contains NUL bytes: a spec is a UTF-8 text file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(
            file, "", f"the file is not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x})"
        ) from None
    spec = parse_spec(text, file)
    return dataclasses.replace(spec, source=file, sha256=hashlib.sha256(data).hexdigest())
