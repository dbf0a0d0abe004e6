"""AC75 hull: a documented canoe body, its hydrostatics and its resistance, as pure functions.

Frames and conventions (as :mod:`foilvpp.forces`): body frame x forward, y to port, z up, origin O on the
MWP (the plane of the hull bottom) at ``hull.ref_x`` forward of the TRP; ``heave`` is the height of O above
the undisturbed surface; ``roll`` and ``pitch`` are the angles of :func:`foilvpp.forces.rotation_matrix`
(roll positive raising the port side, pitch positive bow up). The equilibrium's tack-relative heel maps to
``roll = -y_sign * heel``. The height of a body point r above the water is ``heave + n_w . r`` with
``n_w = R[2, :] = (sin pitch, cos pitch sin roll, cos pitch cos roll)`` (yaw does not enter).

Hydrostatics
------------
The hull is a stack of station polygons (the section at each station, closed over the deck) integrated
with Simpson's rule along x. Within a station every integral is exact: Green's theorem turns the area
integrals into edge integrals, each edge is split where the depth crosses the kernel's break points and
integrated by 3-point Gauss-Legendre quadrature, exact for the piecewise polynomials involved.

The waterline is smoothed: a body point at depth D counts with the weight S(D), the integral of a hat
kernel of half-width ``eps`` (a few cm: the sea surface is never flatter). Then

* the immersed volume ``V = int S(D) dV`` is C2 in (heave, roll, pitch) even where a flat face (the
  bustle's bottom) meets the water: nothing jumps when a station first touches;
* the pressure ``p = rho g Phi1(D)`` (Phi1' = S, equal to rho g D below ``eps``) gives exactly
  ``F = rho g V n_w`` and ``M = rho g Q x n_w`` with ``Q = int S r dV`` (divergence theorem);
* the waterplane quantities are the kernel-weighted volume integrals ``K0 = int k(D) dV`` (the area),
  ``K1 = int k r dV`` and ``K2 = int k r r^T dV``, so that exactly ``dV/dheave = -K0``,
  ``dV/dq = -(dn_w/dq) . K1`` and ``dQ/dq = -K2 dn_w/dq``: the Jacobian of the buoyancy in
  :class:`Hydrostatics` is analytic and exact for the smoothed model (no finite differences).

Below a depth ``eps`` the smoothing changes nothing: a box or a wedge floating deeper than ``eps`` has
its exact volume, waterplane and centre of buoyancy (to O(eps^2) for the vertical centre).

Resistance
----------
:func:`hull_resistance`: ITTC-1957 friction on the wetted area at the state, times a form factor, plus the
residuary resistance of the Delft Systematic Yacht Hull Series regression of Keuning & Katgert (2008) in
displacement/semi-displacement (Fn <= 0.75, held beyond), blended smoothly into Savitsky's (1964) planing
pressure drag where his method becomes valid (wetted length-beam ratio <= 4); both scale with the load the
hull carries (its buoyancy at the state), so the resistance goes to zero smoothly as the foils lift the
hull out. See docs/hull.md for the choice and the validity ranges.

References
----------
Keuning, J.A. & Sonnenberg, U.B. (1998), Approximation of the hydrodynamic forces on a sailing yacht based
on the 'Delft Systematic Yacht Hull Series', 15th Int. Symp. on Yacht Design and Construction, Amsterdam.
Keuning, J.A. & Katgert, M. (2008), A bare hull resistance prediction method derived from the results of
the Delft Systematic Yacht Hull Series extended to higher speeds, Int. Conf. Innovation in High
Performance Sailing Yachts, Lorient.
Savitsky, D. (1964), Hydrodynamic design of planing hulls, Marine Technology 1(1), 71-95.
ITTC (1957), ITTC-1957 model-ship correlation line (ITTC Recommended Procedures 7.5-02-02-02).
"""

from __future__ import annotations

import argparse
import math
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from foilvpp.errors import VppInputError

# 3-point Gauss-Legendre on [0, 1]: exact to degree 5 (the edge integrands are at most quartic)
_GX = 0.5 + 0.5 * np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
_GW = np.array([5.0, 8.0, 5.0]) / 18.0


# --------------------------------------------------------------------------------------------------
# the smoothed waterline
# --------------------------------------------------------------------------------------------------
def waterline_kernel(depth, eps):
    """Hat kernel k(D) = max(eps - |D|, 0) / eps^2 of the smoothed waterline [1/m].

    Parameters
    ----------
    depth : numeric
        Depth below the undisturbed surface (negative above). [m]
    eps : float
        Half-width of the smoothing band. [m]
    """
    return np.maximum(eps - np.abs(depth), 0.0) / eps**2


def waterline_step(depth, eps):
    """Smoothed immersion indicator S(D) = int k: 0 for D <= -eps (above the band), 1 for D >= eps [-].

    S(D) = (D + eps)^2 / (2 eps^2) on [-eps, 0], 1 - (eps - D)^2 / (2 eps^2) on [0, eps]; C1.

    Parameters
    ----------
    depth : numeric
        Depth below the undisturbed surface. [m]
    eps : float
        Half-width of the smoothing band. [m]
    """
    d = np.clip(np.asarray(depth, dtype=float), -eps, eps)
    lo = (d + eps) ** 2 / (2.0 * eps**2)
    hi = 1.0 - (eps - d) ** 2 / (2.0 * eps**2)
    return np.where(d <= 0.0, lo, hi)


# --------------------------------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HullGeometry:
    """A hull as station polygons in the body frame.

    Attributes
    ----------
    x : array (N,)
        Station positions, body frame, uniform spacing, N odd (Simpson's rule). [m]
    sections : array (N, P, 2)
        Closed section polygons (y, z), counter-clockwise seen from ahead (y to port, z up). [m]
    eps : float
        Half-width of the smoothed waterline. [m]
    name : str
    """

    x: np.ndarray
    sections: np.ndarray
    eps: float = 0.02
    name: str = "hull"

    def __post_init__(self):
        n = len(self.x)
        if n < 3 or n % 2 == 0:
            raise VppInputError("hull_shape.stations", f"needs an odd number >= 3 of stations, got {n}")
        if self.sections.shape[0] != n or self.sections.shape[2] != 2:
            raise VppInputError("hull_shape", f"sections must be (N, P, 2), got {self.sections.shape}")
        if not self.eps > 0:
            raise VppInputError("hull_shape.waterline_smoothing", "must be > 0 [m]")
        h = np.diff(self.x)
        w = np.ones(n)
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0
        object.__setattr__(self, "weights", w * h[0] / 3.0)
        if not np.allclose(h, h[0], rtol=1e-9, atol=1e-12):
            raise VppInputError("hull_shape.stations", "stations must be evenly spaced")
        object.__setattr__(self, "sections_next", np.roll(self.sections, -1, axis=1))
        # wetted-area surface element per unit girth: sqrt(1 + (dr/dx . n_edge)^2) (exact for r(x, s))
        dsec = np.gradient(self.sections, self.x, axis=0)
        e = self.sections_next - self.sections
        ell = np.hypot(e[..., 0], e[..., 1])
        nrm = np.stack([e[..., 1], -e[..., 0]], -1) / np.maximum(ell, 1e-12)[..., None]
        rx = 0.5 * (dsec + np.roll(dsec, -1, axis=1))
        stretch = np.sqrt(1.0 + np.einsum("npk,npk->np", rx, nrm) ** 2)
        object.__setattr__(self, "girth_element", ell * stretch)


def _simpson_x(length, n):
    return np.linspace(0.0, length, n)


def box_hull(length, beam, depth, x0=0.0, stations=5, eps=1e-3) -> HullGeometry:
    """Rectangular box, bottom on z = 0, from x0 to x0 + length, centred on y = 0 (a test shape)."""
    x = x0 + _simpson_x(length, stations)
    b = 0.5 * beam
    sec = np.array([[0.0, 0.0], [b, 0.0], [b, depth], [0.0, depth], [-b, depth], [-b, 0.0]])
    return HullGeometry(x, np.broadcast_to(sec, (stations, 6, 2)).copy(), eps, "box")


def wedge_hull(length, beam, depth, x0=0.0, stations=5, eps=1e-3) -> HullGeometry:
    """Prism of triangular section, apex (keel) on z = 0, top edge of width ``beam`` at ``depth``."""
    x = x0 + _simpson_x(length, stations)
    b = 0.5 * beam
    sec = np.array([[0.0, 0.0], [b, depth], [0.0, depth], [-b, depth]])
    return HullGeometry(x, np.broadcast_to(sec, (stations, 4, 2)).copy(), eps, "wedge")


