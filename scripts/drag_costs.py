#!/usr/bin/env python
"""Print the table of docs/forces.md: the boat speed each parasitic drag term costs.

At TWS 12 and 14 kn, TWA 50 / 90 / 140 deg, the free-sailing equilibrium (default preset, heel trimmed)
with every term of the drag inventory (foilvpp.drag), then with each term switched off in turn (its force
and moment subtracted from the loads), and with all of them off (the model before the inventory). The
V_b change is V_b(all terms) - V_b(term off): negative = the speed the term costs. The drag column is
the term's drag along the course at the TWA 90 equilibrium with every term.

    .venv/bin/python scripts/drag_costs.py [--cubes DIR] [--json]

Coefficients: the cubes of tables/cubes read locally (as the client interpolates them after download).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from foilreport.forces import format_cost_table, term_costs  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cubes", default=str(HERE.parent / "tables" / "cubes"), help="folder of the cubes")
    ap.add_argument("--json", action="store_true", help="print the results as JSON as well")
    args = ap.parse_args(argv)
    from foilvpp.boat import load_boat
    from foilvpp.coefficients import CUBE_NAMES, open_cube_folder

    folder = Path(args.cubes)
    missing = [n for n in CUBE_NAMES if not (folder / f"{n}.nc").is_file()]
    if missing:
        print(
            f"cubes: {folder} lacks {', '.join(missing)} (run `make tables` or pass --cubes DIR)",
            file=sys.stderr,
        )
        return 2
    coeffs = open_cube_folder(folder)
    t0 = time.process_time()
    res = term_costs(load_boat(), coeffs)
    print(format_cost_table(res))
    print()
    for (tws, twa), b in res["base"].items():
        print(
            f"TWS {tws:g} TWA {twa:g}: V_b {b['V_b_kn']:.2f} kn ({b['state']}), heel {b['heel_deg']:.2f} deg, "
            f"flat {b['flat']:.3f}, total drag {b.get('total_drag_N', float('nan')) / 1e3:.2f} kN"
        )
    for r in res["rows"]:
        off = {f"{k[0]:g}/{k[1]:g}": s for k, s in r["states_off"].items() if s != "foiling"}
        if off:
            print(f"  {r['term']} off: not foiling at {off}")
    print(f"({time.process_time() - t0:.1f} s CPU)")
    if args.json:
        print(
            json.dumps(
                {
                    "base": {f"{k[0]:g}/{k[1]:g}": v for k, v in res["base"].items()},
                    "rows": [
                        {
                            **r,
                            "dV": {f"{k[0]:g}/{k[1]:g}": v for k, v in r["dV"].items()},
                            "states_off": {f"{k[0]:g}/{k[1]:g}": v for k, v in r["states_off"].items()},
                        }
                        for r in res["rows"]
                    ],
                },
                indent=1,
                default=str,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
