"""Building hostile inputs from the shipped problems: a base spec plus changes at key paths, written as YAML
text (so that a value can also be raw YAML: `.inf`, `1e99999999999999999999`, a double-quoted lone surrogate),
and counterexample files for `certify replay` following the schema `certify/counterexample/v1`."""

from __future__ import annotations

import copy
import json
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from tests.hostile.runner import Ctx

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "problems"
DATA = Path(__file__).resolve().parent / "data"


@dataclass(frozen=True)
class Raw:
    """A value written verbatim into the YAML (or JSON) text."""

    text: str


DELETE = object()  # as a value: remove the key


@cache
def _problem(name: str) -> str:
    return (PROBLEMS / f"{name}.yaml").read_text()


_GAINS2 = {"alpha": 4.0, "Kp": [[50.0, 0.0], [0.0, 50.0]], "Kv": [[200.0, 0.0], [0.0, 200.0]],
           "limits": {"kp_max": 50, "kv_max": 200}}
_GAINS3 = {"alpha": 4.0, "Kp": [[100.0, 0, 0], [0, 100.0, 0], [0, 0, 100.0]],
           "Kv": [[100.0, 0, 0], [0, 100.0, 0], [0, 0, 100.0]], "limits": {"kp_max": 600, "kv_max": 150}}
_SMALL_SIM = {"duration": 1.0, "runs": 2, "seed": 0}
_ONE_LINK = {"kind": "planar", "gravity": 9.81,
             "links": [{"length": 1.0, "mass": {"nominal": 2.0, "rel": 0.25}, "com": 0.5, "inertia": 0.1}]}

# name -> (shipped problem, changes)
BASES: dict[str, tuple[str, dict[str, Any]]] = {
    "slotine": ("slotine-li-2link", {}),
    "planar2": ("planar2-payload", {}),
    "planar3": ("planar3-coulomb", {}),
    "torque": ("slotine-li-torque", {}),
    # the Slotine-Li arm with its own gains and a short campaign: `check` runs it, and quickly
    "gains": ("slotine-li-2link", {"controller": _GAINS2, "simulation": _SMALL_SIM}),
    # planar2 with a `bounds` trajectory (the setting of the former false certificate)
    "bounds": ("planar2-payload", {"trajectory": {"kind": "bounds", "velocity": 1.0, "acceleration": 1.0,
                                                  "position": [[-1.0, 1.0], [-1.0, 1.0]]}}),
    # planar3 with gains: a run that takes minutes (for checks that must come before any computation)
    "heavy3g": ("planar3-coulomb", {"controller": _GAINS3}),
    # one link, given gains, a long campaign: reaches the simulation in seconds, then stays there
    "one": ("planar2-payload", {
        "robot": _ONE_LINK,
        "trajectory": {"kind": "sinusoid", "amplitude": [0.5], "omega": [1.0]},
        "controller": {"alpha": 4.0, "Kp": [[50.0]], "Kv": [[200.0]]},
        "requirements": DELETE,
        "simulation": {"duration": 10.0, "runs": 64, "seed": 0}}),
    # one link (sampling takes a fraction of a second): for the edges of keys that do not need two links
    "one-gains": ("planar2-payload", {
        "name": "one-link", "description": "one link, uncertain mass, given gains", "robot": _ONE_LINK,
        "trajectory": {"kind": "sinusoid", "amplitude": [0.5], "omega": [1.0]},
        "controller": {"alpha": 4.0, "Kp": [[50.0]], "Kv": [[200.0]],
                       "limits": {"kp_max": 50, "kv_max": 200}},
        "requirements": {"tracking_error": 0.1}, "simulation": _SMALL_SIM}),
    "one-synth": ("planar2-payload", {
        "name": "one-link", "description": "one link, uncertain mass, synthesized gains", "robot": _ONE_LINK,
        "trajectory": {"kind": "sinusoid", "amplitude": [0.5], "omega": [1.0]},
        "controller": {"alpha_range": [0.1, 50.0], "limits": {"kp_max": 400, "kv_max": 100}},
        "requirements": {"tracking_error": 0.1}, "simulation": _SMALL_SIM}),
    # planar3 with given gains: a branch and bound that lasts with a small --tol (a two-link arm with an
    # uncertain length no longer does: its lengths are taken at vertices, and it converges in a second)
    "p3-long-bb": ("planar3-coulomb", {
        "controller": {"alpha": 4.0, "Kp": [[100.0, 0.0, 0.0], [0.0, 100.0, 0.0], [0.0, 0.0, 100.0]],
                       "Kv": [[50.0, 0.0, 0.0], [0.0, 50.0, 0.0], [0.0, 0.0, 50.0]]}}),
}

_TOKEN = re.compile(r"\[(\d+)\]|([^.\[\]]+)")


def _tokens(path: str) -> list[str | int]:
    out: list[str | int] = []
    for index, key in _TOKEN.findall(path):
        out.append(int(index) if index else key)
    return out