def wigley_hull(length, beam, draft, freeboard, stations=81, points=33, eps=1e-3) -> HullGeometry:
    """Wigley parabolic hull y = B/2 (1 - (2x/L)^2)(1 - (d/T)^2), keel on z = 0, walls vertical above z = T.

    Wigley (1934), the standard test hull of ship hydrodynamics; ``d = T - z`` is the depth below the
    design waterline z = T. Midship at x = 0.
    """
    x = np.linspace(-0.5 * length, 0.5 * length, stations)
    z = np.linspace(0.0, draft, points)
    fx = 1.0 - (2.0 * x / length) ** 2
    fz = 1.0 - ((draft - z) / draft) ** 2
    half = 0.5 * beam * fx[:, None] * fz[None, :]  # (N, points) port half-breadths from keel to waterline
    top = draft + freeboard
    secs = []
    for i in range(stations):
        port = np.column_stack([half[i], z])
        port = np.vstack([port, [[half[i, -1], top], [0.0, top]]])  # vertical wall, deck
        stbd = port[:-1][::-1][:-1] * np.array([-1.0, 1.0])  # mirror back down to the keel
        secs.append(np.vstack([port, stbd]))
    return HullGeometry(x, np.array(secs), eps, "wigley")


def _shape_curve(points, xs):
    """Monotone piecewise-cubic (PCHIP) through ``points`` [(fraction of length, value), ...]."""
    p = np.asarray(points, dtype=float)
    return PchipInterpolator(p[:, 0], p[:, 1])(xs)


def ac75_hull(boat) -> HullGeometry:
    """The documented AC75 canoe body of ``[hull_shape]`` (ac75.toml), body frame.

    Each station's section (port half, mirrored): the bustle's flat bottom (half-width
    ``bustle_half_width``) at z_k = z_c - h_b, its vertical side up to the canoe body's keel line
    z_c = bustle_depth + rocker(x), a V bottom with deadrise beta (slightly convex) out to the chine
    (b_c, z_c'), a straight flared topside to the sheer (b_d, z_d), and the deck. Where the bustle has
    tapered out (h_b = 0) its strip is the canoe body's own flat keel. The bustle's bottom at the canoe
    body's lowest point (``keel_low_x``, full bustle depth) is the MWP (z = 0).
    """
    p = boat.params
    hs = p["hull_shape"]
    L, ref_x = p["hull"]["length"], p["hull"]["ref_x"]
    n = int(hs["stations"])
    xt = np.linspace(0.0, L, n)  # from the TRP
    f = xt / L
    ### canoe-body keel line (rocker above its lowest point): flat run aft, rising to the stem
    x_low = hs["keel_low_x"]
    xb0, xb1, tap = hs["bustle_x_aft"], hs["bustle_x_fwd"], hs["bustle_taper"]

    def keel(xq):
        aft = np.clip((x_low - xq) / x_low, 0.0, None)
        fwd = np.clip((xq - x_low) / (L - x_low), 0.0, None)
        rocker = hs["keel_rise_transom"] * aft**2 + hs["stem_height"] * fwd ** hs["rocker_exponent"]
        ### bustle below the canoe body: depth window (sin^2 tapers at both ends)
        win = np.clip(np.minimum((xq - xb0) / tap, (xq * 0 + xb1 - xq) / tap), 0.0, 1.0)
        return hs["bustle_depth"] + rocker, hs["bustle_depth"] * np.sin(0.5 * np.pi * win) ** 2

    # the MWP is the hull's lowest point: the keel line's minimum, found on a fine grid
    z_canoe_f, hb_f = keel(np.linspace(0.0, L, 4001))
    z_mwp = float((z_canoe_f - hb_f).min())
    z_canoe, hb = keel(xt)
    z_canoe = z_canoe - z_mwp
    zk = z_canoe - hb
    wb = hs["bustle_half_width"] * np.ones(n)
    ### plan shape and deadrise
    bc = _shape_curve(hs["chine_half_breadth"], f)
    bd = _shape_curve(hs["sheer_half_breadth"], f)
    zd = _shape_curve(hs["sheer_height"], f)
    beta = np.radians(_shape_curve(hs["deadrise"], f))
    kappa = hs["bottom_convexity"]
    zk = np.minimum(zk, zd)
    wb = np.minimum(wb, bc)
    z0 = np.minimum(z_canoe, zd)
    u = np.array([0.25, 0.5, 0.75, 1.0])
    yb = wb[:, None] + (bc - wb)[:, None] * u[None, :]
    zb = z0[:, None] + ((bc - wb) * np.tan(beta))[:, None] * ((u + kappa * u**2) / (1.0 + kappa))[None, :]
    zb = np.minimum(zb, zd[:, None])
    port = np.concatenate(
        [
            np.stack([wb, zk], -1)[:, None],
            np.stack([wb, z0], -1)[:, None],
            np.stack([yb, zb], -1),
            np.stack([bd, zd], -1)[:, None],
        ],
        axis=1,
    )  # (n, 7, 2)
    centre_bot = np.stack([np.zeros(n), zk], -1)[:, None]
    centre_top = np.stack([np.zeros(n), zd], -1)[:, None]
    stbd = port[:, ::-1] * np.array([-1.0, 1.0])
    secs = np.concatenate([centre_bot, port, centre_top, stbd], axis=1)  # CCW seen from ahead
    return HullGeometry(xt - ref_x, secs, float(hs["waterline_smoothing"]), "ac75")


# --------------------------------------------------------------------------------------------------
# hydrostatics
# --------------------------------------------------------------------------------------------------
def _cross(a, b) -> np.ndarray:
    """Cross product of two 3-vectors (numpy.cross is slow for single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def waterline_normal(roll, pitch):
    """Earth-up unit vector in the body frame, n_w = R[2, :] of :func:`foilvpp.forces.rotation_matrix`,
    and its derivatives with respect to roll and pitch [rad]."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    n = np.array([sp, cp * sr, cp * cr])
    dn_droll = np.array([0.0, cp * cr, -cp * sr])
    dn_dpitch = np.array([cp, -sp * sr, -sp * cr])
    return n, dn_droll, dn_dpitch


@dataclass
class Hydrostatics:
    """Hydrostatics of the hull at one state (body frame, about O).

    Attributes
    ----------
    volume : float
        Immersed volume V. [m3]
    force, moment : array (3,)
        Buoyancy rho g V n_w and its moment about O, body frame. [N], [N m]
    centre : array (3,)
        Centre of buoyancy (O if nothing is immersed). [m]
    waterplane_area : float
        A_wp = -dV/dheave. [m2]
    flotation_centre : array (3,)
        Centroid of the waterplane (kernel-weighted). [m]
    waterplane_moments : array (3, 3)
        K2 = int k r r^T dV: second moments of the waterplane about O (kernel-weighted). [m4]
    wetted_area : float
        Wetted surface. [m2]
    waterline_length : float
        Length over which the waterline chord exceeds ~10 cm (tanh-smoothed; for reports, the
        resistance takes its Reynolds length from the wetted area). [m]
    jac_force, jac_moment : array (3, 3)
        d force / d (heave, roll, pitch) and d moment / d (heave, roll, pitch), columns per variable,
        exact derivatives of the smoothed model. [N/m, N/rad], [N m/m, N m/rad]
    station_area, station_waterline : array (N,)
        Immersed section areas [m2] and kernel-weighted waterline chords [m] at the stations.
    normal : array (3,)
        n_w, the earth-up unit vector in the body frame.
    first_moment : array (3,)
        Q = int S r dV. [m4]
    waterplane_first_moment : array (3,)
        K1 = int k r dV (= A_wp x flotation centre). [m3]
    wetted_gradient : array (4,)
        Exact d wetted_area / d (heave, n_w): (-int k dS, -int k r dS), the derivative with respect to
        any state follows by the chain rule through n_w = R[2, :]. [m], [m]
    """

    volume: float
    force: np.ndarray
    moment: np.ndarray
    centre: np.ndarray
    waterplane_area: float
    flotation_centre: np.ndarray
    waterplane_moments: np.ndarray
    wetted_area: float
    waterline_length: float
    jac_force: np.ndarray
    jac_moment: np.ndarray
    station_area: np.ndarray
    station_waterline: np.ndarray
    normal: np.ndarray
    first_moment: np.ndarray
    waterplane_first_moment: np.ndarray
    wetted_gradient: np.ndarray


_DEEP_ROWS = np.array([0, 1, 2, 9])[:, None]


