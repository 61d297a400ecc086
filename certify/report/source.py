"""certificate.json read back for the reports (`certify report DIR/certificate.json`).

`load_certificate` refuses, with a `SpecError` naming the file and the key path, anything the renderers
could not read: a file that is missing, unreadable, not a regular file, too large, not UTF-8 JSON (a
truncated file ends before its JSON does), not an object, of another schema, or without a key the reports
show, or with a value of the wrong JSON type there. `SHAPE` lists those keys: the reports' half of the
contract of SPEC.md section 4. Keys it does not list are allowed (a certificate may gain fields, never
lose them), and a key marked ``?`` may be absent.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import SpecError
from ..files import DuplicateKey, Unreadable, read_regular, unique_keys
from .wording import CONSTANT_ROWS, OPTIONAL_CONSTANTS

__all__ = ["MAX_BYTES", "READABLE", "SHAPE", "load_certificate"]

READABLE = ("certify/certificate/v1",)  # the schemas the reports read (certify.certificate.SCHEMA writes)
MAX_BYTES = 16 << 20  # a certificate is under 100 kB; anything above 16 MiB is not one
BIG = 1e300  # a number the reports print: |x| <= BIG (a longer integer cannot be formatted as a float)

Fail = Callable[[str, str], None]


def _kind(x: object) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean", type(None): "null"}.get(
        type(x), "a number")


def _at(path: str, key: str | int) -> str:
    return f"{path}[{key}]" if isinstance(key, int) else (f"{path}.{key}" if path else key)


@dataclass(frozen=True)
class _Type:
    """A JSON scalar: ``what`` says which, ``ok`` decides."""

    what: str
    ok: Callable[[object], bool]

    def check(self, x: object, path: str, fail: Fail) -> None:
        if self.ok(x):
            return
        if _kind(x) == "a number" and "number" in self.what:  # out of range
            fail(path, f"expected {self.what} of magnitude at most {BIG:g}, got {str(x)[:40]}")
        fail(path, f"expected {self.what}, got {_kind(x)}")


def _number(x: object) -> bool:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return False
    return abs(x) <= BIG and math.isfinite(x)  # in this order: isfinite overflows on an integer past 1e308


NUM = _Type("a number", _number)
INT = _Type("an integer", lambda x: isinstance(x, int) and not isinstance(x, bool) and abs(x) <= BIG)
STR = _Type("a string", lambda x: isinstance(x, str))
BOOL = _Type("a boolean", lambda x: isinstance(x, bool))
FLAG = _Type("a number or a boolean", lambda x: isinstance(x, bool) or _number(x))


@dataclass(frozen=True)
class _Null:
    """``shape`` or null."""

    shape: Any

    def check(self, x: object, path: str, fail: Fail) -> None:
        if x is not None:
            _check(self.shape, x, path, fail)


@dataclass(frozen=True)
class _List:
    """A list of ``shape`` (of ``length`` items when given)."""

    shape: Any
    length: int | None = None

    def check(self, x: object, path: str, fail: Fail) -> None:
        if not isinstance(x, list):
            fail(path, f"expected a list, got {_kind(x)}")
        if self.length is not None and len(x) != self.length:
            fail(path, f"expected a list of {self.length}, got {len(x)} items")
        for i, v in enumerate(x):
            _check(self.shape, v, _at(path, i), fail)


@dataclass(frozen=True)
class _Map:
    """An object of any keys, each value ``shape``."""

    shape: Any

    def check(self, x: object, path: str, fail: Fail) -> None:
        if not isinstance(x, dict):
            fail(path, f"expected an object, got {_kind(x)}")
        for k, v in x.items():
            _check(self.shape, v, _at(path, k), fail)


@dataclass(frozen=True)
class _If:
    """An object that is ``then`` where ``test`` holds of it, else ``other``: the simulation section, which
    says more when a campaign ran."""

    test: Callable[[dict], bool]
    then: dict
    other: dict

    def check(self, x: object, path: str, fail: Fail) -> None:
        if not isinstance(x, dict):
            fail(path, f"expected an object, got {_kind(x)}")
        _check(self.then if self.test(x) else self.other, x, path, fail)


@dataclass(frozen=True)
class _Kind:
    """An object whose "kind" (one of ``shapes``' keys) says its shape: the robot section."""

    shapes: dict[str, dict]

    def check(self, x: object, path: str, fail: Fail) -> None:
        if not isinstance(x, dict):
            fail(path, f"expected an object, got {_kind(x)}")
        kind = x.get("kind")
        if not isinstance(kind, str) or kind not in self.shapes:  # a list or an object cannot be looked up
            if "kind" not in x:
                got = "nothing"
            elif isinstance(kind, str):
                got = repr(kind[:40])
            else:
                got = _kind(kind)
            fail(_at(path, "kind"), f"expected one of {', '.join(self.shapes)}, got {got}")
        _check(self.shapes[kind], x, path, fail)


@dataclass(frozen=True)
class _Either:
    """A number or an object of ``shape`` (a spec's number: exact, or its nominal and range)."""

    shape: dict

    def check(self, x: object, path: str, fail: Fail) -> None:
        if isinstance(x, dict):
            _check(self.shape, x, path, fail)
        elif not _number(x):
            fail(path, f"expected a number or an object, got {_kind(x)}")


def _check(shape: Any, x: object, path: str, fail: Fail) -> None:
    """``x`` against ``shape``: a dict (its keys required unless marked ``?``) or one of the shapes above."""
    if not isinstance(shape, dict):
        shape.check(x, path, fail)
        return
    if not isinstance(x, dict):
        fail(path, f"expected an object, got {_kind(x)}")
    for key, sub in shape.items():
        name = key.removesuffix("?")
        if name in x:
            _check(sub, x[name], _at(path, name), fail)
        elif not key.endswith("?"):
            fail(_at(path, name), "missing: the reports show it, and certify writes it in every certificate")


NUMBER = _Null(NUM)  # a quantity that may not exist
SERIES = _List(_Null(NUM))  # a time series: null where a value was not finite
MATRIX = _List(_List(NUM))

_CONSTANT = {"bound": NUMBER, "sampled": NUMBER, "rigorous": BOOL, "method": STR}
_THEOREM1 = {
    **{k: NUMBER for k in ("s3", "lambda2", "xi0", "xi1", "xi2", "r1", "r2", "lambda_L", "lambda_U",
                           "ultimate_bound_y", "ultimate_bound_E", "region_of_attraction_y", "envelope_y")},
    "holds": BOOL,
    "initial_error_covered": _Null(BOOL),
    "reasons": _List(STR),
    "torque?": _Null({"limits": _List(NUMBER), "bound": _List(NUMBER), "E_max": NUMBER, "S_max": NUMBER}),
}
_THEOREM2 = {
    "applicable": BOOL,
    "conditions": _List({"text": STR, "met": _Null(BOOL), "why": _Null(STR)}),
    "reasons": _List(STR),
    "holds": BOOL,
    **{k: NUMBER for k in ("xi1", "xi2", "L_g", "region_of_attraction_y")},
    "caught": _Null(BOOL),
}
_RECHECK = {
    "method": STR,
    **{k: NUMBER for k in ("Kp_lambda_min", "Kv_lambda_min", "kp_limit_margin", "kv_limit_margin",
                           "s3_verified", "s3_solver")},
    "passed": BOOL,
}
_CAMPAIGN = {
    "plant": STR,
    "confirmed": BOOL,
    "worst_case": {"run": STR, "max_y_over_envelope": NUMBER},
    "violations": _List({"run": STR, "what": STR}),
    "unfinished?": _List({"why": STR}),
    "worst_E_from_rest": NUMBER,
    "conservatism_ratio": NUMBER,
    "worst_E_tail": NUMBER,
    "max_abs_torque": _List(NUMBER),  # null: a run that broke down (no finite torque)
    "torque_bound": _Null(_List(NUM)),
    "recording": STR,
    "rerun_version": STR,
}
_RUN = {"run": STR, "t?": SERIES}
_PLOTS = {
    "arm": _Null({"q": _List(NUM), "joint_positions": _List(_List(NUM, 3))}),
    "simulation": _Null({
        "t": SERIES,
        "from_rest": _List({**_RUN, "E": SERIES}),
        "worst": {**_RUN, "y": SERIES, "V": SERIES, "envelope_y": NUM, "level": NUM},
    }),
}

_RANGE = {"nominal": NUM, "lo": NUM, "hi": NUM}
VALUE = _Either(_RANGE)
_LIMITS = _Null(_List(NUM, 2))
_ARM = {"joints": INT, "gravity": VALUE, "payload": _Null({"mass": VALUE})}
_SPATIAL = {**_ARM, "gravity": _List(NUM, 3)}
_ROBOT = _Kind({
    "planar": {**_ARM, "chain": _List({"joint": INT, "length": VALUE, "mass": VALUE, "com": VALUE,
                                       "com_left": VALUE, "inertia": VALUE, "limits": _LIMITS})},
    "dh": {**_SPATIAL, "convention": STR,
           "chain": _List({"joint": INT, "a": NUM, "d": NUM, "alpha": NUM, "offset": NUM, "limits": _LIMITS,
                           "mass": VALUE, "rotor_inertia": VALUE})},
    "urdf": {**_SPATIAL, "file": STR, "sha256": STR, "flange": STR,
             "chain": _List({"joint": STR, "links": _List(STR), "mass": VALUE, "rotor_inertia": VALUE,
                             "limits": _LIMITS})},
})

SHAPE: dict[str, Any] = {
    "schema": STR,
    "name": STR,
    "description": _Null(STR),
    "spec_file": STR,
    "spec_sha256": STR,
    "tool_version": STR,
    "versions": _Map(STR),
    "mode": STR,
    "command": _Null(STR),
    "verdict": STR,
    "passed?": BOOL,
    "reason": STR,
    "initial_error?": NUMBER,
    "controller": _Null({"alpha": NUM, "Kp": MATRIX, "Kv": MATRIX, "source": STR}),
    "constants": {**{k + ("?" if k in OPTIONAL_CONSTANTS else ""): _CONSTANT for k, _ in CONSTANT_ROWS},
                  **{f"beta{i}?": {"bound": NUMBER, "sampled": NUMBER} for i in range(5)}},
    "robot?": _ROBOT,
    "operating_set": {
        "joint_box": _List(_List(NUM, 2)),
        "joint_limit_radius_E": NUMBER,
        "parameters": _Map(_RANGE),
    },
    "synthesis": _Null({
        "objective": STR,
        "alpha_search": _List({"alpha": NUM, "xi1": NUMBER, "ultimate_bound_E": NUMBER}),
        "recheck": _Null(_RECHECK),
    }),
    "theorem1": _Null(_THEOREM1),
    "theorem2": _Null(_THEOREM2),
    "baseline": {"restrictions": STR, "reason?": _Null(STR),
                 **{k: NUMBER for k in ("alpha", "xi1", "ultimate_bound_E", "region_of_attraction_y")}},
    "requirements": _List({"name": STR, "required": FLAG, "achieved": _Null(FLAG), "met": BOOL}),
    "simulation": _If(lambda s: s.get("runs") != 0,
                      {"runs": INT, **_CAMPAIGN}, {"runs": INT, "note": _Null(STR)}),
    "plots?": _Null(_PLOTS),
    "regression?": {"baseline": STR, "tolerance": NUMBER, "regressed": _List(STR)},
}


class _Constant(ValueError):
    """What json's parse_constant makes of NaN / Infinity: certify never writes them."""


def _refuse_constant(name: str) -> None:
    raise _Constant(name)


# what may stand where a parser that ran out of text stopped: the start of a number or of a literal
_PARTIAL_TOKEN = re.compile(
    r"-?[0-9]*\.?[0-9]*(?:[eE][-+]?[0-9]*)?"  # a number
    r"|t(?:r(?:u)?)?|f(?:a(?:l(?:s)?)?)?|n(?:u(?:l)?)?"  # true, false, null
)


def _truncated(text: str, exc: json.JSONDecodeError) -> bool:
    """Whether the JSON went wrong only because the text ended: a prefix of a certificate."""
    if exc.msg.startswith("Unterminated string"):
        return True
    return _PARTIAL_TOKEN.fullmatch(text[exc.pos:].rstrip()) is not None


def load_certificate(path: str | os.PathLike[str]) -> dict:
    """The certificate in ``path`` (a certificate.json written by certify), checked against `SHAPE`.

    Raises
    ------
    SpecError : the file cannot be read or is not a certificate the reports can show (the key path and
        what was expected)
    """
    file = os.fsdecode(path)

    def fail(where: str, message: str) -> None:
        raise SpecError(file, where, message)

    try:
        data = read_regular(file, MAX_BYTES)
    except OSError as exc:
        fail("", f"cannot read the certificate: {exc.strerror or exc.__class__.__name__}")
    except Unreadable as exc:
        fail("", f"not a certificate: {exc}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        fail("", f"not a certificate: not UTF-8 text (byte {exc.start})")
    if not text.strip():
        fail("", "the file is empty; expected the certificate.json certify writes")
    try:
        doc = json.loads(text, parse_constant=_refuse_constant, object_pairs_hook=unique_keys)
    except json.JSONDecodeError as exc:
        fail("", f"not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
             + ("; the file ends early: truncated?" if _truncated(text, exc) else ""))
    except _Constant as exc:
        fail("", f"not a certificate: it holds {exc.args[0]}, which certify never writes")
    except DuplicateKey as exc:
        fail("", f"not a certificate: the key {repr(exc.key)[:40]} appears twice")
    except RecursionError:
        fail("", "not a certificate: the JSON is nested too deeply")
    except ValueError:  # an integer of more digits than Python converts
        fail("", "not valid JSON (a number with too many digits)")
    if not isinstance(doc, dict):
        fail("", f"expected a JSON object (a certify certificate), got {_kind(doc)}")
    schema = doc.get("schema")
    if schema not in READABLE:
        got = "no schema" if schema is None else f"schema {str(schema)[:60]!r}"
        fail("schema", f"not a certificate these reports read: {got}, expected {' or '.join(READABLE)}")
    _check(SHAPE, doc, "", fail)
    return doc