def set_path(data: Any, path: str, value: Any) -> None:
    """Set (or with `DELETE` remove) the value at a key path such as ``robot.links[0].mass``."""
    keys = _tokens(path)
    node = data
    for k in keys[:-1]:
        if isinstance(k, str) and (k not in node or not isinstance(node[k], dict | list)):
            node[k] = {}
        node = node[k]
    last = keys[-1]
    if value is DELETE:
        del node[last]
    else:
        node[last] = copy.deepcopy(value)


def base_data(base: str) -> dict[str, Any]:
    """A fresh copy of the base spec's data (parsed once: ~150 cases start from a handful of bases)."""
    return copy.deepcopy(_base_data(base))


@cache
def _base_data(base: str) -> dict[str, Any]:
    problem, changes = BASES[base]
    data = yaml.safe_load(_problem(problem))
    for path, value in changes.items():
        set_path(data, path, value)
    return data


def _dump(data: Any, raws: list[str]) -> str:
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=1 << 20, allow_unicode=True)
    for i, raw in enumerate(raws):
        text = text.replace(f"RAWVALUEX{i}X", raw)
    return text


def _with_raws(value: Any, raws: list[str]) -> Any:
    if isinstance(value, Raw):
        raws.append(value.text)
        return f"RAWVALUEX{len(raws) - 1}X"
    if isinstance(value, list):
        return [_with_raws(v, raws) for v in value]
    if isinstance(value, dict):
        return {k: _with_raws(v, raws) for k, v in value.items()}
    return value


def spec(base: str = "slotine", changes: dict[str, Any] | None = None) -> str:
    """The YAML text of a base spec with `changes` ({key path: value}) applied in order."""
    data = base_data(base)
    raws: list[str] = []
    for path, value in (changes or {}).items():
        set_path(data, path, value if value is DELETE else _with_raws(value, raws))
    return _dump(data, raws)


# ---------------------------------------------------------------------------------------------------------
# Counterexample files

CX_SPEC = "cxspec.yaml"  # the spec a counterexample names: Slotine-Li with a 1 s simulation


def cx_spec_text() -> str:
    return spec("slotine", {"simulation": {"duration": 1.0, "runs": 2, "seed": 0}})


THETA_NAMES = ["robot.links[0].length", "robot.links[1].length", "robot.links[0].mass", "robot.links[1].mass",
               "robot.links[0].com.x", "robot.links[1].com.x", "robot.links[0].com.y", "robot.links[1].com.y",
               "robot.links[0].inertia", "robot.links[1].inertia", "robot.payload.mass", "robot.gravity",
               "robot.friction.viscous[0]", "robot.friction.viscous[1]"]
# The nominal arm, a run from inside the certified ball, and the bounds of alpha = 4, Kp = 50 I, Kv = 200 I
# (Theorem 1 of that design; Theorem 2 holds and the move stops at 2 s): replays with no violation.
VALID_CX: dict[str, Any] = {
    "schema": "certify/counterexample/v1",
    "run": "vertex 1",
    "violation": "||E|| leaves the ultimate bound",
    "theta": [1.0, 1.0, 1.0, 2.0, 0.5, 0.5196, 0.0, 0.3, 0.12, 0.25, 0.0, 0.0, 0.0, 0.0],
    "theta_names": THETA_NAMES,
    "y0": [0.02, 0.0, 0.0, 0.0],
    "adversarial_friction": True,
    "controller": {"alpha": 4.0, "Kp": [[50.0, 0.0], [0.0, 50.0]], "Kv": [[200.0, 0.0], [0.0, 200.0]]},
    "bounds": {"lambda_L": 0.05696923394505854, "lambda_U": 25.0, "r1": 0.017896168748492043,
               "ultimate_bound_E": 0.017896168748492043, "rest_time": 2.0, "torque": None},
}
# The heaviest load from rest, held to an ultimate bound of 1e-9 rad: the replay reproduces a violation.
VIOLATED = {"theta[3]": 2.5, "y0": [0.0, 0.0, 0.0, 0.0], "bounds.ultimate_bound_E": 1e-9}


def cx(changes: dict[str, Any] | None = None, spec_file: str = CX_SPEC, sha: str | None = None,
       pad: int = 0) -> Callable[[Ctx], str]:
    """A builder of a counterexample file naming `spec_file` in the case folder (created before it)."""

    def build(ctx: Ctx) -> str:
        doc = copy.deepcopy(VALID_CX)
        doc = {"schema": doc.pop("schema"), "spec": str(ctx.dir / spec_file),
               "spec_sha256": sha if sha is not None else ctx.sha256(spec_file), **doc}
        raws: list[str] = []
        for path, value in (changes or {}).items():
            set_path(doc, path, value if value is DELETE else _with_raws(value, raws))
        text = json.dumps(doc, indent=1)
        for i, raw in enumerate(raws):
            text = text.replace(f'"RAWVALUEX{i}X"', raw)
        return text + " " * pad

    return build


def raw_json(text: str | bytes) -> Callable[[Ctx], str | bytes]:
    return lambda ctx: text


def lines(*parts: Iterable[str]) -> str:
    return "\n".join(parts) + "\n"
