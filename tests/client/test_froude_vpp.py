"""The VPP with the finite-Froude correction cube: lookups, the foils' loads, the exact Jacobian.

Oracles: the correction cube's node values (a spline interpolates its nodes), the interpolant's own
derivative API for complex-step lookups (Squire & Trapp 1998: exact to round-off), the force assembled by
hand from the two lookups (biplane cube + correction at Fr_c = V / sqrt(g S/b)), and central finite
differences of the full residual for the Jacobian (as tests/client/test_jacobian.py, same tolerance).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from synthcubes import PLANFORMS

import foilcubes as cubes
from foilcubes.spec import FOILS_FROUDE
from foilvpp import forces
from foilvpp.coefficients import CUBE_NAMES, CubeCoefficients, open_netcdf
from foilvpp.equilibrium import SCALE, VARIABLES, solve_equilibrium
from foilvpp.jacobian import DualCoefficients

ALPHA_FR = np.arange(-4.0, 16.01, 2.0)
DELTA_FR = np.array([0.0, 10.0, 20.0, 30.0, 45.0])
H_FR = np.array([0.01, 0.05, 0.1, 0.2, 0.4, 0.8, 1.5, cubes.DEEP_H_OVER_B])
FR = np.array([2.4, 3.0, 3.7, 4.6, 5.8, 7.5, 10.0, 15.0, 30.0])


def _corrections(alpha, delta, h, fr):
    """Smooth corrections of the lifting line's shape (docs/froude.md: lift loss and wave drag falling with
    depth and Froude number, ~10 % of lift at take-off)."""
    decay = np.exp(-4.0 * h) * (3.0 / fr) ** 2 * (1.0 + 0.002 * delta)
    cl = 0.09 * (alpha + 0.5)
    return {
        "dCL": -0.12 * cl * decay,
        "dCDi": -0.02 * cl**2 * decay,
        "dy_cp": 0.002 * decay,
        "CDw_3d": 0.02 * cl**2 * decay,
    }


def froude_dataset() -> xr.Dataset:
    a, d, h, f = np.meshgrid(ALPHA_FR, DELTA_FR, H_FR, FR, indexing="ij")
    vals = _corrections(a, d, h, f)
    deep = h >= cubes.DEEP_H_OVER_B
    data = {}
    for k, v in vals.items():
        v = np.where(deep, 0.0, v)
        data[k] = (FOILS_FROUDE.dim_names, np.broadcast_to(v, (2, 2, *v.shape)).copy())
    ds = xr.Dataset(
        data,
        coords={
            "planform": list(cubes.PLANFORMS),
            "profile": list(cubes.PROFILES),
            "alpha_fr": ALPHA_FR,
            "delta_fr": DELTA_FR,
            "h_over_b_fr": H_FR,
            "froude_c": FR,
        },
    )
    ds["mean_chord"] = (("planform",), np.array([0.5 * (c0 + c1) for _, c0, c1 in PLANFORMS.values()]))
    ds.attrs.update(
        generator_version="synthetic", git_commit="none", grid="synthetic", created="2026-01-01T00:00:00Z"
    )
    return ds


@pytest.fixture(scope="module")
def fcoeffs(synth_dir, tmp_path_factory):
    path = tmp_path_factory.mktemp("froude") / FOILS_FROUDE.filename
    cubes.write_cube(froude_dataset(), path, FOILS_FROUDE)
    ds = {n: open_netcdf(synth_dir / f"{n}.nc") for n in CUBE_NAMES}
    ds["foils_froude"] = open_netcdf(path)
    return CubeCoefficients(ds)


def test_lookup_nodes_and_complex_step(fcoeffs):
    """Node values returned exactly; a complex-step lookup carries the interpolant's derivatives."""
    out = fcoeffs.foil_froude("main", "naca0012", 4.0, 20.0, 0.1, 4.6)
    ref = _corrections(4.0, 20.0, 0.1, 4.6)
    for k, v in ref.items():
        assert out[k] == pytest.approx(v, rel=1e-12, abs=1e-15)
    assert fcoeffs.has_froude() and fcoeffs.froude_range() == (2.4, 30.0)
    h = 1e-30
    d = fcoeffs.foil_froude("main", "naca0012", 3.3, 17.0, 0.13, 5.1, derivatives=True)
    z = fcoeffs.foil_froude("main", "naca0012", 3.3, 17.0 + 0j, 0.13, 5.1 + 1j * h)
    for k in ("dCL", "CDw_3d"):
        assert z[k].real == pytest.approx(float(d[k]), rel=1e-14)
        assert z[k].imag / h == pytest.approx(float(d[f"d{k}_dfroude_c"]), rel=1e-12)


def test_dual_froude_lookup_is_the_interpolant_derivative_and_cached(fcoeffs):
    """Through :class:`DualCoefficients` (the Jacobian's complex-step passes) a correction lookup returns
    value + i h dc/dp with the interpolant's own derivatives, evaluated once per real point: the other
    directions of the same Jacobian reuse it (each direction perturbs a different input here)."""
    dual = DualCoefficients(fcoeffs)
    h = 1e-30
    d = fcoeffs.foil_froude("main", "naca0012", 3.3, 17.0, 0.13, 5.1, derivatives=True)
    for k, name in enumerate(("alpha_fr", "delta_fr", "h_over_b_fr", "froude_c")):
        args = [3.3 + 0j, 17.0 + 0j, 0.13 + 0j, 5.1 + 0j]
        args[k] += 1j * h
        z = dual.foil_froude("main", "naca0012", *args)
        for var in ("dCL", "dCDi", "CDw_3d"):
            assert z[var].real == pytest.approx(float(d[var]), rel=1e-14, abs=1e-16)
            assert z[var].imag / h == pytest.approx(float(d[f"d{var}_d{name}"]), rel=1e-12, abs=1e-14)
    assert dual.lookups == 1
    assert dual.foil_froude("main", "naca0012", 3.3, 17.0, 0.13, 5.1)["dCL"] == pytest.approx(float(d["dCL"]))


