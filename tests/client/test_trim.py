"""Optimal trims (foilvpp.trim) and the optimised polar's sweep, on the synthetic analytic cubes.

Oracles: a brute-force grid over two trims (the optimum of a continuous problem is at least the best grid
node that satisfies the same constraints); the first-order (KKT) conditions of the maximisation; central
differences of two converged equilibria for the implicit-function gradients (in this test only); the
solver's own tip-depth margin for the closed-form tip geometry; the definition of a maximum for the
refined VMG angle (no better VMG half a tolerance either side); the default polar's specification that heel
and ride height are trims (their polars vary with TWA).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from foilvpp.equilibrium import KNOT, solve_equilibrium
from foilvpp.trim import FORMULATION, TrimOptions, TrimProblem, _NoEquilibrium, kkt, optimise_trims
from foilvpp.variables import SCALE, to_internal

POINTS = ((12.0, 90.0), (12.0, 50.0))
#: the crew's trims without the rear-foil incidence: with a flap in the synthetic foils cube, the optimum
#: of alpha_rF drives the main foil's alpha to the cube's edge at these points (a table limit, not an
#: optimum of the boat), where the first-order conditions do not apply
TRIMS = ("heave", "heel", "boom", "cant")


@pytest.fixture(scope="module")
def optima(boat, coeffs):
    return {p: optimise_trims(boat, coeffs, *p, options=TrimOptions(trims=TRIMS)) for p in POINTS}


def test_optimum_converges_with_windward_heel_and_few_solves(optima):
    """Oracle: this model's measured trend (windward heel is worth boat speed in this model: the heel sits
    on its windward bound upwind and reaching) and the solve budget of the benchmark (a cold optimisation
    in at most 30 equilibrium solves)."""
    for p, r in optima.items():
        assert r.success, (p, r.message)
        assert r.trims["heel"] < 0.0, p
        assert r.solves <= 30, (p, r.solves)


@pytest.mark.slow
@pytest.mark.parametrize("point", POINTS)
def test_optimum_beats_a_brute_force_grid_over_two_trims(boat, coeffs, point):
    """Oracle: brute force. Trims ride height and cant only (heel fixed at -5 deg, boom at 0): a 7 x 7 grid
    of converged equilibria over the optimum's heave +-0.3 m and cant +-6 deg, visited in a snake so
    that each node starts from its neighbour; the optimised V_b is at least the best grid node that
    satisfies the same constraints less the grid's resolution (the largest V_b step between neighbouring
    nodes there), and in fact at least the best node less 1e-6 m/s (a continuous optimum over a set that
    contains every node)."""
    options = TrimOptions(trims=("heave", "cant"), fixed=(("heel", -5.0),))
    res = optimise_trims(boat, coeffs, *point, options=options)
    assert res.success, res.message
    tp = TrimProblem(boat, coeffs, *point, options=options)
    heaves = res.trims["heave"] + np.linspace(-0.3, 0.3, 7)
    cants = np.clip(res.trims["cant"] + np.linspace(-6.0, 6.0, 7), 0.0, 45.0)
    V = np.full((7, 7), np.nan)
    tp.last = res.eq
    for i, h in enumerate(heaves):
        for j in range(7) if i % 2 == 0 else range(6, -1, -1):
            try:
                out = tp.evaluate(tp.z_of({"heave": h, "cant": cants[j]}))
            except _NoEquilibrium:
                continue
            if np.min(out["g"]) >= 0:
                V[i, j] = out["V"]
    assert np.isfinite(V).sum() >= 8
    i, j = np.unravel_index(np.nanargmax(V), V.shape)
    steps = [
        abs(V[i, j] - V[a, b])
        for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
        if 0 <= a < 7 and 0 <= b < 7 and np.isfinite(V[a, b])
    ]
    resolution = max(steps, default=0.0)
    assert res.eq.V_b_ms >= V[i, j] - resolution
    assert res.eq.V_b_ms >= V[i, j] - 1e-6


def test_kkt_conditions_at_the_optimum(boat, coeffs, optima):
    """Oracle: first-order optimality of max V_b s.t. bounds and constraints. At the returned trims the
    Lagrangian gradient (projected gradient) is below 1e-2 of the gradient (SLSQP stops when V_b/10 changes
    by less than ftol = 1e-6 per step: with steps of ~1e-3 scaled units that leaves a projected gradient of
    up to ~1e-2 of the gradient),
    each multiplier of an active bound or constraint is >= 0 (less 1e-6 kn of round-off), and the
    gradient on the free trims vanishes."""
    for p, r in optima.items():
        tp = TrimProblem(boat, coeffs, *p, options=TrimOptions(trims=TRIMS))
        tp.last = r.eq
        z = tp.z_of(r.trims)
        k = kkt(tp, z)
        assert k["residual"] < 1e-2, (p, k)
        assert all(m >= -1e-6 for m in k["active"].values()), (p, k["active"])
        out = tp.evaluate(z)
        scale = float(np.linalg.norm(out["dV"]))
        for t, g in k["projected_gradient"].items():
            assert abs(g) <= 1e-2 * scale, (p, t, g)


def test_implicit_function_gradient_against_two_converged_equilibria(boat, coeffs, optima):
    """Oracle: central differences of two converged equilibria (used here only, as the reference), step
    1e-3 of each trim's scale: truncation O(h^2) ~ 1e-6 relative, solver tolerance 1e-9 / 1e-3 = 1e-6;
    the exact gradient must agree to 1e-4 relative (or 1e-6 m/s per scaled unit absolute). The same for
    the tip-depth constraint's gradient."""
    p = POINTS[0]
    r = optima[p]
    trims = dict(r.trims)
    trims["heel"] = 2.0  # off the bound, so both sides are admissible
    trims["heave"] = trims["heave"] - 0.2
    tp = TrimProblem(boat, coeffs, *p, options=TrimOptions(trims=TRIMS))
    tp.last = r.eq
    z = tp.z_of(trims)
    out = tp.evaluate(z)
    i_tip = out["names"].index("tip depth >= breach margin")
    for j, t in enumerate(tp.trims):
        h = 1e-3
        vals = []
        for sgn in (1, -1):
            zz = z.copy()
            zz[j] += sgn * h
            fixed = tp.user(zz)
            eq = solve_equilibrium(
                boat,
                coeffs,
                *p,
                preset=FORMULATION,
                unknowns=tp.unknowns,
                equations=tp.equations,
                guess=out["eq"],
                fixed=fixed,
                tol=1e-12,
            )
            assert eq.converged, eq.message
            vals.append((eq.V_b_ms, eq.margins["tip_depth_m"]))
        fd_v = (vals[0][0] - vals[1][0]) / (2 * h)
        fd_tip = (vals[0][1] - vals[1][1]) / (2 * h)
        assert out["dV"][j] == pytest.approx(fd_v, rel=1e-4, abs=1e-6), t
        assert out["dg"][i_tip][j] == pytest.approx(fd_tip, rel=1e-4, abs=1e-6), t


