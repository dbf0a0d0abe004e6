"""The interpolant of the contract (foilcubes.interp.SplineInterpolant), used by the service and the client.

Oracles: scipy.interpolate.interpn as an independent implementation (method="cubic_legacy": recursive 1-D
not-a-knot splines, exact solves) and RegularGridInterpolator(method="cubic", solver=spsolve); polynomial
reproduction (a not-a-knot cubic spline is exact for cubics, a degree-(n-1) interpolant for polynomials of
that degree) with numpy.polynomial's exact derivatives; the definition of C1 (left and right one-sided
derivative limits agree at the nodes).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import Polynomial
from scipy.interpolate import RegularGridInterpolator, interpn
from scipy.sparse.linalg import spsolve

from foilcubes.interp import SplineInterpolant, axis_degree

RNG = np.random.default_rng(42)
AXES = (
    np.array([-4.0, -2.0, 0.0, 1.0, 2.5, 4.0, 8.0, 16.0]),
    np.array([0.0, 5.0, 15.0, 30.0, 45.0]),
    np.array([0.01, 0.05, 0.1, 0.3, 1.0, 2.0, 20.0]),
)


def _inside(n, axes=AXES):
    return np.column_stack([RNG.uniform(a[0], a[-1], n) for a in axes])


def test_nodes_reproduced_exactly():
    """At every node the interpolant returns the node value (to rounding, ~1e-15 relative)."""
    values = RNG.normal(size=tuple(a.size for a in AXES) + (2,))
    s = SplineInterpolant(AXES, values, [False] * 3)
    grid = np.stack(np.meshgrid(*AXES, indexing="ij"), -1).reshape(-1, 3)
    np.testing.assert_allclose(s(grid), values.reshape(-1, 2), rtol=0, atol=1e-12)


def test_matches_scipy_interpn_cubic():
    """Same function as scipy's tensor not-a-knot cubic spline (interpn), at random points in the box."""
    values = RNG.normal(size=tuple(a.size for a in AXES))
    s = SplineInterpolant(AXES, values[..., None], [False] * 3)
    xi = _inside(500)
    got = s(xi)[:, 0]
    # recursive 1-D splines with exact solves: agreement to rounding
    np.testing.assert_allclose(got, interpn(AXES, values, xi, method="cubic_legacy"), rtol=0, atol=1e-10)
    # RegularGridInterpolator "cubic" (the NdBSpline path) with a direct solver: the same spline.
    # (Its default iterative solver, gcrotmk with atol=1e-6, was measured 8.5e-3 off on this unit-scale
    # random data, which is why the service and the client must not rely on the default; docs/service.md.)
    rgi = RegularGridInterpolator(AXES, values, method="cubic", solver=spsolve)
    np.testing.assert_allclose(got, rgi(xi), rtol=0, atol=1e-9)
    np.testing.assert_allclose(s.derivative(xi, 1)[:, 0], rgi(xi, nu=(0, 1, 0)), rtol=0, atol=1e-9)


def test_log_axis_is_interpolated_in_log10():
    """Along a log axis the interpolant is interpn's cubic over log10 of the coordinate."""
    re = np.array([1e5, 3e5, 1e6, 3e6, 1e7])
    alpha = AXES[0]
    values = RNG.normal(size=(alpha.size, re.size))
    s = SplineInterpolant((alpha, re), values, [False, True])
    xi = np.column_stack([RNG.uniform(-4, 16, 200), 10 ** RNG.uniform(5, 7, 200)])
    ref = interpn(
        (alpha, np.log10(re)), values, np.column_stack([xi[:, 0], np.log10(xi[:, 1])]), method="cubic_legacy"
    )
    np.testing.assert_allclose(s(xi), ref, atol=1e-10)


def _poly_case(degrees, log=(False, False, False)):
    polys = [Polynomial(RNG.uniform(-1, 1, k + 1)) for k in degrees]
    axes = AXES

    def t(i, x):
        return np.log10(x) if log[i] else x

    def f(x):
        return np.prod([p(t(i, x[:, i]) / 10.0) for i, p in enumerate(polys)], axis=0)

    grid = np.meshgrid(*axes, indexing="ij")
    values = np.prod([p(t(i, g) / 10.0) for i, (p, g) in enumerate(zip(polys, grid, strict=True))], axis=0)
    return polys, f, values


@pytest.mark.parametrize("log", [(False, False, False), (False, False, True)])
def test_tensor_cubics_reproduced_with_exact_derivatives(log):
    """A product of cubics (in log10 along a log axis) is reproduced exactly, and so are its partials."""
    polys, f, values = _poly_case((3, 3, 3), log)
    s = SplineInterpolant(AXES, values[..., None], list(log))
    xi = _inside(300)
    np.testing.assert_allclose(s(xi)[:, 0], f(xi), atol=1e-11)
    for axis in range(3):
        # analytic partial: d/dx prod p_i(t_i/10) = p_a'(t_a/10)/10 * dt_a/dx * prod_{i!=a} p_i
        def t(i, x):
            return np.log10(x) if log[i] else x

        dt = 1.0 / (xi[:, axis] * np.log(10.0)) if log[axis] else 1.0
        exact = polys[axis].deriv()(t(axis, xi[:, axis]) / 10.0) / 10.0 * dt
        for i in range(3):
            if i != axis:
                exact = exact * polys[i](t(i, xi[:, i]) / 10.0)
        np.testing.assert_allclose(s.derivative(xi, axis)[:, 0], exact, atol=1e-10)


