"""Theorem 2's applicability is data: certificate.json's ``theorem2.conditions`` are the theorem's conditions.

Before, certificate.py set each ``met`` by looking for an English phrase ("Coulomb", "gravity at the goal")
in Theorem 2's reasons, so rewording a reason flipped a field that CI scripts read. Now the theorem decides
each condition (an id, met, why) and the certificate lists them as they are: any words, any combination.
"""

from __future__ import annotations

import dataclasses

from hypothesis import given, settings
from hypothesis import strategies as st

from certify.certificate import certificate
from certify.theorems import Condition, ConditionId
from tests.conftest import fast_outcome

IDS = ["rest", "gravity", "coulomb", "disturbance", "viscous"]  # the ids certificate.json has always used


def _reworded(c: Condition, words: str) -> Condition:
    return dataclasses.replace(c, why=words if c.why is not None else None)


def test_the_condition_ids_are_the_certificates():
    assert [c.value for c in ConditionId] == IDS
    for name in ("planar3-coulomb", "slotine-li-2link"):
        cert = certificate(fast_outcome(name))
        assert [c["condition"] for c in cert["theorem2"]["conditions"]] == IDS


@settings(max_examples=30, deadline=None)
@given(words=st.text(max_size=40))
def test_rewording_a_reason_does_not_flip_met(words):
    """planar3-coulomb fails rest, Coulomb and disturbance: whatever the words, those stay unmet."""
    out = fast_outcome("planar3-coulomb")
    t2 = out.theorem2
    t2 = dataclasses.replace(t2, conditions=tuple(_reworded(c, words) for c in t2.conditions),
                             reasons=tuple(words for _ in t2.reasons))
    conds = certificate(dataclasses.replace(out, theorem2=t2))["theorem2"]["conditions"]
    assert [(c["condition"], c["met"]) for c in conds] == [
        ("rest", False), ("gravity", None), ("coulomb", False), ("disturbance", False), ("viscous", True)
    ]
    assert [c["why"] for c in conds] == [words, words, words, words, None]


@settings(max_examples=40, deadline=None)
@given(met=st.lists(st.sampled_from([True, False, None]), min_size=5, max_size=5),
       words=st.lists(st.text(max_size=20), min_size=5, max_size=5))
def test_the_certificate_lists_the_conditions_as_decided(met, words):
    """Every combination of met / not met / not evaluated reaches certificate.json as it was decided."""
    out = fast_outcome("slotine-li-2link")
    conditions = tuple(
        Condition(cid, m, None if m is True else w) for cid, m, w in zip(ConditionId, met, words, strict=True)
    )
    t2 = dataclasses.replace(out.theorem2, conditions=conditions)
    section = certificate(dataclasses.replace(out, theorem2=t2))["theorem2"]
    assert [(c["condition"], c["met"], c["why"]) for c in section["conditions"]] == [
        (cid.value, m, None if m is True else w) for cid, m, w in zip(ConditionId, met, words, strict=True)
    ]
    assert section["applicable"] == all(m is True for m in met)
