"""Clearance-ratio optimisation (frbcas.optimise): the NLP against the plain steady solver.

Coarse films (24 x 7) and the default three speeds: these tests check the optimisation (embedded
equilibria, derivatives, multipliers, infeasibility report), not grid convergence.  The plain
steady solver (frbcas.steady.equilibrium, pressures eliminated by a banded LDL solve) and the NLP
(pressures as variables, Gumbel residuals as constraints) discretise the same equations, so their
values at the same design agree to solver tolerance, not to discretisation error.
"""

import numpy as np
import pytest

from frbcas.optimise import (ClearanceOptimisation, InfeasibleLimits, L_PER_MIN, Limits)

GRID = (24, 7)


@pytest.fixture(scope="module")
def problem():
    return ClearanceOptimisation(grid=GRID)


@pytest.fixture(scope="module")
def optimum(problem):
    return problem.solve()


def test_start_point_is_the_plain_equilibrium(problem):
    # the NLP start (plain equilibrium + pressures of its films) satisfies the embedded
    # equilibrium constraints to round-off (1e-9 in scaled units: accelerations per g, O(1) film
    # residuals), and the NLP's objective equals the plain solver's friction to 1e-10 relative
    x0, _ = problem.initial_point()
    res = np.abs(np.asarray(problem._geq_fn(x0))).max()
    assert res < 1e-9
    J_plain, _, _ = problem.evaluate(None)
    assert float(problem.f_objective(x0)) == pytest.approx(J_plain, rel=1e-10)


def test_derivatives_match_central_differences():
    # exact Jacobian and Lagrangian Hessian (assembled from per-point SX derivatives) against
    # central differences along a random direction, main and feasibility-phase NLP.  The smoothed
    # cavitation and feed terms have large higher derivatives, so the central-difference error of
    # the Jacobian is visible down to steps of ~1e-9; it must be below 1e-4 of the largest entry at
    # step 1e-9 and 1e-5 at 1e-10.  The Hessian must agree with the differences of the exact gradient
    # to 1e-5 of its largest entry at the better of the two steps (measured 7e-8 at 1e-9, where
    # truncation and round-off ~1e-16 / step are both small).  A wrong derivative entry leaves an
    # error of order one.
    import casadi as ca
    opt = ClearanceOptimisation(grid=(12, 5), speeds_rpm=(60e3, 110e3))
    x0, _ = opt.initial_point({"clearance_ratio": 2.6})
    rng = np.random.default_rng(1)
    n_rel = sum(c.relaxable for c in opt.constraints)
    for ns in (0, n_rel):
        _, _, _, gf, jg, h = opt._derivative_functions(900.0, ns)
        xx = np.r_[x0, np.full(ns, 0.3)]
        lam = rng.standard_normal(opt.n_eq + opt.n_ineq)
        sig = 0.7
        v = rng.standard_normal(xx.size)
        v[0] *= 0.05

        def grad_L(xv):
            _, gr = gf(xv, [])
            _, J = jg(xv, [])
            return sig * np.asarray(gr).ravel() + np.asarray(J.T @ ca.DM(lam)).ravel()

        G = lambda xv: np.asarray(jg(xv, [])[0]).ravel()
        Jv = np.asarray(jg(xx, [])[1] @ ca.DM(v)).ravel()
        Hu = ca.DM(h(xx, [], sig, lam))
        Hv = np.asarray((Hu + Hu.T - ca.diag(ca.diag(Hu))) @ ca.DM(v)).ravel()
        errs = {}
        for e in (1e-9, 1e-10):
            Jfd = (G(xx + e * v) - G(xx - e * v)) / (2 * e)
            Hfd = (grad_L(xx + e * v) - grad_L(xx - e * v)) / (2 * e)
            errs[e] = (np.abs(Jv - Jfd).max() / np.abs(Jfd).max(), np.abs(Hv - Hfd).max() / np.abs(Hfd).max())
        assert errs[1e-9][0] < 1e-4 and errs[1e-10][0] < 1e-5
        assert min(errs[1e-9][1], errs[1e-10][1]) < 1e-5