def test_quartic_is_not_reproduced():
    """Sanity of the oracle above: a quartic along one axis is NOT exact (so the test has teeth)."""
    x = AXES[0]
    s = SplineInterpolant((x,), ((x / 10.0) ** 4)[:, None], [False])
    xi = np.array([[-3.0], [5.0], [11.0]])
    assert np.max(np.abs(s(xi)[:, 0] - (xi[:, 0] / 10.0) ** 4)) > 1e-6


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_short_axes_fall_back_to_degree_n_minus_1(n):
    """Axes of n < 4 nodes use degree n-1 (one polynomial piece): exact for polynomials of that degree."""
    assert axis_degree(n) == min(3, n - 1)
    short = np.linspace(0.0, 2.0, n) if n > 1 else np.array([1.0])
    p = Polynomial(RNG.uniform(-1, 1, max(n, 1)))
    alpha = AXES[0]
    q = Polynomial(RNG.uniform(-1, 1, 4))
    values = q(alpha / 10)[:, None] * p(short)[None, :]
    s = SplineInterpolant((alpha, short), values, [False, False])
    xs = RNG.uniform(short[0], short[-1], 50)
    xa = RNG.uniform(-4, 16, 50)
    pts = np.column_stack([xa, xs])
    np.testing.assert_allclose(s(pts), q(xa / 10) * p(xs), atol=1e-11)
    d = s.derivative(pts, 1)
    np.testing.assert_allclose(d, q(xa / 10) * p.deriv()(xs) if n > 1 else 0.0, atol=1e-10)


def test_first_derivative_continuous_across_nodes():
    """C1: one-sided derivative limits agree at interior nodes (to O(eps) of the probe)."""
    values = RNG.normal(size=tuple(a.size for a in AXES))
    s = SplineInterpolant(AXES, values[..., None], [False] * 3)
    eps = 1e-7
    for node in AXES[0][1:-1]:
        base = np.array([[node, 12.0, 0.2]])
        left, right = base.copy(), base.copy()
        left[0, 0] -= eps
        right[0, 0] += eps
        # value continuity and derivative continuity (a jump would show up as O(1) differences)
        assert abs(s(left)[0, 0] - s(right)[0, 0]) < 1e-5
        assert abs(s.derivative(left, 0)[0, 0] - s.derivative(right, 0)[0, 0]) < 1e-4


@pytest.mark.property
@given(seed=st.integers(0, 2**32 - 1), frac=st.lists(st.floats(0.02, 0.98), min_size=3, max_size=3))
@settings(max_examples=40, deadline=None)
def test_derivative_is_the_slope_of_the_value(seed, frac):
    """Invariant: each returned partial equals the central difference of the returned values (O(h^2))."""
    rng = np.random.default_rng(seed)
    values = rng.normal(size=tuple(a.size for a in AXES) + (2,))
    log = (False, False, True)
    s = SplineInterpolant(AXES, values, log)
    x = np.array([[a[0] + f * (a[-1] - a[0]) for a, f in zip(AXES, frac, strict=True)]])
    for axis in range(3):
        h = 1e-6 * (AXES[axis][-1] - AXES[axis][0]) if not log[axis] else 1e-6 * x[0, axis]
        up, dn = x.copy(), x.copy()
        up[0, axis] += h
        dn[0, axis] -= h
        fd = (s(up) - s(dn)) / (2 * h)
        np.testing.assert_allclose(s.derivative(x, axis), fd, rtol=1e-4, atol=1e-4)


@pytest.mark.parametrize("singleton", [False, True])
def test_one_point_gradient_equals_the_batch_call(singleton):
    """``at_with_gradient`` (the compiled kernel at one point) gives what the public batch calls give
    (``__call__`` and ``gradient`` of a one-point batch, NdBSpline's own evaluation): values and every
    partial to round-off, with a log axis, a batch dimension and (``singleton``) an axis of one node."""
    axes = (*AXES, np.array([3.0])) if singleton else AXES
    values = RNG.normal(size=tuple(a.size for a in axes) + (3,))
    log = (False, False, True) + ((False,) if singleton else ())
    s = SplineInterpolant(axes, values, log)
    for x in _inside(20, axes):
        vals, grads = s.at_with_gradient(list(x))
        np.testing.assert_allclose(vals, s(x[None, :])[0], rtol=1e-13, atol=1e-13)
        for g, ref in zip(grads, s.gradient(x[None, :]), strict=True):
            np.testing.assert_allclose(g, ref[0], rtol=1e-12, atol=1e-12)
