"""Benchmark: equilibria started from a neighbour's solution (TWA 5 deg away), on one core.

Figures (at TWS 12 kn, and in a full run also at 14 kn: ``tws14``): the median time of one equilibrium
of the default free-sailing model (7 equations with the yaw balance and the ride-height setpoint, heel at
the neighbour's trim; target <= 15 ms), of a default-preset point with its heel trim (several equilibria),
of the thesis's 5-DOF preset; the exact Jacobian's cost (the unknowns' columns and all 12 variables'), a
residual's, and the solver's residual and Jacobian evaluations. The coefficients are the shipped cubes
(tables/cubes) read locally exactly as the client interpolates them after download; if they are not built
yet, the synthetic analytic cubes of tests/client/synthcubes.py (the figures say which).

    .venv/bin/python benchmarks/bench_equilibrium.py [--quick] [--cubes DIR]
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
#: CPU time of this process (one core): on the shared 2-core machine, wall time mostly measures the
#: other jobs' load; the process's CPU time is what the target is about
CLOCK = time.process_time


def _coefficients(cubes=None):
    from foilvpp.coefficients import CUBE_NAMES, open_cube_folder

    shipped = REPO / "tables" / "cubes"
    if cubes is not None:
        folder, source = Path(cubes), f"cubes in {cubes}"
    elif all((shipped / f"{n}.nc").is_file() for n in CUBE_NAMES):
        folder, source = shipped, "shipped cubes (tables/cubes)"
    else:
        sys.path.insert(0, str(REPO / "tests" / "client"))
        from synthcubes import write_synthetic_cubes

        folder = write_synthetic_cubes(tempfile.mkdtemp(prefix="bench-eq-"))
        source = "synthetic cubes (shipped cubes not built)"
    return open_cube_folder(folder), source


def _median_solve(solve, reps):
    for _ in range(2):  # warm-up
        solve()
    samples = []
    for _ in range(reps):
        t = CLOCK()
        eq = solve()
        samples.append(CLOCK() - t)
    return samples, eq


def run(quick: bool = False, cubes=None) -> dict:
    """The figures at TWS 12 kn (the target's), and unless ``quick`` also the same at TWS 14 kn (``tws14``):
    at TWS 12 the TWA 145 deg point has no foiling equilibrium with the parasitic drag terms (the solver's
    failure path, ~200 ms, is one third of the samples), at TWS 14 every point foils."""
    res = _run_at(12.0, quick, cubes)
    if not quick and "error" not in res:
        other = _run_at(14.0, quick, cubes)
        res["tws14"] = {
            k: other[k]
            for k in (
                "median_ms",
                "p90_ms",
                "trimmed_median_ms",
                "all_converged",
                "solver_residual_evaluations",
                "solver_jacobian_evaluations",
            )
        }
    return res


def _run_at(tws: float, quick: bool, cubes) -> dict:
    """Median CPU times of equilibria from a neighbour's solution at ``tws`` [kn], the Jacobian's cost."""
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    except (AttributeError, OSError):
        pass
    from foilvpp.boat import load_boat
    from foilvpp.equilibrium import VARIABLES, solve_equilibrium

    coeffs, source = _coefficients(cubes)
    boat = load_boat()
    twa0 = 50.0
    twas = [twa0 + 5.0] if quick else [twa0 + 5.0, 95.0, 145.0]
    reps = 5 if quick else 11
    single, trimmed, thesis, iters, jevs, eq_per_trim, ok = [], [], [], [], [], [], True
    jac_ms, jac_all_ms, res_ms = [], [], []
    for twa in twas:
        nb = solve_equilibrium(boat, coeffs, tws, twa - 5.0)
        if not nb.converged:
            return {"bench": "equilibrium", "error": f"neighbour did not converge: {nb.message}"}
        # one equilibrium of the default (free-sailing) model: 7 equations with yaw and ride height
        s, eq = _median_solve(
            lambda twa=twa, nb=nb: solve_equilibrium(
                boat, coeffs, tws, twa, guess=nb, preset="free-flat", fixed={"heel": nb.heel_deg}
            ),
            reps,
        )
        single += s
        ok &= eq.converged
        iters.append(eq.iterations)
        jevs.append(eq.jacobian_evaluations)
        prob, _ = eq._context
        iu = [VARIABLES.index(u) for u in eq.unknowns]
        for cols, out in ((iu, jac_ms), (None, jac_all_ms)):
            t = CLOCK()
            for _ in range(reps):
                prob.jacobian(eq.state, cols)
            out.append((CLOCK() - t) / reps)
        t = CLOCK()
        for _ in range(5 * reps):
            prob.residual(eq.state)
        res_ms.append((CLOCK() - t) / (5 * reps))
        # the default preset: the heel trim (a few equilibria) included
        s, eq = _median_solve(
            lambda twa=twa, nb=nb: solve_equilibrium(boat, coeffs, tws, twa, guess=nb), reps
        )
        trimmed += s
        ok &= eq.converged
        eq_per_trim.append(int(eq.message.rsplit("(", 1)[-1].split()[0]) if "maximises" in eq.message else 1)
        # the thesis's 5-DOF preset (no yaw), for comparison with earlier figures
        nb5 = solve_equilibrium(boat, coeffs, tws, twa - 5.0, preset="5dof")
        s, eq = _median_solve(
            lambda twa=twa, nb5=nb5: solve_equilibrium(boat, coeffs, tws, twa, guess=nb5, preset="5dof"), reps
        )
        thesis += s
        ok &= eq.converged
    med = statistics.median(single) * 1e3

    def ms(v):
        return round(statistics.median(v) * 1e3, 2)

    return {
        "bench": "equilibrium",
        "coefficients": source,
        "median_ms": round(med, 2),
        "p90_ms": round(sorted(single)[int(0.9 * (len(single) - 1))] * 1e3, 2),
        "target_ms": 15.0,
        "meets_target": med <= 15.0,
        "trimmed_median_ms": ms(trimmed),
        "equilibria_per_trimmed_point": eq_per_trim,
        "thesis_5dof_median_ms": ms(thesis),
        "jacobian_unknowns_ms": ms(jac_ms),
        "jacobian_all_variables_ms": ms(jac_all_ms),
        "residual_ms": ms(res_ms),
        "solver_residual_evaluations": iters,
        "solver_jacobian_evaluations": jevs,
        "clock": "process CPU time",
        "all_converged": bool(ok),
        "samples": len(single),
        "tws_kn": tws,
        "twa_deg": twas,
        "load_average_1min": round(os.getloadavg()[0], 2),
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--cubes", default=None, help="folder of cubes (default: tables/cubes, else synthetic)")
    args = p.parse_args(argv)
    res = run(args.quick, args.cubes)
    for k, v in res.items():
        print(f"{k:>22}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