def test_optimum_is_meaningful(optimum):
    # default limits: the outer-film thickness limit h_min >= 0.6 C_o of the turbine bearing at
    # 50,000 rpm (lowest speed: least hydrodynamic lift, most eccentric ring) is the active one;
    # the optimum is interior to the design bounds
    assert optimum.status == "Solve_Succeeded"
    active = [c["name"] for c in optimum.active]
    assert active == ["turbine_hmin_outer>=0.6C@50000rpm"]
    r = optimum.design["clearance_ratio"]
    assert 1.2 + 0.1 < r < 4.0 - 0.1
    assert all(v == 0.0 for v in optimum.bound_multipliers.values())
    # friction falls with the clearance ratio, so the price of the active limit is positive
    assert optimum.active[0]["price"] > 0
    for pt in optimum.points:
        assert pt["equilibrium_residual"] < 1e-8


def test_optimum_agrees_with_dense_sweep(problem, optimum):
    # brute force with the plain steady solver: the best feasible grid value lies within one
    # spacing below the NLP optimum (friction falls monotonically with the ratio here, so the
    # sweep's answer is the last feasible grid value), and the NLP objective is not above the
    # sweep's best objective (the NLP optimum is the better point of the same function)
    h = 0.05
    sw = problem.sweep(np.round(np.arange(1.2, 4.0 + 1e-9, h), 10))
    r = optimum.design["clearance_ratio"]
    assert sw["best"] is not None
    assert abs(sw["best"] - r) <= h
    k = int(np.argmin(np.abs(sw["values"] - sw["best"])))
    assert optimum.objective_W <= sw["objective_W"][k] + 1e-9 * optimum.objective_W
    # and a finer local sweep pins it to 0.005
    h2 = 0.005
    sw2 = problem.sweep(np.round(np.arange(r - 0.03, r + 0.03, h2), 10))
    assert abs(sw2["best"] - r) <= h2 * (1 + 1e-6)   # grid values are rounded to 10 digits
    assert sw2["best"] <= r


def test_plain_solver_reproduces_constraints(problem, optimum):
    # re-solve the optimum design with frbcas.steady.equilibrium: every constraint value and the
    # objective agree with the NLP to 1e-8 relative (both converge the same discrete equations to
    # ~1e-10 in scaled residuals; the difference is solver tolerance only)
    J, cons, _ = problem.evaluate(optimum.design)
    assert J == pytest.approx(optimum.objective_W, rel=1e-8)
    assert [c["name"] for c in cons] == [c["name"] for c in optimum.constraints]
    for c_plain, c_nlp in zip(cons, optimum.constraints):
        assert c_plain["value"] == pytest.approx(c_nlp["value"], rel=1e-8), c_nlp["name"]
        assert c_plain["limit"] == pytest.approx(c_nlp["limit"], rel=1e-10), c_nlp["name"]
    act = [c for c, n in zip(cons, optimum.constraints) if n["active"]]
    assert all(abs(c["margin"]) < 1e-3 * 1e-6 for c in act)  # active: margin < 1 nm


@pytest.mark.parametrize("start", [1.5, 2.8, 3.9])
def test_several_starts_reach_the_same_optimum(problem, optimum, start):
    r = problem.solve({"clearance_ratio": start})
    assert r.design["clearance_ratio"] == pytest.approx(optimum.design["clearance_ratio"], rel=1e-7)
    assert r.objective_W == pytest.approx(optimum.objective_W, rel=1e-9)
    assert r.active[0]["price"] == pytest.approx(optimum.active[0]["price"], rel=1e-5)


