#!/usr/bin/env python
"""Benchmark: clearance-ratio optimisation with Ipopt against the brute-force sweep that finds the
same answer.

The NLP time ``nlp_s`` is everything from nothing to the optimum: building the symbolic model and
the NLP, the exact-derivative graphs and the Ipopt instance, the plain-solver start point and the
Ipopt solve.  The sweep time ``sweep_s`` is a plain-solver (frbcas.steady.equilibrium) sweep over
the whole design range with the spacing ``--spacing`` (default 0.01 in C_o/C_i, i.e. the optimum
to two decimals), including building the eliminated model; its answer is the best feasible grid
value, which must agree with the NLP optimum to within the spacing (checked, exit code 1 if not).
A second NLP solve from another start on the built problem is timed too (``nlp_resolve_s``).
Final line: JSON with nlp_s, sweep_s, speedup (sweep_s / nlp_s), optimum_clearance_ratio and details.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np


def main(argv=None):
    from frbcas import cli
    ap = cli.parser(__doc__)
    cli.add_grid(ap, default=(32, 9))
    ap.add_argument("--spacing", type=cli.number(0.0, 1.0, False), default=0.01, help="sweep spacing of the clearance ratio")
    ap.add_argument("--lower", type=cli.number(0.0, None, False), default=1.2, help="lower bound of the clearance ratio")
    ap.add_argument("--upper", type=cli.number(0.0, None, False), default=4.0, help="upper bound of the clearance ratio")
    a = ap.parse_args(argv)
    from frbcas.config import load_preset
    from frbcas.optimise import ClearanceOptimisation
    from frbcas.system import TurbochargerModel

    tc = load_preset("table1")
    t0 = time.perf_counter()
    prob = ClearanceOptimisation(tc, grid=tuple(a.grid), design={"clearance_ratio": (a.lower, a.upper)})
    res = prob.solve()
    nlp_s = time.perf_counter() - t0
    r = res.design["clearance_ratio"]
    print(res.summary())
    print(f"NLP total {nlp_s:.2f} s (model+NLP graph {res.build_s:.2f} s, derivatives+Ipopt instance "
          f"{res.derivatives_s:.2f} s, start point {res.init_s:.2f} s, Ipopt {res.solve_s:.2f} s)")
    # a second solve from another start on the built problem (what each further design study,
    # start or limit check costs once the derivative graphs exist)
    t2 = time.perf_counter()
    res2 = prob.solve({"clearance_ratio": 0.5 * (a.lower + a.upper)})
    resolve_s = time.perf_counter() - t2
    print(f"re-solve from C_o/C_i = {0.5 * (a.lower + a.upper):.2f}: {resolve_s:.2f} s, optimum "
          f"{res2.design['clearance_ratio']:.6f}")
    # the sweep: its own eliminated model build + the plain solver over the range
    t1 = time.perf_counter()
    TurbochargerModel(tc, grid=tuple(a.grid))  # the build a sweep needs (the problem's copy is reused below)
    n = int(round((a.upper - a.lower) / a.spacing)) + 1
    vals = np.round(np.linspace(a.lower, a.upper, n), 10)
    sw = prob.sweep(vals)
    sweep_s = time.perf_counter() - t1
    best = sw["best"]
    print(f"sweep: {n} values x {prob.speeds_rpm.size} speeds = {n * prob.speeds_rpm.size} equilibria, "
          f"{sweep_s:.2f} s, best feasible {best}")
    ok = best is not None and abs(best - r) <= a.spacing + 1e-12
    print(f"agreement within the spacing {a.spacing}: {ok} (|{best} - {r:.5f}| = {abs(best - r) if best else float('nan'):.5f})")
    print(json.dumps({"nlp_s": round(nlp_s, 3), "sweep_s": round(sweep_s, 3), "speedup": round(sweep_s / nlp_s, 3),
                      "optimum_clearance_ratio": r, "nlp_resolve_s": round(resolve_s, 3), "sweep_best": best, "sweep_spacing": a.spacing,
                      "sweep_points": int(n), "ipopt_iterations": res.iterations, "ipopt_s": round(res.solve_s, 3),
                      "n_variables": res.n_variables, "grid": list(a.grid)}))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