def _foil_args(boat, coeffs, speed=9.0, depth_tip=0.3):
    """Main foil, level, tip depth ``depth_tip``, boat speed ``speed`` (body x forward)."""
    mf = boat.params["main_foil"]
    point = np.array([0.0, 2.0, -1.0])
    span_out = np.array([0.0, 1.0, 0.0])
    normal = np.array([0.0, 0.0, 1.0])
    heave = 1.0 - depth_tip  # point at z = -1 below O: tip depth = -(heave - 1)
    env = boat.params["environment"]
    return (
        coeffs,
        mf["planform"],
        "naca0012",
        "biplane",
        point,
        span_out,
        normal,
        math.radians(3.0),
        coeffs.planform(mf["planform"]).span,
        coeffs.planform(mf["planform"]).span,
        np.eye(3),
        heave,
        np.array([speed, 0.0, 0.0]),
        np.zeros(3),
        env["rho_water"],
        env["nu_water"],
    ), env["g"]


@pytest.mark.parametrize("speed", [9.0, 20.6])
def test_foil_loads_take_the_correction(boat, fcoeffs, speed):
    """F(with froude) - F(biplane) = q S (dCL lift_dir + (dCDi + CDw_3d) u_hat) at Fr_c = V / sqrt(g S/b),
    hand-assembled from the two lookups (docs/froude.md "VPP use")."""
    args, g = _foil_args(boat, fcoeffs, speed)
    F0, _, st0, _ = forces.lifting_surface_loads(*args)
    F1, _, st1, _ = forces.lifting_surface_loads(*args, g=g)
    pf = fcoeffs.planform("main")
    fr = speed / math.sqrt(g * pf.mean_chord)
    assert st1.froude_c == pytest.approx(fr, rel=1e-12) and st0.froude_c == 0.0
    wc = fcoeffs.foil_froude("main", "naca0012", st0.alpha_deg, st0.delta_deg, st0.h_over_b, fr)
    q = 0.5 * boat.params["environment"]["rho_water"] * speed**2 * pf.area
    lift_dir, u_hat = np.array([0.0, 0.0, 1.0]), np.array([-1.0, 0.0, 0.0])
    want = q * (wc["dCL"] * lift_dir + (wc["dCDi"] + wc["CDw_3d"]) * u_hat)
    np.testing.assert_allclose(F1 - F0, want, rtol=1e-9, atol=1e-9 * np.max(np.abs(F0)))
    assert st1.CDw == pytest.approx(wc["CDw_3d"], rel=1e-12)
    assert st1.CL < st0.CL and st1.CDw > 0.0


def test_no_correction_without_gravity_or_for_other_models(boat, fcoeffs):
    args, g = _foil_args(boat, fcoeffs)
    classic = list(args)
    classic[3] = "classic"
    F0, *_ = forces.lifting_surface_loads(*classic)
    F1, *_ = forces.lifting_surface_loads(*classic, g=g)
    np.testing.assert_array_equal(F0, F1)


def test_froude_clamped_at_the_table_edges(boat, fcoeffs):
    """Beyond the table (V > 30 sqrt(g S/b)) the edge value stands and d/dV of the correction is 0."""
    args, g = _foil_args(boat, fcoeffs, speed=70.0)
    _, _, st, clamped = forces.lifting_surface_loads(*args, g=g)
    wc = fcoeffs.foil_froude("main", "naca0012", st.alpha_deg, st.delta_deg, st.h_over_b, 30.0)
    assert st.CDw == pytest.approx(wc["CDw_3d"], rel=1e-12)
    assert "froude_c" not in clamped


def central_jacobian(fun, x, scales, h_rel=1e-6):
    cols = []
    for i, sc in enumerate(scales):
        h = h_rel * sc
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        cols.append((fun(xp) - fun(xm)) / (2 * h))
    return np.column_stack(cols)


def test_equilibrium_and_exact_jacobian_with_froude(boat, fcoeffs, coeffs):
    """The equilibrium converges with the correction and its complex-step Jacobian (through the correction
    cube's derivatives and Fr_c(V)) matches central differences (test_jacobian.py's tolerance 1e-5)."""
    eq = solve_equilibrium(boat, fcoeffs, 12.0, 60.0, preset="free")
    assert eq.converged, eq.message
    assert eq.foils["main"].froude_c > 0.0 and eq.foils["main"].CDw > 0.0
    prob, _ = eq._context
    x = eq.state.copy()
    x[VARIABLES.index("flat")] = min(x[VARIABLES.index("flat")], 0.9)
    x[VARIABLES.index("reef")] = min(x[VARIABLES.index("reef")], 1.8)
    x[VARIABLES.index("rudder")] += 0.01
    J = prob.jacobian(x)
    Jfd = central_jacobian(prob.residual, x, [SCALE[v] for v in VARIABLES])
    for j, name in enumerate(VARIABLES):
        size = max(np.max(np.abs(Jfd[:, j])), 1e-3)
        assert np.max(np.abs(J[:, j] - Jfd[:, j])) < 1e-5 * size, name
    base = solve_equilibrium(boat, coeffs, 12.0, 60.0, preset="free")
    assert base.converged and base.foils["main"].CDw == 0.0
    assert isinstance(DualCoefficients(fcoeffs).foil_froude, type(fcoeffs.foil_froude))
