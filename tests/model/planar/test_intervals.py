"""The planar arm's interval face: its regressor against python-flint (arb), its parameter vertices against
the spec's exact decimals, and its tight Coriolis norm against float evaluations (MATH.md section 2)."""

from __future__ import annotations

import ival
import numpy as np
import pytest
from flint import arb

from certify.model import manipulator_for
from certify.model.planar.regressor import Backend, M_coefficients, angle_tables, dM_coefficients
from certify.model.planar.vertices import parameter_vertices
from tests.conftest import ROOT

ARB = Backend(lambda x: x.cos(), lambda x: x.sin(), lambda x: arb(x))
IV = Backend(ival.cos, ival.sin, lambda x: ival.Interval(float(x), float(x)))


def _flat(nested):
    if isinstance(nested, list):
        return [e for x in nested for e in _flat(x)]
    return [nested]


@pytest.mark.parametrize("seed", range(6))
def test_interval_regressor_contains_arb_and_is_as_tight(seed):
    """Every ival enclosure over a random box contains arb's values at points of the box, and its width is
    within 1 % (+ rounding) of arb's enclosure of the same expression over the same box."""
    rng = np.random.default_rng(seed)
    n = 3
    lo = rng.uniform(-3, 3, n)
    hi = lo + rng.uniform(0, 0.5, n)
    L = [float(x) for x in rng.uniform(0.2, 1.5, n)]
    q_iv = [ival.Interval(np.array([lo[i]]), np.array([hi[i]])) for i in range(n)]
    q_arb = [arb(lo[i]).union(arb(hi[i])) for i in range(n)]
    Liv = [ival.Interval(np.array([x]), np.array([x])) for x in L]
    for coeffs in (M_coefficients, dM_coefficients):
        yi = _flat(coeffs(*angle_tables(q_iv, IV), Liv, IV))
        ya = _flat(coeffs(*angle_tables(q_arb, ARB), [arb(x) for x in L], ARB))
        for _k in range(5):
            qp = rng.uniform(lo, hi)
            yp = _flat(coeffs(*angle_tables([arb(x) for x in qp], ARB), [arb(x) for x in L], ARB))
            for a, p in zip(yi, yp, strict=True):
                assert float(np.min(a.inf)) <= float(p.lower()) + 1e-15
                assert float(p.upper()) <= float(np.max(a.sup)) + 1e-15
        for a, b in zip(yi, ya, strict=True):
            wi = float(np.max(a.sup) - np.min(a.inf))
            wa = float(b.upper() - b.lower())
            assert wi <= 1.01 * wa + 1e-12


def test_parameter_vertices_enclose_the_decimals():
    from fractions import Fraction

    from certify.spec import load_spec

    spec = load_spec(ROOT / "problems" / "slotine-li-2link.yaml")
    pv = parameter_vertices(manipulator_for(spec.robot))
    # link 2: com 0.5196 (not a double), mass in [1.5, 2.5]: hx = m cx at the vertices, enclosing exact values
    hx = [(float(pv.pi.inf[v, 1, 1]), float(pv.pi.sup[v, 1, 1])) for v in range(pv.pi.shape[0])]
    exact = {Fraction(3, 2) * Fraction("0.5196"), Fraction(5, 2) * Fraction("0.5196")}
    for e in exact:
        assert any(Fraction(lo) <= e <= Fraction(hi) for lo, hi in hx)


def test_tight_coriolis_norm_encloses_the_matrices_it_bounds():
    """The rotated, mean-value bound on ||Vm_u(q, x)|| covers the norm at random joint angles of each box
    (parameter vertex and direction fixed), on the three-link problem."""
    from certify.model.planar.trig import TrigBasisVmNorm
    from certify.spec import load_spec

    spec = load_spec(ROOT / "problems" / "planar3-coulomb.yaml")
    arm = manipulator_for(spec.robot)
    ia = arm.enclosures()
    tvn = TrigBasisVmNorm(ia, ia.dpi)
    rng = np.random.default_rng(3)
    M = 64
    qlo = rng.uniform(-2.5, 2.3, (M, 2))
    qhi = qlo + rng.uniform(0.001, 0.3, (M, 2))
    v = rng.integers(0, ia.dpi.shape[0], M)
    x = rng.normal(size=(M, 3))
    bq = tvn.basis(qlo, qhi, [1, 2])
    qc = (qlo + qhi) / 2
    b0 = tvn.basis(qc, qc, [1, 2])
    half = (qhi - qlo) / 2 * (1 + 1e-12)
    ub = tvn.norm_upper(v, x, bq, (b0, half, tvn.derivative_maps([1, 2])))
    # the vertex's parameters in theta-space are not unique (pi-hull); compare in pi-space via the regressor:
    # Vm_u(q, x) = sum_i c_i(q, dpi_v) x_i, evaluated in floats at random q in the box
    fb = Backend(np.cos, np.sin, lambda z: np.float64(z))
    L = [float(l.inf) for l in ia.pv.lengths]
    dpi = (ia.dpi.inf + ia.dpi.sup) / 2
    for m in range(M):
        for _ in range(10):
            q = np.concatenate([[0.0], rng.uniform(qlo[m], qhi[m])])
            dY = np.array(dM_coefficients(*angle_tables(list(q), fb), L, fb))  # (link, p, j, k, l)
            dM = np.einsum("lp,lpjkm->jkm", dpi[v[m]], dY)
            c = 0.5 * (np.einsum("ikj->ijk", dM) + np.einsum("jki->ijk", dM) - np.einsum("kij->ijk", dM))
            Vm = np.einsum("ijk,i->kj", c, x[m])
            assert np.linalg.norm(Vm, 2) <= ub[m] * (1 + 1e-9) + 1e-12




