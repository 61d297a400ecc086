"""The soundness checks are not vacuous: the same code that passes on the reported constants finds a
violation as soon as one constant is made too optimistic.

For each case a copy of the outcome's constants (or of the Lemma's numbers) gets one value deliberately
wrong — a sup shrunk by 10 %, the inf m1 enlarged by 10 %, ... — and the plain seeded version of the
inequality sampler (`tests.bounds.sampler.worst`, the very check functions the hypothesis tests call) must
report a relative excess above the sampling slack, while on the true constants it reports none.
"""

from __future__ import annotations

import dataclasses

import pytest

from certify.bounds import Bound

from .sampler import REL, Problem, worst

COUNT = 4000  # seeded states per check


def _scaled(b: Bound, factor: float) -> Bound:
    """``factor`` times the SAMPLED value, as both ends: for factor < 1 certainly below the true sup (the
    sampled value is a lower estimate of it), even if ``bound`` is a looser rigorous enclosure."""
    return dataclasses.replace(b, sampled=b.sampled * factor, bound=b.sampled * factor, rigorous=False)


def _constant(name: str, factor: float):
    def make(P: Problem) -> Problem:
        return P.with_constants(**{name: _scaled(getattr(P.constants, name), factor)})

    make.value = lambda P: getattr(P.constants, name).sampled  # what must be non-zero for the case to bite
    return make


def _lemma(factor: float, *fields: str, betas: bool = False):
    def make(P: Problem) -> Problem:
        if betas:
            b = P.lemma.betas
            return P.with_lemma(betas=dataclasses.replace(b, **{f: factor * getattr(b, f) for f in fields}))
        return P.with_lemma(**{f: factor * getattr(P.lemma, f) for f in fields})

    make.value = lambda P: 1.0
    return make


def _plane(factor: float, *fields: str):
    def make(P: Problem) -> Problem:
        pl = P.lemma.plane
        return P.with_lemma(plane=dataclasses.replace(pl, **{f: factor * getattr(pl, f) for f in fields}))

    make.value = lambda P: 1.0 if P.lemma is not None and P.lemma.plane is not None else 0.0
    return make


def _shifted(factor: float, *fields: str):
    """`_plane`'s change, for the shifted function's checks (which read the plane's coefficients too): they
    exist only where the Lemma carries c_k."""
    make = _plane(factor, *fields)
    plane_value = make.value
    make.value = lambda P: plane_value(P) if P.lemma.c_k is not None else 0.0
    return make


_MODEL_ERROR = ("m3", "lambda3", "v_d", "c_u", "c_u_prime", "f_d", "g0")


def _rest(factor: float):
    def make(P: Problem) -> Problem:
        return dataclasses.replace(P, rest=(factor * P.rest[0], P.rest[1]))

    make.value = lambda P: 1.0 if P.rest is not None else 0.0
    return make