def _station_integrals(geom: HullGeometry, heave, n):
    """Per-station integrals of the smoothed immersion, in the rotated section coordinates (t, xi).

    Returns (13, N): S-weighted [area, int t, int xi], k-weighted [int 1, t, xi, t^2, t xi, xi^2],
    the S-weighted girth and the k-weighted girth [int 1, y, z], with (c, sn) = (n2, n1) / G.

    Edges wholly deeper than ``eps`` (S = 1, k = 0) take the closed-form polygon-moment terms; edges
    reaching the band are split where the depth crosses -eps, 0, eps and integrated with 3-point Gauss
    on each piece (exact: the integrands are polynomials of degree <= 4 there); dry edges are skipped.
    """
    G = math.hypot(n[1], n[2])
    c, sn = n[2] / G, n[1] / G
    Y, Z = geom.sections[..., 0], geom.sections[..., 1]
    Y1, Z1 = geom.sections_next[..., 0], geom.sections_next[..., 1]
    xi, xi1 = sn * Y + c * Z, sn * Y1 + c * Z1  # in-plane "up", normal to the waterline
    t, t1 = c * Y - sn * Z, c * Y1 - sn * Z1  # along the waterline in the section plane
    base = -(heave + n[0] * geom.x[:, None])
    D, D1 = base - G * xi, base - G * xi1  # depths of the vertices
    eps = geom.eps
    N = len(geom.x)
    out = np.zeros((13, N))
    ### deep edges: S = 1 (Green: int t dxi, int t^2/2 dxi, int t xi dxi along the straight edge)
    sd, pd = np.nonzero(np.minimum(D, D1) >= eps)
    if sd.size:
        a0, a1, b0, b1 = t[sd, pd], t1[sd, pd], xi[sd, pd], xi1[sd, pd]
        dxi = b1 - b0
        vals = np.stack(
            [
                (a0 + a1) * 0.5 * dxi,
                (a0 * a0 + a0 * a1 + a1 * a1) / 6.0 * dxi,
                (2 * a0 * b0 + a0 * b1 + a1 * b0 + 2 * a1 * b1) / 6.0 * dxi,
                geom.girth_element[sd, pd],
            ]
        )
        np.add.at(out, (_DEEP_ROWS, sd), vals)
    ### edges in the band: piecewise-polynomial integrands, split quadrature
    si, pi = np.nonzero((np.maximum(D, D1) > -eps) & (np.minimum(D, D1) < eps))
    if si.size:
        t0, dt = t[si, pi], t1[si, pi] - t[si, pi]
        xi0, dxi = xi[si, pi], xi1[si, pi] - xi[si, pi]
        D0, dD = D[si, pi], D1[si, pi] - D[si, pi]
        with np.errstate(divide="ignore", invalid="ignore"):
            sb = (np.array([-eps, 0.0, eps]) - D0[:, None]) / dD[:, None]
        sb = np.where(np.isfinite(sb), np.clip(sb, 0.0, 1.0), 0.0)
        sb.sort(axis=-1)
        e = len(si)
        nodes = np.concatenate([np.zeros((e, 1)), sb, np.ones((e, 1))], axis=-1)
        lo, h = nodes[:, :-1], np.diff(nodes, axis=-1)  # (E, 4)
        sq = (lo[..., None] + h[..., None] * _GX).reshape(e, 12)
        w = (h[..., None] * _GW).reshape(e, 12)
        tq = t0[:, None] + sq * dt[:, None]
        xq = xi0[:, None] + sq * dxi[:, None]
        Dq = D0[:, None] + sq * dD[:, None]
        Sq = waterline_step(Dq, eps)
        kq = waterline_kernel(Dq, eps)
        wx = w * dxi[:, None]  # Green's dxi measure
        St, kt = Sq * tq * wx, kq * tq * wx
        gw = w * geom.girth_element[si, pi][:, None]
        kg = kq * gw
        yq, zq = c * tq + sn * xq, -sn * tq + c * xq
        terms = (
            St,
            0.5 * St * tq,
            St * xq,
            kt,
            0.5 * kt * tq,
            kt * xq,
            kt * tq * tq / 3.0,
            0.5 * kt * tq * xq,
            kt * xq * xq,
            Sq * gw,
            kg,
            kg * yq,
            kg * zq,
        )
        np.add.at(out, (slice(None), si), np.stack([a.sum(axis=1) for a in terms]))
    return out, c, sn


def hydrostatics(geom: HullGeometry, heave, roll, pitch, rho=1025.0, g=9.81) -> Hydrostatics:
    """Buoyancy, waterplane and wetted area of a hull at (heave, roll, pitch), with exact derivatives.

    Parameters
    ----------
    geom : HullGeometry
    heave : float
        Height of the body origin O above the undisturbed surface. [m]
    roll, pitch : float
        Angles of :func:`foilvpp.forces.rotation_matrix` (roll raises the port side, pitch bow up). [rad]
    rho : float
        Water density. [kg/m3]
    g : float
        Gravity. [m/s2]

    Returns
    -------
    Hydrostatics

    Notes
    -----
    Archimedes with a smoothed waterline (module docstring): V = int S(D) dV, F = rho g V n_w,
    M = rho g Q x n_w, Q = int S r dV. Within a station, Green's theorem in the rotated coordinates
    (t along the waterline, xi normal to it) gives int f(D) t^a xi^b dA = oint f(D) t^(a+1) xi^b / (a+1)
    dxi, integrated exactly edge by edge; along x, Simpson's rule.
    """
    n, dn_r, dn_p = waterline_normal(roll, pitch)
    I, c, sn = _station_integrals(geom, heave, n)
    ### along x (Simpson): zeroth, first and second x-moments of every station integral
    W = geom.weights
    s0, s1 = I @ W, I @ (W * geom.x)
    s2 = float(I[3] @ (W * geom.x**2))
    A, A_t, A_xi, K0, K_t, K_xi, K_tt, K_txi, K_xixi, girth, G0, Gy, Gz = s0
    xA, xA_t, xA_xi, xK0, xK_t, xK_xi = s1[:6]
    ### back to (y, z): y = c t + sn xi, z = -sn t + c xi (c, sn = n2/G, n1/G)
    V = float(A)
    Q = np.array([xA, c * A_t + sn * A_xi, -sn * A_t + c * A_xi])
    Kw0 = float(K0)
    K1 = np.array([xK0, c * K_t + sn * K_xi, -sn * K_t + c * K_xi])
    K_yy = c * c * K_tt + 2 * c * sn * K_txi + sn * sn * K_xixi
    K_zz = sn * sn * K_tt - 2 * c * sn * K_txi + c * c * K_xixi
    K_yz = -c * sn * K_tt + (c * c - sn * sn) * K_txi + c * sn * K_xixi
    Kxy, Kxz = c * xK_t + sn * xK_xi, -sn * xK_t + c * xK_xi
    K2 = np.array([[s2, Kxy, Kxz], [Kxy, K_yy, K_yz], [Kxz, K_yz, K_zz]])
    ### wetted area: int S ds along the girth, times the surface stretch sqrt(1 + (dr/dx . n_edge)^2)
    wetted = float(girth)
    wetted_grad = -np.array([G0, s1[10], Gy, Gz])
    lwl = float(W @ np.tanh(I[3] / 0.1))
    A, K0 = I[0], I[3]
    ### loads and their exact derivatives (columns: heave, roll, pitch)
    rg = rho * g
    F = rg * V * n
    M = rg * _cross(Q, n)
    dV = np.array([-Kw0, -dn_r @ K1, -dn_p @ K1])
    dQ = np.column_stack([-K1, -K2 @ dn_r, -K2 @ dn_p])
    dn = np.column_stack([np.zeros(3), dn_r, dn_p])
    jF = rg * (np.outer(n, dV) + V * dn)
    jM = rg * np.column_stack([_cross(dQ[:, j], n) + _cross(Q, dn[:, j]) for j in range(3)])
    centre = Q / V if V > 0 else np.zeros(3)
    fc = K1 / Kw0 if Kw0 > 0 else np.zeros(3)
    return Hydrostatics(V, F, M, centre, Kw0, fc, K2, wetted, lwl, jF, jM, A, K0, n, Q, K1, wetted_grad)


#: the last :func:`hydrostatics` of each hull geometry (id -> (geometry, inputs, result)): the passes of one
#: complex-step Jacobian (one per state variable) and the residual evaluation before it share one real
#: point, so its hydrostatics are computed once instead of once per column
_HYDROSTATICS_LAST: dict[int, tuple] = {}


