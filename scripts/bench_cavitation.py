"""Benchmark: the JFO (mass-conserving) transient of the default turbocharger against the Gümbel
transient at the same grid, in the same process.

Both start from their own static equilibrium at the configured speed and run ``--revs`` shaft
revolutions with IDAS (same grid, tolerances, outputs and chunking, ``compiled="auto"``); the wall
time per revolution is the integration's (``TransientSolution.wall_time``: the integrator is built
before the timed run, the C compilation of the Gümbel model excluded as in
``scripts/bench_transient.py``).  What is compared: at the default grids the Gümbel right-hand side
in its loop form compiled to C (``compiled="auto"``) with its chain-rule Jacobian and a dense LU of
its mechanical and thermal states, the JFO right-hand side in CasADi's virtual machine (it is never
compiled) with its chain-rule Jacobian (the right-hand side's ``custom_jacobian``) and a sparse LU
(``--linear-solvers``) in the fill-reducing state order of
``frbcas.functions.ModelFunctions.content_order``.  For the JFO run
it also measures the linear solvers of the IDAS Newton iteration (``--linear-solvers``) and the
mass balance of every film over the whole run,

    error = max_film, t |content(t) - content(0) - (V_supplied(t) - V_leaked(t))| / V_supplied(T),

with the supplied and leaked volumes integrated by IDAS with the model (the state group
``frbcas.layout.film_flow_group``, in an untimed run of the same length), and the instantaneous
identity d(content)/dt = supply - side leakage at every output (round-off: the discrete fluxes
conserve, and IDAS's BDF keeps this linear invariant, so the balance error is round-off too).

Last line: one JSON object with ``jfo_revs_per_s``, ``gumbel_revs_per_s``, ``ratio`` (JFO wall time
per revolution / Gümbel wall time per revolution), ``max_mass_balance_error`` and the details.
"""

from __future__ import annotations

import json
import time

import numpy as np

from frbcas.solvers import IDASSolver
from frbcas import cli
from frbcas.cavitation import JFO, TURBOCHARGER_JFO_SMOOTHING
from frbcas.config import load_preset
from frbcas.integrate import simulate
from frbcas.jfo import content_m3
from frbcas.layout import FLOW_VOLUME_UNIT, film_flow_group
from frbcas.steady import equilibrium
from frbcas.system import TurbochargerModel, normalise_grid
from frbcas.timing import per_call


def run(model, revs, outputs_per_rev, x0=None, repeat=1, solver=IDASSolver()):
    """(equilibrium or None, the fastest of ``repeat`` timed runs with ``solver``, default
    ``IDASSolver()``: ``compiled="auto"``, the linear solver chosen from the model)."""
    eq = equilibrium(model) if x0 is None else None
    x0 = eq.x if eq is not None else x0
    # the same run once to build the integrator (cached per output count: its construction is
    # not the run, as in bench_transient)
    simulate(model, solver=solver, revolutions=revs, x0=x0, outputs_per_rev=outputs_per_rev, chunk_revs=revs)
    runs = [simulate(model, solver=solver, revolutions=revs, x0=x0, outputs_per_rev=outputs_per_rev,
                     chunk_revs=revs) for _ in range(repeat)]
    return eq, min(runs, key=lambda s: s.wall_time)


def mass_balance(model, sol):
    """(balance error over the run, instantaneous identity error) over every JFO film of a run of
    ``model`` with the film flow volumes as states (:func:`frbcas.layout.film_flow_group`): the
    largest |content change - (volume supplied - volume leaked)| at any output, relative to the
    volume that passed through the film; and the largest |d(content)/dt - (supply - leakage)| at
    any output relative to the flows (the discrete conservation of the right-hand side)."""
    X, t = sol.x, sol.t
    names = model.output_names
    films = [f for b in model.bearings for f in (b.inner, b.outer)]
    rhs = model.functions.rhs
    worst, ident = 0.0, 0.0
    for (b, tag, film), sl in zip(model.content_films, model.content_slices):
        k = films.index(film)
        ii = model.layout.group_indices("film_flow", b, f"{tag}_supplied", f"{tag}_leaked")
        i_in = names.index(f"{b}_flow_supply_{tag}_m3s")
        i_0, i_1 = names.index(f"{b}_flow_side0_{tag}_m3s"), names.index(f"{b}_flow_side1_{tag}_m3s")
        through = max(X[-1, ii[0]] * FLOW_VOLUME_UNIT, 1e-30)   # the volume supplied over the run
        c0 = None
        for j in range(t.size):
            tau = t[j] * model.scales.omega
            u = np.asarray(model.f_film_inputs(X[j], tau, sol.p))[:, k]
            c = content_m3(film, X[j, sl], u)
            c0 = c if c0 is None else c0
            v_in, v_out = X[j, ii] * FLOW_VOLUME_UNIT
            worst = max(worst, abs((c - c0) - (v_in - v_out)) / through)
            y = np.asarray(model.f_out(X[j], [], tau, sol.p)).ravel()
            dm = content_m3(film, np.asarray(rhs(X[j], tau, sol.p)).ravel()[sl] * model.scales.omega, u)
            q = y[i_in] - y[i_0] - y[i_1]
            ident = max(ident, abs(dm - q) / max(abs(y[i_in]) + abs(y[i_0] + y[i_1]), 1e-30))
    return worst, ident


