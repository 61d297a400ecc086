"""Whatever the input, the loader answers with a `Spec` or a `SpecError`, never another exception."""

from __future__ import annotations

import copy
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from certify.errors import SpecError
from certify.spec import Spec, Uncertain, load_spec, parse_spec

from .test_load import VALID

KEYS = [
    *("name", "description", "robot", "trajectory", "controller", "initial_error", "requirements"),
    *("simulation", "kind", "gravity", "links", "payload", "joint_limits", "friction", "length", "mass"),
    *("com", "inertia", "x", "y", "nominal", "range", "rel", "abs", "viscous", "coulomb", "disturbance"),
    *("amplitude", "omega", "phase", "offset", "start", "goal", "duration", "velocity", "acceleration"),
    *("position", "alpha", "alpha_range", "Kp", "Kv", "gravity_at_goal", "limits", "kp_max", "kv_max"),
    *("torque", "tracking_error", "asymptotic", "runs", "seed"),
]
WORDS = ["planar", "dh", "urdf", "sinusoid", "point-to-point", "bounds", "model", "measured", "", "a b"]
EDGE_NUMBERS = [0, 1, -1, 2, 0.5, -0.5, 1e-300, 1e-301, 1e300, 1e301, 3.1416, 10**400, 2**63]

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.floats(),  # with infinities and NaN
    st.sampled_from(EDGE_NUMBERS),
    st.sampled_from(WORDS + KEYS),
    st.text(max_size=12),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=6) | st.integers(), inner, max_size=4),
        st.tuples(st.sampled_from(EDGE_NUMBERS), st.sampled_from(EDGE_NUMBERS)).map(list),
        st.fixed_dictionaries({"nominal": inner}, optional={"rel": inner, "abs": inner, "range": inner}),
    ),
    max_leaves=10,
)


def _locations(tree: Any, prefix: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    yield prefix
    children = tree.items() if isinstance(tree, dict) else enumerate(tree) if isinstance(tree, list) else ()
    for key, child in children:
        yield from _locations(child, (*prefix, key))


def _mutated(tree: Any, where: tuple[Any, ...], operation: str, data: st.DataObject) -> Any:
    tree = copy.deepcopy(tree)
    if not where:
        return None if operation == "delete" else data.draw(values)
    parent = tree
    for key in where[:-1]:
        parent = parent[key]
    key, old = where[-1], parent[where[-1]]
    if operation == "delete":
        del parent[key]
    elif operation == "replace":
        parent[key] = data.draw(values)
    elif operation == "wrap":
        parent[key] = data.draw(st.sampled_from([[old], [old, old], {"nominal": old}, {"x": old}]))
    elif operation == "grow" and isinstance(old, list):
        old.append(copy.deepcopy(old[-1]) if old else data.draw(values))
    elif operation == "grow" and isinstance(old, dict):
        old[data.draw(st.sampled_from(KEYS))] = data.draw(values)
    return tree


def _uncertains(spec: Spec) -> Iterator[Uncertain]:
    robot = spec.robot
    yield robot.gravity
    for link in robot.links:
        yield from (link.length, link.mass, link.com_x, link.com_y, link.inertia)
    if robot.payload is not None:
        yield robot.payload.mass
    yield from robot.friction.viscous


def _check(text: str) -> None:
    """`parse_spec` gives a consistent Spec or a SpecError naming the file, and nothing else."""
    try:
        spec = parse_spec(text, "fuzzed.yaml")
    except SpecError as error:
        assert error.file == "fuzzed.yaml" and isinstance(error.path, str) and error.message
        assert str(error).startswith("fuzzed.yaml")
        return
    assert isinstance(spec, Spec) and 1 <= spec.robot.n <= 7
    for number in _uncertains(spec):
        assert number.lo_exact <= number.hi_exact and number.lo <= number.nominal <= number.hi


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_specs_give_a_spec_or_a_spec_error(data: st.DataObject) -> None:
    tree = yaml.safe_load(VALID)
    for _ in range(data.draw(st.integers(1, 3), label="mutations")):
        where = data.draw(st.sampled_from(list(_locations(tree))), label="where")
        operation = data.draw(st.sampled_from(["delete", "replace", "wrap", "grow"]), label="operation")
        tree = _mutated(tree, where, operation, data)
    _check(yaml.safe_dump(tree, sort_keys=False, allow_unicode=True))


YAML_CHARACTERS = "[]{},:-?&*!|>'\"#%@` \n\t.0123456789eE+_abcdefinxyzNLKp~<=\\\x85\u2028\ufeff"


@settings(max_examples=300, deadline=None)
@given(
    position=st.integers(0, len(VALID)), cut=st.integers(0, 8), insert=st.text(YAML_CHARACTERS, max_size=10)
)
def test_edited_text_gives_a_spec_or_a_spec_error(position: int, cut: int, insert: str) -> None:
    _check(VALID[:position] + insert + VALID[position + cut :])


@settings(max_examples=300, deadline=None)
@given(text=st.text(YAML_CHARACTERS, max_size=60) | st.text(max_size=60))
def test_any_text_gives_a_spec_error(text: str) -> None:
    _check(text)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz") / "spec.yaml"


@settings(max_examples=200, deadline=None)
@given(data=st.binary(max_size=200))
def test_any_bytes_give_a_spec_or_a_spec_error(scratch: Path, data: bytes) -> None:
    scratch.write_bytes(data)
    try:
        load_spec(scratch)
    except SpecError as error:
        assert error.file == str(scratch)
