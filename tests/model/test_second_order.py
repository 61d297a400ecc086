"""`certify.model.affine.SecondOrder`: second-order forms enclose, at the same noise symbols, what exact
arithmetic gives on the points they stand for.

Under a `SecondOrder` algebra a form's coefficients are those of the linear symbols eps_0..eps_(d-1) and then
of the products of the tracked ones: ``nu_i = 2 eps_i^2 - 1`` and ``eta_ij = eps_i eps_j`` (i < j). So a point
of a form at eps is ``c + sum_s X_s sigma_s(eps) + E``, with the products' symbols *computed from eps*, not
drawn independently: this file evaluates them so (`_sigma`), in exact rationals (python-flint's arb for cos
and sin), at every vertex of the noise box and at random eps, and checks products, sums, `einsum`, and
`joint_cos_sin`'s second-order expansion against them; also that the remainders shrink as the cube of a
box's size (what the second order is for) and that a wrong-size operand is refused.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from flint import arb, ctx
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.model import affine as A
from certify.model.affine import AffineForm, SecondOrder

from .test_affine import _fr, _noise, _signs

seeds = st.integers(0, 2**32 - 1)


def _sigma(alg: SecondOrder, eps) -> list[Fraction]:
    """Every symbol's value at eps: the linear ones, then nu_i and eta_ij of the tracked ones, exactly."""
    e = [Fraction(float(x)) for x in eps]
    out = list(e)
    f = alg.first_tracked
    for a in range(alg.tracked):
        for b in range(a, alg.tracked):
            i, j = f + a, f + b
            assert alg.slot(i, j) == len(out)
            out.append(2 * e[i] * e[i] - 1 if i == j else e[i] * e[j])
    return out


def _linear(f: AffineForm, sigma) -> np.ndarray:
    c, X, _ = f._full()
    v = _fr(c)
    if X is not None:
        for s, x in enumerate(sigma):
            v = v + _fr(X[s]) * x
    return v


def _point(f, sigma, rng):
    if not isinstance(f, AffineForm):
        return _fr(f)
    _, _, e = f._full()
    return _linear(f, sigma) + _fr(e) * _fr(_signs(rng, e.shape))


def _encloses(out: AffineForm, sigma, value, what=""):
    c, _, e = out._full()
    assert np.all(np.isfinite(c)) and np.all(np.isfinite(e)), what
    gap = np.broadcast_to(np.asarray(value - _linear(out, sigma), dtype=object), out.shape)
    bad = [(k, float(abs(gap[k])), float(e[k])) for k in np.ndindex(out.shape)
           if abs(gap[k]) > Fraction(float(e[k]))]
    assert not bad, (what, bad[:4])


def _form(rng, shape, alg: SecondOrder, kind: str, scale: float = 1.0):
    """A second-order form: centre, every coefficient (the products' ones smaller, as on a small box),
    remainder; ``ball``: no coefficients; ``float``: an array."""
    mag = 10.0 ** rng.uniform(-3, 3, shape)
    c = rng.normal(size=shape) * mag
    if kind == "float":
        return c
    e = np.abs(rng.normal(size=shape)) * mag * 1e-3 * (rng.random(shape) < 0.7)
    if kind == "ball":
        return AffineForm(c, None, e)
    X = rng.normal(size=(alg.size,) + shape) * mag * scale
    X[alg.linear:] *= scale
    X = np.where(rng.random(X.shape) < 0.15, 0.0, X)
    return AffineForm(c, X, e)


ALGEBRAS = [(1, 1), (2, 2), (3, 2), (4, 4), (3, 0)]  # (linear symbols, tracked ones)


@settings(max_examples=80, deadline=None)
@given(seeds, st.sampled_from(ALGEBRAS), st.sampled_from(["*", "+", "-", "r*"]),
       st.sampled_from(["form", "ball", "float"]), st.sampled_from([(2, 3), (1, 3), (3,)]))
def test_products_and_sums_enclose_the_points(seed, dims, op, kb, bshape):
    rng = np.random.default_rng(seed)
    alg = SecondOrder(*dims)
    a = _form(rng, (2, 3), alg, "form", 10.0 ** rng.uniform(-3, 0))
    b = _form(rng, bshape, alg, kb, 10.0 ** rng.uniform(-3, 0))
    ops = {"*": lambda x, y: x * y, "+": lambda x, y: x + y, "-": lambda x, y: x - y,
           "r*": lambda x, y: y * x}
    with A.second_order(alg):
        out = ops[op](a, b)
    for eps in _noise(rng, alg.linear, 6):
        s = _sigma(alg, eps)
        _encloses(out, s, ops[op](_point(a, s, rng), _point(b, s, rng)), (op, dims, kb))


EINSUMS = {"...ij,...jk->...ik": ((2, 3), (3, 2)), "...ij,...j->...i": ((3, 3), (3,)),
           "...x,...x->...": ((6,), (6,)), "...fxy,...fby->...fbx": ((2, 3, 3), (2, 2, 3))}


