#!/usr/bin/env python
"""Benchmark of long run-ups: shaft revolutions per wall second, IDAS steps, right-hand-side
evaluations, peak memory, and where the time goes.

In one process:

* the Jeffcott preset on two FRBs with short-bearing films (closed form, right-hand side and
  Jacobian compiled to C: ``compiled="full"``) run up 0 -> 120,000 rpm in 10 s (10,000 shaft
  revolutions), output to an HDF5 store in a temporary folder (as ``run_transient.py`` does);
* the baseline in the same process: the same run-up with the Gauss-quadrature short films
  (ShortBearingFilm(method="quadrature"), the previous default) over its first ``--baseline-seconds``;
* the default turbocharger (preset table1) with FD films (right-hand side compiled, the
  implicit-function Jacobian in CasADi's virtual machine; ``--fd-compiled full`` compiles it too,
  which at 32x9 takes ~1.5 min once but at the default 80x21/32x9 grid needed more than the 24 GB
  of this machine: gcc's cc1 was killed at 24 GB resident, measured) run up 20,000 -> 160,000 rpm
  in 5 s, of which the first ``--fd-seconds`` are run (default: all);
* the same Table 1 run-up on map films (:mod:`frbcas.filmmap`, right-hand side compiled), the
  first ``--map-seconds`` (JSON key ``map_runup_revs_per_s``).

Starting from rest the journals sink under gravity before the films lift them (the hmin minimum
is ~4% of the outer clearance at 0.2 s): the breakdown limit is set to 1% of the clearance
(``--breakdown``) so the run-up goes through.  Compilation and integrator construction are done
in a short warm-up run first and are not timed.  Memory: peak resident set size of the process
(``resource.getrusage``; tracemalloc is not used: it slows the run's Python parts several times).
Reports the load average seen and, besides the wall time, the process's CPU time (user + system)
with revolutions per CPU second, which a shared, loaded machine disturbs less.  The breakdown of
the integrator's time uses IDAS's own timers of the right-hand side and Jacobian calls (CasADi's
``t_wall_daeF`` / ``t_wall_jacF``, wrappers included); the batched C cost of one evaluation is
printed for comparison, and the rate IDAS's own work alone allows (its time per step outside the
model's evaluations times the steps per revolution of the run: ``short_idas_floor_revs_per_s``).
The FD case runs at the converged default grid (inner 80x21 / outer 32x9) unless ``--grid`` says
otherwise (its tag is in the JSON line).  Last line: one JSON object.
"""

from __future__ import annotations

import json
import os
import pathlib
import resource
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # the checkout's frbcas, also without an install

from frbcas import cli  # noqa: E402


def _cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _load():
    try:
        return os.getloadavg()
    except OSError:  # pragma: no cover
        return (float("nan"),) * 3


def _rhs_cost(model, compiled, n=4096):
    """Wall time (s) of one right-hand-side evaluation in C (mapped over n states: no Python
    overhead per evaluation), and of one state Jacobian."""
    import casadi as ca
    import numpy as np
    from frbcas.integrate import compiled_functions
    from frbcas.steady import initial_guess
    c = compiled_functions(model, full=compiled == "full")
    p = model.default_parameters(100000.0)
    x = initial_guess(model, p)
    X = np.tile(x[:, None], (1, n)) * (1 + 1e-3 * np.random.default_rng(0).normal(size=(model.n_x, n)))
    P = np.tile(np.r_[p, 0.0][:, None], (1, n))
    f = c["ode"].map(n)
    f(0.0, X, P)
    t0 = time.perf_counter()
    f(0.0, X, P)
    rhs = (time.perf_counter() - t0) / n
    jac = c["ode"].jacobian()
    tM, xM, pM = ca.MX.sym("t"), ca.MX.sym("x", model.n_x), ca.MX.sym("p", c["n_pe"])
    J = ca.Function("J", [tM, xM, pM], [jac(tM, xM, pM, c["ode"](tM, xM, pM))[1]]).map(256)
    J(0.0, X[:, :256], P[:, :256])
    t0 = time.perf_counter()
    J(0.0, X[:, :256], P[:, :256])
    return rhs, (time.perf_counter() - t0) / 256


