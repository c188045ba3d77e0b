#!/usr/bin/env python
"""Benchmark of the two forms of the eliminated FD films at the default grids, in one process.

* SX form: every film's banded LDL^T written into one SX graph (``TurbochargerModel(film_form="sx")``; before the loop form, ``compiled="auto"`` left it in CasADi's virtual machine at the
  default grids, too large to compile);
* loop form: the films as MX vector operations and CasADi's sparse LDL^T
  (:attr:`frbcas.film.FilmModel.f_outputs_loop`, :mod:`frbcas.functions`), compiled to C in seconds.

For the default turbocharger (Table 1, 110,000 rpm, inner films 80x21 with the ring's feed holes,
outer 32x9): model build, equilibrium and first-run set-up times; one right-hand-side evaluation
(SX in the virtual machine, loop form in the virtual machine and compiled); ``--revs`` shaft
revolutions of the transient from the same equilibrium (after an untimed warm-up run) with each
form, their steps and the largest state difference; where the loop form's transient spends its
time (IDAS's own timers); and the build time of a model with ``--build-grid`` films (loop form).
Ends with one JSON line.
"""

from __future__ import annotations

import json
import time

import numpy as np

from frbcas.solvers import IDASSolver
from frbcas.timing import per_call


def main(argv=None):
    from frbcas import cli
    ap = cli.parser(__doc__)
    ap.add_argument("--revs", type=cli.number(0.0, 1e4, False), default=6.0, help="shaft revolutions timed")
    ap.add_argument("--build-grid", type=cli.grid_list, default="64x65",
                    help="film grid(s) whose model build is timed (loop form), comma-separated")
    args = ap.parse_args(argv)

    import casadi as ca

    from frbcas.config import load_preset
    from frbcas.integrate import compiled_functions, simulate
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel

    tc = load_preset("table1")
    res = {}
    models = {}
    for form in ("loop", "sx"):
        t0 = time.perf_counter()
        m = TurbochargerModel(tc, film_form=form)
        t1 = time.perf_counter()
        eq = equilibrium(m)
        t2 = time.perf_counter()
        assert m.functions.loop_form == (form == "loop")
        models[form] = (m, eq)
        res[form] = {"build_s": t1 - t0, "equilibrium_s": t2 - t1}
    print(models["loop"][0].describe())
    m, eq = models["loop"]
    p = m.default_parameters()
    x = eq.x + 1e-3 * np.sin(np.arange(m.n_x))
    xd, pd = ca.DM(x), ca.DM(np.r_[p, 0.0])
    t0 = time.perf_counter()
    c = compiled_functions(m)
    res["loop"]["compile_s"] = time.perf_counter() - t0
    rhs = {"loop_c": per_call(c["ode"], 0.0, xd, pd, number=1000),
           "loop_vm": per_call(compiled_functions(m, vm=True)["ode"], 0.0, xd, pd, number=200),
           "sx_vm": per_call(compiled_functions(models["sx"][0], vm=True)["ode"], 0.0, xd, pd, number=50)}
    r_l = np.asarray(c["ode"](0.0, xd, pd)).ravel()
    r_s = np.asarray(compiled_functions(models["sx"][0], vm=True)["ode"](0.0, xd, pd)).ravel()
    rhs_diff = float(np.max(np.abs(r_l - r_s)) / np.max(np.abs(r_s)))
    print(f"right-hand side: loop form compiled {rhs['loop_c'] * 1e6:.0f} us, loop form VM {rhs['loop_vm'] * 1e6:.0f} us, "
          f"SX form VM {rhs['sx_vm'] * 1e6:.0f} us (SX / loop compiled {rhs['sx_vm'] / rhs['loop_c']:.1f}x); "
          f"largest relative difference {rhs_diff:.1e}")

    x0 = eq.x
    runs = {}
    for lab, form, comp in (("loop_c", "loop", True), ("loop_vm", "loop", False), ("sx_vm", "sx", False)):
        mm = models[form][0]
        t0 = time.perf_counter()
        simulate(mm, solver=IDASSolver(compiled=comp), revolutions=args.revs, x0=x0)    # warm-up: integrator build
        setup = time.perf_counter() - t0
        s = simulate(mm, solver=IDASSolver(compiled=comp), revolutions=args.revs, x0=x0)
        runs[lab] = s
        res.setdefault(form, {})[f"first_run_{lab}_s"] = setup
        print(f"{lab:8s} {args.revs / s.wall_time:8.1f} rev/s  {s.solver_steps} steps  {s.rhs_evals} rhs evaluations  "
              f"(first run with set-up {setup:.1f} s)")
    dx = float(np.max(np.abs(runs["loop_c"].x - runs["sx_vm"].x)))
    st = runs["loop_c"].settings
    ss, tm = st["solver_stats"], st["timers_s"]
    wall = runs["loop_c"].wall_time
    print(f"loop form compiled, {wall:.3f} s: residuals {ss['t_wall_daeF']:.3f} s ({ss['n_call_dae'] or ss['nfevals']} calls), "
          f"Jacobians {ss['t_wall_jacF']:.3f} s ({ss['n_call_jacF']}), outputs {tm.get('outputs', 0.0):.3f} s, "
          f"store {tm.get('store', 0.0):.3f} s; states of the two forms within {dx:.1e} (scaled)")
    builds = {}
    for nt, nz in args.build_grid:
        t0 = time.perf_counter()
        mb = TurbochargerModel(tc, grid=(nt, nz))
        builds[f"{nt}x{nz}"] = time.perf_counter() - t0
        print(f"build of the {nt}x{nz} model: {builds[f'{nt}x{nz}']:.1f} s (loop form: {mb.functions.loop_form})")
    print(json.dumps({
        "revs_per_s_loop_compiled": args.revs / runs["loop_c"].wall_time,
        "revs_per_s_loop_vm": args.revs / runs["loop_vm"].wall_time,
        "revs_per_s_sx_vm": args.revs / runs["sx_vm"].wall_time,
        "speedup": runs["sx_vm"].wall_time / runs["loop_c"].wall_time,
        "rhs_us": {k: v * 1e6 for k, v in rhs.items()}, "rhs_relative_difference": rhs_diff,
        "steps": {k: s.solver_steps for k, s in runs.items()}, "state_difference": dx,
        "setup_s": res, "build_s": builds,
        "idas_s": {"daeF": ss["t_wall_daeF"], "jacF": ss["t_wall_jacF"], "outputs": tm.get("outputs", 0.0),
                   "wall": wall}}))


if __name__ == "__main__":
    main()
