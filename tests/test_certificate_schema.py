"""certificate.json's JSON Schema (certify/schemas/certificate.schema.json) against what certify writes.

The schema is for a certificate's readers (CI scripts, dashboards): it must accept every certificate certify
writes and require what the reports read back. The certificates judged: ones made here in-process (a
certified run with its campaign, a requirement not met with a --baseline regression, a --fast estimate, torque
limits, a Theorem 1 that fails, a DH and a URDF arm, and, edited from those as certify.certificate writes
them, no gains at all and a campaign with a violation and an unfinished run), and the committed
reports/*/certificate.json, which must carry the top-level `passed` certify now writes.

`certify.report.source.SHAPE` is the reports' half of the contract: every key it requires must be required by
the schema with a type it accepts. Checked by walking SHAPE along the certificates: each required key deleted,
each value replaced by values of other JSON types; whatever SHAPE refuses the schema must refuse too, and the
walk must reach every key SHAPE requires.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator
from jsonschema.exceptions import best_match

from certify import cli
from certify.certificate import SCHEMA
from certify.report import source as S
from certify.report.wording import CONSTANT_ROWS, passed
from certify.schemas import CERTIFICATE_SCHEMA_PATH, SPEC_SCHEMA_PATH, certificate_schema, spec_schema
from tests._small import ONE_LINK, ONE_LINK_SYNTHESIZED, write

ROOT = Path(__file__).resolve().parents[1]
COMMITTED = sorted((ROOT / "reports").glob("*/certificate.json"))
REGENERATE = "regenerate the committed reports (`python -m certify.regenerate`) and commit reports/"


@cache
def validator() -> Draft202012Validator:
    schema = certificate_schema()
    Draft202012Validator.check_schema(schema)
    return Draft202012Validator(schema)


def errors(cert: Any) -> list[str]:
    """The schema's errors on ``cert``, the most relevant first (empty: accepted)."""
    found = list(validator().iter_errors(cert))
    if not found:
        return []
    return [f"{e.json_path}: {e.message[:160]}" for e in [best_match(found), *found]]


# ---- the certificates made here ---------------------------------------------------------------------------

LIMITS = "limits: {kp_max: 50, kv_max: 200}"
FAILS_REQUIREMENT = ONE_LINK.replace("tracking_error: 0.1", "tracking_error: 0.005")
TORQUE = ONE_LINK.replace(LIMITS, "limits: {kp_max: 50, kv_max: 200, torque: [100]}")
# gains too weak for Theorem 1, and every planar number of the robot section given with its range
WEAK = (ONE_LINK.replace("Kp: [[50.0]]", "Kp: [[0.5]]").replace("Kv: [[200.0]]", "Kv: [[1.0]]")
        .replace("gravity: 9.81", "gravity: [9.8, 9.82]\n  payload: {mass: [0.0, 0.5]}")
        .replace("{length: 1.0,", "{length: [0.95, 1.05],")
        .replace("inertia: 0.1}", "inertia: [0.09, 0.11]}"))
assert len({ONE_LINK, FAILS_REQUIREMENT, TORQUE, WEAK}) == 4 and "length: [" in WEAK and "inertia: [" in WEAK
# the spatial arms, one joint each: a DH row and the Panda's first joint, with uncertain rotor inertias
SPATIAL = """\
name: NAME
description: one joint of a spatial arm, uncertain rotor inertia
robot:
ROBOT
trajectory: {kind: point-to-point, start: [0.0], goal: [0.5], duration: 2.0}
controller: {alpha: 4.0, Kp: [[50.0]], Kv: [[200.0]], limits: {kp_max: 50, kv_max: 200}}
initial_error: 0.05
requirements: {tracking_error: 0.1}
"""
DH = SPATIAL.replace("NAME", "one-dh").replace("ROBOT", """\
  kind: dh
  convention: standard
  gravity: [0, -9.81, 0]
  joints: [{a: 1.0, d: 0.0, alpha: 0.0, limits: [-2.0, 2.0], armature: [0.1, 0.2]}]
  links: [{mass: {nominal: 2.0, rel: 0.25}, com: [-0.5, 0, 0], inertia: {xx: 0.01, yy: 0.1, zz: 0.1}}]""")
