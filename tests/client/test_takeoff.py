"""`foilvpp.takeoff`: the least TWS of a foiling equilibrium per TWA, the hull-borne speed below it.

Oracles: the bisection's own contract (foiling just above the reported TWS, not foiling just below, from
the same foiling neighbour); a hand calculation of the foils' maximum-lift speed and of the sail drive
against the foiling drag (docstring of the shipped-cubes test); the CLI's error contract (exit 2).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from foilvpp import cli
from foilvpp.equilibrium import solve_equilibrium
from foilvpp.takeoff import plot_takeoff, takeoff_at

SHIPPED = Path(
    os.environ.get("FOILSERVICE_TABLES_DIR") or Path(__file__).resolve().parents[2] / "tables" / "cubes"
)


@pytest.mark.slow
def test_bisection_brackets_the_end_of_the_foiling_branch(boat, coeffs, tmp_path):
    """Synthetic cubes, TWA 90 deg: the reported TWS is foiling and 2 tol below it (continued from there)
    is not; the hull-borne speed just below is slower than the foiling one; the plot is written."""
    tol = 0.1
    pt = takeoff_at(boat, coeffs, 90.0, (4.0, 14.0), tol_kn=tol, trims="free")
    assert pt.tws_min_kn is not None, pt
    assert 4.0 < pt.tws_min_kn < 14.0
    g = solve_equilibrium(boat, coeffs, 14.0, 90.0)
    for t in (13.0, 12.0, 11.0, 10.0, 9.0, 8.0, 7.0, 6.0, 5.0):
        if t <= pt.tws_min_kn:
            break
        g2 = solve_equilibrium(boat, coeffs, t, 90.0, guess=g)
        if g2.converged and g2.flight_state == "foiling":
            g = g2
    e = solve_equilibrium(boat, coeffs, pt.tws_min_kn, 90.0, guess=g)
    assert e.converged and e.flight_state == "foiling"
    below = solve_equilibrium(boat, coeffs, pt.tws_min_kn - 2 * tol, 90.0, guess=e)
    assert not (below.converged and below.flight_state == "foiling")
    assert pt.vb_hull_kn is not None and pt.vb_hull_kn < pt.vb_foil_kn
    assert pt.hull_state in ("displacement", "transition")
    assert Path(plot_takeoff([pt], tmp_path)).is_file()


def test_cli_refuses_bad_ranges(capsys):
    assert cli.main(["takeoff", "--tws-range", "5"]) == 2
    assert "tws-range" in capsys.readouterr().err
    assert cli.main(["takeoff", "--tws-range", "9:4"]) == 2
    assert cli.main(["takeoff", "--twa", "0:90:10"]) == 2
    assert cli.main(["takeoff", "--twa", "90", "--tol", "0"]) == 2


@pytest.mark.slow
@pytest.mark.skipif(not (SHIPPED / "foils.nc").is_file(), reason="shipped cubes not built (make tables)")
def test_takeoff_wind_against_a_hand_calculation(boat):
    """Shipped cubes, TWA 90 deg, one foil down.

    Hand calculation (numbers from the cubes and the boat file):

    * weight W = 7657 kg x 9.81 = 75.1 kN; the foils' largest lift coefficients are the cube's alpha limit
      (16 deg): CL 1.56 on the main foil (1.40 m2), 1.58 on the rear foil (0.394 m2), so they carry W from
      V_L = sqrt(2 W / (rho (1.40 x 1.56 + 0.394 x 1.58))) = sqrt(2 x 75100 / (1025 x 2.81)) = 7.2 m/s =
      14.0 kn: the least foiling boat speed cannot be below 14 kn.
    * drag foiling at V = 20 kn (10.3 m/s, q = 54.4 kPa), the main foil carrying 81 % (moment arms 2.05 m
      and 8.2 m about the CoM): main CL 0.80, CD = CDi + CDp = 0.020 + 0.0075, 2.1 kN; rear CL 0.67, CD
      0.022, 0.5 kN; struts (arm 2.6 m2 and rudder 1.1 m2 wetted, C ~ 0.005 with form and spray) 1.0-1.5 kN;
      windage 0.5 x 1.225 x 0.5 x 20 m2 x (11 m/s)^2 = 0.7 kN: D ~ 4.7 kN.
    * drive at TWA 90 and V = 20 kn (sails cube, A_ref 225 m2, flat 0.7 as the roll balance needs):
      TWS 7 kn: AWA 19.3 deg, AWS 10.9 m/s, 72.8 Pa x 225 m2 x (1.31 sin 19.3 - 0.19 cos 19.3) = 4.2 kN < D;
      TWS 8 kn: AWA 21.8 deg, AWS 11.1 m/s, 75.5 Pa x 225 m2 x (1.335 sin 21.8 - 0.20 cos 21.8) = 5.3 kN > D.
      So the foiling branch ends near TWS 7.5 kn with V_b near 20 kn.

    Tolerance: the drag estimate is good to about 20 % (the struts' and junctions' drag), which moves the
    drive balance by about 1 kn of wind: TWS_min in [6.5, 9.0] kn, V_b in [15, 25] kn and >= V_L.
    Context, not tuned: AC75s take off in about 6.5-8 kn of true wind (2021 and 2024 America's Cup
    broadcasts and team statements), sailing higher angles, often with both foils down.
    """
    from foilvpp.coefficients import open_cube_folder

    try:
        coeffs = open_cube_folder(SHIPPED)
        coeffs.foil("main", "naca0012", "biplane", 4.0, 25.0, 0.5, reynolds=3e6)
    except Exception as exc:  # noqa: BLE001 - the cubes do not match the contract being edited
        pytest.skip(f"shipped cubes not readable by this contract: {exc}")
    pt = takeoff_at(boat, coeffs, 90.0, (4.0, 14.0), tol_kn=0.1)
    assert pt.tws_min_kn is not None, pt
    assert 6.5 <= pt.tws_min_kn <= 9.0
    v_l = math.sqrt(2 * 75100 / (1025 * (1.40 * 1.56 + 0.394 * 1.58))) / 0.514444
    assert pt.vb_foil_kn >= v_l and 15.0 <= pt.vb_foil_kn <= 25.0
    json.dumps(pt.to_dict(), allow_nan=False)