def test_tip_depth_geometry_is_the_solvers(boat, coeffs, optima):
    """Oracle: the equilibrium's own tip-depth margin (its ride-height equation) at the same state."""
    for p, r in optima.items():
        tp = TrimProblem(boat, coeffs, *p)
        assert tp.tip_depth(r.eq.state) == pytest.approx(r.eq.margins["tip_depth_m"], abs=1e-12)


def test_max_heel_and_cavitation_constraints_hold(boat, coeffs):
    """Oracle: the constraints themselves. With --max-heel 2 the heel is <= 2 deg; with --no-cavitation
    every foil's cavitation margin (recomputed from the equilibrium's foil states) is >= 0, or the result
    says the constraints are violated."""
    r = optimise_trims(boat, coeffs, 12.0, 90.0, options=TrimOptions(max_heel=-3.0))
    assert r.converged and r.trims["heel"] <= -3.0 + 1e-9
    r = optimise_trims(boat, coeffs, 12.0, 90.0, options=TrimOptions(no_cavitation=True))
    assert r.converged
    tp = TrimProblem(boat, coeffs, 12.0, 90.0)
    margins = tp.cavitation_margins(r.eq.state)
    if r.success:
        assert all(m >= -1e-6 for m in margins.values() if np.isfinite(m)), margins
    else:
        assert "constraints violated" in r.message or "SLSQP" in r.message


def test_max_heel_out_of_range_is_an_input_error():
    """Oracle: the heel bounds of foilvpp.variables (-5..25 deg)."""
    from foilvpp.errors import VppInputError

    with pytest.raises(VppInputError, match="max-heel"):
        TrimOptions(max_heel=40.0)


