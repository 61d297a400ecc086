"""Affine arithmetic on NumPy arrays: Taylor forms of first (or second) order with an enclosed remainder, for
enclosures of sums of products over joint boxes (`certify.model.spatial.intervals`).

An `AffineForm` ``(c, X, e)`` stands for the set of arrays ``c + sum_i X[i] eps_i + E`` over every noise
symbol ``eps_i in [-1, 1]`` and every ``|E| <= e`` entrywise (Comba & Stolfi, "Affine arithmetic and its
applications to computer graphics", SIBGRAPI 1993; de Figueiredo & Stolfi, *Numerical Algorithms* 37,
2004). Here the noise symbols are the joints of a box, ``q_j = q0_j + r_j eps_j``: the linear dependence of
every intermediate quantity on each joint is carried exactly, so large terms that cancel in the dynamics
(the base-frame moment arms of a chain) cancel in the form too, and only what is nonlinear goes into e.
A product's remainder is ``s_x s_y + (|c_x| + s_x) e_y + (|c_y| + s_y) e_x + e_x e_y`` with ``s = sum_i
|X_i|``: second order in the box's size, where an interval enclosure's excess is first order.

Second-order forms (`SecondOrder`, switched on for a block by `second_order`): the products of noise
symbols become symbols of their own, so a product's remainder is third order in the box's size.

Rounding: centres and coefficients are computed in floating point, as the float code computes them, and
every rounding error goes into e: ``|fl(sum_k a_k b_k) - sum_k a_k b_k| <= gamma_K sum_k |a_k b_k|`` for
any summation order of K products (``gamma_K = K u / (1 - K u)``, u = 2^-53; Higham, *Accuracy and
Stability of Numerical Algorithms*, 2nd ed., section 3.1). The remainder is itself computed in floating
point and enlarged by a relative 2^-40 (far above its few dozen roundings) plus an absolute 2^-1000
(underflow). So every form encloses its quantity in exact arithmetic. With no noise symbols (``X`` is
None) a form is a midpoint-radius interval (a "ball"; Rump, "Fast and parallel interval arithmetic", BIT
39, 1999).

Non-finite numbers never produce a finite bound: `AffineForm.interval` turns a form with a non-finite
number into the whole real line.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Callable
from dataclasses import dataclass

import ival
import numpy as np

__all__ = ["AffineForm", "SecondOrder", "second_order", "constant", "from_interval", "einsum", "stack",
           "concatenate", "joint_cos_sin", "round_up"]

_U = 2.0**-53
_GROW = 1.0 + 2.0**-40
_TINY = 2.0**-1000


def round_up(e: np.ndarray) -> np.ndarray:
    """A float sum of nonnegative terms (a remainder) enlarged past its own roundings (module docstring)."""
    return e * _GROW + _TINY


_up = round_up


def _key(key) -> tuple:
    return key if isinstance(key, tuple) else (key,)


@dataclass(frozen=True)
class SecondOrder:
    """The symbols of second-order forms: ``linear`` noise symbols eps_0..eps_(linear-1), of which the last
    ``tracked`` ones also have their products as symbols of their own, one slot each after the linear ones:
    ``nu_i = 2 eps_i^2 - 1`` for a tracked symbol with itself and ``eta_ij = eps_i eps_j`` (i < j) for two of
    them, each again in [-1, 1]. A product of two forms then keeps its quadratic part in the tracked symbols
    exactly (terms that cancel across a sum of products cancel), and only what is third order or involves an
    untracked symbol twice goes into the remainder: on a box of half-width r, the remainder is O(r^3) where a
    first-order form's is O(r^2) (measured on the PUMA 560's Christoffel symbols at r = 0.05: the second-order
    part is 2-3 % of the norm, the first-order forms' remainder 55-110 %). The spatial interval face tracks
    every symbol (its joints' and its mass symbols'); `joint_cos_sin` needs a joint's symbol to be tracked."""

    linear: int
    tracked: int

    @property
    def first_tracked(self) -> int:
        return self.linear - self.tracked

    @property
    def size(self) -> int:
        """How many coefficients a form carries: the linear symbols and the tracked ones' pairs."""
        return self.linear + self.tracked * (self.tracked + 1) // 2

    def slot(self, i: int, j: int) -> int:
        """The slot of eps_i eps_j (i <= j, both tracked, counted among all linear symbols)."""
        a, b = i - self.first_tracked, j - self.first_tracked
        J = self.tracked
        return self.linear + a * J - a * (a - 1) // 2 + (b - a)

    def split(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The coefficients of the untracked symbols, of the tracked ones, of the pairs."""
        f = self.first_tracked
        return X[:f], X[f:self.linear], X[self.linear:]


_ORDER: contextvars.ContextVar[SecondOrder | None] = contextvars.ContextVar("second_order", default=None)


@contextlib.contextmanager
def second_order(algebra: SecondOrder | None):
    """Within this block, products of forms with ``algebra.size`` coefficients follow `SecondOrder`'s
    rule (with None: the first-order rule, as outside)."""
    token = _ORDER.set(algebra)
    try:
        yield
    finally:
        _ORDER.reset(token)


def _algebra(*Xs) -> SecondOrder | None:
    """The active second-order algebra if every coefficient array given (not None) has its size."""
    alg = _ORDER.get()
    if alg is None:
        return None
    sizes = {np.shape(X)[0] for X in Xs if X is not None}
    if not sizes:
        return None
    if sizes != {alg.size}:
        raise ValueError(f"forms with {sorted(sizes)} coefficients under a second-order algebra of "
                         f"{alg.size}")
    return alg


def _pairs(alg: SecondOrder) -> tuple[list[tuple[int, int, int]], list[tuple[int, int]]]:
    """(i, j, slot) of every tracked pair i < j (indices among the tracked), and (i, slot) of every one."""
    f = alg.first_tracked
    off = [(a, b, alg.slot(f + a, f + b)) for a in range(alg.tracked) for b in range(a + 1, alg.tracked)]
    diag = [(a, alg.slot(f + a, f + a)) for a in range(alg.tracked)]
    return off, diag


def _parts(alg: SecondOrder, X: np.ndarray):
    """The tracked symbols' coefficients and the spreads (sums of magnitudes) of the untracked symbols', the
    tracked ones' and the pairs' (unrounded: each is used in a sum of nonnegative terms, rounded up)."""
    m, j, q = alg.split(X)
    return j, np.sum(np.abs(m), axis=0), np.sum(np.abs(j), axis=0), np.sum(np.abs(q), axis=0)


def _place_pairs(alg: SecondOrder, X: np.ndarray, c, pair: Callable[[int, int], np.ndarray]):
    """Add the products of tracked terms, ``pair(i, j)`` for the terms of tracked symbols i of the one
    operand and j of the other, to their slots of X (in place) and to the centre c (eps_i^2 = (1 + nu_i) / 2:
    half of each square to the centre, half to nu_i's slot); returns the new centre."""
    off, diag = _pairs(alg)
    for i, j, slot in off:
        X[slot] = X[slot] + (pair(i, j) + pair(j, i))
    for i, slot in diag:
        half = pair(i, i) * 0.5
        X[slot] = X[slot] + half
        c = c + half
    return c


@dataclass(frozen=True)
class AffineForm:
    """Arrays of affine forms: centre c (shape S), coefficients X (d, *S) of the d noise symbols (None: no
    noise symbol), remainder e >= 0 (shape S). NumPy broadcasting applies across forms."""

    c: np.ndarray
    X: np.ndarray | None
    e: np.ndarray

    __array_ufunc__ = None  # ndarray (op) form: NumPy defers to the form's reflected operator

    @property
    def shape(self) -> tuple[int, ...]:
        shapes = [np.shape(self.c), np.shape(self.e)]
        if self.X is not None:
            shapes.append(np.shape(self.X)[1:])
        return np.broadcast_shapes(*shapes)

    @property
    def spread(self) -> np.ndarray | float:
        """``sum_i |X_i|``: the range of the linear part (rounded up)."""
        return 0.0 if self.X is None else _up(np.sum(np.abs(self.X), axis=0))

    def _full(self):
        shape = self.shape
        X = None if self.X is None else np.broadcast_to(_lift(self.X, 1 + len(shape)),
                                                        (np.shape(self.X)[0],) + shape)
        return np.broadcast_to(self.c, shape), X, np.broadcast_to(self.e, shape)

    def __getitem__(self, key) -> AffineForm:
        c, X, e = self._full()
        k = _key(key)
        return AffineForm(c[k], None if X is None else X[(slice(None),) + k], e[k])

    def swapaxes(self, a: int, b: int) -> AffineForm:
        if a < 0 and b < 0:
            c, X, e = self._full()
            return AffineForm(np.swapaxes(c, a, b), None if X is None else np.swapaxes(X, a, b),
                              np.swapaxes(e, a, b))
        raise ValueError("swapaxes takes trailing (negative) axes")

    def transpose_last(self, order: tuple[int, ...]) -> AffineForm:
        """Permute the last len(order) axes (order relative to them)."""
        c, X, e = self._full()
        k = len(order)
        lead = c.ndim - k

        def perm(nd):
            base = nd - k
            return tuple(range(base)) + tuple(base + o for o in order)

        return AffineForm(np.transpose(c, perm(c.ndim)), None if X is None else np.transpose(X, perm(X.ndim)),
                          np.transpose(e, perm(e.ndim))) if lead >= 0 else self

    def __neg__(self) -> AffineForm:
        return AffineForm(-np.asarray(self.c), None if self.X is None else -self.X, self.e)

    def __add__(self, other) -> AffineForm:
        me, o = _lifted(self, _as_form(other))
        return me._add(o)

    def _add(self, o: AffineForm) -> AffineForm:
        c = self.c + o.c
        X = _add_x(self.X, o.X)
        err = 2 * _U * (np.abs(c) + (0.0 if X is None else np.sum(np.abs(X), axis=0)))
        return AffineForm(c, X, _up(self.e + o.e + err))

    __radd__ = __add__

    def __sub__(self, other) -> AffineForm:
        return self + (-_as_form(other))

    def __rsub__(self, other) -> AffineForm:
        return _as_form(other) + (-self)

    def __mul__(self, other) -> AffineForm:
        me, o = _lifted(self, _as_form(other))
        return me._mul(o)

    def _mul(self, o: AffineForm) -> AffineForm:
        alg = _algebra(self.X, o.X)
        if alg is not None and self.X is not None and o.X is not None:
            return _mul2(self, o, alg)
        ac, bc = np.abs(self.c), np.abs(o.c)
        sa, sb = self.spread, o.spread
        c = self.c * o.c
        X = _add_x(None if o.X is None else self.c * o.X, None if self.X is None else o.c * self.X)
        nonlinear = sa * sb + (ac + sa) * o.e + (bc + sb) * self.e + self.e * o.e
        rounding = 4 * _U * (ac * bc + ac * sb + sa * bc)
        return AffineForm(c, X, _up(nonlinear + rounding))

    __rmul__ = __mul__

    def mag(self) -> np.ndarray:
        """Upper bounds of ``|x|`` over each form."""
        return _up(np.abs(self.c) + self.spread + self.e)

    def interval(self) -> ival.Interval:
        """The range of each form as `ival` intervals, outward (the whole line where not finite)."""
        c, _, _ = self._full()
        rad = np.broadcast_to(_up(self.spread + self.e), c.shape)
        lo = np.nextafter(np.nextafter(c - rad, -np.inf), -np.inf)
        hi = np.nextafter(np.nextafter(c + rad, np.inf), np.inf)
        bad = ~(np.isfinite(c) & np.isfinite(rad))
        return ival.Interval(np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi))


def _mul2(a: AffineForm, b: AffineForm, alg: SecondOrder) -> AffineForm:
    """The second-order product (`SecondOrder`): with x = c_x + sum X_s sigma_s + E_x, the products of two
    tracked symbols' terms go to their pair's slot (eps_i^2 = (1 + nu_i) / 2: half to the centre), and into
    the remainder: pairs that involve an untracked symbol, every product with a pair's term (third order and
    up), the remainders' products, and every rounding (sums of nonnegative terms, rounded up at the end)."""
    ac, bc = np.abs(a.c), np.abs(b.c)
    aj, s_am, s_aj, s_aq = _parts(alg, a.X)
    bj, s_bm, s_bj, s_bq = _parts(alg, b.X)
    sa, sb = s_am + s_aj + s_aq, s_bm + s_bj + s_bq
    X = a.c * b.X + b.c * a.X
    c = _place_pairs(alg, X, a.c * b.c, lambda i, j: aj[i] * bj[j])
    nonlinear = (s_am * (s_bm + s_bj) + s_aj * s_bm  # pairs with an untracked symbol
                 + s_aq * sb + (s_am + s_aj) * s_bq  # a pair's term times anything
                 + (ac + sa) * b.e + (bc + sb) * a.e + a.e * b.e)
    # each coefficient a few roundings (products, up to J + 2 additions per slot), the centre likewise
    rounding = (4 + alg.tracked) * _U * (ac * bc + ac * sb + sa * bc + 2 * s_aj * s_bj)
    return AffineForm(c, X, _up(nonlinear + rounding))


def _add_x(a: np.ndarray | None, b: np.ndarray | None) -> np.ndarray | None:
    if a is None:
        return b
    if b is None:
        return a
    nd = max(a.ndim, b.ndim)
    return _lift(a, nd) + _lift(b, nd)


def _lift(X: np.ndarray | None, ndim: int) -> np.ndarray | None:
    """Coefficients (d, *S) with size-1 data axes inserted after the noise axis up to ``ndim`` axes in all:
    NumPy aligns shapes from the right, and the noise axis must never meet a data axis."""
    if X is None or X.ndim >= ndim:
        return X
    return X.reshape((X.shape[0],) + (1,) * (ndim - X.ndim) + X.shape[1:])


def _lifted(a: AffineForm, b: AffineForm) -> tuple[AffineForm, AffineForm]:
    """Both forms with coefficients of as many data axes as the larger of the two."""
    nd = 1 + max(len(a.shape), len(b.shape))
    return AffineForm(a.c, _lift(a.X, nd), a.e), AffineForm(b.c, _lift(b.X, nd), b.e)


def constant(x: np.ndarray | float, e: np.ndarray | float = 0.0) -> AffineForm:
    """A form with no noise symbol: the floats x (exactly, e = 0) or a ball of radius e around them."""
    c = np.asarray(x, float)
    return AffineForm(c, None, np.broadcast_to(np.asarray(e, float), c.shape))


def _as_form(x) -> AffineForm:
    return x if isinstance(x, AffineForm) else constant(x)


def from_interval(x: ival.Interval) -> AffineForm:
    """A ball around each interval ``[inf, sup]`` (no noise symbol)."""
    lo, hi = np.asarray(x.inf, float), np.asarray(x.sup, float)
    c = lo + (hi - lo) / 2
    r = np.maximum(hi - c, c - lo)
    return AffineForm(c, None, _up(r + 2 * _U * np.abs(c)))


def _terms(spec: str, shapes: list[tuple[int, ...]]) -> int:
    """How many products each output entry of ``einsum(spec)`` sums (the contracted indices' sizes)."""
    inputs, output = spec.replace("...", "").split("->")
    sizes: dict[str, int] = {}
    for letters, shape in zip(inputs.split(","), shapes, strict=True):
        for letter, size in zip(letters, shape[len(shape) - len(letters):], strict=True):
            sizes[letter] = max(sizes.get(letter, 1), size)
    K = 1
    for letter, size in sizes.items():
        if letter not in output:
            K *= size
    return K


def einsum(spec: str, a, b) -> AffineForm:
    """``np.einsum(spec, a, b)`` for two operands (forms or float arrays; ``spec`` with a leading ``...``
    on every term), enclosed (module docstring)."""
    A, B = _as_form(a), _as_form(b)
    # the noise axis must stay before every ellipsis axis: lift each operand's coefficients to as many
    # ellipsis axes as the other has (the subscripted axes are the trailing ones)
    letters = spec.replace("...", "").split("->")[0].split(",")
    ell = max(len(A.shape) - len(letters[0]), len(B.shape) - len(letters[1]), 0)
    A = AffineForm(A.c, _lift(A.X, 1 + ell + len(letters[0])), A.e)
    B = AffineForm(B.c, _lift(B.X, 1 + ell + len(letters[1])), B.e)
    K = _terms(spec, [A.shape, B.shape])
    if (K + 2) * _U >= 2.0**-44:
        raise ValueError(f"einsum {spec!r} sums {K} terms: too many for its rounding bound")
    alg = _algebra(A.X, B.X)
    if alg is not None and A.X is not None and B.X is not None:
        return _einsum2(spec, A, B, K, alg)
    E = np.einsum
    ac, bc = np.abs(A.c), np.abs(B.c)
    sa, sb = A.spread, B.spread
    c = E(spec, A.c, B.c)
    X = _add_x(None if B.X is None else E(spec, A.c, B.X), None if A.X is None else E(spec, A.X, B.c))
    gamma = (K + 2) * _U / (1 - (K + 2) * _U)
    terms = []
    if A.X is not None and B.X is not None:
        terms.append(E(spec, sa, sb))
    if np.any(B.e):
        terms.append(E(spec, ac + sa, B.e))
    if np.any(A.e):
        terms.append(E(spec, A.e, bc + sb))
    if np.any(A.e) and np.any(B.e):
        terms.append(E(spec, A.e, B.e))
    rounding = E(spec, ac, bc)
    if B.X is not None:
        rounding = rounding + E(spec, ac, sb)
    if A.X is not None:
        rounding = rounding + E(spec, sa, bc)
    e = gamma * rounding
    for t in terms:
        e = e + t
    return AffineForm(c, X, _up(e + (K + 2) * _TINY))


def _einsum2(spec: str, A: AffineForm, B: AffineForm, K: int, alg: SecondOrder) -> AffineForm:
    """`einsum` of two second-order forms: `_mul2`'s rule with every product summed as the spec sums
    it (each remainder term an einsum of the magnitudes, so it bounds the sum of the products' terms)."""
    def E(spec, a, b):
        return np.einsum(spec, a, b, optimize=True)

    ac, bc = np.abs(A.c), np.abs(B.c)
    aj, s_am, s_aj, s_aq = _parts(alg, A.X)
    bj, s_bm, s_bj, s_bq = _parts(alg, B.X)
    sa, sb = s_am + s_aj + s_aq, s_bm + s_bj + s_bq
    X = E(spec, A.c, B.X) + E(spec, A.X, B.c)
    P = E(spec, aj[:, None], bj[None, :])  # (J, J, …): every two tracked terms' products, summed
    c = _place_pairs(alg, X, E(spec, A.c, B.c), lambda i, j: P[i, j])
    J = alg.tracked
    gamma = (K + 4 + J) * _U / (1 - (K + 4 + J) * _U)
    nonlinear = (E(spec, s_am, s_bm + s_bj) + E(spec, s_aj, s_bm) + E(spec, s_aq, sb)
                 + E(spec, s_am + s_aj, s_bq))
    if np.any(B.e):
        nonlinear = nonlinear + E(spec, ac + sa, B.e)
    if np.any(A.e):
        nonlinear = nonlinear + E(spec, A.e, bc + sb)
    if np.any(A.e) and np.any(B.e):
        nonlinear = nonlinear + E(spec, A.e, B.e)
    rounding = E(spec, ac, bc) + E(spec, ac, sb) + E(spec, sa, bc) + 2 * E(spec, s_aj, s_bj)
    return AffineForm(c, X, _up(nonlinear + gamma * rounding + (K + 2) * _TINY))


def stack(parts: list, axis: int) -> AffineForm:
    """``np.stack`` of forms along a trailing (negative) axis."""
    if axis >= 0:
        raise ValueError("stack takes a trailing (negative) axis")
    forms = [_as_form(p) for p in parts]
    shape = np.broadcast_shapes(*(f.shape for f in forms))
    forms = [AffineForm(f.c, _lift(f.X, 1 + len(shape)), f.e) for f in forms]
    d = next((np.shape(f.X)[0] for f in forms if f.X is not None), None)
    c = np.stack([np.broadcast_to(f.c, shape) for f in forms], axis)
    e = np.stack([np.broadcast_to(f.e, shape) for f in forms], axis)
    X = None
    if d is not None:
        X = np.stack([np.zeros((d,) + shape) if f.X is None else np.broadcast_to(f.X, (d,) + shape)
                      for f in forms], axis)
    return AffineForm(c, X, e)


def concatenate(parts: list, axis: int) -> AffineForm:
    """``np.concatenate`` of forms along a trailing (negative) axis."""
    if axis >= 0:
        raise ValueError("concatenate takes a trailing (negative) axis")
    forms = [_as_form(p) for p in parts]
    nd = 1 + max(len(f.shape) for f in forms)
    forms = [AffineForm(f.c, _lift(f.X, nd), f.e) for f in forms]
    full = [f._full() for f in forms]
    lead = np.broadcast_shapes(*(f.shape[:axis] + f.shape[axis + 1:] if axis != -1 else f.shape[:-1]
                                 for f in forms))

    def widen(x, extra=()):
        size = x.shape[axis]
        target = list(extra + lead)
        pos = len(target) + axis + 1
        target.insert(pos, size)
        return np.broadcast_to(x, tuple(target))

    c = np.concatenate([widen(cf) for cf, _, _ in full], axis)
    e = np.concatenate([widen(ef) for _, _, ef in full], axis)
    d = next((np.shape(X)[0] for _, X, _ in full if X is not None), None)
    X = None
    if d is not None:
        X = np.concatenate([widen(_lift(np.zeros((d,) + cf.shape) if Xf is None else Xf, nd), (d,))
                            for cf, Xf, _ in full], axis)
    return AffineForm(c, X, e)


def joint_cos_sin(q0: np.ndarray, r: np.ndarray, symbols: list[int | None], d: int
                  ) -> tuple[AffineForm, AffineForm]:
    """``cos q_j`` and ``sin q_j`` for ``q_j = q0_j + r_j eps_(symbols[j])`` (N, n) (a joint whose symbol is
    None is the point q0_j). Two enclosures, one chosen entry by entry: the first-order form ``cos(q0 + t) =
    cos q0 - sin(q0) t + R`` with ``|R| <= t^2 / 2`` (likewise for sin; what keeps the joint's
    correlations), or, on wide joint intervals where that remainder alone exceeds the range, the ball around
    `ival`'s enclosure of cos (sin) over the whole interval, with no noise symbol (cos q0 and sin q0, and the
    ranges, from `ival`'s correctly rounded enclosures)."""
    q0 = np.asarray(q0, float)
    r = np.asarray(r, float)
    N, n = q0.shape
    alg = _ORDER.get()
    if alg is not None:
        if d != alg.linear:
            raise ValueError(f"{d} symbols under a second-order algebra of {alg.linear}")
        return _joint_cos_sin2(q0, r, symbols, alg)
    point = ival.Interval(q0, q0)
    co, si = from_interval(ival.cos(point)), from_interval(ival.sin(point))
    whole = ival.Interval(np.nextafter(q0 - r, -np.inf), np.nextafter(q0 + r, np.inf))
    rc, rs = from_interval(ival.cos(whole)), from_interval(ival.sin(whole))
    Xc, Xs = np.zeros((d, N, n)), np.zeros((d, N, n))
    ec, es = co.e.copy(), si.e.copy()
    cc, cs = co.c.copy(), si.c.copy()
    for j, sym in enumerate(symbols):
        if sym is None:
            continue
        xc, xs = -si.c[:, j] * r[:, j], co.c[:, j] * r[:, j]
        quad = r[:, j] * r[:, j] / 2 + (si.e[:, j] + co.e[:, j]) * r[:, j]
        # rounding of the coefficient (one product) and of the quadratic term
        e_c = _up(co.e[:, j] + quad * (1 + 4 * _U) + 2 * _U * np.abs(xc))
        e_s = _up(si.e[:, j] + quad * (1 + 4 * _U) + 2 * _U * np.abs(xs))
        use_c = e_c <= rc.e[:, j]  # the remainder within the range: keep the correlation
        use_s = e_s <= rs.e[:, j]
        Xc[sym, :, j] = np.where(use_c, xc, 0.0)
        Xs[sym, :, j] = np.where(use_s, xs, 0.0)
        ec[:, j] = np.where(use_c, e_c, rc.e[:, j])
        es[:, j] = np.where(use_s, e_s, rs.e[:, j])
        cc[:, j] = np.where(use_c, co.c[:, j], rc.c[:, j])
        cs[:, j] = np.where(use_s, si.c[:, j], rs.c[:, j])
    return AffineForm(cc, Xc, ec), AffineForm(cs, Xs, es)


def _joint_cos_sin2(q0: np.ndarray, r: np.ndarray, symbols: list[int | None], alg: SecondOrder
                    ) -> tuple[AffineForm, AffineForm]:
    """`joint_cos_sin` in second order: ``cos(q0 + t) = cos q0 - sin(q0) t - cos(q0) t^2 / 2 + R`` with
    ``|R| <= |t|^3 / 6`` and ``t^2 = r^2 (1 + nu) / 2`` (likewise for sin), or the ball on wide intervals
    where that remainder exceeds the range (the joint's symbols then carry nothing)."""
    N, n = q0.shape
    point = ival.Interval(q0, q0)
    co, si = from_interval(ival.cos(point)), from_interval(ival.sin(point))
    whole = ival.Interval(np.nextafter(q0 - r, -np.inf), np.nextafter(q0 + r, np.inf))
    rc, rs = from_interval(ival.cos(whole)), from_interval(ival.sin(whole))
    D = alg.size
    Xc, Xs = np.zeros((D, N, n)), np.zeros((D, N, n))
    ec, es = co.e.copy(), si.e.copy()
    cc, cs = co.c.copy(), si.c.copy()
    for j, sym in enumerate(symbols):
        if sym is None:
            continue
        rj = r[:, j]
        cube = rj * rj * rj / 6 * (1 + 8 * _U)
        # cos: centre C - C r^2/4, eps: -S r, nu: -C r^2/4 (C, S: cos q0, sin q0 within co.e, si.e)
        quarter = rj * rj / 4
        a_c, a_s = co.c[:, j] * quarter, si.c[:, j] * quarter
        xc, xs = -si.c[:, j] * rj, co.c[:, j] * rj
        c_c, c_s = co.c[:, j] - a_c, si.c[:, j] - a_s
        if not alg.first_tracked <= sym < alg.linear:
            raise ValueError("a joint's symbol must be one of the algebra's tracked symbols")
        slot = alg.slot(sym, sym)
        # what C, S's own radii, the roundings (a few per coefficient) and the cubic term add
        e_c = _up(co.e[:, j] * (1 + 2 * quarter) + si.e[:, j] * rj + cube
                  + 4 * _U * (np.abs(c_c) + np.abs(xc) + 2 * np.abs(a_c) + np.abs(co.c[:, j])))
        e_s = _up(si.e[:, j] * (1 + 2 * quarter) + co.e[:, j] * rj + cube
                  + 4 * _U * (np.abs(c_s) + np.abs(xs) + 2 * np.abs(a_s) + np.abs(si.c[:, j])))
        use_c = e_c + np.abs(a_c) <= rc.e[:, j]  # within the range: keep the correlations
        use_s = e_s + np.abs(a_s) <= rs.e[:, j]
        Xc[sym, :, j] = np.where(use_c, xc, 0.0)
        Xs[sym, :, j] = np.where(use_s, xs, 0.0)
        Xc[slot, :, j] = np.where(use_c, -a_c, 0.0)
        Xs[slot, :, j] = np.where(use_s, -a_s, 0.0)
        ec[:, j] = np.where(use_c, e_c, rc.e[:, j])
        es[:, j] = np.where(use_s, e_s, rs.e[:, j])
        cc[:, j] = np.where(use_c, c_c, rc.c[:, j])
        cs[:, j] = np.where(use_s, c_s, rs.c[:, j])
    return AffineForm(cc, Xc, ec), AffineForm(cs, Xs, es)
