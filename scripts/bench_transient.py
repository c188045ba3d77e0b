#!/usr/bin/env python
"""Benchmark of the transient: shaft revolutions per wall second at equal accuracy.

In one process, for the default turbocharger (four FD films, default grid) at 110,000 rpm, from
the static equilibrium over ``--revs`` revolutions of the growing whirl:

* IDAS on the symbolic model (pressures eliminated inside the right-hand side, exact Jacobian; at
  the default grids the films in loop form, :mod:`frbcas.functions`), with the right-hand side
  compiled to C (the default) and in CasADi's virtual machine, and with short-bearing films,
* the paper's Newmark-beta on the same model functions,
* a reference that does what typical codes do: scipy ``solve_ivp`` (LSODA, finite-difference
  Jacobian) calling, in every right-hand-side evaluation, a sparse linear Reynolds solve
  (``scipy.sparse.linalg.splu``) for each of the four films on the same discretisation,

each compared with a tight-tolerance IDAS run (orbit error = largest journal-position difference
over the run, in units of the smallest clearance).  Then the IDAS cost per revolution at 24x6,
48x10 and 96x16 nodes and its growth exponent in the number of film nodes.  Ends with one JSON
line: revs_per_s, reference_revs_per_s, newmark_revs_per_s, speedup, orbit_error and, for the map
films (:mod:`frbcas.filmmap`, the same transient with the four films tabulated), map_revs_per_s,
fd_revs_per_s (= revs_per_s), map_speedup, map_revs_per_cpu_s, fd_revs_per_cpu_s and
map_speedup_cpu (revolutions per CPU second of this process: the figure a loaded machine moves
least), load_average (the 1-min load at the FD and the map runs) and cores,
map_orbit_error (against the same FD reference as orbit_error: the map films' source grids differ
from the FD run's, see README "Film maps") and map_build_s (the largest map build, as recorded).
"""

from __future__ import annotations

import json
import os
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.integrate import solve_ivp


def journal_track(model, sol):
    cols = [f"{b}_journal_{a}_m" for b in model.bearing_names for a in ("x", "y")]
    return np.column_stack([sol[c] for c in cols])


def reference_run(model, x0, p, revs, outputs_per_rev, rtol):
    """solve_ivp + sparse Reynolds solve per right-hand-side call (the 'typical code')."""
    import casadi as ca
    films = model.films
    f_u, f_r = model.f_film_inputs, model.f_rhs_given_films
    pd = ca.DM(p)
    n_calls = [0]

    def rhs(tau, x):
        n_calls[0] += 1
        U = np.asarray(f_u(x, tau, pd))
        Y = []
        for k, film in enumerate(films):
            u = U[:, k]
            A, b = film.f_assemble(u)
            A = sp.csc_matrix(A)  # casadi DM -> scipy sparse
            P = spla.splu(A).solve(np.asarray(b).ravel())
            Y.append(np.asarray(film.f_outputs_smooth(P, u)).ravel())
        return np.asarray(f_r(x, tau, pd, np.concatenate(Y))).ravel()

    dtau = 2 * np.pi / outputs_per_rev
    t_eval = dtau * np.arange(1, int(revs * outputs_per_rev) + 1)
    t0 = time.perf_counter()
    r = solve_ivp(rhs, (0.0, t_eval[-1]), x0, method="LSODA", t_eval=t_eval, rtol=rtol, atol=rtol)
    wall = time.perf_counter() - t0
    if not r.success:
        raise RuntimeError(f"reference solve_ivp failed: {r.message}")
    t = r.t / model.scales.omega
    from frbcas.solution import TransientSolution
    sol = TransientSolution(model, p, {"integrator": "solve_ivp LSODA + splu"})
    sol.append(t, r.y.T)
    return sol, wall, n_calls[0]