def run_case(label, model, runup, seconds, compiled, breakdown, out_dir):
    from frbcas.integrate import TransientError, simulate
    # warm-up: compilation (cached on disk) and the integrator objects
    simulate(model, runup=runup, duration=min(0.002, seconds), compiled=compiled, breakdown_fraction=breakdown)
    load0 = _load()
    c0 = _cpu_s()
    t0 = time.perf_counter()
    status = "ok"
    try:
        sol = simulate(model, runup=runup, duration=seconds, compiled=compiled, breakdown_fraction=breakdown,
                       out_dir=out_dir)
    except TransientError as err:
        sol, status = err.solution, f"{err.reason}: {err}"
    wall = time.perf_counter() - t0
    cpu = _cpu_s() - c0
    load1 = _load()
    st = sol.settings.get("solver_stats", {})
    tm = sol.settings.get("timers_s", {})
    r = {"label": label, "status": status, "simulated_s": float(sol.t[-1]), "revolutions": sol.revolutions,
         "wall_s": wall, "revs_per_s": sol.revolutions / wall, "cpu_s": cpu, "revs_per_cpu_s": sol.revolutions / cpu,
         "steps": sol.solver_steps, "t_rhs_s": float(st.get("t_wall_daeF", 0.0) + st.get("t_wall_dae", 0.0)),
         "rhs_evals": sol.rhs_evals, "jacobians": int(st.get("nlinsetups", 0)),
         "t_jacobian_s": float(st.get("t_wall_jacF", 0.0)), "timers_s": tm, "rows": sol.n_rows, "load": (load0[0], load1[0])}
    print(f"{label}: {r['revolutions']:.0f} rev in {wall:.1f} s = {r['revs_per_s']:.0f} rev/s "
          f"(CPU {cpu:.1f} s: {r['revs_per_cpu_s']:.0f} rev/CPU-s); "
          f"{r['steps']} IDAS steps ({r['steps'] / max(r['revolutions'], 1e-9):.1f}/rev), "
          f"{r['rhs_evals']} RHS, {r['jacobians']} Jacobians; {sol.n_rows} output rows; status {status[:80]}; "
          f"load {load0[0]:.2f} -> {load1[0]:.2f}")
    return r, sol


def breakdown_report(r, rhs_s, jac_s):
    """Where the wall time of a run went (s and share): IDAS's timers of its right-hand-side and
    Jacobian calls where it reports them, else the batched C cost times the counts."""
    tm = r["timers_s"]
    integ = tm.get("integrator", 0.0)
    rhs = r["t_rhs_s"] or r["rhs_evals"] * rhs_s
    jac = r["t_jacobian_s"] or r["jacobians"] * jac_s
    rest = max(integ - rhs - jac, 0.0)
    steps = max(r["steps"], 1)
    print(f"  per IDAS step: {1e6 * integ / steps:.1f} us = RHS {1e6 * rhs / steps:.1f} us "
          f"({r['rhs_evals'] / steps:.2f} calls, {1e6 * rhs / max(r['rhs_evals'], 1):.1f} us each) + Jacobian "
          f"{1e6 * jac / steps:.1f} us ({r['jacobians'] / steps:.2f} calls, {1e6 * jac / max(r['jacobians'], 1):.1f} us "
          f"each) + rest {1e6 * rest / steps:.1f} us; per revolution {r['steps'] / max(r['revolutions'], 1e-9):.0f} steps")
    parts = {"RHS evaluations (IDAS timer)": rhs, "Jacobians (IDAS timer)": jac, "IDAS (steps, LU, overhead)": rest,
             "outputs (evaluation + breakdown check)": tm.get("outputs", 0.0),
             "store (HDF5 appends, checkpoints)": tm.get("store", 0.0),
             "other Python (per chunk)": tm.get("other", 0.0)}
    other = r["wall_s"] - sum(parts.values())
    parts["end (CSV, summary)"] = max(other, 0.0)
    # IDAS's own work per step (everything but the model's right-hand side and Jacobian) times the
    # steps the run needed: what a revolution costs even with model evaluations of zero cost
    floor = r["revolutions"] / rest if rest > 0 else float("inf")
    r["idas_floor_revs_per_s"] = floor
    print(f"  IDAS's own work alone ({1e6 * rest / steps:.1f} us per step x {r['steps'] / max(r['revolutions'], 1e-9):.0f} "
          f"steps per revolution) allows at most {floor:.0f} rev/s")
    print(f"  where the {r['wall_s']:.1f} s went:")
    for k, v in parts.items():
        print(f"    {k:<40}{v:8.2f} s {100 * v / r['wall_s']:6.1f}%")
    return parts


def map_runup(seconds, compiled, breakdown, out_dir):
    """The Table 1 run-up (20,000 -> 160,000 rpm in 5 s, the FD case's) on map films
    (:mod:`frbcas.filmmap`, ``film="map"``): its result dict (:func:`run_case`)."""
    from frbcas.config import load_preset
    from frbcas.system import TurbochargerModel
    model = TurbochargerModel(load_preset("table1"), film="map")
    print(model.describe(), "|", model.films[0].describe())
    r, _ = run_case("map films, 20,000 -> 160,000 rpm / 5 s", model, (20000.0, 160000.0, 5.0), seconds, compiled,
                    breakdown, out_dir)
    return r