def test_price_is_the_sensitivity_of_the_optimum(optimum):
    # price = friction increase per um of tightening the active h_min limit.  The limit is
    # 0.6 C_o, so moving the fraction by df tightens it by df * C_o: dJ*/df = price * C_o / 1 um.
    # Central difference over df = +-0.005 (limit moves +-0.17 um): the error is O(df^2) of the
    # curvature; 2% covers it.
    J = {}
    for f in (0.595, 0.605):
        J[f] = ClearanceOptimisation(grid=GRID, limits=Limits(hmin_outer_frac=f)).solve().objective_W
    dJ_df = (J[0.605] - J[0.595]) / 0.01
    c = optimum.active[0]
    C_o = c["limit"] / 0.6
    assert dJ_df == pytest.approx(c["price"] * C_o / 1e-6, rel=2e-2)


def test_infeasible_limits_give_a_clear_report():
    # a cooling flow of 5 L/min needs a larger outer clearance than the outer-film limit allows
    # (and more than the design bounds give): the report names the failing limits and by how
    # much; the violations equal the plain solver's values at the reported design (1e-6 relative)
    opt = ClearanceOptimisation(grid=GRID, limits=Limits(flow_min_m3s=5 * L_PER_MIN, flow_max_m3s=None))
    with pytest.raises(InfeasibleLimits) as err:
        opt.solve()
    e = err.value
    msg = str(e)
    assert "cannot all be met" in msg and "flow_total>=5L/min" in msg and "violated by" in msg
    assert "Traceback" not in msg and "EXIT" not in msg
    assert any(n.startswith("flow_total>=5L/min") for n, *_ in e.violations)
    _, cons, _ = opt.evaluate(e.design)
    byname = {c["name"]: c for c in cons}
    for name, viol, unit, value, limit in e.violations:
        assert -byname[name]["margin"] == pytest.approx(viol, rel=1e-6, abs=1e-12)


def test_input_errors_name_the_parameter():
    with pytest.raises(ValueError, match="hmin_outer_frac"):
        Limits(hmin_outer_frac=1.5)
    with pytest.raises(ValueError, match="flow_min_m3s"):
        Limits(flow_min_m3s=5e-5, flow_max_m3s=1e-5)
    with pytest.raises(ValueError, match="weights"):
        ClearanceOptimisation(grid=(12, 5), speeds_rpm=(50e3, 80e3), weights=(1.0,))
    with pytest.raises(ValueError, match="speeds_rpm"):
        ClearanceOptimisation(grid=(12, 5), speeds_rpm=(-1.0,))
    with pytest.raises(ValueError, match="unknown design variable"):
        ClearanceOptimisation(grid=(12, 5), design={"gap": (1, 2)})
    with pytest.raises(ValueError, match="clearance_ratio"):
        ClearanceOptimisation(grid=(12, 5), design={"clearance_ratio": (3.0, 2.0)})


def test_failed_start_is_retried_inside_the_bounds():
    # Ipopt's first solve is made to report a failed restoration phase (seen from the Table 1 design
    # on coarse grids); the solve is retried from inside the design bounds and reaches the same
    # optimum as an undisturbed solve, which the plain solver confirms is feasible.
    prob = ClearanceOptimisation(grid=(24, 7), speeds_rpm=(80e3, 110e3))
    ref = prob.solve()
    orig = prob._main_solver
    calls = {"n": 0}

    class FailingOnce:
        def __init__(self, s):
            self.s = s

        def __call__(self, **kw):
            return self.s(**kw)

        def stats(self):
            st = dict(self.s.stats())
            if calls["n"] == 0:
                st["return_status"] = "Restoration_Failed"
            calls["n"] += 1
            return st

    prob._main_solver = lambda scale: FailingOnce(orig(scale))
    res = prob.solve()
    assert calls["n"] >= 2
    assert res.design["clearance_ratio"] == pytest.approx(ref.design["clearance_ratio"], abs=1e-6)
    J, constraints, _ = prob.evaluate(res.design)
    assert all(c["margin"] >= -1e-6 for c in constraints)