def map_runs(tc, fd_model, p, err, revs, rtol, opr):
    """The same transient on map films (:mod:`frbcas.filmmap`, ``film="map"``): rev/s with the
    right-hand side and the exact Jacobian compiled (``compiled="auto"``: the maps' B-spline kernel,
    :mod:`frbcas.bspline`, value and gradient from one table, carried into the compiled code), the
    orbit error against the
    same tight-tolerance FD reference as the FD runs, and the recorded build time of the maps."""
    from frbcas.integrate import simulate
    from frbcas.solvers import IDASSolver
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel
    t0 = time.perf_counter()
    model = TurbochargerModel(tc, film="map")
    build = time.perf_counter() - t0
    maps = {f.key: f for f in model.films}
    map_build = max(f.build_seconds for f in maps.values())
    print(model.describe(), "|", model.films[0].describe(), "|", model.films[1].describe())
    print(f"map films: model built in {build:.1f} s; largest map build {map_build:.1f} s"
          + (" (from the disk cache now)" if all(f.samples["loaded"] for f in maps.values()) else ""))
    x0 = equilibrium(model, p).x
    out = {}
    for kind in ("auto",):
        for _ in range(2):
            c0 = time.process_time()
            s = simulate(model, solver=IDASSolver(rtol=rtol, atol=rtol, compiled=kind), revolutions=revs, x0=x0,
                         outputs_per_rev=opr, progress=False)
            cpu = time.process_time() - c0
        out[kind] = (revs / s.wall_time, err(s), s.solver_steps, revs / cpu)
    from frbcas.integrate import describe_compilation
    print("map films, compiled='auto':", "; ".join(describe_compilation(model)))
    return out, map_build