URDF = SPATIAL.replace("NAME", "one-urdf").replace("ROBOT", f"""\
  kind: urdf
  file: {ROOT / "problems" / "robots" / "panda.urdf"}
  joints: [panda_joint1]
  gravity: [0, 0, -9.81]
  armature: [[0.1, 0.2]]""")


def _run(tmp: Path, name: str, text: str, *args: str, check: bool = True) -> dict:
    spec = write(tmp, text, f"{name}.yaml")
    out = tmp / name
    code = cli.main([*(["check"] if check else []), str(spec), "--quiet", "--out", str(out), *args])
    cert = json.loads((out / "certificate.json").read_text())
    assert cert["passed"] is (code == 0), (name, code)
    return cert


def _no_gains(cert: dict) -> dict:
    """``cert`` as certify.certificate writes a run in which no gains were found (certificate.py: every
    section of a design null, no betas, the baseline without a design)."""
    c = copy.deepcopy(cert)
    c.update(verdict="not_certified", passed=False, controller=None, synthesis=None, theorem1=None,
             theorem2=None, reason="no gains within the limits give a Theorem 1 certificate at any alpha")
    for i in range(5):
        c["constants"].pop(f"beta{i}")
    b = c["baseline"]
    for k in ("s1", "s2"):
        b.pop(k)
    b.update(alpha=None, Kp=None, Kv=None, xi1=None, ultimate_bound_E=None, region_of_attraction_y=None,
             holds=False, reason="no admissible scalar gains")
    for r in c["requirements"]:
        r["met"] = False
        r["achieved"] = None if r["name"] == "tracking_error" else False
    return c


def _broken_campaign(cert: dict) -> dict:
    """``cert`` with a violation and an unfinished run, as certify.certificate writes them."""
    c = copy.deepcopy(cert)
    sim = c["simulation"]
    run = sim["worst_case"]["run"]
    sim["violations"] = [{"run": run, "what": "||y(t)|| = 0.2 above its envelope 0.1"}]
    sim["unfinished"] = [{"run": run, "status": "work cap", "why": "stopped after 1000 evaluations",
                          "rhs_evaluations": 1000, "work_cap": 1000}]
    sim["confirmed"] = False
    c.update(verdict="not_certified", passed=False, reason="SOUNDNESS FAILURE: simulation broke it")
    return c


@pytest.fixture(scope="module")
def made(tmp_path_factory) -> dict[str, dict]:
    """The certificates of this module, by case (about 25 s: one campaign, one full run without it, five
    --fast runs)."""
    tmp = tmp_path_factory.mktemp("certificates")
    certified = _run(tmp, "certified", ONE_LINK)
    certs = {
        "certified": certified,
        "requirement_not_met": _run(tmp, "unmet", FAILS_REQUIREMENT, "--no-simulate",
                                    "--baseline", str(tmp / "certified" / "certificate.json")),
        "estimated": _run(tmp, "estimated", ONE_LINK_SYNTHESIZED, "--fast", check=False),
        "torque_limits": _run(tmp, "torque", TORQUE, "--fast"),
        "theorem1_fails": _run(tmp, "weak", WEAK, "--fast"),
    }
    certs["dh"] = _run(tmp, "dh", DH, "--fast")
    certs["urdf"] = _run(tmp, "urdf", URDF, "--fast")
    certs["no_gains"] = _no_gains(certs["theorem1_fails"])
    certs["broken_campaign"] = _broken_campaign(certified)
    return certs


def _met(cert: dict) -> bool:
    return all(r["met"] for r in cert["requirements"])


# what each case must be, so that the case it stands for is really covered
CASES = {
    "certified": lambda c: (c["verdict"] == "certified" and c["passed"] and _met(c) and c["mode"] == "full"
                            and c["simulation"]["runs"] > 0 and c["plots"]["simulation"] is not None
                            and "goal_gravity" in c["constants"] and "regression" not in c),
    "requirement_not_met": lambda c: (c["verdict"] == "certified" and not c["passed"] and not _met(c)
                                      and c["simulation"]["runs"] == 0 and c["simulation"]["note"]
                                      and c["regression"]["regressed"]),
    "estimated": lambda c: (c["verdict"] == "estimated" and c["mode"] == "fast" and not c["passed"]
                            and not any(c["constants"][k]["rigorous"] for k, _ in CONSTANT_ROWS)
                            and c["controller"]["source"] == "synthesized"
                            and c["synthesis"]["alpha_search"]),
    "torque_limits": lambda c: isinstance(c["theorem1"]["torque"], dict) and "feedforward" in c["constants"],
    "theorem1_fails": lambda c: (c["verdict"] == "not_certified" and not c["theorem1"]["holds"]
                                 and c["theorem1"]["ultimate_bound_E"] is None
                                 and c["theorem1"]["torque"] is None and "feedforward" not in c["constants"]
                                 and isinstance(c["robot"]["chain"][0]["inertia"], dict)),
    "dh": lambda c: c["robot"]["kind"] == "dh" and isinstance(c["robot"]["chain"][0]["rotor_inertia"], dict),
    "urdf": lambda c: (c["robot"]["kind"] == "urdf"
                       and isinstance(c["robot"]["chain"][0]["rotor_inertia"], dict)),
    "no_gains": lambda c: c["controller"] is None and c["theorem1"] is None,
    "broken_campaign": lambda c: bool(c["simulation"]["violations"] and c["simulation"]["unfinished"]),
}