@pytest.mark.parametrize("seed", range(4))
def test_exact_lengths_that_are_not_doubles_keep_their_one_ulp_term(seed):
    """planar3's lengths 0.4 and 0.35 are decimals no double represents: the controller runs the doubles, the
    true arm the decimals. Its unknown part M(q, theta_v) - M_k(q) = Y(q, l) pi_v - Y(q, l_k) pi_k, evaluated
    in arb at 60 digits with the decimals, lies in the exact-length enclosure of a box around q, and the
    one-ulp term it now adds, (Y(q, l) - Y(q, l_k)) pi_k, contains arb's value of that term, which is not 0
    (whether dropping it lets a bound fall below the truth depends on the rounding of the rest: at 1e-17 it
    is below what a float test can see, which is why it is enclosed rather than argued away)."""
    from flint import ctx

    from certify.model.planar.regressor import G_coefficients, absolute_tables
    from certify.spec import load_spec

    arm = manipulator_for(load_spec(ROOT / "problems" / "planar3-coulomb.yaml").robot)
    ia = arm.enclosures()
    assert ia.lengths_exact and ia._ulp is not None
    rng = np.random.default_rng(seed)
    old, ctx.dps = ctx.dps, 60
    try:
        L = [arb("0.4"), arb("0.35"), arb("0.25")]  # the decimals the spec writes
        Lk = [arb(float(x)) for x in (0.4, 0.35, 0.25)]  # the doubles the controller runs
        ball = lambda a, b: arb(float(a)).union(arb(float(b)))  # noqa: E731
        pi_v = [[ball(ia.pv.pi.inf[0, i, p], ia.pv.pi.sup[0, i, p]) for p in range(4)] for i in range(3)]
        pi_k = [[ball(ia.pv.pi_k.inf[i, p], ia.pv.pi_k.sup[i, p]) for p in range(4)] for i in range(3)]
        q = rng.uniform(-2.5, 2.5, 3)
        qa = [arb(float(x)) for x in q]
        Y = M_coefficients(*angle_tables(qa, ARB), L, ARB)
        Yk = M_coefficients(*angle_tables(qa, ARB), Lk, ARB)
        lo, hi = (q - 1e-9)[None, 1:], (q + 1e-9)[None, 1:]  # M does not see q_1
        Mu = ia.M_u(lo, hi)  # (1, V, 3, 3)
        missed = 0
        for k in range(3):
            for m in range(3):
                exact_u = sum((Y[i][p][k][m] * pi_v[i][p] - Yk[i][p][k][m] * pi_k[i][p]
                               for i in range(3) for p in range(4)), arb(0))
                assert float(Mu.inf[0, 0, k, m]) <= float(exact_u.lower())
                assert float(exact_u.upper()) <= float(Mu.sup[0, 0, k, m])
                # the exact term the ulp enclosure stands for
                d = sum(((Y[i][p][k][m] - Yk[i][p][k][m]) * pi_k[i][p] for i in range(3) for p in range(4)),
                        arb(0))
                assert float(ia._ulp["M"].inf[0, 0, k, m]) <= float(d.lower())
                assert float(d.upper()) <= float(ia._ulp["M"].sup[0, 0, k, m])
                missed += d.lower() > 0 or d.upper() < 0
        assert missed  # the term is really there: some entry's difference is nonzero
        # gravity likewise, with the absolute angles
        qg = [arb(float(x)) for x in q]
        Gd = G_coefficients(*absolute_tables(qg, ARB), L, ARB)
        Gdk = G_coefficients(*absolute_tables(qg, ARB), Lk, ARB)
        g_k = ball(ia.pv.g_k.inf, ia.pv.g_k.sup)
        E = ia._ulp["G"]
        for k in range(3):
            d = sum(
                ((Gd[i][p][k] - Gdk[i][p][k]) * g_k * pi_k[i][p] for i in range(3) for p in range(3)), arb(0)
            )
            # (an exact zero comes out of arb as a ball of radius 1e-61: its centre is what must be inside)
            assert float(E.inf[0, 0, k]) <= float(d.mid()) <= float(E.sup[0, 0, k])
    finally:
        ctx.dps = old