def _hydrostatics_last(geom: HullGeometry, heave: float, roll: float, pitch: float, rho: float, g: float):
    """:func:`hydrostatics` (a pure function of its arguments), reused while the inputs repeat exactly."""
    key = (heave, roll, pitch, rho, g)
    hit = _HYDROSTATICS_LAST.get(id(geom))
    if hit is not None and hit[0] is geom and hit[1] == key:
        return hit[2]
    hs = hydrostatics(geom, heave, roll, pitch, rho, g)
    _HYDROSTATICS_LAST[id(geom)] = (geom, key, hs)
    return hs


def hydrostatics_dual(geom: HullGeometry, heave, R, rho=1025.0, g=9.81):
    """Complex-step-safe hydrostatics: (V, Q, wetted area, n_w, Hydrostatics) at ``heave`` and ``R``.

    With a real state the values are real. With a complex-step state (``heave`` and/or ``R`` carrying
    imaginary parts h * direction, as in :mod:`foilvpp.jacobian`), the hydrostatics are evaluated at the
    real parts and each returned scalar carries ``1j * (exact derivative . Im(state))``, from the analytic
    derivatives: dV = -A_wp dh - K1 . dn, dQ = -K1 dh - K2 dn, dS = -(int k dS) dh - (int k r dS) . dn
    (dn = Im(R[2, :])). Products formed from them (buoyancy rho g V n_w, its moment rho g Q x n_w, the
    resistance) are then complex-step exact too.

    Parameters
    ----------
    geom : HullGeometry
    heave : float or complex
        Height of O above the undisturbed surface. [m]
    R : array (3, 3), float or complex
        Body-to-earth rotation (only its last row, n_w, matters).
    rho, g : float
        Water density [kg/m3] and gravity [m/s2] (for the Hydrostatics' forces).
    """
    n_c = np.asarray(R)[2, :]
    n_r = np.real(n_c)
    roll = math.atan2(float(n_r[1]), float(n_r[2]))
    pitch = math.asin(float(np.clip(n_r[0], -1.0, 1.0)))
    hs = _hydrostatics_last(geom, float(np.real(heave)), roll, pitch, rho, g)
    V, Q, S = hs.volume, hs.first_moment, hs.wetted_area
    if not (np.iscomplexobj(heave) or np.iscomplexobj(n_c)):
        return V, Q, S, n_r, hs
    dh, dn = float(np.imag(heave)), np.imag(n_c)
    K1, K2, gS = hs.waterplane_first_moment, hs.waterplane_moments, hs.wetted_gradient
    V = V + 1j * (-hs.waterplane_area * dh - K1 @ dn)
    Q = Q + 1j * (-K1 * dh - K2 @ dn)
    S = S + 1j * (gS[0] * dh + gS[1:] @ dn)
    return V, Q, S, n_c, hs


def static_float(geom: HullGeometry, mass, cg_x, rho=1025.0, cg_z=0.0, heave0=-0.3, tol=1e-10, max_iter=60):
    """Upright static waterline: (heave, pitch) with rho V = mass and the centre of buoyancy under the CG.

    Newton on (rho V - m, pitch moment of the buoyancy about the CG) with the exact Jacobian of
    :func:`hydrostatics` (unit gravity).

    Parameters
    ----------
    geom : HullGeometry
    mass : float
        Mass the hull carries. [kg]
    cg_x, cg_z : float
        Body-frame x and z of its centre of mass. [m]
    rho : float
        Water density. [kg/m3]

    Returns
    -------
    heave, pitch : float
        [m], [rad]
    hs : Hydrostatics
        At unit gravity (force in kg).
    """
    h, th = heave0, 0.0
    for _ in range(max_iter):
        hs = hydrostatics(geom, h, 0.0, th, rho, 1.0)
        n = np.array([math.sin(th), 0.0, math.cos(th)])
        dn = np.array([math.cos(th), 0.0, -math.sin(th)])
        F, jF, jM = hs.force, hs.jac_force, hs.jac_moment
        # pitch moment about G = (cg_x, 0, cg_z): M_O,y - (r_G x F)_y = M_O,y - cg_z F_x + cg_x F_z
        r = np.array([F @ n - mass, hs.moment[1] - cg_z * F[0] + cg_x * F[2]])
        J = np.array(
            [
                [jF[:, 0] @ n, jF[:, 2] @ n + F @ dn],
                [jM[1, 0] - cg_z * jF[0, 0] + cg_x * jF[2, 0], jM[1, 2] - cg_z * jF[0, 2] + cg_x * jF[2, 2]],
            ]
        )
        if abs(r[0]) < tol * mass and abs(r[1]) < tol * mass:
            break
        step = np.linalg.solve(J, -r)
        h, th = h + float(np.clip(step[0], -0.2, 0.2)), th + float(np.clip(step[1], -0.05, 0.05))
    else:
        raise VppInputError("hull_shape", f"no static waterline found for {mass:.0f} kg (residual {r})")
    return h, th, hs


# --------------------------------------------------------------------------------------------------
# resistance
# --------------------------------------------------------------------------------------------------
def ittc57_cf(reynolds):
    """ITTC-1957 model-ship correlation line C_F = 0.075 / (log10 Re - 2)^2 [-].

    Parameters
    ----------
    reynolds : numeric
        Reynolds number on the length. [-]
    """
    return 0.075 / (np.log10(reynolds) - 2.0) ** 2


#: Keuning & Katgert (2008) residuary-resistance coefficients of the DSYHS bare hull, Fn 0 - 0.75
#: (Table as carried in Fossati, "Aero-hydrodynamics and the performance of sailing yachts", 2009, p. 24):
#: R_r / (rho g V) = a0 + (a1 LCB/Lwl + a2 Cp + a3 V^(2/3)/Aw + a4 Bwl/Lwl) V^(1/3)/Lwl
#:                 + (a5 LCB/LCF + a6 Bwl/Tc + a7 Cm) V^(1/3)/Lwl, LCB and LCF from the forward perpendicular.
KK2008_FN = np.array([0.00, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75])
# fmt: off
KK2008_A = np.array([
    [0.0000, -0.0005, -0.0003, -0.0002, -0.0009, -0.0026, -0.0064, -0.0218, -0.0388, -0.0347, -0.0361, 0.0008, 0.0108, 0.1023],
    [0.0000, 0.0023, 0.0059, -0.0156, 0.0016, -0.0567, -0.4034, -0.5261, -0.5986, -0.4764, 0.0037, 0.3728, -0.1238, 0.7726],
    [0.0000, -0.0086, -0.0064, 0.0031, 0.0337, 0.0446, -0.1250, -0.2945, -0.3038, -0.2361, -0.2960, -0.3667, -0.2026, 0.5040],
    [0.0000, -0.0015, 0.0070, -0.0021, -0.0285, -0.1091, 0.0273, 0.2485, 0.6033, 0.8726, 0.9661, 1.3957, 1.1282, 1.7867],
    [0.0000, 0.0061, 0.0014, -0.0070, -0.0367, -0.0707, -0.1341, -0.2428, -0.0430, 0.4219, 0.6123, 1.0343, 1.1836, 2.1934],
    [0.0000, 0.0010, 0.0013, 0.0148, 0.0218, 0.0914, 0.3578, 0.6293, 0.8332, 0.8990, 0.7534, 0.3230, 0.4973, -1.5479],
    [0.0000, 0.0001, 0.0005, 0.0010, 0.0015, 0.0021, 0.0045, 0.0081, 0.0106, 0.0096, 0.0100, 0.0072, 0.0038, -0.0115],
    [0.0000, 0.0052, -0.0020, -0.0043, -0.0172, -0.0078, 0.1115, 0.2086, 0.1336, -0.2272, -0.3352, -0.4632, -0.4477, -0.0977],
])
# fmt: on