# ---- the schema itself ------------------------------------------------------------------------------------

def test_the_schema_is_a_versioned_draft_2020_12_schema_shipped_with_the_package():
    schema = certificate_schema()
    Draft202012Validator.check_schema(schema)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["$id"] == "https://certify.invalid/schemas/certificate-v1.schema.json"
    assert schema["title"] and schema["description"]
    assert schema["properties"]["schema"]["const"] == SCHEMA == "certify/certificate/v1"
    assert schema["additionalProperties"] is True
    assert CERTIFICATE_SCHEMA_PATH.parent == SPEC_SCHEMA_PATH.parent  # package data beside the spec's
    assert schema == json.loads(CERTIFICATE_SCHEMA_PATH.read_text(encoding="utf-8"))
    assert spec_schema()["$id"] != schema["$id"]  # the spec's schema is still there


def _keys(node: Any, path: str = "") -> Iterator[tuple[str, Any]]:
    """Every key the schema describes (properties, $defs, a map's values) with its subschema."""
    if isinstance(node, dict):
        for name in ("properties", "$defs"):
            for k, sub in node.get(name, {}).items():
                yield f"{path}/{name}/{k}", sub
        if isinstance(node.get("additionalProperties"), dict):
            yield f"{path}/additionalProperties", node["additionalProperties"]
        for k, v in node.items():
            yield from _keys(v, f"{path}/{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _keys(v, f"{path}/{i}")


def test_every_key_has_a_description():
    keys = list(_keys(certificate_schema()))
    assert len(keys) > 200
    missing = [path for path, sub in keys if not (isinstance(sub, dict) and sub.get("description"))]
    assert not missing, missing


def test_sections_allow_additional_keys():
    """The format only gains keys within v1: an unknown key anywhere is accepted."""
    schema = certificate_schema()
    closed = [path for path, sub in _keys(schema) if isinstance(sub, dict) and "properties" in sub
              and sub.get("additionalProperties") is not True]
    assert not closed, closed


# ---- the certificates certify writes -----------------------------------------------------------------------

@pytest.mark.parametrize("case", list(CASES))
def test_certificates_certify_writes_are_accepted(made, case):
    cert = made[case]
    assert CASES[case](cert), f"{case}: the run is not the case it stands for"
    assert not errors(cert), errors(cert)[:5]


def test_unknown_keys_are_accepted(made):
    cert = copy.deepcopy(made["certified"])
    cert["a_key_of_v1_to_come"] = {"x": 1}
    for section in ("constants", "operating_set", "synthesis", "theorem1", "theorem2", "baseline",
                    "simulation", "plots", "robot"):
        cert[section]["a_key_of_v1_to_come"] = [1, "x"]
    cert["constants"]["m1"]["a_key_of_v1_to_come"] = None
    cert["robot"]["chain"][0]["a_key_of_v1_to_come"] = True
    assert not errors(cert), errors(cert)[:5]


def test_there_are_committed_certificates():
    assert len(COMMITTED) >= 1, "no reports/*/certificate.json"


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: p.parent.name)
def test_committed_certificates_are_accepted(path):
    cert = json.loads(path.read_text(encoding="utf-8"))
    if "passed" not in cert:
        pytest.fail(f"{path.relative_to(ROOT)} has no top-level `passed` (the CI gate, which certify now "
                    f"writes in every certificate): it was written by an older certify; {REGENERATE}")
    assert not errors(cert), [f"{path.relative_to(ROOT)}: {e}" for e in errors(cert)[:5]]


