"""Benchmark of the steady film solve against a plain scipy.sparse implementation.

A turbocharger-like film (R = 7.23 mm, L = 8.5 mm, c = 18.5 um, journal at 110,000 rpm, mu = 10
mPa s, eps = 0.6, Reynolds/Swift-Stieber cavitation), with no feed and with a central feed groove
(1.5 mm, 2 bar), on 30 x 10 and 48 x 12 nodes.  Timed in this process (best of several repeats of
many calls, so the numbers are per call):

* frbcas, uncompiled: ``FilmModel._solve`` (pressures: active-set loop over an MX ldl solve) and
  ``FilmModel.solve`` (pressures + all outputs, a FilmSolution);
* frbcas, ``compiled=True``: the same two with the C-compiled banded-LDL active-set sweeps;
* the reference: the same discretisation (the film's assembled Gumbel system, ``f_assemble``) and
  Swift-Stieber solved with scipy by the same primal-dual active-set loop, each sweep a
  ``scipy.sparse.linalg.splu`` factorisation of the reduced matrix;
* one residual + Jacobian evaluation (smoothed Fischer-Burmeister residual and dR/dP), SX virtual
  machine and (30 x 10 only: the Jacobian is dense, see below) compiled.

The reference pressures must equal the frbcas ones (checked, 1e-10 relative).  The last line is
one JSON object: grid, solve_ms (compiled ``FilmModel.solve`` with all outputs at 30 x 10, no
feed), reference_solve_ms (the scipy pressure solve, assembly included, same case), speedup.
"""

from __future__ import annotations

import json
import time

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from frbcas import scaling
from frbcas.compile import compile_function
from frbcas.timing import per_call
from frbcas.film import FilmGeometry, FilmModel
from frbcas.grid import FEED, Groove, NoFeed
from frbcas.reynolds import IDX

R, L, C = 7.23e-3, 8.5e-3, 18.5e-6
OMEGA = scaling.rpm_to_rad_s(110_000.0)
MU, EPS, P_FEED = 0.010, 0.6, 2e5


# ----------------------------------------------------------------------------- scipy reference
def reference_solve(fm, u, max_iter=100):
    """Free-node pressures (dimensionless) of the same discrete Reynolds equation by scipy: the
    Gumbel system W = A P - b of the film (``FilmModel.f_assemble``, evaluated here, so the
    reference's time includes the assembly) and Swift-Stieber by the same primal-dual active-set
    loop as frbcas, each sweep a ``scipy.sparse.linalg.splu`` factorisation of the reduced matrix."""
    A, b = fm.f_assemble(u)
    A = sp.csc_matrix(A)
    b = np.asarray(b).ravel()
    nf = b.size
    P_cav = u[IDX["p_cav"]] / scaling.pressure_scale(u[IDX["mu"]], fm.omega_ref, u[IDX["radius"]], u[IDX["clearance"]])
    act = np.ones(nf, bool)
    for _ in range(max_iter):
        P = np.full(nf, P_cav)
        Aa = A[act][:, act]
        rhs = b[act] - A[act][:, ~act] @ P[~act]
        P[act] = spla.splu(sp.csc_matrix(Aa)).solve(rhs)
        W = A @ P - b
        new = np.where(act, P - P_cav > 0, W <= 0)
        if np.array_equal(new, act):
            return P
        act = new
    raise RuntimeError("reference active-set loop did not converge")


def main(argv=None):
    from frbcas import cli
    cli.parser(__doc__).parse_args(argv)   # --help; no options
    results = []
    for grid in [(30, 10), (48, 12)]:
        for feed in (NoFeed(), Groove(1.5e-3)):
            geom = FilmGeometry(R, L, C, feed)
            t0 = time.perf_counter()
            fm = FilmModel(geom, grid)
            t_build = time.perf_counter() - t0
            t0 = time.perf_counter()
            fc = FilmModel(geom, grid, compiled=True)
            t_comp = time.perf_counter() - t0
            u = fm.inputs(x=EPS * C * np.cos(0.3), y=EPS * C * np.sin(0.3), omega_a=OMEGA, mu=MU,
                          p_feed=P_FEED if not isinstance(feed, NoFeed) else 0.0)
            P_ref = reference_solve(fm, u)
            P_un, P_c = fm.solve_pressure(u), fc.solve_pressure(u)
            err = max(np.max(np.abs(P_un - P_ref)), np.max(np.abs(P_c - P_ref))) / np.max(np.abs(P_ref))
            assert err < 1e-10, f"reference and frbcas pressures differ by {err:.3g} (relative)"
            # residual + Jacobian (smoothed FB residual and dR/dP)
            Ps, us = ca.SX.sym("P", fm.grid.n_free), ca.SX.sym("u", 14)
            Rs = fm.f_res_smooth(Ps, us)
            J = ca.jacobian(Rs, Ps)
            f_rj = ca.Function(f"film_res_jac_{grid[0]}x{grid[1]}", [Ps, us], [Rs, J])
            # dR/dP has the 5-point stencil's sparsity; the compiled variant returns its nonzeros
            f_rj_nz = ca.Function(f"film_res_jacnz_{grid[0]}x{grid[1]}", [Ps, us], [Rs, ca.vertcat(*J.nonzeros())])
            f_rj_c = compile_function(f_rj_nz)
            Pd = ca.DM(P_un)
            ud = ca.DM(u)
            r = dict(
                grid=f"{grid[0]}x{grid[1]}", feed=type(feed).__name__, n_free=fm.grid.n_free,
                build_s=t_build, compile_or_load_s=t_comp,
                pressure_ms=1e3 * per_call(lambda: fm.solve_pressure(u), repeat=5),
                solve_ms=1e3 * per_call(lambda: fm.solve(u), repeat=5),
                pressure_compiled_ms=1e3 * per_call(lambda: fc.solve_pressure(u), repeat=5),
                solve_compiled_ms=1e3 * per_call(lambda: fc.solve(u), repeat=5),
                reference_ms=1e3 * per_call(lambda: reference_solve(fm, u), repeat=5),
                res_jac_sx_ms=1e3 * per_call(lambda: f_rj.call([Pd, ud]), repeat=5),
                res_jac_compiled_ms=1e3 * per_call(lambda: f_rj_c.casadi.call([Pd, ud]), repeat=5) if f_rj_c else float("nan"),
                jac_nnz=J.nnz(),
                max_rel_diff=err,
                cavitated=int(fc.solve(u)["cavitation_fraction"] * 100),
            )
            results.append(r)
            print(f"{r['grid']:>6} {r['feed']:<7} n={r['n_free']:<4} pressure: {r['pressure_ms']:.3f} ms "
                  f"(compiled {r['pressure_compiled_ms']:.3f}), solve(): {r['solve_ms']:.3f} ms "
                  f"(compiled {r['solve_compiled_ms']:.3f}), scipy reference {r['reference_ms']:.3f} ms; "
                  f"res+jac SX {r['res_jac_sx_ms']:.3f} / C {r['res_jac_compiled_ms']:.3f} ms (nnz {r['jac_nnz']}); "
                  f"|dP|/Pmax {err:.1e}; build {t_build:.2f} s, compile/load {t_comp:.2f} s; "
                  f"cavitated {r['cavitated']}%")
    head = results[0]
    print(json.dumps(dict(grid=head["grid"], solve_ms=round(head["solve_compiled_ms"], 4),
                          reference_solve_ms=round(head["reference_ms"], 4),
                          speedup=round(head["reference_ms"] / head["solve_compiled_ms"], 2))))


if __name__ == "__main__":
    main()