def anatomy(jm, eq, gsol, jsol, revs):
    """Where the JFO run's time goes: IDAS's counters per revolution for both runs, the cost of one
    JFO right-hand side, Jacobian, LU factorisation (csparse in the fill-reducing order, as IDAS
    runs it, with its solve) and triangular solve of the iteration matrix at the equilibrium,
    and the lower bound
    ``free_setup_ratio``: the JFO time per revolution if every Jacobian and LU were free (its
    right-hand sides and solves only, one of each per Newton iteration), over the Gumbel run's
    measured time per revolution."""
    import casadi as ca
    per_rev = lambda sol: {k: v / revs for k, v in sol.settings["solver_stats"].items()}   # noqa: E731
    g, j = per_rev(gsol), per_rev(jsol)
    f = jm.functions
    x, p = eq.x, eq.p
    order = np.asarray(f.content_order, int)
    J = f.content_jacobian(x, 0.0, p)[order.tolist(), order.tolist()]
    cj = max(j["nsteps"], 1.0) / (2 * np.pi)          # a typical 1/h in the model's time units
    M = cj * ca.DM.eye(jm.n_x) - J
    ls = ca.Linsol("jfo_iteration", "csparse", M.sparsity())
    # the triangular solves with the factors (CasADi's Linsol.solve factorises as well): SuperLU's
    # in the same order without column pivoting reordering (permc_spec NATURAL), the fill csparse has
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla
    lu = spla.splu(sp.csc_matrix(M.sparse()), permc_spec="NATURAL")
    b = np.ones(jm.n_x)
    out = {"gumbel": g, "jfo": j,
           "rhs_ms": 1e3 * per_call(f.rhs, x, 0.0, p, number=200),
           "jacobian_ms": 1e3 * per_call(f.content_jacobian, x, 0.0, p, number=20),
           "lu_ms": 1e3 * per_call(lambda: ls.solve(M, ca.DM(b)), number=20),
           "solve_ms": 1e3 * per_call(lu.solve, b, number=200),
           "lu_nnz": int(lu.L.nnz + lu.U.nnz)}
    free = j["nniters"] * (out["rhs_ms"] + out["solve_ms"]) * 1e-3
    out["free_setup_s_per_rev"] = free
    out["free_setup_ratio"] = free / (gsol.wall_time / revs)
    return out