def main(argv=None):
    from frbcas import cli
    ap = cli.parser(__doc__)
    ap.add_argument("--revs", type=cli.number(0.0, 1e4, False), default=10.0, help="shaft revolutions timed")
    ap.add_argument("--rtol", type=cli.number(*cli.RTOL_RANGE), default=1e-5, help="IDAS tolerance")
    ap.add_argument("--reference-rtol", type=cli.number(*cli.RTOL_RANGE), default=1e-5,
                    help="tolerance of the solve_ivp reference")
    ap.add_argument("--newmark-steps", type=cli.number(4, 10000, integer=True), default=64, help="Newmark steps per revolution")
    ap.add_argument("--grids", type=cli.grid_list, default="24x6,48x10,96x16", help="grids of the cost-scaling runs, comma-separated")
    ap.add_argument("--skip-scaling", action="store_true", help="skip the cost-scaling runs")
    ap.add_argument("--skip-map", action="store_true", help="skip the map-film runs")
    args = ap.parse_args(argv)

    from frbcas.config import load_preset
    from frbcas.integrate import simulate
    from frbcas.solvers import IDASSolver, NewmarkSolver
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel

    tc = load_preset("table1")
    opr = 24
    model = TurbochargerModel(tc)
    p = model.default_parameters()
    x0 = equilibrium(model, p).x
    c = model.scales.length
    print(model.describe())
    # warm-up: integrator construction is not part of the per-revolution cost
    # every timed run is preceded by the same run untimed: building an integrator (and its
    # Jacobian graph) is set-up, not cost per revolution

    simulate(model, solver=IDASSolver(rtol=1e-9, atol=1e-9, compiled=True), revolutions=args.revs, x0=x0,
             outputs_per_rev=opr)
    truth = simulate(model, solver=IDASSolver(rtol=1e-9, atol=1e-9, compiled=True), revolutions=args.revs, x0=x0,
                     outputs_per_rev=opr)
    ref_track = journal_track(model, truth)

    def err(sol):
        tr = journal_track(model, sol)
        n = min(len(tr), len(ref_track))
        return float(np.max(np.abs(tr[:n] - ref_track[:n])) / c)

    res = {}
    load = [os.getloadavg()[0]]
    for _ in range(2):
        c0 = time.process_time()
        s = simulate(model, solver=IDASSolver(rtol=args.rtol, atol=args.rtol, compiled=True), revolutions=args.revs,
                     x0=x0, outputs_per_rev=opr)
        cpu = time.process_time() - c0
    res["idas"] = (args.revs / s.wall_time, err(s), s.solver_steps, args.revs / cpu)
    for _ in range(2):
        s = simulate(model, solver=IDASSolver(rtol=args.rtol, atol=args.rtol, compiled=False), revolutions=args.revs,
                     x0=x0, outputs_per_rev=opr)
    res["idas_vm"] = (args.revs / s.wall_time, err(s), s.solver_steps)
    short = TurbochargerModel(tc, film="short")
    xs = equilibrium(short, p).x
    for _ in range(2):  # right-hand side and Jacobian compiled (~45 s once, then cached)
        s = simulate(short, solver=IDASSolver(rtol=args.rtol, atol=args.rtol, compiled="full"), revolutions=args.revs,
                     x0=xs, outputs_per_rev=opr)
    res["short"] = (args.revs / s.wall_time, float("nan"), s.solver_steps)
    if not args.skip_map:
        mres, map_build = map_runs(tc, model, p, err, args.revs, args.rtol, opr)
        res["map"] = mres["auto"]
        load.append(os.getloadavg()[0])
    simulate(model, solver=NewmarkSolver(steps_per_rev=args.newmark_steps), revolutions=1, x0=x0, outputs_per_rev=opr)
    s = simulate(model, solver=NewmarkSolver(steps_per_rev=args.newmark_steps), revolutions=args.revs, x0=x0,
                 outputs_per_rev=opr)
    res["newmark"] = (args.revs / s.wall_time, err(s), s.solver_steps)
    s, wall, calls = reference_run(model, x0, p, args.revs, opr, args.reference_rtol)
    res["reference"] = (args.revs / wall, err(s), calls)
    print(f"{'method':<34}{'rev/s':>10}{'orbit error / c':>18}{'steps|calls':>14}")
    for k, lab in (("idas", f"IDAS rtol {args.rtol:g} (compiled rhs)"),
                   ("idas_vm", f"IDAS rtol {args.rtol:g} (CasADi VM)"),
                   ("newmark", f"Newmark {args.newmark_steps} steps/rev"),
                   ("reference", f"solve_ivp LSODA rtol {args.reference_rtol:g} + splu"),
                   ("short", "IDAS, short films (rhs + Jacobian in C)"),
                   ("map", "IDAS, map films (rhs + Jacobian in C)")):
        if k not in res:
            continue
        r = res[k]
        print(f"{lab:<34}{r[0]:>10.2f}{r[1]:>18.2e}{r[2]:>14d}")
    speedup = res["idas"][0] / res["reference"][0]
    print(f"IDAS / reference speed ratio: {speedup:.1f}x (orbit errors {res['idas'][1]:.1e} vs {res['reference'][1]:.1e})")
    print(f"Newmark / reference speed ratio: {res['newmark'][0] / res['reference'][0]:.1f}x")

    if not args.skip_scaling:
        rows = []
        for nt, nz in args.grids:
            g = f"{nt}x{nz}"
            t0 = time.perf_counter()
            m = TurbochargerModel(tc, grid=(nt, nz))
            build = time.perf_counter() - t0
            xe = equilibrium(m).x
            for _ in range(2):
                s = simulate(m, solver=IDASSolver(rtol=args.rtol, atol=args.rtol, compiled=True), revolutions=5,
                             x0=xe, outputs_per_rev=opr)
            nodes = sum(f.grid.n_free for f in m.films)
            rows.append((g, nodes, s.wall_time / 5 * 1e3, s.solver_steps / 5, build))
        print(f"{'grid':<8}{'free nodes (4 films)':>22}{'ms/rev':>10}{'steps/rev':>11}{'build s':>9}")
        for g, n, ms, st, b in rows:
            print(f"{g:<8}{n:>22d}{ms:>10.1f}{st:>11.0f}{b:>9.1f}")
        n = np.log([r[1] for r in rows])
        cst = np.log([r[2] for r in rows])
        slope = float(np.polyfit(n, cst, 1)[0])
        print(f"cost grows as N^{slope:.2f} in the number of film nodes (target about N^1.2)")
    summary = {"revs_per_s": res["idas"][0], "reference_revs_per_s": res["reference"][0],
               "newmark_revs_per_s": res["newmark"][0], "speedup": speedup, "orbit_error": res["idas"][1]}
    if "map" in res:
        fd_rate = res["idas"][0]
        print(f"map films / FD films: {res['map'][0] / fd_rate:.1f}x; orbit error against the FD reference {res['map'][1]:.2e} c "
              f"(the FD run at rtol {args.rtol:g}: {res['idas'][1]:.2e} c)")
        print(f"per CPU second of this process: map films {res['map'][3]:.1f} rev, FD films {res['idas'][3]:.1f} rev "
              f"({res['map'][3] / res['idas'][3]:.1f}x); load average {min(load):.2f}-{max(load):.2f} on "
              f"{os.cpu_count()} cores")
        summary.update({"map_revs_per_s": res["map"][0], "fd_revs_per_s": fd_rate, "map_speedup": res["map"][0] / fd_rate,
                        "map_orbit_error": res["map"][1], "map_build_s": map_build,
                        "map_revs_per_cpu_s": res["map"][3], "fd_revs_per_cpu_s": res["idas"][3],
                        "map_speedup_cpu": res["map"][3] / res["idas"][3], "map_steps": res["map"][2],
                        "load_average": [min(load), max(load)], "cores": os.cpu_count()})
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