@settings(max_examples=60, deadline=None)
@given(seeds, st.sampled_from(sorted(EINSUMS)), st.sampled_from(ALGEBRAS), st.sampled_from(["form", "ball"]),
       st.booleans())
def test_einsum_encloses_the_points(seed, spec, dims, kb, batch):
    rng = np.random.default_rng(seed)
    alg = SecondOrder(*dims)
    sa, sb = EINSUMS[spec]
    lead = (2,) if batch else ()
    a = _form(rng, lead + sa, alg, "form", 10.0 ** rng.uniform(-3, 0))
    b = _form(rng, sb, alg, kb, 10.0 ** rng.uniform(-3, 0))
    with A.second_order(alg):
        out = A.einsum(spec, a, b)
    for eps in _noise(rng, alg.linear, 4):
        s = _sigma(alg, eps)
        value = np.asarray(np.einsum(spec, _point(a, s, rng), _point(b, s, rng)), dtype=object)
        _encloses(out, s, value, (spec, dims, kb))


@settings(max_examples=60, deadline=None)
@given(seeds, st.sampled_from([(1, 1), (3, 2), (4, 4)]))
def test_joint_cos_sin_in_second_order_hold_cos_and_sin(seed, dims):
    """``cos q``, ``sin q`` for ``q = q0 + r eps_j`` against arb at 200 bits (q0 up to 1e3, radii 1e-8 to
    1.5: the wide ones fall back to the ball), the products' symbols at their values."""
    rng = np.random.default_rng(seed)
    alg = SecondOrder(*dims)
    N, n = 2, 4
    q0 = rng.uniform(-7, 7, (N, n)) * np.where(rng.random((N, n)) < 0.2, 150.0, 1.0)
    r = 10.0 ** rng.uniform(-8, 0.2, (N, n))
    tracked = list(range(alg.first_tracked, alg.linear))
    symbols = [int(rng.choice(tracked)) if rng.random() < 0.8 else None for _ in range(n)]
    with A.second_order(alg):
        co, si = A.joint_cos_sin(q0, r, symbols, alg.linear)
    with ctx.workprec(200):
        for eps in _noise(rng, alg.linear, 4) + [np.zeros(alg.linear)]:
            s = _sigma(alg, eps)
            for f, fn in ((co, "cos"), (si, "sin")):
                c, X, e = f._full()
                for i in range(N):
                    for j in range(n):
                        q = arb(float(q0[i, j]))
                        if symbols[j] is not None:
                            q += arb(float(r[i, j])) * arb(float(eps[symbols[j]]))
                        exact = q.cos() if fn == "cos" else q.sin()
                        lin = arb(float(c[i, j]))
                        for k, x in enumerate(s):
                            lin += arb(float(X[k, i, j])) * arb(x.numerator) / arb(x.denominator)
                        assert (exact - lin).abs_upper() <= arb(float(e[i, j])), (fn, i, j)


def test_the_remainder_of_a_product_of_rotations_shrinks_as_the_cube():
    """cos(q1) cos(q2) sin(q1 + q2)-like products on boxes of half-width r: the remainder falls about 8x
    when r halves (first-order forms: 4x), and is far below the first-order forms' at r = 0.05."""
    q0 = np.array([[0.7, -1.2]])
    alg = SecondOrder(2, 2)

    def rem(r, order):
        rr = np.full((1, 2), r)
        with A.second_order(alg if order else None):
            co, si = A.joint_cos_sin(q0, rr, [0, 1], 2)
            x = co[:, 0] * co[:, 1] * (si[:, 0] * co[:, 1] + co[:, 0] * si[:, 1])
        return float(np.max(x.e))

    ratios = [rem(r, True) / rem(r / 2, True) for r in (0.1, 0.05)]
    assert all(6.0 < q < 9.0 for q in ratios), ratios
    assert rem(0.05, True) < rem(0.05, False) / 20


def test_a_form_of_another_size_is_refused():
    alg = SecondOrder(3, 2)
    a = AffineForm(np.ones(2), np.ones((alg.size, 2)), np.zeros(2))
    b = AffineForm(np.ones(2), np.ones((3, 2)), np.zeros(2))
    with A.second_order(alg), pytest.raises(ValueError, match="second-order"):
        a * b


@pytest.mark.parametrize("sym", [0, 3])
def test_a_joint_on_an_untracked_or_missing_symbol_is_refused(sym):
    """A joint's quadratic term needs its own pair slot: a symbol before the tracked ones (0 of SecondOrder(3,
    2)) or past the linear ones (3, which would land in a pair's slot) is refused."""
    alg = SecondOrder(3, 2)
    with A.second_order(alg), pytest.raises(ValueError, match="tracked symbols"):
        A.joint_cos_sin(np.zeros((1, 1)), np.full((1, 1), 0.1), [sym], alg.linear)
