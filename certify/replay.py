"""counterexample.json (schema ``certify/counterexample/v1``): written when a simulated run breaks a
certificate, read back, validated and simulated again by ``certify replay``.

The schema lives here alone: `counterexample` builds one from a pipeline outcome and
`Counterexample.to_json` writes it; `load_counterexample` reads one and refuses anything else with a
`SpecError` naming the key path (``theta[3]``, ``bounds.lambda_L``, ``controller.Kp[1][0]``); `replay`
checks it against its spec and simulates the run with a bounded amount of work.

A counterexample file may come from anyone, and the spec it names may be any file: nothing here prints,
and no message quotes the content of the spec (only its path, which is the counterexample's own text, and
facts such as the number of links). Values are quoted only when they are numbers or short scalars of the
counterexample itself.

Layout (all keys required; numbers finite)::

    schema: "certify/counterexample/v1"
    spec: path of the spec (absolute as written; a relative one is read beside the counterexample)
    spec_sha256: hex SHA-256 of the spec's bytes when the run was made
    run, violation: the run's label and what it broke
    theta: (P,) true parameters, named by theta_names (the spec's parameter box layout)
    y0: (2n,) initial error [E0; S0]; adversarial_friction: bool
    controller: {alpha, Kp (n, n), Kv (n, n)}
    bounds: {lambda_L, lambda_U, r1, ultimate_bound_E, rest_time (s or null), torque ((n,) N m or null),
            ultimate_level (J; optional: written since issue 13, without it the level is lambda_U r1^2),
            shift_b (1/s), shift_level (J) (optional, together: Theorem 1's shifted function V_b)}
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .errors import InternalError, SpecError
from .files import DuplicateKey, IsFolder, Unreadable, read_regular, unique_keys

if TYPE_CHECKING:  # the pipeline and the simulation are loaded only when needed
    from .pipeline import Outcome
    from .simulation.campaign import RunResult

__all__ = [
    "MAX_BYTES", "SCHEMA", "Counterexample", "ReplayResult", "counterexample", "load_counterexample",
    "replay",
]

SCHEMA = "certify/counterexample/v1"
MAX_BYTES = 1 << 20  # a counterexample is ~2 kB; anything above 1 MiB is not one
TOL = 1e-9  # relative: how far a number may sit outside a range it was computed inside (rounding)
# ranges of the validator (notes/CONTRACT.md) that a counterexample's own numbers must also respect
ALPHA = (1e-4, 1e4)
GAIN_ENTRY = 1e8  # |Kp_ij|, |Kv_ij|
GAIN_EIG = 1e-6  # smallest eigenvalue of Kp, Kv
INITIAL_ERROR = 100.0  # the largest initial_error a spec may have: a bound on ||y0|| before the spec is read
BIG = 1e300  # any number: |x| <= BIG


@dataclass(frozen=True)
class Counterexample:
    """A validated counterexample: one run and the promises it was held to.

    theta : (P,) true parameters; theta_names : (P,) their key paths; y0 : (2n,) rad, rad/s;
    Kp, Kv : (n, n); lambda_L, lambda_U : bounds of V* (15); r1 : the ultimate radius; ultimate_bound_E :
    rad; rest_time : s (Theorem 2) or None; torque : (n,) N m or None; ultimate_level : J, the level c* of
    V*'s ultimate set the run's invariant level is taken from (``max(V*(0), c*)``; None in a file written
    before it existed: then ``lambda_U r1^2``, as then). ``source`` is the file it was read from ("" when
    built in memory): a relative ``spec`` is taken beside it.
    """

    spec: str
    spec_sha256: str
    run: str
    violation: str
    theta: tuple[float, ...]
    theta_names: tuple[str, ...]
    y0: tuple[float, ...]
    adversarial_friction: bool
    alpha: float
    Kp: tuple[tuple[float, ...], ...]
    Kv: tuple[tuple[float, ...], ...]
    lambda_L: float
    lambda_U: float
    r1: float
    ultimate_bound_E: float
    rest_time: float | None
    torque: tuple[float, ...] | None
    source: str = ""
    ultimate_level: float | None = None
    shift_b: float | None = None
    shift_level: float | None = None

    @property
    def n(self) -> int:
        return len(self.Kp)

    @property
    def spec_path(self) -> str:
        """The spec's path, a relative one taken beside the counterexample file."""
        if os.path.isabs(self.spec) or not self.source:
            return self.spec
        return os.path.join(os.path.dirname(self.source), self.spec)

    def to_json(self) -> dict:
        """The v1 layout (module docstring), ready for `certify.certificate.dumps`."""
        return {
            "schema": SCHEMA,
            "spec": self.spec,
            "spec_sha256": self.spec_sha256,
            "run": self.run,
            "violation": self.violation,
            "theta": list(self.theta),
            "theta_names": list(self.theta_names),
            "y0": list(self.y0),
            "adversarial_friction": self.adversarial_friction,
            "controller": {
                "alpha": self.alpha, "Kp": [list(r) for r in self.Kp], "Kv": [list(r) for r in self.Kv],
            },
            "bounds": {
                "lambda_L": self.lambda_L, "lambda_U": self.lambda_U, "r1": self.r1,
                "ultimate_bound_E": self.ultimate_bound_E, "rest_time": self.rest_time,
                "torque": list(self.torque) if self.torque is not None else None,
                **({} if self.ultimate_level is None else {"ultimate_level": self.ultimate_level}),
                **({} if self.shift_b is None
                   else {"shift_b": self.shift_b, "shift_level": self.shift_level}),
            },
        }