# ---- mutations --------------------------------------------------------------------------------------------

def _set(path: tuple, value: Any):
    def mutate(cert: dict) -> None:
        node = cert
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return mutate


def _delete(path: tuple):
    def mutate(cert: dict) -> None:
        node = cert
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]
    return mutate


MUTATIONS = {
    "another schema": _set(("schema",), "certify/certificate/v2"),
    "no schema": _delete(("schema",)),
    "passed a string": _set(("passed",), "true"),
    "no passed": _delete(("passed",)),
    "an unknown verdict": _set(("verdict",), "maybe"),
    "an unknown mode": _set(("mode",), "quick"),
    "a bound a string": _set(("constants", "m1", "bound"), "1.5"),
    "no constants": _delete(("constants",)),
    "a constant missing": _delete(("constants", "c_u")),
    "rigorous a string": _set(("constants", "m2", "rigorous"), "yes"),
    "an unknown robot kind": _set(("robot", "kind"), "scara"),
    "a campaign without its plant": _delete(("simulation", "plant")),
    "a joint's limits of three": _set(("robot", "chain", 0, "limits"), [0.0, 1.0, 2.0]),
    "a regression without its list": _set(("regression",), {"baseline": "b.json", "tolerance": 0.01}),
}


@pytest.mark.parametrize("what", list(MUTATIONS))
def test_mutations_are_refused(made, what):
    cert = copy.deepcopy(made["certified"])
    assert not errors(cert)
    MUTATIONS[what](cert)
    assert errors(cert), f"{what}: accepted"


@pytest.mark.parametrize("case", ["certified", "requirement_not_met", "theorem1_fails"])
def test_the_no_campaign_form_is_its_own(made, case):
    """runs 0 goes with null confirmed, worst_E_tail and recording and a note; runs > 0 with the campaign."""
    cert = copy.deepcopy(made[case])
    sim = cert["simulation"]
    if sim["runs"] == 0:
        sim["runs"] = 3  # a note but no campaign
    else:
        sim["runs"] = 0  # a campaign that says it did not run
    assert errors(cert)


# ---- SHAPE: what the reports read -------------------------------------------------------------------------

def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def required_by_shape(shape: Any = S.SHAPE, path: str = "") -> Iterator[str]:
    """Every key SHAPE requires, as an abstract path: ``[]`` a list's items, ``.*`` a map's values,
    ``<kind>`` a robot of that kind, ``<campaign>``/``<no campaign>`` the simulation's two forms,
    ``<range>`` a spec number given with its range."""
    if isinstance(shape, dict):
        for key, sub in shape.items():
            name = _join(path, key.removesuffix("?"))
            if not key.endswith("?"):
                yield name
            yield from required_by_shape(sub, name)
    elif isinstance(shape, S._Null):
        yield from required_by_shape(shape.shape, path)
    elif isinstance(shape, S._List):
        yield from required_by_shape(shape.shape, path + "[]")
    elif isinstance(shape, S._Map):
        yield from required_by_shape(shape.shape, path + ".*")
    elif isinstance(shape, S._If):
        yield from required_by_shape(shape.then, path + "<campaign>")
        yield from required_by_shape(shape.other, path + "<no campaign>")
    elif isinstance(shape, S._Kind):
        yield _join(path, "kind")
        for kind, sub in shape.shapes.items():
            yield from required_by_shape(sub, f"{path}<{kind}>")
    elif isinstance(shape, S._Either):
        yield from required_by_shape(shape.shape, path + "<range>")


# values of every JSON type (and a list of three numbers, for the fixed-length lists)
OTHERS = ("x", 1.5, 7, True, None, [], [0.0, 1.0, 2.0], {})
DELETE = object()


def _walk(shape: Any, x: Any, path: str, where: tuple) -> Iterator[tuple[str, tuple, Any]]:
    """(abstract path, location, replacement or DELETE) for every key and value of ``x`` that SHAPE
    describes: what the mutations try."""
    yield from ((path, where, v) for v in OTHERS)
    if isinstance(shape, S._Null):
        if x is not None:
            yield from _inside(shape.shape, x, path, where)
        return
    yield from _inside(shape, x, path, where)


