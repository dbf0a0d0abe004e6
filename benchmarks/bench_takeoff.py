"""Benchmark: take-off searches and the polar with the flying states.

Figures: the wall and CPU time of ``foilvpp.takeoff.takeoff_at`` per TWA (continuation and bisection in
TWS, the hull-borne branch below and above it), the number of equilibria it solves, and, full run only,
the wall and CPU time of the polar TWS 6:24:2 x TWA 30:180:5 (310 points, every point a speed and a
flying state; target 90 s wall on the 2-core machine), ``foilvpp.polar.compute_polar`` with the boom-0
envelope on one Dask worker process per core over the shipped cubes read locally (its CPU seconds summed
over the workers, CPU per point, the load average). The take-off figures use the shipped cubes read
locally (as the client interpolates them after download), else the synthetic cubes of
tests/client/synthcubes.py (the figures say which).

    .venv/bin/python benchmarks/bench_takeoff.py [--quick | --polar-only]
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def _coefficients():
    from foilvpp.coefficients import CUBE_NAMES, open_cube_folder

    shipped = REPO / "tables" / "cubes"
    if all((shipped / f"{n}.nc").is_file() for n in CUBE_NAMES):
        folder, source = shipped, "shipped cubes (tables/cubes)"
    else:
        sys.path.insert(0, str(REPO / "tests" / "client"))
        from synthcubes import write_synthetic_cubes

        folder = write_synthetic_cubes(tempfile.mkdtemp(prefix="bench-takeoff-"))
        source = "synthetic cubes (shipped cubes not built)"
    return open_cube_folder(folder), source


def _polar_states(folder: str, workers: int | None = None) -> dict:
    """Wall and CPU time of the 310-point polar with states (TWS 6:24:2 x TWA 30:180:5, boom 0 envelope:
    one equilibrium of the free preset per point, its heel trim and its modal analysis) on ``workers``
    Dask worker processes (default one per core; the target is a wall time on the 2-core machine), the
    cubes read locally by each worker (``foilvpp.physics.LocalCubesPhysics``). CPU: the sweeps' own CPU
    seconds summed over the workers (independent of the machine's load); load average before and after."""
    import numpy as np

    from foilvpp import physics, polar

    workers = workers or os.cpu_count() or 1

    req = polar.PolarRequest(
        tws=tuple(range(6, 25, 2)),
        twa=tuple(float(a) for a in range(30, 181, 5)),
        boom=(0.0,),
        trim="envelope",
    )
    load0 = os.getloadavg()[0]
    t = time.perf_counter()
    res = polar.compute_polar(req, physics.LocalCubesPhysics(folder), workers=workers)
    wall = time.perf_counter() - t
    ds = res.dataset
    v = ds["V_b"].values
    out = {
        "polar_6_24_x_30_180_wall_s": round(wall, 1),
        "polar_6_24_x_30_180_cpu_s_sweeps": round(res.cpu_s, 1),
        "polar_cpu_per_point_s": round(res.cpu_s / v.size, 3),
        "polar_workers": workers,
        "polar_load_average_1min_before_after": [round(load0, 2), round(os.getloadavg()[0], 2)],
    }
    out["polar_points"] = int(v.size)
    out["polar_points_with_speed"] = int(np.isfinite(v).sum())
    st = ds["status"].values
    out["polar_not_converged_share"] = round(float((st == polar.STATUSES.index("not converged")).mean()), 4)
    out["polar_not_converged_tws_twa"] = [
        f"{a:g}/{b:g}"
        for a, b, s_ in zip(
            np.broadcast_to(ds["tws"].values[:, None], st.shape).ravel(),
            np.broadcast_to(ds["twa"].values[None, :], st.shape).ravel(),
            st.ravel(),
            strict=True,
        )
        if s_ == polar.STATUSES.index("not converged")
    ]
    if "flight_state" in ds:
        codes, counts = np.unique(
            ds["flight_state"].values[np.isfinite(ds["flight_state"].values)], return_counts=True
        )
        out["polar_states"] = {str(int(k)): int(n) for k, n in zip(codes, counts, strict=True)}
    return out


def run(quick: bool) -> dict:
    from foilvpp.boat import load_boat
    from foilvpp.takeoff import takeoff_at

    coeffs, source = _coefficients()
    boat = load_boat()
    twas = (90.0,) if quick else (60.0, 90.0, 120.0, 150.0)
    per, rows = [], {}
    for a in twas:
        t, c = time.perf_counter(), time.process_time()
        pt = takeoff_at(boat, coeffs, a, (4.0, 14.0), tol_kn=0.05)
        per.append((time.perf_counter() - t, time.process_time() - c, pt.equilibria))
        rows[f"twa_{a:g}"] = {
            "tws_min_kn": pt.tws_min_kn,
            "vb_foil_kn": pt.vb_foil_kn,
            "vb_hull_kn": pt.vb_hull_kn,
        }
    res = {
        "coefficients": source,
        "takeoff_per_twa_wall_s": round(sum(p[0] for p in per) / len(per), 2),
        "takeoff_per_twa_cpu_s": round(sum(p[1] for p in per) / len(per), 2),
        "takeoff_equilibria_per_twa": round(sum(p[2] for p in per) / len(per), 1),
        "takeoff": rows,
    }
    if not quick and source.startswith("shipped"):
        res.update(_polar_states(str(REPO / "tables" / "cubes")))
    return res


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--polar-only", action="store_true", help="only the polar with states")
    a = ap.parse_args()
    if a.polar_only:
        print(json.dumps(_polar_states(str(REPO / "tables" / "cubes")), indent=2))
    else:
        print(json.dumps(run(a.quick), indent=2))