#: Keuning & Sonnenberg (1998) DSYHS Series 1-4 upright residuary coefficients, Fn 0 - 0.60:
#: R_r / (rho g V) = a0 + (a1 LCB/Lwl + a2 Cp + a3 V^(2/3)/Aw + a4 Bwl/Lwl) V^(1/3)/Lwl
#:                 + (a5 V^(2/3)/Sc + a6 LCB/LCF + a7 (LCB/Lwl)^2 + a8 Cp^2) V^(1/3)/Lwl.
KS1998_FN = np.array([0.00, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60])
# fmt: off
KS1998_A = np.array([
    [0.0000, -0.0014, 0.0004, 0.0014, 0.0027, 0.0056, 0.0032, -0.0064, -0.0171, -0.0201, 0.0495, 0.0808],
    [0.0000, 0.0403, -0.1808, -0.1071, 0.0463, -0.8005, -0.1011, 2.3095, 3.4017, 7.1576, 1.5618, -5.3233],
    [0.0000, 0.0470, 0.1793, 0.0637, -0.1263, 0.4891, -0.0813, -1.5152, -1.9862, -6.3304, -6.0661, -1.1513],
    [0.0000, -0.0227, -0.0004, 0.0090, 0.0150, 0.0269, -0.0382, 0.0751, 0.3242, 0.5829, 0.8641, 0.9663],
    [0.0000, -0.0119, 0.0097, 0.0153, 0.0274, 0.0519, 0.0320, -0.0858, -0.1450, 0.1630, 1.1702, 1.6084],
    [0.0000, 0.0061, 0.0118, 0.0011, -0.0299, -0.0313, -0.1481, -0.5349, -0.8043, -0.3966, 1.7610, 2.7459],
    [0.0000, -0.0086, -0.0055, 0.0012, 0.0110, 0.0292, 0.0837, 0.1715, 0.2952, 0.5023, 0.9176, 0.8491],
    [0.0000, -0.0307, 0.1721, 0.1021, -0.0595, 0.7314, 0.0223, -2.4550, -3.5284, -7.1579, -2.1191, 4.7129],
    [0.0000, -0.0553, -0.1728, -0.0648, 0.1220, -0.3619, 0.1587, 1.1865, 1.3575, 5.2534, 5.4281, 1.1089],
])
# fmt: on


@dataclass(frozen=True)
class HullForm:
    """Form parameters of a hull at a waterline, the inputs of the DSYHS regressions.

    volume [m3], lwl, bwl, tc [m] (canoe-body draft), aw [m2] (waterplane), sc [m2] (wetted area),
    lcb, lcf [-] (fractions of Lwl from the forward end of the waterline), cp, cm [-] (prismatic and
    midship coefficients).
    """

    volume: float
    lwl: float
    bwl: float
    tc: float
    aw: float
    sc: float
    lcb: float
    lcf: float
    cp: float
    cm: float

    def ratios(self) -> dict:
        """The DSYHS validity parameters (Keuning & Katgert 2008 ranges in docs/hull.md)."""
        return {
            "Lwl/Bwl": self.lwl / self.bwl,
            "Bwl/Tc": self.bwl / self.tc,
            "Lwl/V^(1/3)": self.lwl / self.volume ** (1 / 3),
            "Cp": self.cp,
            "Cm": self.cm,
            "LCB": self.lcb,
            "LCF": self.lcf,
            "Aw/V^(2/3)": self.aw / self.volume ** (2 / 3),
        }


#: validity box of Keuning & Katgert (2008) (the DSYHS hulls' range of each form parameter)
KK2008_RANGE = {
    "Lwl/Bwl": (2.73, 5.88),
    "Bwl/Tc": (2.46, 19.38),
    "Lwl/V^(1/3)": (4.34, 8.50),
    "Cp": (0.52, 0.60),
    "Cm": (0.65, 0.79),
    "LCB": (0.500, 0.582),
    "LCF": (0.518, 0.595),
    "Aw/V^(2/3)": (3.78, 12.67),
}


class FroudeTable:
    """A regression's R_r / (rho g V) at its tabulated Froude numbers, joined by a C1 monotone cubic.

    Calling it with Fn returns the PCHIP value, Fn held inside the table's range; with a complex-step Fn
    it returns ``value + 1j * dvalue/dFn * Im(Fn)`` (the spline's exact derivative).
    """

    def __init__(self, fn, values):
        self.fn = np.asarray(fn, dtype=float)
        self.spline = PchipInterpolator(self.fn, np.asarray(values, dtype=float))
        self.slope = self.spline.derivative()

    def __call__(self, fn):
        x = np.real(fn)
        xc = np.clip(x, self.fn[0], self.fn[-1])
        val = self.spline(xc)
        if np.iscomplexobj(fn):
            inside = (x >= self.fn[0]) & (x <= self.fn[-1])
            val = val + 1j * np.where(inside, self.slope(xc), 0.0) * np.imag(fn)
        return val


def dsyhs_kk2008(form: HullForm, clamp: bool = True):
    """R_r / (rho g V) of Keuning & Katgert (2008) as a C1 function of Fn (PCHIP through their table).

    Parameters
    ----------
    form : HullForm
        The hull's form parameters at its waterline.
    clamp : bool
        Evaluate the regression with each form parameter held inside the DSYHS range
        (:data:`KK2008_RANGE`) rather than extrapolating its linear terms.

    Returns
    -------
    FroudeTable
        ``r(Fn)`` [-] for 0 <= Fn <= 0.75; beyond, held at its 0.75 value.
    """
    a = KK2008_A
    q = form.ratios()
    if clamp:
        q = {k: float(np.clip(v, *KK2008_RANGE[k])) for k, v in q.items()}
    v3 = 1.0 / q["Lwl/V^(1/3)"]
    r = (
        a[0]
        + (a[1] * q["LCB"] + a[2] * q["Cp"] + a[3] / q["Aw/V^(2/3)"] + a[4] / q["Lwl/Bwl"]) * v3
        + (a[5] * q["LCB"] / q["LCF"] + a[6] * q["Bwl/Tc"] + a[7] * q["Cm"]) * v3
    )
    return FroudeTable(KK2008_FN, r)


def dsyhs_ks1998(form: HullForm):
    """R_r / (rho g V) of Keuning & Sonnenberg (1998), a C1 function of Fn (PCHIP), 0 <= Fn <= 0.60."""
    a = KS1998_A
    f = form
    v3 = f.volume ** (1 / 3) / f.lwl
    r = (
        a[0]
        + (a[1] * f.lcb + a[2] * f.cp + a[3] * f.volume ** (2 / 3) / f.aw + a[4] * f.bwl / f.lwl) * v3
        + (a[5] * f.volume ** (2 / 3) / f.sc + a[6] * f.lcb / f.lcf + a[7] * f.lcb**2 + a[8] * f.cp**2) * v3
    )
    return FroudeTable(KS1998_FN, r)


@dataclass
class Savitsky:
    """Savitsky (1964) prismatic planing hull, all forces through the CG ("short form").

    tau [rad] running trim, lam [-] mean wetted length / beam, cv [-] speed coefficient V / sqrt(g b),
    cl_beta, cl0 [-] lift coefficients, pressure_drag = Delta tan(tau) [N], friction_drag [N] (on the
    wetted bottom, at the mean bottom velocity), drag [N] = Delta tan tau + D_f / cos tau.
    """

    tau: np.ndarray
    lam: np.ndarray
    cv: np.ndarray
    cl_beta: np.ndarray
    cl0: np.ndarray
    pressure_drag: np.ndarray
    friction_drag: np.ndarray
    drag: np.ndarray


#: Newton iterations in Savitsky's two monotone equations (quadratic convergence from the start values:
#: 12 reach round-off over 1 <= V <= 25 m/s and 1e-6 <= C_Lbeta <= 1, tested)
_NEWTON_ITER = 12


def savitsky_wetted_length(cv, lcg_over_beam):
    """Mean wetted length-beam ratio lambda with the centre of pressure at the CG (Savitsky 1964 eq. 27).

    Solves lambda (0.75 - 1 / (5.21 Cv^2 / lambda^2 + 2.39)) = LCG / b by Newton (monotone in lambda)
    from lambda = LCG / (0.75 b) + 0.5; complex-step safe.

    Parameters
    ----------
    cv : numeric
        Speed coefficient V / sqrt(g b). [-]
    lcg_over_beam : float
        Centre of gravity forward of the transom over the chine beam. [-]
    """
    cv = np.asarray(cv)
    lam = lcg_over_beam / 0.75 + 0.5 + 0.0 * cv
    for _ in range(_NEWTON_ITER):
        q = 5.21 * cv**2 / lam**2 + 2.39
        f = lam * (0.75 - 1.0 / q) - lcg_over_beam
        df = 0.75 - 1.0 / q - lam * (2.0 * 5.21 * cv**2 / lam**3) / q**2
        lam = _floor(lam - f / df, 1e-3)
    return lam