def _inside(shape: Any, x: Any, path: str, where: tuple) -> Iterator[tuple[str, tuple, Any]]:
    if isinstance(shape, dict) and isinstance(x, dict):
        for key, sub in shape.items():
            name = key.removesuffix("?")
            if name in x:
                if not key.endswith("?"):
                    yield _join(path, name), (*where, name), DELETE
                yield from _walk(sub, x[name], _join(path, name), (*where, name))
    elif isinstance(shape, S._List) and isinstance(x, list) and x:
        yield from _walk(shape.shape, x[0], path + "[]", (*where, 0))
    elif isinstance(shape, S._Map) and isinstance(x, dict) and x:
        k = next(iter(x))
        yield from _walk(shape.shape, x[k], path + ".*", (*where, k))
    elif isinstance(shape, S._If) and isinstance(x, dict):
        branch = "<campaign>" if shape.test(x) else "<no campaign>"
        yield from _inside(shape.then if shape.test(x) else shape.other, x, path + branch, where)
    elif isinstance(shape, S._Kind) and isinstance(x, dict) and x.get("kind") in shape.shapes:
        yield _join(path, "kind"), (*where, "kind"), DELETE
        yield from ((_join(path, "kind"), (*where, "kind"), v) for v in OTHERS)
        kind = x["kind"]
        yield from _inside(shape.shapes[kind], x, f"{path}<{kind}>", where)
    elif isinstance(shape, S._Either) and isinstance(x, dict):
        yield from _inside(shape.shape, x, path + "<range>", where)


class _Refused(Exception):
    pass


def _fail(where: str, message: str) -> None:
    raise _Refused(f"{where}: {message}")


def shape_refuses(cert: dict) -> str | None:
    """Why SHAPE (the reports' reader) refuses ``cert``, or None when it reads it."""
    try:
        S._check(S.SHAPE, cert, "", _fail)
    except _Refused as exc:
        return str(exc)
    return None


@contextmanager
def _mutated(cert: dict, where: tuple, value: Any):
    node = cert
    for k in where[:-1]:
        node = node[k]
    old = node[where[-1]]
    if value is DELETE:
        del node[where[-1]]
    else:
        node[where[-1]] = copy.deepcopy(value)
    try:
        yield
    finally:
        node[where[-1]] = old  # (a deleted key comes back at its object's end: no check reads the order)


def _short(x: Any) -> Any:
    """``x`` with every list cut to its first three items (the same shape, far quicker to validate)."""
    if isinstance(x, list):
        return [_short(v) for v in x[:3]]
    if isinstance(x, dict):
        return {k: _short(v) for k, v in x.items()}
    return x


def _samples(made: dict[str, dict]) -> list[tuple[str, dict]]:
    """The certificates walked: those made here, then the committed ones (dh and urdf arms, payloads) with
    `passed` as the reports would read it where an older certify did not write it."""
    out = [(case, _short(cert)) for case, cert in made.items()]
    for path in COMMITTED:
        cert = json.loads(path.read_text(encoding="utf-8"))
        cert.setdefault("passed", passed(cert))
        out.append((str(path.relative_to(ROOT)), _short(cert)))
    return out


def test_what_the_reports_require_the_schema_requires(made):
    """Each key SHAPE requires is required by the schema, and each value SHAPE refuses (another JSON type, a
    list of another length) the schema refuses: a certificate the schema accepts, the reports can show."""
    tried: set[tuple[str, str]] = set()
    required: set[str] = set()
    accepted = []
    for name, cert in _samples(made):
        assert shape_refuses(cert) is None, f"{name}: {shape_refuses(cert)}"
        assert not errors(cert), f"{name}: {errors(cert)[:3]}"
        for path, where, value in list(_walk(S.SHAPE, cert, "", ())):
            if not where:
                continue
            what = "deleted" if value is DELETE else json.dumps(value)
            if (path, what) in tried:
                continue  # what SHAPE makes of it depends on the path alone
            tried.add((path, what))
            with _mutated(cert, where, value):
                why = shape_refuses(cert)
                if why is None:
                    continue  # the reports read it: nothing to hold the schema to
                if value is DELETE:
                    required.add(path)
                if validator().is_valid(cert):
                    accepted.append(f"{name}: {path} {what}: the reports refuse it ({why}), the schema not")
    assert not accepted, "\n".join(accepted[:40])
    unreached = sorted(set(required_by_shape()) - required)
    assert not unreached, f"keys SHAPE requires that no certificate here has: {unreached}"