def main(argv=None):
    ap = cli.parser(__doc__)
    cli.add_grid(ap)
    ap.add_argument("--revs", type=cli.number(0.0, 1e4, False), default=3.0,
                    help="shaft revolutions of each timed run (default 3)")
    ap.add_argument("--outputs-per-rev", type=cli.number(1, 4096, integer=True), default=32,
                    help="output points per revolution (the quadrature of the mass balance; default 32)")
    ap.add_argument("--linear-solvers", default="csparse",
                    help="IDAS linear solvers measured on the JFO run (comma-separated, e.g. csparse,mumps; the "
                         "fastest gives jfo_revs_per_s; default csparse, in the fill-reducing state order of "
                         "frbcas.functions.ModelFunctions.content_order about 2x faster than MUMPS)")
    ap.add_argument("--repeat", type=cli.number(1, 100, integer=True), default=3,
                    help="timed runs of each model; the fastest counts (a shared machine's load only slows "
                         "runs down; default 3)")
    args = ap.parse_args(argv)
    tc = load_preset("table1")
    gi, go = normalise_grid(args.grid)
    res = {"grid": f"{gi[0]}x{gi[1]}/{go[0]}x{go[1]}", "revs": args.revs, "repeat": args.repeat}

    t0 = time.perf_counter()
    gm = TurbochargerModel(tc, inner_grid=gi, outer_grid=go)
    _, gsol = run(gm, args.revs, args.outputs_per_rev, repeat=args.repeat)
    res["gumbel_revs_per_s"] = args.revs / gsol.wall_time
    res["gumbel_steps"] = gsol.solver_steps
    print(f"gumbel: {gsol.solver_steps} steps, {gsol.wall_time:.2f} s for {args.revs:g} revs "
          f"(all-in {time.perf_counter() - t0:.1f} s)", flush=True)

    t0 = time.perf_counter()
    jm = TurbochargerModel(tc, inner_grid=gi, outer_grid=go, cavitation=JFO(smoothing=TURBOCHARGER_JFO_SMOOTHING))
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    eq = equilibrium(jm)
    t_eq = time.perf_counter() - t0
    res.update(jfo_states=jm.n_x, jfo_build_s=t_build, jfo_equilibrium_s=t_eq)
    per_solver = {}
    sol = None
    for ls in args.linear_solvers.split(","):
        t0 = time.perf_counter()
        _, s = run(jm, args.revs, args.outputs_per_rev, x0=eq.x, repeat=args.repeat,
                   solver=IDASSolver(linear_solver=ls))
        per_solver[ls] = {"revs_per_s": args.revs / s.wall_time, "steps": s.solver_steps,
                          "setup_and_run_s": time.perf_counter() - t0}
        print(f"jfo ({ls}): {s.solver_steps} steps, {s.wall_time:.2f} s for {args.revs:g} revs", flush=True)
        sol = sol or s
    best = max(per_solver, key=lambda k: per_solver[k]["revs_per_s"])
    res["jfo_linear_solvers"] = per_solver
    res["jfo_linear_solver"] = best
    res["jfo_revs_per_s"] = per_solver[best]["revs_per_s"]
    res["ratio"] = res["gumbel_revs_per_s"] / res["jfo_revs_per_s"]
    res["anatomy"] = anatomy(jm, eq, gsol, sol, args.revs)
    a = res["anatomy"]
    print(f"per revolution: Gumbel {a['gumbel']['nsteps']:.0f} steps, {a['gumbel']['nlinsetups']:.0f} setups; "
          f"JFO {a['jfo']['nsteps']:.0f} steps, {a['jfo']['nlinsetups']:.0f} setups, {a['jfo']['nncfails']:.0f} "
          f"Newton convergence failures, {a['jfo']['netfails']:.0f} error-test failures, {a['jfo']['nfevals']:.0f} "
          f"right-hand sides; one JFO right-hand side {a['rhs_ms']:.3f} ms, one solve {a['solve_ms']:.3f} ms, one "
          f"Jacobian {a['jacobian_ms']:.2f} ms, one LU {a['lu_ms']:.2f} ms; with free Jacobians and LUs the JFO "
          f"run would still cost {a['free_setup_ratio']:.1f}x the Gumbel run", flush=True)
    # the mass balance on the same run of the model with the film flow volumes as states (they
    # change IDAS's steps, so this run is not the timed one)
    fm = TurbochargerModel(tc, inner_grid=gi, outer_grid=go, cavitation=JFO(smoothing=TURBOCHARGER_JFO_SMOOTHING),
                           groups=(film_flow_group(),))
    fsol = simulate(fm, solver=IDASSolver(linear_solver=best), revolutions=args.revs, x0=np.r_[eq.x, np.zeros(fm.n_x - jm.n_x)],
                    outputs_per_rev=args.outputs_per_rev, chunk_revs=args.revs)
    err, ident = mass_balance(fm, fsol)
    res["max_mass_balance_error"] = err
    res["max_rate_identity_error"] = ident
    # release the JFO integrators (MUMPS prints a banner when it is released) and flush C's stdout,
    # so that the JSON line is the last line of the output
    del sol, s, fsol
    jm.functions.integrators.clear()
    fm.functions.integrators.clear()
    import ctypes
    import gc
    gc.collect()
    ctypes.CDLL(None).fflush(None)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(cli.run(main))