def savitsky_planing(load, speed, beam, deadrise, lcg, rho=1025.0, nu=1.19e-6, g=9.81, delta_cf=0.0):
    """Savitsky's (1964) prismatic planing hull at free trim, with thrust, drag and lift through the CG.

    Parameters
    ----------
    load : numeric
        Weight carried by the planing bottom, Delta. [N]
    speed : numeric
        Speed. [m/s]
    beam : float
        Chine beam b. [m]
    deadrise : float
        Deadrise angle beta. [deg] (Savitsky's equations take it in degrees)
    lcg : float
        Centre of gravity forward of the transom. [m]
    rho, nu, g : float
        Water density [kg/m3], kinematic viscosity [m2/s], gravity [m/s2].
    delta_cf : float
        Roughness allowance added to C_F (Savitsky's example: 0.0004). [-]

    Returns
    -------
    Savitsky

    Notes
    -----
    Savitsky (1964) eqs. 15-16 and 27 (centre of pressure), special case of all forces through the CG:
    C_L0 = tau^1.1 (0.012 lambda^0.5 + 0.0055 lambda^2.5 / Cv^2) (tau in deg), C_Lbeta = C_L0 - 0.0065
    beta C_L0^0.6, C_Lbeta = Delta / (0.5 rho V^2 b^2); l_p / (lambda b) = 0.75 - 1 / (5.21 Cv^2 /
    lambda^2 + 2.39) = LCG / (lambda b) fixes lambda; mean bottom velocity V_m = V (1 - 0.012 tau^1.1 /
    (lambda^0.5 cos tau))^0.5, D_f = 0.5 rho V_m^2 lambda b^2 C_F / cos(beta), C_F = ITTC-1957 at
    V_m lambda b / nu (Savitsky used the ATTC line; the difference is ~3 %). Valid for 0.60 <= Cv <= 13,
    2 <= tau <= 15 deg, lambda <= 4.
    """
    V = np.asarray(speed)
    load = np.asarray(load)
    cv = V / math.sqrt(g * beam)
    lam = savitsky_wetted_length(cv, lcg / beam) + 0.0 * load
    ### C_L0 from C_Lbeta (Newton on C_L0 - 0.0065 beta C_L0^0.6 = C_Lbeta)
    clb = load / (0.5 * rho * _floor(V, 1e-9) ** 2 * beam**2)
    cl0 = _floor(clb, 1e-12)
    for _ in range(_NEWTON_ITER):
        f = cl0 - 0.0065 * deadrise * cl0**0.6 - clb
        df = 1.0 - 0.6 * 0.0065 * deadrise * cl0 ** (-0.4)
        cl0 = _floor(cl0 - f / df, 1e-12)
    tau_deg = (cl0 / (0.012 * lam**0.5 + 0.0055 * lam**2.5 / cv**2)) ** (1.0 / 1.1)
    tau = tau_deg * (math.pi / 180.0)
    vm = V * np.sqrt(_floor(1.0 - 0.012 * tau_deg**1.1 / (lam**0.5 * np.cos(tau)), 0.0))
    re = _floor(vm * lam * beam / nu, 1e5)
    cf = ittc57_cf(re) + delta_cf
    df_ = 0.5 * rho * vm**2 * lam * beam**2 * cf / math.cos(math.radians(deadrise))
    dp = load * np.tan(tau)
    return Savitsky(tau, lam, cv, clb, cl0, dp, df_, dp + df_ / np.cos(tau))


def savitsky_given_trim(load, speed, beam, deadrise, tau_deg, rho=1025.0, nu=1.19e-6, g=9.81, delta_cf=0.0):
    """Savitsky's (1964) prismatic planing hull at a given trim: wetted length, friction and total drag.

    The rows of his Table 1 (computational procedure) for one trial trim: C_Lbeta from the load, C_L0
    from the deadrise equation, lambda from the lift equation at the trim tau, V_1, Re, C_F and
    D_f = 0.5 rho V_1^2 lambda b^2 (C_F + Delta C_F) / cos(beta), D = Delta tan(tau) + D_f / cos(tau).

    Parameters
    ----------
    load : numeric
        Weight carried, Delta. [N]
    speed : numeric
        Speed. [m/s]
    beam : float
        Chine beam. [m]
    deadrise : float
        Deadrise angle. [deg]
    tau_deg : numeric
        Trim angle of the planing bottom. [deg]
    rho, nu, g, delta_cf : float
        Water density [kg/m3], kinematic viscosity [m2/s], gravity [m/s2], roughness allowance [-].

    Returns
    -------
    Savitsky
        (the ``tau`` field is the given trim [rad]).
    """
    V = np.asarray(speed)
    load = np.asarray(load)
    tau_deg = np.asarray(tau_deg, dtype=float)
    cv = V / math.sqrt(g * beam)
    clb = load / (0.5 * rho * _floor(V, 1e-9) ** 2 * beam**2)
    cl0 = _floor(clb, 1e-12)
    for _ in range(_NEWTON_ITER):
        f = cl0 - 0.0065 * deadrise * cl0**0.6 - clb
        df = 1.0 - 0.6 * 0.0065 * deadrise * cl0 ** (-0.4)
        cl0 = _floor(cl0 - f / df, 1e-12)
    ### lambda from the lift equation (monotone increasing in lambda), Newton from lambda = 2
    t11 = tau_deg**1.1
    lam = 2.0 + 0.0 * cl0
    for _ in range(3 * _NEWTON_ITER):
        f = t11 * (0.012 * lam**0.5 + 0.0055 * lam**2.5 / cv**2) - cl0
        df = t11 * (0.006 * lam**-0.5 + 0.01375 * lam**1.5 / cv**2)
        lam = _floor(lam - f / df, 1e-4)
    tau = tau_deg * (math.pi / 180.0)
    vm = V * np.sqrt(_floor(1.0 - 0.012 * t11 / (lam**0.5 * np.cos(tau)), 0.0))
    re = _floor(vm * lam * beam / nu, 1e5)
    cf = ittc57_cf(re) + delta_cf
    df_ = 0.5 * rho * vm**2 * lam * beam**2 * cf / math.cos(math.radians(deadrise))
    dp = load * np.tan(tau)
    return Savitsky(tau + 0.0 * lam, lam, cv, clb, cl0, dp, df_, dp + df_ / np.cos(tau))


def _floor(x, lo):
    """max(x, lo) on the real part, complex-step safe (the floor's derivative is zero)."""
    return np.where(np.real(x) < lo, lo + 0.0 * x, x)


def _smoothstep(x, a, b):
    """C1 cubic step from 0 at x <= a to 1 at x >= b (complex-step safe)."""
    u = (x - a) / (b - a)
    ur = np.real(u)
    return np.where(ur <= 0.0, 0.0 * u + 0.0, np.where(ur >= 1.0, 1.0 + 0.0 * u, u * u * (3.0 - 2.0 * u)))


@dataclass
class HullModel:
    """Everything the hull forces need, built once per boat (:func:`hull_model`).

    geometry : HullGeometry; form : HullForm at the static waterline; rest : (heave [m], pitch [rad]) of
    the static waterline with the boat's whole mass; mass [kg]; params : the ``[hull_resistance]`` table;
    residuary : FroudeTable, R_r / (rho g V)(Fn); planing_beam [m], planing_deadrise [deg], planing_lcg [m]
    (from the transom); ref_x [m] (body origin from the TRP).
    """

    geometry: HullGeometry
    form: HullForm
    rest: tuple
    mass: float
    params: dict
    residuary: object
    planing_beam: float
    planing_deadrise: float
    planing_lcg: float
    ref_x: float


def hull_form(geom: HullGeometry, heave, pitch, rho=1025.0) -> HullForm:
    """DSYHS form parameters of the hull at an upright waterline (from the station integrals)."""
    hs = hydrostatics(geom, heave, 0.0, pitch, rho, 1.0)
    x, bw, area = geom.x, hs.station_waterline, hs.station_area
    ### waterline ends: where the waterline chord crosses 2 cm, interpolated between stations
    thr = 0.02
    wet = np.nonzero(bw > thr)[0]
    if not wet.size:
        raise VppInputError("hull_shape", "the hull does not float at this waterline")
    i0, i1 = int(wet[0]), int(wet[-1])
    x_aft = x[i0] if i0 == 0 else x[i0] - (x[i0] - x[i0 - 1]) * (bw[i0] - thr) / (bw[i0] - bw[i0 - 1])
    x_fwd = (
        x[i1] if i1 == len(x) - 1 else x[i1] + (x[i1 + 1] - x[i1]) * (bw[i1] - thr) / (bw[i1] - bw[i1 + 1])
    )
    lwl = max(x_fwd - x_aft, 1e-6)
    bwl = float(bw.max())
    ax = float(area.max())
    # canoe-body draft at the deepest section: deepest keel point below the water
    n, _, _ = waterline_normal(0.0, pitch)
    depth = -(heave + n[0] * x[:, None] + n[2] * geom.sections[..., 1])
    tc = float(depth.max())
    i = int(area.argmax())
    cm = ax / max(bw[i] * tc, 1e-9)
    lcb = (x_fwd - hs.centre[0]) / lwl
    lcf = (x_fwd - hs.flotation_centre[0]) / lwl
    return HullForm(
        hs.volume, lwl, bwl, tc, hs.waterplane_area, hs.wetted_area, lcb, lcf, hs.volume / (ax * lwl), cm
    )


