"""Benchmark of the steady film solve against a plain scipy.sparse implementation.

A turbocharger-like film (R = 7.23 mm, L = 8.5 mm, c = 18.5 um, journal at 110,000 rpm, mu = 10
mPa s, eps = 0.6, Reynolds/Swift-Stieber cavitation), with no feed and with a central feed groove
(1.5 mm, 2 bar), on 30 x 10 and 48 x 12 nodes.  Timed in this process (best of several repeats of
many calls, so the numbers are per call):

* frbcas, uncompiled: ``FilmModel._solve`` (pressures: active-set loop over an MX ldl solve) and
  ``FilmModel.solve`` (pressures + all outputs, a FilmSolution);
* frbcas, ``compiled=True``: the same two with the C-compiled banded-LDL active-set sweeps;
* the reference: the same discretisation assembled with numpy/scipy.sparse (written out here
  independently of the CasADi graph) and Swift-Stieber solved by the same primal-dual active-set
  loop, each sweep a ``scipy.sparse.linalg.splu`` factorisation of the reduced matrix;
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
from frbcas.film import FilmGeometry, FilmModel
from frbcas.grid import FEED, Groove, NoFeed
from frbcas.reynolds import IDX

R, L, C = 7.23e-3, 8.5e-3, 18.5e-6
OMEGA = scaling.rpm_to_rad_s(110_000.0)
MU, EPS, P_FEED = 0.010, 0.6, 2e5


# ----------------------------------------------------------------------------- scipy reference
def reference_solve(grid, u, omega_ref=scaling.DEFAULT_OMEGA_REF, max_iter=100):
    """Free-node pressures (dimensionless) of the same discrete Reynolds equation, numpy/scipy only."""
    x, y, xd, yd = u[0], u[1], u[2], u[3]
    om_m = 0.5 * (u[IDX["omega_a"]] + u[IDX["omega_b"]]) - u[IDX["omega_frame"]]
    mu, Rr, Ll, c = u[IDX["mu"]], u[IDX["radius"]], u[IDX["length"]], u[IDX["clearance"]]
    phi, om_f = u[IDX["phi"]], u[IDX["omega_frame"]]
    cph, sph = np.cos(phi), np.sin(phi)
    xg, yg = cph * x + sph * y, -sph * x + cph * y
    xgd, ygd = cph * xd + sph * yd + om_f * yg, -sph * xd + cph * yd - om_f * xg
    p_ref = scaling.pressure_scale(mu, omega_ref, Rr, c)
    nt, nr = grid.n_theta, grid.n_rows
    th, dth = grid.theta, grid.dtheta
    thf = th + 0.5 * dth
    dz = grid.dZ * Ll / Rr
    Hn = 1 - (xg * np.cos(th) + yg * np.sin(th)) / c
    Hf = 1 - (xg * np.cos(thf) + yg * np.sin(thf)) / c
    Hdot_cv = -(xgd * (np.sin(thf) - np.sin(np.roll(thf, 1))) - ygd * (np.cos(thf) - np.cos(np.roll(thf, 1)))) / c
    kt = (Hf**3)[:, None] * grid.wz[None, :] * (dz / dth)           # face (i,j)-(i+1,j)
    kz = np.repeat((Hn**3 * (dth / dz))[:, None], nr - 1, axis=1)   # face (i,j)-(i,j+1)
    S = (2 / omega_ref) * grid.wz[None, :] * dz * (om_m * (Hf - np.roll(Hf, 1)) + Hdot_cv)[:, None]
    Pfix = np.where(grid.status == FEED, u[IDX["p_feed"]] / p_ref, 0.0)
    idx = grid.index
    nf = grid.n_free
    scale = 1 / (dth * dz)
    rows, cols, vals = [], [], []
    ii, jj = np.nonzero(idx >= 0)
    k = idx[ii, jj]
    b = np.zeros(nf)
    b[k] = -S[ii, jj]
    diag = np.zeros(nf)

    def couple(sel, kap, i2, j2):
        """Faces of the free nodes ``sel`` to neighbours (i2, j2) with conductances kap."""
        kk = k[sel]
        n = idx[i2, j2]
        fr = n >= 0
        rows.append(kk[fr])
        cols.append(n[fr])
        vals.append(-kap[fr])
        np.add.at(b, kk[~fr], kap[~fr] * Pfix[i2[~fr], j2[~fr]])   # fixed neighbour to the rhs
        np.add.at(diag, kk, kap)

    allsel = np.arange(ii.size)
    couple(allsel, kt[ii, jj], (ii + 1) % nt, jj)
    couple(allsel, kt[(ii - 1) % nt, jj], (ii - 1) % nt, jj)
    up = np.nonzero(jj + 1 < nr)[0]           # no face across the mid-plane of a half domain
    couple(up, kz[ii[up], jj[up]], ii[up], jj[up] + 1)
    dn = np.nonzero(jj >= 1)[0]
    couple(dn, kz[ii[dn], jj[dn] - 1], ii[dn], jj[dn] - 1)
    A = sp.csc_matrix((np.concatenate([diag, *vals]) * scale,
                       (np.concatenate([np.arange(nf), *rows]), np.concatenate([np.arange(nf), *cols]))),
                      shape=(nf, nf))
    b = b * scale
    P_cav = u[IDX["p_cav"]] / p_ref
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


def per_call(fn, min_time=0.25, repeats=5):
    """Best over ``repeats`` of the mean time per call (s) of loops lasting about min_time."""
    fn()
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    n = max(3, int(min_time / one))
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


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
            P_ref = reference_solve(fm.grid, u)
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
                pressure_ms=1e3 * per_call(lambda: fm._solve(u)),
                solve_ms=1e3 * per_call(lambda: fm.solve(u)),
                pressure_compiled_ms=1e3 * per_call(lambda: fc._solve(u)),
                solve_compiled_ms=1e3 * per_call(lambda: fc.solve(u)),
                reference_ms=1e3 * per_call(lambda: reference_solve(fm.grid, u)),
                res_jac_sx_ms=1e3 * per_call(lambda: f_rj.call([Pd, ud])),
                res_jac_compiled_ms=1e3 * per_call(lambda: f_rj_c.casadi.call([Pd, ud])) if f_rj_c else float("nan"),
                jac_nnz=J.nnz(),
                max_rel_diff=err,
                cavitated=int(fc.solve(u).cavitation_fraction * 100),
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