def counterexample(outcome: Outcome, spec_path: str) -> Counterexample:
    """The first violated run of ``outcome``'s campaign, with the bounds the campaign held it to."""
    campaign = outcome.campaign
    if campaign is None or not campaign.violations:
        raise InternalError("a counterexample was asked for, but no simulated run broke the certificate")
    run, what = campaign.violations[0]
    b = campaign.bounds

    def floats(x) -> tuple[float, ...]:
        return tuple(float(v) for v in x)

    return Counterexample(
        spec=str(os.path.realpath(spec_path)),
        spec_sha256=outcome.spec.sha256,
        run=run.spec.label,
        violation=what,
        theta=floats(run.spec.theta),
        theta_names=tuple(outcome.arm.box.names),
        y0=floats(run.spec.y0),
        adversarial_friction=bool(run.spec.adversarial),
        alpha=float(b.alpha),
        Kp=tuple(floats(r) for r in np.asarray(b.Kp)),
        Kv=tuple(floats(r) for r in np.asarray(b.Kv)),
        lambda_L=float(b.lambda_L),
        lambda_U=float(b.lambda_U),
        r1=float(b.r1),
        ultimate_bound_E=float(b.ultimate_E),
        rest_time=float(b.rest_time) if b.rest_time is not None else None,
        torque=floats(b.torque) if b.torque is not None else None,
        ultimate_level=float(b.ultimate_level) if b.ultimate_level is not None else None,
        shift_b=float(b.shift) if b.shift is not None else None,
        shift_level=float(b.shift_level) if b.shift is not None else None,
    )


# ---- reading -----------------------------------------------------------------------------------------------


class _NonFinite:
    """What json's parse_constant makes of NaN / Infinity / -Infinity: refused where it stands, by key
    path."""

    def __init__(self, name: str):
        self.name = name


def _unreadable(exc: Unreadable) -> str:
    """Why a named file is not read, in replay's words."""
    return "it is a directory, not a file" if isinstance(exc, IsFolder) else str(exc)


def _kind(x: object) -> str:
    if isinstance(x, _NonFinite):
        return x.name
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean", type(None): "null"}.get(
        type(x), "a number"
    )