def hull_model(boat) -> HullModel:
    """The AC75 hull of ``boat`` (``[hull_shape]``, ``[hull_resistance]``) with its static waterline."""
    p = boat.params
    geom = ac75_hull(boat)
    rho = p["environment"]["rho_water"]
    mp = boat.mass_properties(1.0)
    h0, th0, _ = static_float(geom, mp.mass, float(mp.cg[0]), rho, cg_z=float(mp.cg[2]))
    form = hull_form(geom, h0, th0, rho)
    hr = p["hull_resistance"]
    hs = p["hull_shape"]
    xt = float(mp.cg[0]) + p["hull"]["ref_x"]
    beam = 2.0 * float(_shape_curve(hs["chine_half_breadth"], xt / p["hull"]["length"]))
    beta = float(_shape_curve(hs["deadrise"], hr["planing_deadrise_x"] / p["hull"]["length"]))
    return HullModel(
        geom, form, (h0, th0), mp.mass, hr, dsyhs_kk2008(form), beam, beta, xt, p["hull"]["ref_x"]
    )


@dataclass
class HullResistance:
    """Hull resistance at one state: total [N] and its parts, the regime weight and numbers.

    ``force`` and ``moment`` (about O, body frame) may be complex in a complex-step pass; the scalars
    are then their real parts.
    """

    total: float
    friction: float
    residuary_displacement: float
    pressure_planing: float
    planing_weight: float
    froude: float
    reynolds: float
    load: float
    force: np.ndarray
    moment: np.ndarray


def hull_resistance(
    model: HullModel, volume, wetted_area, centre, v_body, n_w, rho=1025.0, nu=1.19e-6, g=9.81
) -> HullResistance:
    """Resistance of the hull at a state: friction + residuary (DSYHS) blended into planing (Savitsky).

    Parameters
    ----------
    model : HullModel
    volume : float or complex
        Immersed volume at the state (:class:`Hydrostatics` or :func:`hydrostatics_dual`). [m3]
    wetted_area : float or complex
        Wetted area at the state. [m2]
    centre : array (3,)
        Centre of buoyancy, body frame: the resistance is applied there. [m]
    v_body : array (3,)
        Velocity of the hull (of O) through the water, body frame. [m/s]
    n_w : array (3,)
        Earth-up unit vector in the body frame (R[2, :]). [-]
    rho, nu, g : float
        Water density [kg/m3], kinematic viscosity [m2/s], gravity [m/s2].

    Returns
    -------
    HullResistance
        ``force`` opposes the velocity's component along the water surface, applied at the centre of
        buoyancy; ``moment`` is its moment about O.

    Notes
    -----
    R = (1 + k) R_F + (1 - w) Delta r_KK(Fn) + w Delta tan(tau_S), with
    R_F = 0.5 rho V^2 S C_F(Re) (ITTC-1957 on the wetted area S at the state, Re on 0.7 L as in the
    DSYHS reduction, L = L_wl,rest sqrt(S / S_rest) (a geometrically similar waterline shrinking with the
    wetted area) floored by ``reynolds_length_floor``, Re floored at 1e5), Delta = rho g V_state the
    load the hull carries (its buoyancy), r_KK the Keuning & Katgert (2008) R_r / (rho g V) at the
    hull's static-waterline form and Fn = V / sqrt(g L_wl,rest) (held at its Fn = 0.75 value beyond the
    regression, where its growth has slowed: +10 % from Fn 0.70 to 0.75 for the AC75), tau_S
    Savitsky's (1964) free trim for the load Delta with the planing bottom's centre of pressure at the
    boat's CG, and w a C1 step from 0 to 1 as Savitsky's wetted length-beam ratio lambda (a function of
    the speed coefficient only) falls from ``planing_lambda_start`` to ``planing_lambda_end`` (his
    validity limit lambda <= 4). Every term vanishes with the wetted area and the load: the resistance
    goes to zero smoothly as the hull leaves the water. Complex-step safe in every input.
    """
    p = model.params
    v = np.asarray(v_body)
    n_w = np.asarray(n_w)
    v_h = v - (v @ n_w) * n_w  # along the water surface
    V = np.sqrt(v_h @ v_h)
    load = rho * g * volume
    if np.real(V) < 1e-9 or np.real(volume) <= 0:
        z = np.zeros(3) + 0.0 * v
        return HullResistance(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, float(np.real(load)), z, z)
    ### friction (ITTC-1957) on the wetted area
    f = model.form
    L = np.sqrt(f.lwl**2 * wetted_area / f.sc + p["reynolds_length_floor"] ** 2)
    re = np.sqrt((V * 0.7 * L / nu) ** 2 + 1e10)
    rf = 0.5 * rho * V**2 * wetted_area * ittc57_cf(re) * p["form_factor"]
    ### residuary: DSYHS (displacement) blended into Savitsky's pressure drag where his method is valid
    fn = V / math.sqrt(g * f.lwl)
    lam = savitsky_wetted_length(
        V / math.sqrt(g * model.planing_beam), model.planing_lcg / model.planing_beam
    )
    l0, l1 = p["planing_lambda_start"], p["planing_lambda_end"]
    w = _smoothstep((l0 - lam) / (l0 - l1), 0.0, 1.0)
    rr = load * model.residuary(fn) if np.real(w) < 1 else 0.0 * load
    rp = 0.0 * load
    if np.real(w) > 0:
        sv = savitsky_planing(
            load, V, model.planing_beam, model.planing_deadrise, model.planing_lcg, rho, nu, g
        )
        rp = sv.pressure_drag
    total = rf + (1.0 - w) * rr + w * rp
    F = -total * v_h / V
    M = _cross(np.asarray(centre), F)
    re_ = [float(np.real(x)) for x in (total, rf, rr, rp, w, fn, re, load)]
    re_[5] = float(np.real(fn))
    return HullResistance(*re_, F, M)


@dataclass
class HullLoads:
    """Buoyancy and resistance of the hull (body frame, about O), possibly complex in a complex-step pass."""

    force: np.ndarray
    moment: np.ndarray
    buoyancy: np.ndarray
    buoyancy_moment: np.ndarray
    hydrostatics: Hydrostatics
    resistance: HullResistance


def hull_loads(model: HullModel, heave, R, v_body, rho=1025.0, nu=1.19e-6, g=9.81) -> HullLoads:
    """Buoyancy + resistance of the hull at a state, complex-step safe.

    Parameters
    ----------
    model : HullModel
    heave : float or complex
        Height of O above the undisturbed surface. [m]
    R : array (3, 3)
        Body-to-earth rotation (:func:`foilvpp.forces.rotation_matrix`), real or complex.
    v_body : array (3,)
        Velocity of O through the water, body frame (real or complex). [m/s]
    rho, nu, g : float
        Water density [kg/m3], kinematic viscosity [m2/s], gravity [m/s2].

    Returns
    -------
    HullLoads
        ``force``, ``moment`` (buoyancy + resistance) are what :func:`foilvpp.forces.loads` sums.

    Notes
    -----
    Buoyancy F = rho g V n_w, M = rho g Q x n_w (Archimedes over the smoothed waterline); resistance
    :func:`hull_resistance` at the state. With complex inputs the imaginary parts are h times the exact
    directional derivative (:func:`hydrostatics_dual`).
    """
    V, Q, S, n, hs = hydrostatics_dual(model.geometry, heave, R, rho, g)
    Fb = rho * g * V * n
    Mb = rho * g * _cross(Q, n)
    centre = Q / V if np.real(V) > 0 else np.zeros(3)
    res = hull_resistance(model, V, S, centre, v_body, n, rho, nu, g)
    return HullLoads(Fb + res.force, Mb + res.moment, Fb, Mb, hs, res)


_MODELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def hull_model_cached(boat) -> HullModel:
    """:func:`hull_model` built once per :class:`foilvpp.boat.Boat` object (boats are not mutated)."""
    m = _MODELS.get(boat)
    if m is None:
        m = _MODELS[boat] = hull_model(boat)
    return m


def hull_clear(model: HullModel, heave, R) -> bool:
    """Whether every station-polygon vertex is above the smoothed waterline band (depth < -eps - 1 mm).

    Parameters
    ----------
    model : HullModel
    heave : float or complex
        Height of O above the undisturbed surface (real part used). [m]
    R : array (3, 3)
        Body-to-earth rotation (real part used).

    Notes
    -----
    Between stations the hull surface is the straight (ruled) join of neighbouring polygons, so its
    lowest point is a vertex; above the band the kernel weight S(D) of every body point is zero, hence
    the hull's volume, its moments and wetted area and all their derivatives vanish exactly.
    """
    geom = model.geometry
    pts = getattr(geom, "_vertices", None)
    if pts is None:
        m = geom.sections.shape[1]
        pts = np.column_stack(
            [np.repeat(geom.x, m), geom.sections[..., 0].ravel(), geom.sections[..., 1].ravel()]
        )
        object.__setattr__(geom, "_vertices", pts)
    z = float(np.real(heave)) + pts @ np.real(R[2, :])
    return bool(z.min() > geom.eps + 1e-3)


