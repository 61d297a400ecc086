"""No inequality of a proof is decided on a non-finite number (MATH.md section 8.5).

A gravity of 1e200 once made g_u overflow, xi0 and r1 became -inf and Theorem 1 "held". Whatever number of
the Lemma or of the constants is poisoned with inf, -inf or NaN, the Theorems say "not proven" and name it;
the structural infinities (xi2 = 0 gives r2 = inf, no joint limits give an unbounded region) still prove.
"""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.bounds.constants import Betas
from certify.theorems import Lemma, asymptotic, theorem1
from tests.conftest import fast_outcome

POISON = st.sampled_from([math.inf, -math.inf, math.nan, 1e308 * 10])
LEMMA_FIELDS = ["s3", "lambda2", "xi0", "xi1", "xi2", "lambda_L", "lambda_U", "rho", "kp_min", "kp_max"]
BETAS = ["beta0", "beta1", "beta2", "beta3", "beta4"]


def _lemma(xi0=1.0, xi1=3.0, xi2=1.0, lam_L=0.5, lam_U=2.0, kp_min=4.0) -> Lemma:
    return Lemma(1.0, 10.0, 1.0, Betas(1.0, 0, 0, 0, 0, 0), xi0, xi1, xi2, lam_L, lam_U,
                 math.sqrt(lam_L / lam_U) * (1 - 1e-15), kp_min, kp_min, 1.0, 1.0)


def test_the_healthy_lemma_holds():
    u = theorem1(_lemma(), math.inf, 1.0, 0.1)
    assert u.holds and u.initial_error_covered


@settings(max_examples=80, deadline=None)
@given(field=st.sampled_from(LEMMA_FIELDS + BETAS + ["m1", "initial_error"]), bad=POISON,
       radius=st.sampled_from([math.inf, 10.0]))
def test_a_poisoned_number_never_holds(field, bad, radius):
    lem, m1, e0 = _lemma(), 1.0, 0.1
    if field in BETAS:
        lem = dataclasses.replace(lem, betas=dataclasses.replace(lem.betas, **{field: bad}))
    elif field == "m1":
        m1 = bad
    elif field == "initial_error":
        e0 = bad
    else:
        lem = dataclasses.replace(lem, **{field: bad})
    u = theorem1(lem, radius, m1, e0)
    assert not u.holds and not u.initial_error_covered
    assert u.reasons and ("not a finite number" in u.reasons[0] or "<= 0" in u.reasons[0]
                          or "no real roots" in u.reasons[0]), u.reasons


def test_xi2_zero_is_a_structural_infinity_and_still_proves():
    u = theorem1(_lemma(xi2=0.0), math.inf, 1.0, 0.1)
    assert u.holds and u.r2 == math.inf and u.region_y == math.inf


def test_outward_rounding_keeps_huge_but_finite_roots_sound():
    """ival encloses an overflowing product as [max double, inf]: the roots' safe ends stay valid."""
    u = theorem1(_lemma(xi0=1e300, xi1=1e300, xi2=1e-300), math.inf, 1.0, 0.0)
    assert u.holds and 1.0 <= u.r1 <= 2.0 and u.r2 > 1e300  # true roots ~1 and ~1e600


def test_an_overflowing_level_is_not_proven():
    lem = dataclasses.replace(_lemma(xi0=1e200, xi1=1e100, xi2=1e-300), lambda_U=1e300)
    u = theorem1(lem, math.inf, 1.0, 0.0)
    assert not u.holds and "not a finite number" in u.reasons[0]


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(["m3", "L_g", "c_u", "c_u_prime", "m1"]), bad=POISON)
def test_theorem2_never_stable_on_a_poisoned_constant(name, bad):
    out = fast_outcome("slotine-li-2link")
    c = out.constants
    c = dataclasses.replace(c, **{name: dataclasses.replace(getattr(c, name), bound=bad)})
    a = asymptotic(c, out.design.lemma, c.rest_radius, out.design.ultimate.level)
    assert not a.stable and a.reason


def test_theorem2_names_lambda_L_when_m1_is_not_proven_positive():
    out = fast_outcome("slotine-li-2link")
    lem = dataclasses.replace(out.design.lemma, lambda_L=-0.01)
    a = asymptotic(out.constants, lem, out.constants.rest_radius, out.design.ultimate.level)
    assert not a.stable and a.reason.startswith("lambda_L = ") and "m1" in a.reason


@pytest.mark.parametrize("name", ["g_u", "c_u", "m3", "lambda3"])
def test_an_infinite_constant_gives_no_certificate_end_to_end(name):
    """The pipeline's own evaluation of a design on constants with one infinite bound."""
    from certify.synthesis import evaluate_design

    out = fast_outcome("planar2-payload")
    c = out.constants
    c = dataclasses.replace(c, **{name: dataclasses.replace(getattr(c, name), bound=math.inf)})
    d = evaluate_design(c, out.design.alpha, out.design.Kp, out.design.Kv, out.spec.initial_error,
                        out.spec.controller.limits, "given")
    assert not d.ok and not d.ultimate.holds
    assert "not a finite number" in d.ultimate.reasons[0] or "<= 0" in d.ultimate.reasons[0]
