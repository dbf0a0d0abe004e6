"""The one interpolant of the cubes: a tensor-product interpolating spline with exact partial derivatives.

Method (the service and the VPP client both use this module; docs/service.md spells it out):

* per continuous axis, the coordinate is used as stored, or as ``log10`` of it when the contract says
  ``Coord.scale == "log"`` (``reynolds``);
* per axis of ``n`` points the spline degree is ``k = min(3, n - 1)`` with scipy's not-a-knot knots
  (``scipy.interpolate.make_interp_spline(x, y, k, axis=j)``, default ``bc_type``);
* the B-spline coefficients of the tensor product are obtained by applying ``make_interp_spline`` along
  one axis after the other (each pass solves that axis' collocation system exactly for every column at
  once), and the interpolant is evaluated in compiled code as a ``scipy.interpolate.NdBSpline``, its
  partial derivatives with ``nu=``; axes of a single point are constant (derivative 0).

For axes of >= 4 points this is the same function as
``RegularGridInterpolator(points, values, method="cubic", solver=scipy.sparse.linalg.spsolve)`` (the default
RGI solver, ``gcrotmk`` with ``atol=1e-6``, is iterative and not exact at the nodes). With ``n <= 4`` the
interpolant along that axis is a single polynomial of degree ``n - 1`` (linear through 2 points, quadratic
through 3), so the result is exact at the nodes and at least C1 (C2 along cubic axes) everywhere in the box.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import BSpline, NdBSpline, make_interp_spline

from foilcubes.units import LN10

FloatArray = NDArray[np.float64]


def axis_degree(n_points: int) -> int:
    """Spline degree used along an axis of ``n_points`` nodes: ``min(3, n_points - 1)``."""
    return max(0, min(3, int(n_points) - 1))


def _point_evaluator(spline: NdBSpline) -> Callable[..., FloatArray] | None:
    """The compiled kernel of ``NdBSpline.__call__`` bound to ``spline``'s prepared arrays, or None.

    ``NdBSpline.__call__`` re-checks and re-shapes its coefficients on every call: two thirds of the time of
    a one-point evaluation (measured 7.4 us against 2.7 us). This calls scipy's own kernel with the arrays
    ``__call__`` would pass; ``evaluate(row, nu)`` takes the derivative orders as ``__call__``'s ``nu``. It
    uses scipy internals, so it is checked against the public call on one point (the value and the first
    derivative along the first axis) here and not used (None: the public call is made) if anything differs
    or is missing.
    """
    try:
        from scipy.interpolate import _dierckx

        kernel = _dierckx.evaluate_ndbspline
        nd = len(spline.t)
        c = spline._c
        c1 = c.reshape(c.shape[:nd] + (-1,))
        c1r = c1.ravel()
        strides = np.asarray([s // c1.dtype.itemsize for s in c1.strides], dtype=np.int64)
        ntr = c1.shape[-1]
        nu = np.zeros(nd, dtype=np.int64)
        t, len_t, k, idx = spline._t, spline._len_t, spline._k, spline._indices_k1d
        out_shape = c.shape[nd:]
        if c.dtype.kind != "f":
            return None

        def evaluate(row: FloatArray, nu: np.ndarray = nu) -> FloatArray:
            return np.asarray(kernel(row, t, len_t, k, nu, True, c1r, ntr, strides, idx)).reshape(out_shape)

        probe = np.array(
            [[0.3 * tj[kj] + 0.7 * tj[-kj - 1] for tj, kj in zip(spline.t, spline.k, strict=True)]]
        )
        if not np.array_equal(evaluate(probe), np.asarray(spline(probe))[0]):
            return None
        nu1 = np.zeros(nd, dtype=np.int64)
        nu1[0] = 1
        if not np.array_equal(evaluate(probe, nu1), np.asarray(spline(probe, nu=tuple(nu1)))[0]):
            return None
        return evaluate
    except Exception:  # any change of scipy's internals: fall back to the public call
        return None


class SplineInterpolant:
    """Interpolating tensor-product spline on a rectilinear grid, with exact partial derivatives.

    Parameters
    ----------
    axes : sequence of 1-D arrays
        Strictly increasing node coordinates of each continuous axis, as served (not log-transformed). [-]
    values : ndarray, shape (n_1, ..., n_d, *batch)
        Node values; trailing dimensions are interpolated together (e.g. several variables). [-]
    log_axes : sequence of bool
        For each axis, whether to interpolate in ``log10`` of the coordinate.
    """

    def __init__(self, axes: Sequence[ArrayLike], values: ArrayLike, log_axes: Sequence[bool]):
        grid = [np.asarray(a, dtype=float) for a in axes]
        c = np.asarray(values, dtype=float)
        if len(grid) != len(log_axes) or c.ndim < len(grid):
            raise ValueError("axes, log_axes and values do not agree")
        self.ndim = len(grid)
        self.log_axes = tuple(bool(b) for b in log_axes)
        self.batch_shape: tuple[int, ...] = c.shape[self.ndim :]
        # axes of one node are constant: drop them from the spline
        self._active = tuple(i for i, a in enumerate(grid) if a.size > 1)
        self._log_active = tuple(j for j, i in enumerate(self._active) if self.log_axes[i])
        self.degrees = tuple(axis_degree(a.size) for a in grid)
        c = c[tuple(slice(None) if a.size > 1 else 0 for a in grid)]
        knots: list[FloatArray] = []
        ks: list[int] = []
        for j, i in enumerate(self._active):
            x = np.log10(grid[i]) if self.log_axes[i] else grid[i]
            spline = make_interp_spline(x, c, k=self.degrees[i], axis=j)
            # BSpline keeps the interpolation axis first in .c: put it back in place j
            c = np.moveaxis(spline.c, 0, j)
            knots.append(spline.t)
            ks.append(self.degrees[i])
        self._spline: NdBSpline | None = None
        self._constant = np.asarray(c)
        self._point: Callable[..., FloatArray] | None = None
        if self._active:
            self._spline = NdBSpline(tuple(knots), np.ascontiguousarray(c), tuple(ks), extrapolate=True)
            self._point = _point_evaluator(self._spline)

    @classmethod
    def _from_parts(
        cls,
        log_axes: Sequence[bool],
        active: Sequence[int],
        knots: Sequence[FloatArray],
        ks: Sequence[int],
        c: FloatArray,
        degrees: Sequence[int],
    ) -> SplineInterpolant:
        self = cls.__new__(cls)
        self.ndim = len(log_axes)
        self.log_axes = tuple(log_axes)
        self._active = tuple(active)
        self._log_active = tuple(j for j, i in enumerate(self._active) if self.log_axes[i])
        self.degrees = tuple(degrees)
        self.batch_shape = c.shape[len(self._active) :]
        self._constant = np.asarray(c)
        self._spline = None
        self._point = None
        if self._active:
            self._spline = NdBSpline(tuple(knots), np.ascontiguousarray(c), tuple(ks), extrapolate=True)
            self._point = _point_evaluator(self._spline)
        return self

    def fix(self, values: dict[int, float], derivative_along: int | None = None) -> SplineInterpolant:
        """The same spline with the axes of ``values`` ({axis: coordinate as served}) held fixed.

        The B-spline basis of each fixed axis is evaluated once at its value and contracted with the
        coefficients, which leaves a tensor-product spline over the other axes (in their order): the same
        function, evaluated with (k+1) times fewer products per point and per fixed axis. A batch with one
        scalar input (the foils' default Reynolds number) is evaluated that way. The partial derivatives of
        the result along the remaining axes are those of the full spline; with ``derivative_along`` (one of
        the fixed axes) the result is instead the partial derivative along that axis, per unit of its
        coordinate as served (the basis derivative is contracted, with the chain rule of a log axis).
        """
        keep = [i for i in range(self.ndim) if i not in values]
        if derivative_along is not None and (self._spline is None or derivative_along not in self._active):
            r = self.fix(values)  # constant along that axis: the derivative is 0 everywhere
            if r._spline is None:
                return SplineInterpolant._from_parts(
                    r.log_axes, [], [], [], np.zeros_like(r._constant), r.degrees
                )
            knots0, ks0 = list(r._spline.t), [int(k) for k in r._spline.k]
            c0 = np.zeros_like(np.asarray(r._spline.c))
            return SplineInterpolant._from_parts(r.log_axes, r._active, knots0, ks0, c0, r.degrees)
        if self._spline is None:
            return SplineInterpolant._from_parts(
                [self.log_axes[i] for i in keep], [], [], [], self._constant, [self.degrees[i] for i in keep]
            )
        c = np.asarray(self._spline.c)
        knots, ks, active = [], [], []
        removed = 0
        for j, i in enumerate(self._active):
            t, k = self._spline.t[j], self._spline.k[j]
            if i in values:
                x = math.log10(values[i]) if self.log_axes[i] else float(values[i])
                if i == derivative_along:
                    n = len(t) - int(k) - 1
                    basis = np.asarray(BSpline(t, np.eye(n), int(k))(x, nu=1), dtype=float)
                    if self.log_axes[i]:
                        basis = basis / (float(values[i]) * LN10)
                else:
                    basis = BSpline.design_matrix(np.array([x]), t, int(k), extrapolate=True).toarray()[0]
                c = np.tensordot(basis, c, axes=([0], [j - removed]))
                removed += 1
            else:
                knots.append(t)
                ks.append(int(k))
                active.append(keep.index(i))
        return SplineInterpolant._from_parts(
            [self.log_axes[i] for i in keep], active, knots, ks, c, [self.degrees[i] for i in keep]
        )

    def same_grid(self, other: SplineInterpolant) -> bool:
        """Whether ``other`` has the same axes, knots and degrees (so their outputs can be stacked)."""
        if self.log_axes != other.log_axes or self._active != other._active:
            return False
        if self._spline is None or other._spline is None:
            return self._spline is None and other._spline is None
        return all(
            np.array_equal(a, b) for a, b in zip(self._spline.t, other._spline.t, strict=True)
        ) and tuple(self._spline.k) == tuple(other._spline.k)

    @staticmethod
    def stack(splines: Sequence[SplineInterpolant]) -> SplineInterpolant:
        """One spline whose outputs are those of ``splines`` (same grid, 1-D batch shapes) side by side."""
        first = splines[0]
        cs = [np.asarray(s._constant if s._spline is None else s._spline.c) for s in splines]
        c = np.concatenate([x.reshape(x.shape[: len(first._active)] + (-1,)) for x in cs], axis=-1)
        knots = [] if first._spline is None else list(first._spline.t)
        ks = [] if first._spline is None else [int(k) for k in first._spline.k]
        return SplineInterpolant._from_parts(first.log_axes, first._active, knots, ks, c, first.degrees)

    def _transform(self, points: FloatArray) -> FloatArray:
        x = points[:, self._active]  # fancy indexing: a copy
        for j in self._log_active:
            x[:, j] = np.log10(x[:, j])
        return x

    def at(self, x: Sequence[float]) -> FloatArray:
        """Values at ONE point ``x`` (ndim floats, inside the grid), shape (*batch): the hot path of point
        queries (the same spline as :meth:`__call__`, without the array bookkeeping of a batch)."""
        if self._spline is None:
            return np.array(self._constant)
        row = np.array([[math.log10(x[i]) if self.log_axes[i] else x[i] for i in self._active]])
        if self._point is not None:
            return self._point(row)
        return np.asarray(self._spline(row))[0]

    def at_with_gradient(self, x: Sequence[float]) -> tuple[FloatArray, list[FloatArray]]:
        """Values and every partial derivative at ONE point ``x`` (ndim floats, inside the grid): what
        :meth:`at` and :meth:`gradient` give for it (shapes (*batch) each), without the array bookkeeping
        of a batch (the hot path of the Jacobian's derivative lookups)."""
        if self._spline is None or self._point is None:
            pts = np.array([list(x)], dtype=float)
            return self.at(x), [g[0] for g in self.gradient(pts)]
        row = np.array([[math.log10(x[i]) if self.log_axes[i] else x[i] for i in self._active]])
        vals = self._point(row)
        grads = []
        for axis in range(self.ndim):
            if axis not in self._active:
                grads.append(np.zeros(self.batch_shape))
                continue
            nu = np.zeros(len(self._active), dtype=np.int64)
            nu[self._active.index(axis)] = 1
            d = self._point(row, nu)
            grads.append(d / (x[axis] * LN10) if self.log_axes[axis] else d)
        return vals, grads

    def __call__(self, points: ArrayLike) -> FloatArray:
        """Values at ``points`` (shape (m, ndim), inside the grid), shape (m, *batch)."""
        pts = np.asarray(points, dtype=float)
        if self._spline is None:
            return np.broadcast_to(self._constant, (pts.shape[0], *self.batch_shape)).copy()
        return np.asarray(self._spline(self._transform(pts)))

    def derivative(self, points: ArrayLike, axis: int) -> FloatArray:
        """Partial derivative w.r.t. axis ``axis`` per unit of the coordinate as served, shape (m, *batch).

        Along a log axis the spline's derivative in ``log10 x`` is divided by ``x ln 10`` (chain rule).
        """
        pts = np.asarray(points, dtype=float)
        if self._spline is None or axis not in self._active:
            return np.zeros((pts.shape[0], *self.batch_shape))
        nu = [0] * len(self._active)
        nu[self._active.index(axis)] = 1
        d = np.asarray(self._spline(self._transform(pts), nu=tuple(nu)))
        if self.log_axes[axis]:
            x = pts[:, axis].reshape((-1,) + (1,) * len(self.batch_shape))
            d = d / (x * LN10)
        return d

    def gradient(self, points: ArrayLike) -> list[FloatArray]:
        """Every partial derivative at once: ``[derivative(points, a) for a in range(ndim)]``.

        The points are transformed once (the cost of a point query is mostly per-call overhead).
        """
        pts = np.asarray(points, dtype=float)
        m = pts.shape[0]
        if self._spline is None:
            return [np.zeros((m, *self.batch_shape)) for _ in range(self.ndim)]
        x = self._transform(pts)
        out = []
        for axis in range(self.ndim):
            if axis not in self._active:
                out.append(np.zeros((m, *self.batch_shape)))
                continue
            nu = [0] * len(self._active)
            nu[self._active.index(axis)] = 1
            d = np.asarray(self._spline(x, nu=tuple(nu)))
            if self.log_axes[axis]:
                d = d / (pts[:, axis].reshape((-1,) + (1,) * len(self.batch_shape)) * LN10)
            out.append(d)
        return out


__all__ = ["SplineInterpolant", "axis_degree"]