@pytest.mark.slow
def test_default_polar_frees_heel_and_heave_and_refines_vmg(boat, coeffs):
    """Oracles: the default polar's specification that heel and ride height are trims (their polars vary
    with TWA: spread > 0.2 deg and > 2 cm over TWA 40-170); the definition of a maximum for the refined VMG
    angles: the refined VMG is at least the best grid point's, and an independent (cold) optimisation half a
    tolerance either side is not better by more than 1 % (on these synthetic cubes with a flap, the
    optimum of the rear-foil incidence sits at the foils cube's alpha edge, where SLSQP stops at a
    table-limited point whose V_b depends on the start by up to ~1 %)."""
    from foilvpp import polar
    from foilvpp.physics import CorePhysics

    phys = CorePhysics(boat, coeffs)
    task = polar.SweepTask(
        12.0, "naca0012", 0.0, tuple(float(a) for a in range(40, 171, 10)), 100.0, 5, "optimal"
    )
    recs = polar.run_trim_sweep(task, phys)
    grid = [r for r in recs if r["kind"] == "grid" and r["converged"]]
    assert len(grid) >= 10
    heel = np.array([r["heel"] for r in grid])
    heave = np.array([r["heave"] for r in grid])
    assert np.ptp(heel) > 0.2 and np.ptp(heave) > 0.02
    refined = [r for r in recs if r["kind"] != "grid"]
    assert refined
    for r in refined:
        twa = r["twa"]
        sign = 1.0 if "upwind" in r["kind"] else -1.0
        side = [g for g in grid if g["status"] in polar.KEPT and ((g["twa"] < 90) == (sign > 0))]
        assert sign * r["VMG"] >= max(sign * g["VMG"] for g in side) - 1e-6
        for d in (-polar.VMG_ANGLE_TOL / 2, polar.VMG_ANGLE_TOL / 2):
            o = optimise_trims(boat, coeffs, 12.0, twa + d)
            assert o.converged
            vmg = o.eq.V_b_kn * math.cos(math.radians(twa + d))
            assert sign * vmg <= sign * r["VMG"] * 1.01, (r["kind"], twa, d)


def test_gradient_units():
    """Oracle: unit conversion (deg -> rad, m/s -> kn): a gradient of 1 m/s per scaled unit of heel is
    1 / (SCALE * KNOT) kn per rad, i.e. that times pi/180 per deg."""
    assert to_internal("heel", 1.0) == pytest.approx(math.pi / 180)
    assert SCALE["heel"] > 0 and KNOT == pytest.approx(0.514444, rel=1e-5)


def test_optimised_sweep_split_into_upwind_and_downwind_chains():
    """The optimised polar's tasks: per (TWS, profile) a downwind chain (TWA >= 90 deg) and an upwind one
    (TWA < 90 deg) that leads in from the downwind chain's start (the request's TWA nearest ``start_twa``),
    downwind chains first; a grid on one side only stays one task. Oracle: the specification of
    ``PolarRequest.tasks`` (every grid TWA in exactly one task, distinct checkpoint keys)."""
    from foilvpp import polar

    req = polar.PolarRequest(tws=(12.0, 14.0), twa=tuple(float(a) for a in range(30, 181, 10)))
    tasks = req.tasks()
    assert [t.side for t in tasks] == ["downwind", "downwind", "upwind", "upwind"]
    assert len({t.key for t in tasks}) == 4
    for tws in (12.0, 14.0):
        mine = [t for t in tasks if t.tws == tws]
        assert sorted(a for t in mine for a in t.twa) == list(req.twa)
        down, up = mine
        assert min(down.twa) >= polar.UPWIND_DOWNWIND_SPLIT_DEG > max(up.twa)
        assert down.lead_twa is None and up.lead_twa == 100.0
    one = polar.PolarRequest(tws=(12.0,), twa=(120.0, 150.0)).tasks()
    assert [(t.side, t.lead_twa) for t in one] == [("both", None)]


def test_split_chains_follow_the_whole_sweeps_path(boat, coeffs):
    """The two chains of a sweep give the whole sweep's optima: the upwind chain solves its lead (TWA 100,
    the downwind chain's start) first and continues from it as the whole sweep does, so on a grid whose
    upwind points are reached from 100 directly (TWA 60, 80, 100, 120) every grid record is the same (to
    1e-9); the lead is not recorded and each chain refines only its own side's VMG angle. Oracle: the
    whole sweep (one task) on the same synthetic cubes."""
    from foilvpp import polar
    from foilvpp.physics import CorePhysics

    phys = CorePhysics(boat, coeffs)
    twa = (60.0, 80.0, 100.0, 120.0)
    whole = polar.SweepTask(12.0, "naca0012", 0.0, twa, 100.0, 5, "optimal", vmg_angles=False)
    down, up = polar.PolarRequest(tws=(12.0,), twa=twa, vmg_angles=False).tasks()
    ref = {r["twa"]: r for r in polar.run_trim_sweep(whole, phys)}
    split = polar.run_trim_sweep(down, phys) + polar.run_trim_sweep(up, phys)
    assert sorted(r["twa"] for r in split) == list(twa)  # the lead once, from the downwind chain
    for r in split:
        for k in ("V_b", "heel", "heave", "flat", "cant", "boom", "flap", "status"):
            a, b = r[k], ref[r["twa"]][k]
            assert (a == b) if isinstance(a, str) else np.isclose(a, b, rtol=0, atol=1e-9), (r["twa"], k)
    up_v = polar.SweepTask(**{**up.__dict__, "vmg_angles": True})
    kinds = {r["kind"] for r in polar.run_trim_sweep(up_v, phys)}
    assert kinds == {"grid", "vmg upwind"}