# (id, sampler group, inequality, how to break it)
CASES = [
    ("m1 enlarged 10%", "inertia", "m1", _constant("m1", 1.1)),
    ("m2 shrunk 10%", "inertia", "m2", _constant("m2", 0.9)),
    ("m3 shrunk 10%", "inertia", "m3", _constant("m3", 0.9)),
    ("c_u shrunk 10%", "coriolis", "c_u", _constant("c_u", 0.9)),
    ("c'_u shrunk 10%", "coriolis", "c_u_prime", _constant("c_u_prime", 0.9)),
    ("g_u shrunk 10%", "gravity", "g_u", _constant("g_u", 0.9)),
    ("L_g shrunk 10%", "gravity", "L_g", _constant("L_g", 0.9)),
    ("v_d shrunk 10%", "trajectory", "v_d", _constant("v_d", 0.9)),
    ("lambda3 shrunk 10%", "trajectory", "lambda3", _constant("lambda3", 0.9)),
    # the Lemma's numbers: (13) is a chain of triangle inequalities, tight only on thin sets, so halving
    # the betas is what a few thousand random states reliably see on every problem
    ("13a betas halved", "lemma13", "13a", _lemma(0.5, "beta0", "beta1", "beta2", betas=True)),
    ("13b betas halved", "lemma13", "13b", _lemma(0.5, "beta3", "beta4", betas=True)),
    ("lambda_U shrunk 10%", "lyapunov", "16a_upper", _lemma(0.9, "lambda_U")),
    # (16b) inherits (13)'s slack, and more at the large alphas the synthesis now picks (lambda2 m3 grows as
    # alpha^2): the worst sampled state sits 8-59 % inside it (measured at the true xi1: -0.08 on the Pelican,
    # -0.12 on planar2-payload, -0.38 on planar3-coulomb, -0.59 on slotine-li-2link), so 50 % is not always
    # seen; doubling xi1 is (excess 0.026 on slotine-li-2link, 0.047 on planar2-payload, >= 0.13 elsewhere)
    ("xi1 doubled", "lyapunov", "16b", _lemma(2.0, "xi1")),
    ("xi0 dropped", "lyapunov", "16b", _lemma(0.0, "xi0")),
    # at rest too, at the new alphas: slotine-li-2link's worst state sits 70 % inside (excess -0.70 at the
    # true xi1*, -0.27 at 1.5, +0.045 at 2; the other Slotine-Li problems +0.42 and +0.48 at 2)
    ("xi1* doubled", "rest", "16b_rest", _rest(2.0)),
    # the plane bound and W's: their model-error part is (13)'s chain again, so it is halved as the betas are
    ("plane: model error halved", "lyapunov", "16b_plane", _plane(0.5, *_MODEL_ERROR)),
    ("plane: damping enlarged 25%", "lyapunov", "16b_plane", _plane(1.25, "kp", "kv")),
    ("W: model error halved", "lyapunov", "Wdot", _plane(0.5, *_MODEL_ERROR)),
    ("V*_U: m2 shrunk 10%", "lyapunov", "V_U", _plane(0.9, "m2", "kp_top")),
    # the shifted function at b = alpha / 2: the same model error, and its damping b k e^2 + (kv + ...) z^2
    ("shifted: model error halved", "lyapunov", "shifted_0.5", _shifted(0.5, *_MODEL_ERROR)),
    ("shifted: damping enlarged 25%", "lyapunov", "shifted_0.5", _shifted(1.25, "kp", "kv")),
    ("V_bU: m2 shrunk 10%", "lyapunov", "shifted_0.5_U", _shifted(0.9, "m2", "kp_top")),
]


# (problem, case) -> why the case cannot bite there (measured; every other case runs on every problem)
LOOSE = {
    ("panda-payload", "13b betas halved"):
        "on the Panda (13b) holds with its betas halved at all 4,000 seeded states (worst excess -0.041): "
        "its chain of triangle inequalities is loose by more than 2x there",
    ("pelican-payload", "13b betas halved"):
        "on the Pelican (13b) holds with its betas halved at all 4,000 seeded states (worst excess -0.06; "
        "-0.53 at the true betas, +0.57 at 0.3 of them): at its alpha of 35, beta4 = c_u k_alpha counts the "
        "whole ||y|| as joint speed, which S and alpha E seldom both reach",
    ("pelican-payload", "shifted: model error halved"):
        "on the Pelican the shifted function's bound holds with its model error halved at all 4,000 seeded "
        "states (worst excess -0.003 at b = alpha / 2, 0.007 at 3 alpha / 4): its 1 kg payload's share of "
        "the bound is small beside the damping terms, and the damping case catches a wrong bound there",
}

_TRUE: dict[tuple[str, str], dict] = {}


def _worst_true(P: Problem, group: str):
    """The sampler on the reported constants (computed once: several cases share a group)."""
    key = (P.name, group)
    if key not in _TRUE:
        _TRUE[key] = worst(P, group, seed=0, count=COUNT)
    return _TRUE[key]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_the_sampler_catches_a_too_optimistic_constant(problem_case: Problem, case):
    label, group, inequality, make = case
    P = problem_case
    if (P.name, label) in LOOSE:
        pytest.skip(LOOSE[P.name, label])
    if P.lemma is None and group in ("lemma13", "lyapunov", "rest"):
        pytest.skip("no design")
    if group == "trajectory" and not P.traj.explicit:
        pytest.skip("a 'bounds' trajectory has nothing to sample")
    if make.value(P) == 0.0:
        pytest.skip(f"{label}: nothing to shrink on {P.name} (the constant is 0 or the case does not apply)")
    true = _worst_true(P, group)[inequality]
    assert true.holds, f"{P.name}: {inequality} violated on the reported constants: {true}"
    broken = worst(make(P), group, seed=0, count=COUNT)[inequality]
    assert broken.excess > REL, (
        f"{P.name}, {label}: the sampler did not notice (worst excess {broken.excess:.3g})"
    )