def _main(argv=None):
    ap = cli.parser(__doc__)
    ap.add_argument("--short-seconds", type=float, default=10.0, help="seconds of the 10 s Jeffcott run-up to run")
    ap.add_argument("--baseline-seconds", type=float, default=1.0,
                    help="seconds of the same run-up with the quadrature short films (baseline)")
    ap.add_argument("--fd-seconds", type=float, default=5.0, help="seconds of the 5 s FD run-up to run")
    ap.add_argument("--breakdown", type=float, default=0.01, help="breakdown limit, fraction of the clearance")
    ap.add_argument("--fd-compiled", choices=("yes", "full"), default="yes",
                    help="FD case: right-hand side compiled (yes) or the Jacobian too (full: ~1.5 min once at "
                         "32x9; at the default 80x21/32x9 the compiler needed more than 24 GB)")
    ap.add_argument("--skip-fd", action="store_true", help="run only the short-film run-up")
    ap.add_argument("--map-seconds", type=float, default=5.0, help="seconds of the 5 s run-up on map films to run")
    ap.add_argument("--skip-map", action="store_true", help="skip the run-up on map films")
    cli.add_grid(ap, help="FD case: film grid NTHETAxNZ (every film) or INNER/OUTER")
    args = ap.parse_args(argv)
    args.fd_compiled = True if args.fd_compiled == "yes" else "full"

    import frbcas.ring as ring
    from frbcas.config import load_preset
    from frbcas.system import TurbochargerModel

    print(f"load average at start: {_load()}")
    tmp = tempfile.mkdtemp(prefix="bench_runup_")
    short = TurbochargerModel(load_preset("jeffcott"), film="short")
    print(short.describe(), "|", short.films[0].describe())
    res = {}
    r, sol = run_case("short films, closed form, 0 -> 120,000 rpm / 10 s", short, (0.0, 120000.0, 10.0),
                      args.short_seconds, "full", args.breakdown, os.path.join(tmp, "short"))
    res["short"] = r
    rhs_s, jac_s = _rhs_cost(short, "full")
    print(f"  one RHS evaluation {rhs_s * 1e6:.2f} us, one state Jacobian {jac_s * 1e6:.1f} us (C, batched)")
    res["short"]["breakdown"] = breakdown_report(r, rhs_s, jac_s)
    rss_short = _rss_mb()
    del sol

    ring.SHORT_FILM_METHOD = "quadrature"
    try:
        quad = TurbochargerModel(load_preset("jeffcott"), film="short")
    finally:
        ring.SHORT_FILM_METHOD = "closed"
    rb, _ = run_case("baseline: quadrature short films 32x3", quad, (0.0, 120000.0, 10.0),
                     args.baseline_seconds, "full", args.breakdown, os.path.join(tmp, "quad"))
    # the same first seconds with the closed form, for a ratio at equal work
    rc, _ = run_case("closed form, same seconds", short, (0.0, 120000.0, 10.0), args.baseline_seconds, "full",
                     args.breakdown, os.path.join(tmp, "short_b"))
    ratio = rc["revs_per_s"] / rb["revs_per_s"]
    print(f"closed form / quadrature over the first {args.baseline_seconds:g} s: {ratio:.2f}x "
          f"(steps {rc['steps']} vs {rb['steps']})")

    fd_rate = fd_cpu_rate = fd_grid = None
    if not args.skip_fd:
        fd = TurbochargerModel(load_preset("table1"), grid=args.grid)
        print(fd.describe())
        r, _ = run_case("FD films, 20,000 -> 160,000 rpm / 5 s", fd, (20000.0, 160000.0, 5.0), args.fd_seconds,
                        args.fd_compiled, args.breakdown, os.path.join(tmp, "fd"))
        rhs_f, jac_f = _rhs_cost(fd, args.fd_compiled)
        print(f"  one RHS evaluation {rhs_f * 1e6:.1f} us, one state Jacobian {jac_f * 1e6:.1f} us")
        r["breakdown"] = breakdown_report(r, rhs_f, jac_f)
        res["fd"] = r
        fd_rate, fd_cpu_rate, fd_grid = r["revs_per_s"], r["revs_per_cpu_s"], fd.grid_tag
    map_rate = map_cpu_rate = None
    if not args.skip_map:
        # right-hand side compiled, the Jacobian in the virtual machine (compiling it writes the
        # derivative splines' tables as 680 MB of C: frbcas.filmmap)
        rm = map_runup(args.map_seconds, True, args.breakdown, os.path.join(tmp, "map"))
        map_rate, map_cpu_rate = rm["revs_per_s"], rm["revs_per_cpu_s"]
    peak = _rss_mb()
    print(f"peak RSS: {rss_short:.0f} MB after the short-film run-up, {peak:.0f} MB at the end")
    print(f"load average at end: {_load()}")
    print(json.dumps({"short_revs_per_s": res["short"]["revs_per_s"], "fd_revs_per_s": fd_rate,
                      "short_revs_per_cpu_s": res["short"]["revs_per_cpu_s"], "fd_revs_per_cpu_s": fd_cpu_rate,
                      "fd_grid": fd_grid, "peak_rss_mb": peak, "peak_rss_short_mb": rss_short, "closed_over_quadrature": ratio,
                      "short_steps": res["short"]["steps"], "fd_seconds": None if args.skip_fd else args.fd_seconds,
                      "short_idas_floor_revs_per_s": res["short"]["idas_floor_revs_per_s"],
                      "map_runup_revs_per_s": map_rate, "map_runup_revs_per_cpu_s": map_cpu_rate}))
    return cli.EXIT_OK


def main(argv=None) -> int:
    return cli.run(_main, argv)


if __name__ == "__main__":
    sys.exit(main())