class _Checker:
    """Type, shape, finiteness and range checks with key paths; every failure is a SpecError on ``file``."""

    def __init__(self, file: str):
        self.file = file

    def fail(self, path: str, message: str, value: object = ...) -> None:
        raise SpecError(self.file, path, message, value)

    def _shown(self, x: object) -> object:
        """The value to quote: numbers and short scalars only."""
        if isinstance(x, bool) or x is None or isinstance(x, (int, float)):
            return x
        if isinstance(x, str) and len(x) <= 40:
            return x
        return ...

    def obj(self, x: object, path: str, keys: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict:
        if not isinstance(x, dict):
            self.fail(path, f"expected an object with keys {', '.join(keys)}, got {_kind(x)}")
        for k in keys:
            if k not in x:
                self.fail(f"{path}.{k}" if path else k, "missing: every v1 counterexample has it")
        for k in x:
            if k not in keys + optional:
                self.fail(path, f"unknown key {repr(k)[:40]} (a v1 counterexample has only "
                                f"{', '.join(keys + optional)})")
        return x

    def number(
        self, x: object, path: str, lo: float = -BIG, hi: float = BIG, *, positive: bool = False
    ) -> float:
        """A finite JSON number in [lo, hi] (and > 0 when ``positive``)."""
        if isinstance(x, _NonFinite):
            self.fail(path, f"{x.name} is not allowed: every number must be finite")
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            self.fail(path, f"expected a number, got {_kind(x)}", self._shown(x))
        if isinstance(x, int) and not -BIG <= x <= BIG:
            self.fail(path, f"expected a number within |x| <= {BIG:g}", ...)
        v = float(x)
        if not math.isfinite(v):
            self.fail(path, "expected a finite number", v)
        if positive and not v > 0:
            self.fail(path, "expected a number > 0", v)
        if not lo <= v <= hi:
            self.fail(path, f"expected a number in [{lo:g}, {hi:g}]", v)
        return v

    def string(self, x: object, path: str, max_len: int) -> str:
        if not isinstance(x, str):
            self.fail(path, f"expected a string, got {_kind(x)}", self._shown(x))
        if not 1 <= len(x) <= max_len:
            self.fail(path, f"expected a string of 1 to {max_len} characters, got {len(x)}")
        if not x.isprintable():
            self.fail(path, "expected printable text (no control, format or surrogate characters)")
        return x

    def boolean(self, x: object, path: str) -> bool:
        if not isinstance(x, bool):
            self.fail(path, f"expected true or false, got {_kind(x)}", self._shown(x))
        return x

    def vector(self, x: object, path: str, length: int | None, item) -> tuple:
        if not isinstance(x, list):
            self.fail(path, f"expected a list, got {_kind(x)}", self._shown(x))
        if length is not None and len(x) != length:
            self.fail(path, f"expected {length} entries, got {len(x)}")
        if not x:
            self.fail(path, "expected a non-empty list")
        return tuple(item(v, f"{path}[{i}]") for i, v in enumerate(x))

    def gains(self, x: object, path: str, n: int | None) -> tuple[tuple[float, ...], ...]:
        """An (n, n) finite symmetric matrix, entries |x| <= GAIN_ENTRY, smallest eigenvalue >= GAIN_EIG."""
        def entry(v, p):
            return self.number(v, p, -GAIN_ENTRY, GAIN_ENTRY)

        if not isinstance(x, list):
            self.fail(path, f"expected an n x n matrix (a list of rows), got {_kind(x)}", self._shown(x))
        rows = len(x) if n is None else n
        K = self.vector(x, path, rows, lambda r, p: self.vector(r, p, rows, entry))
        A = np.array(K)
        scale = float(np.abs(A).max())
        asym = np.abs(A - A.T)
        if asym.max() > TOL * scale:
            i, j = np.unravel_index(int(asym.argmax()), asym.shape)
            self.fail(f"{path}[{i}][{j}]",
                      f"the gain matrix must be symmetric: differs from {path}[{j}][{i}]", float(A[i, j]))
        lam = float(np.linalg.eigvalsh((A + A.T) / 2).min())
        if not lam >= GAIN_EIG * (1 - TOL):
            self.fail(path, f"the gain matrix must be positive definite, smallest eigenvalue >= {GAIN_EIG:g}",
                      lam)
        return K


_TOP = ("schema", "spec", "spec_sha256", "run", "violation", "theta", "theta_names", "y0",
        "adversarial_friction", "controller", "bounds")
_CONTROLLER = ("alpha", "Kp", "Kv")
_BOUNDS = ("lambda_L", "lambda_U", "r1", "ultimate_bound_E", "rest_time", "torque")
# written since issue 13: a file without ultimate_level is held to lambda_U r1^2, one without shift_b and
# shift_level to no shifted function
_BOUNDS_OPTIONAL = ("ultimate_level", "shift_b", "shift_level")


def load_counterexample(path: str | os.PathLike[str]) -> Counterexample:
    """Read and validate a counterexample file (schema v1, module docstring) on its own, before any spec.

    Raises
    ------
    SpecError : unreadable, not a regular file, larger than MAX_BYTES, not UTF-8 JSON, NaN/Infinity, a
        duplicate key, or any key missing, unknown, of the wrong type, shape or range (with its key path)
    """
    file = os.fsdecode(path)
    try:
        data = read_regular(file, MAX_BYTES)
    except OSError as exc:
        why = exc.strerror or exc.__class__.__name__
        raise SpecError(file, "", f"cannot read the counterexample: {why}") from None
    except Unreadable as exc:
        raise SpecError(file, "", f"not a counterexample file: {_unreadable(exc)}") from None
    if b"\x00" in data:
        raise SpecError(file, "",
                        "not a counterexample file: it holds NUL bytes (a binary file?); expected JSON text")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(file, "", f"not a counterexample file: not UTF-8 text (byte {exc.start})") from None
    try:
        doc = json.loads(text, parse_constant=_NonFinite, object_pairs_hook=unique_keys)
    except json.JSONDecodeError as exc:
        raise SpecError(file, "",
                        f"not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})") from None
    except DuplicateKey as exc:
        raise SpecError(
            file, "", f"not a counterexample file: the key {repr(exc.key)[:40]} appears twice"
        ) from None
    except RecursionError:
        raise SpecError(file, "", "not a counterexample file: the JSON is nested too deeply") from None
    except ValueError:  # e.g. an integer of more digits than Python converts
        raise SpecError(file, "", "not valid JSON (a number with too many digits)") from None
    return _validate(doc, file)


def _validate(doc: object, file: str) -> Counterexample:
    c = _Checker(file)
    if not isinstance(doc, dict):
        c.fail("", f"expected a JSON object (a certify counterexample), got {_kind(doc)}")
    if doc.get("schema") != SCHEMA:
        if "schema" not in doc:
            c.fail("schema", f"missing: expected {SCHEMA!r}")
        c.fail("schema", f"expected {SCHEMA!r}", c._shown(doc["schema"]))
    c.obj(doc, "", _TOP)
    spec = c.string(doc["spec"], "spec", 4096)
    sha = doc["spec_sha256"]
    if not (isinstance(sha, str) and re.fullmatch(r"[0-9a-f]{64}", sha)):
        c.fail("spec_sha256", "expected the spec's SHA-256 as 64 lowercase hex digits", ...)
    run = c.string(doc["run"], "run", 200)
    violation = c.string(doc["violation"], "violation", 2000)

    ctrl = c.obj(doc["controller"], "controller", _CONTROLLER)
    alpha = c.number(ctrl["alpha"], "controller.alpha", *ALPHA)
    Kp = c.gains(ctrl["Kp"], "controller.Kp", None)
    n = len(Kp)
    Kv = c.gains(ctrl["Kv"], "controller.Kv", n)

    names = c.vector(doc["theta_names"], "theta_names", None, lambda v, p: c.string(v, p, 200))
    theta = c.vector(doc["theta"], "theta", len(names), c.number)
    y0 = c.vector(doc["y0"], "y0", 2 * n, lambda v, p: c.number(v, p, -INITIAL_ERROR, INITIAL_ERROR))
    ny = math.sqrt(sum(v * v for v in y0))
    if ny > INITIAL_ERROR * (1 + TOL):
        c.fail("y0", f"||y0|| exceeds {INITIAL_ERROR:g}, the largest initial_error a spec may have", ny)
    adversarial = c.boolean(doc["adversarial_friction"], "adversarial_friction")

    b = c.obj(doc["bounds"], "bounds", _BOUNDS, _BOUNDS_OPTIONAL)
    lam_L, lam_U, r1, ult = (
        c.number(b[k], f"bounds.{k}", positive=True)
        for k in ("lambda_L", "lambda_U", "r1", "ultimate_bound_E")
    )
    if lam_L > lam_U * (1 + TOL):
        c.fail("bounds.lambda_L", "lambda_L must not exceed lambda_U (they bound the same V*)", lam_L)
    if not math.isfinite(lam_U * r1 * r1 / lam_L):  # the squared envelope the checks compare against
        c.fail("bounds.r1", "the envelope sqrt(lambda_U / lambda_L) r1 is not a finite number", r1)
    rest = None if b["rest_time"] is None else c.number(b["rest_time"], "bounds.rest_time", 0.0, BIG)
    torque = None
    if b["torque"] is not None:
        torque = c.vector(b["torque"], "bounds.torque", n, lambda v, p: c.number(v, p, positive=True))
    level = None
    if "ultimate_level" in b:
        level = c.number(b["ultimate_level"], "bounds.ultimate_level", 0.0, BIG)
    shift = shift_level = None
    if ("shift_b" in b) != ("shift_level" in b):
        c.fail("bounds.shift_b", "shift_b and shift_level come together (the shifted function's b and level)",
               b.get("shift_b", b.get("shift_level")))
    if "shift_b" in b:
        shift = c.number(b["shift_b"], "bounds.shift_b", 0.0, alpha)
        shift_level = c.number(b["shift_level"], "bounds.shift_level", 0.0, BIG)
    return Counterexample(spec, sha, run, violation, theta, names, y0, adversarial, alpha, Kp, Kv, lam_L,
                          lam_U, r1, ult, rest, torque, file, level, shift, shift_level)


# ---- replaying ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ReplayResult:
    """What simulating a counterexample's run again found.

    run : the run (its violations, status, work); duration : s, the spec's; spec_changed : the spec's
    sha256 differs from the saved one (replayed only with ``allow_changed_spec``).
    """

    counterexample: Counterexample
    run: RunResult
    duration: float
    spec_changed: bool

    @property
    def violations(self) -> tuple[str, ...]:
        return self.run.violations

    @property
    def reproduced(self) -> bool:
        return bool(self.run.violations)


def replay(cx: Counterexample, *, allow_changed_spec: bool = False) -> ReplayResult:
    """Check ``cx`` against its spec and simulate its run again (at most `work_cap(duration)` evaluations).

    The spec's bytes are hashed before they are parsed: a spec that changed since the counterexample was
    saved is refused unless ``allow_changed_spec``. Raises SpecError (key path on ``cx.source``) when the
    spec is unreadable, changed, invalid, or does not fit the counterexample; never with its content.
    """
    from .spec.load import MAX_BYTES as SPEC_MAX_BYTES
    from .spec.load import parse_spec

    c = _Checker(cx.source)
    where = cx.spec_path
    try:
        data = read_regular(where, SPEC_MAX_BYTES)
    except OSError as exc:
        c.fail("spec", f"cannot read the spec {cx.spec}: {exc.strerror or exc.__class__.__name__}")
    except Unreadable as exc:
        c.fail("spec", f"cannot use the spec {cx.spec}: {_unreadable(exc)}")
    now = hashlib.sha256(data).hexdigest()
    changed = now != cx.spec_sha256
    if changed and not allow_changed_spec:
        c.fail("spec_sha256", f"the spec {cx.spec} changed since the counterexample was saved (its sha256 is "
               f"now {now[:12]}..., saved {cx.spec_sha256[:12]}...); to replay against the spec as it is "
               "now, add --allow-changed-spec")
    invalid = f"{cx.spec} is not a valid certify spec; run `certify check {cx.spec}` to see why"
    try:
        if b"\x00" in data:
            raise ValueError
        spec = parse_spec(data.decode("utf-8"), where)
    except (SpecError, ValueError):  # UnicodeDecodeError is a ValueError
        c.fail("spec", invalid)
    except Exception as exc:  # noqa: BLE001 -- a bug in reading it: say where, never what the file holds
        raise InternalError(f"reading the spec {cx.spec} failed inside certify ({exc.__class__.__name__}); "
                            f"run `certify check {cx.spec}`") from None

    from .model import desired_trajectory, manipulator_for

    arm = manipulator_for(spec.robot)
    box = arm.box
    n = spec.robot.n
    if cx.n != n:
        c.fail("controller.Kp", f"{cx.n} x {cx.n} gains, but the spec's arm has {n} links")
    if len(cx.theta) != box.size:
        c.fail("theta", f"{len(cx.theta)} parameters, but the spec's arm has {box.size}")
    for i, (mine, theirs) in enumerate(zip(cx.theta_names, box.names, strict=True)):
        if mine != theirs:
            c.fail(f"theta_names[{i}]", "does not name the spec's parameter at this place (another layout)",
                   c._shown(mine))
    for i, x in enumerate(cx.theta):
        lo, hi = float(box.lo[i]), float(box.hi[i])
        tol = TOL * max(abs(lo), abs(hi))
        if not lo - tol <= x <= hi + tol:
            c.fail(f"theta[{i}]", f"lies outside the spec's interval for {box.names[i]}", x)
    ny = float(np.linalg.norm(cx.y0))
    if ny > spec.initial_error * (1 + TOL):
        c.fail("y0", "||y0|| exceeds the spec's initial_error: the certificate covers "
               "||y(0)|| <= initial_error", ny)
    traj = desired_trajectory(spec.trajectory, n)
    if not traj.explicit:
        c.fail("spec", f"{cx.spec} gives its trajectory by bounds only: there is no q_d(t) to simulate")

    from .simulation.campaign import Bounds, ClosedLoop, RunSpec, simulate

    bounds = Bounds(alpha=cx.alpha, Kp=np.array(cx.Kp), Kv=np.array(cx.Kv), lambda_L=cx.lambda_L,
                    lambda_U=cx.lambda_U, r1=cx.r1, ultimate_E=cx.ultimate_bound_E, rest_time=cx.rest_time,
                    torque=cx.torque, ultimate_level=cx.ultimate_level, shift=cx.shift_b,
                    shift_level=cx.shift_level)
    loop = ClosedLoop.of(spec, arm, traj, bounds)
    saved = RunSpec(cx.run, np.array(cx.theta), np.array(cx.y0), cx.adversarial_friction)
    return ReplayResult(cx, simulate(loop, saved), loop.duration, changed)