def hull_component(ctx):
    """The hull as a force component of :func:`foilvpp.forces.loads` (an entry of its COMPONENTS list).

    Reads ``ctx.boat``, ``ctx.heave``, ``ctx.R``, ``ctx.v`` (complex-step safe) and the water properties
    of ``[environment]``; returns (F, M about O), body frame, and stores the real hydrostatics and
    resistance figures in ``ctx.hull`` (a dict) for the reports.
    """
    env = ctx.boat.params["environment"]
    model = hull_model_cached(ctx.boat)
    if hull_clear(model, ctx.heave, ctx.R):
        # clear of the smoothed waterline: exactly zero force and derivatives (C1 exit), 0.4 ms saved
        ctx.hull = {
            "volume_m3": 0.0,
            "load_N": 0.0,
            "wetted_m2": 0.0,
            "resistance_N": 0.0,
            "friction_N": 0.0,
            "Fn": 0.0,
            "planing_weight": 0.0,
            "centre_m": [0.0, 0.0, 0.0],
        }
        return np.zeros(3), np.zeros(3)
    hl = hull_loads(model, ctx.heave, ctx.R, ctx.v, env["rho_water"], env["nu_water"], env["g"])
    hs, r = hl.hydrostatics, hl.resistance
    try:
        ctx.hull = {
            "volume_m3": hs.volume,
            "load_N": r.load,
            "wetted_m2": hs.wetted_area,
            "resistance_N": r.total,
            "friction_N": r.friction,
            "Fn": r.froude,
            "planing_weight": r.planing_weight,
            "centre_m": hs.centre.tolist(),
        }
    except AttributeError:  # a context with __slots__
        pass
    return hl.force, hl.moment


def resistance_curve(model: HullModel, speeds, lift_fraction=0.0, rho=1025.0, nu=1.19e-6, g=9.81):
    """R(V) of the upright hull floating at the load (1 - lift_fraction) x the boat's weight.

    The hull's waterline at each load is its static float (heave and trim with the centre of buoyancy
    under the boat's CG); the foils' share of the weight only unloads the hull (their drag is not here).

    Returns a list of dicts (speed_ms, speed_kn, load_N, heave_m, trim_deg, wetted_m2, Fn, R_N and parts).
    """
    mass = model.mass * (1.0 - lift_fraction)
    geom = model.geometry
    cg_x = model.planing_lcg - model.ref_x
    h, th, _ = static_float(geom, mass, cg_x, rho)
    hs = hydrostatics(geom, h, 0.0, th, rho, g)
    out = []
    for V in np.atleast_1d(speeds):
        r = hull_resistance(
            model, hs.volume, hs.wetted_area, hs.centre, np.array([float(V), 0.0, 0.0]), hs.normal, rho, nu, g
        )
        out.append(
            {
                "speed_ms": float(V),
                "speed_kn": float(V) / 0.514444,
                "load_N": r.load,
                "heave_m": h,
                "trim_deg": math.degrees(th),
                "wetted_m2": hs.wetted_area,
                "Fn": r.froude,
                "R_N": r.total,
                "friction_N": r.friction,
                "residuary_N": r.residuary_displacement,
                "planing_N": r.pressure_planing,
                "w_planing": r.planing_weight,
            }
        )
    return out


# --------------------------------------------------------------------------------------------------
# plot (body plan and profile)
# --------------------------------------------------------------------------------------------------
def plot_hull(geom: HullGeometry, out_dir, waterline=None):
    """Write ``hull_body_plan.png`` and ``hull_profile.png`` (body plan, profile and half-breadth plan).

    ``waterline`` = (heave, pitch) draws the static waterline. Returns the paths written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = len(geom.x)
    xm = 0.5 * (geom.x[0] + geom.x[-1])
    fig, ax = plt.subplots(figsize=(7, 4))
    for i in range(0, n, max(1, n // 20)):
        s = geom.sections[i]
        side = s[:, 0] >= 0 if geom.x[i] >= xm else s[:, 0] <= 0  # fore body right, aft body left
        pts = s[side]
        ax.plot(pts[:, 0], pts[:, 1], color="C0" if geom.x[i] >= xm else "C1", lw=0.8)
    if waterline is not None:
        ax.axhline(-waterline[0], color="C2", ls="--", lw=0.8, label="static waterline (midship)")
        ax.legend(loc="upper center")
    ax.set_aspect("equal")
    ax.set_xlabel("y [m] (fore body right, aft body left)")
    ax.set_ylabel("z above the MWP [m]")
    ax.set_title(f"{geom.name}: body plan")
    p1 = out / "hull_body_plan.png"
    fig.savefig(p1, dpi=120, bbox_inches="tight")
    plt.close(fig)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    zmin = geom.sections[..., 1].min(axis=1)
    zmax = geom.sections[..., 1].max(axis=1)
    a1.plot(geom.x, zmin, label="keel line (bustle bottom)")
    a1.plot(geom.x, zmax, label="sheer")
    ac75 = geom.sections.shape[1] == 16  # the layout of ac75_hull: canoe keel at 2, chine at 6
    if ac75:
        a1.plot(geom.x, geom.sections[:, 2, 1], lw=0.8, label="canoe-body bottom at the centreline")
    if waterline is not None:
        h, th = waterline
        a1.plot(geom.x, -(h + math.sin(th) * geom.x) / math.cos(th), "--", label="static waterline")
    a1.set_ylabel("z [m]")
    a1.legend(fontsize=7)
    a1.set_title(f"{geom.name}: profile and half-breadths (x from O)")
    a2.plot(geom.x, geom.sections[..., 0].max(axis=1), label="max half-breadth")
    if ac75:
        a2.plot(geom.x, geom.sections[:, 6, 0], label="chine half-breadth")
    a2.set_xlabel("x [m]")
    a2.set_ylabel("y [m]")
    a2.legend(fontsize=7)
    p2 = out / "hull_profile.png"
    fig.savefig(p2, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return [p1, p2]


def main(argv=None) -> int:
    """``python -m foilvpp.hull [--plot DIR] [--boat FILE]``: static waterline, form and R(V) table."""
    from foilvpp.boat import load_boat

    ap = argparse.ArgumentParser(prog="python -m foilvpp.hull", description=main.__doc__)
    ap.add_argument("--plot", metavar="DIR", help="write the body plan and profile plots to DIR")
    ap.add_argument("--boat", metavar="FILE", help="boat parameters file (default: the shipped ac75.toml)")
    args = ap.parse_args(argv)
    try:
        boat = load_boat(args.boat)
        model = hull_model(boat)
    except (VppInputError, KeyError) as exc:
        ap.exit(2, f"error: {exc}\n")
    h0, th0 = model.rest
    f = model.form
    lines = [
        f"static float: mass {model.mass:.0f} kg, heave {h0:+.4f} m (draft {-h0:.3f} m at O), "
        f"trim {math.degrees(th0):+.3f} deg",
        f"form: V {f.volume:.3f} m3, Lwl {f.lwl:.2f} m, Bwl {f.bwl:.2f} m, Tc {f.tc:.3f} m, Aw {f.aw:.2f} m2, "
        f"S {f.sc:.2f} m2, LCB {f.lcb:.3f}, LCF {f.lcf:.3f}, Cp {f.cp:.3f}, Cm {f.cm:.3f}",
        "ratios: " + ", ".join(f"{k} {v:.3f}" for k, v in f.ratios().items()),
        "",
        "V_kn   " + "  ".join(f"lift {x:.0%}".rjust(12) for x in (0.0, 0.25, 0.5, 0.75)),
    ]
    speeds = np.arange(2.0, 26.01, 2.0) * 0.514444
    curves = [resistance_curve(model, speeds, lf) for lf in (0.0, 0.25, 0.5, 0.75)]
    for i, V in enumerate(speeds):
        lines.append(f"{V / 0.514444:5.1f}  " + "  ".join(f"{c[i]['R_N']:10.0f} N" for c in curves))
    if args.plot:
        for pth in plot_hull(model.geometry, args.plot, model.rest):
            lines.append(f"wrote {pth}")
    print("\n".join(lines))  # noqa: T201 (CLI edge)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
