"""Whirl limit cycles of the default turbocharger (Table 1: FE rotor, two FRBs, finite-difference
films with the ring's feed holes, lumped thermal model) -- frbcas.limitcycle on FD films.

Coarse grids (inner 32x9, outer 16x5; the Jacobian checks 16x5 everywhere) keep the default run
short; every check compares two independent computations: the implicit-function Jacobians against
AD through the symbolic LDL^T elimination, the collocation orbit against CVODES and against an
IDAS transient of the full model (frbcas.integrate.simulate) with the same hole treatment.
"""

import numpy as np
import pytest

import casadi as ca

from frbcas.solvers import IDASSolver
from frbcas import continuation as ct
from frbcas import limitcycle as lc
from frbcas.config import load_preset
from frbcas.steady import equilibrium, linearise
from frbcas.system import TurbochargerModel


@pytest.fixture(scope="module")
def small():
    """16x5 films everywhere, holes averaged over 2 angles: the implicit and the AD reduced models."""
    m = TurbochargerModel(load_preset("table1"), grid=(16, 5), holes="averaged", n_average=2)
    p = lc.with_speed(m, m.default_parameters(unbalance_scale=0.0), 90000.0)
    return m, p, lc.AutonomousModel(m), lc.AutonomousModel(m, jacobian="ad")


@pytest.fixture(scope="module")
def coarse():
    m = TurbochargerModel(load_preset("table1"), inner_grid=(32, 9), outer_grid=(16, 5), holes="averaged")
    auto = lc.AutonomousModel(m)
    p = m.default_parameters(unbalance_scale=0.0)
    h = lc.hopf_points(auto, p, np.array([48000.0, 51000.0]), tol_rpm=1.0)
    return m, auto, p, h


@pytest.fixture(scope="module")
def inner_orbit(coarse):
    """The inner-film whirl orbit of amplitude 0.05 (turbine ring x, clearances) next to the
    Hopf point, speed free (frbcas.continuation.amplitude_solve), 12 intervals of degree 4."""
    m, auto, p, hopfs = coarse
    h = hopfs[0]
    coll = lc.Collocation(auto, 12, 4)
    w0, ph = coll.guess_from_eigenvector(h.y_eq, h.eigvec, h.omega_whirl, 0.05)
    lam = lc.scaling.rpm_to_rad_s(h.speed_rpm) / m.scales.omega
    w, lam = ct.amplitude_solve(coll, w0, lam, lc.with_speed(m, p, h.speed_rpm), ct.position_of_phase(coll, ph), 0.05)
    return coll, lc.Orbit(coll, w, lc.with_speed(m, p, lc.scaling.rad_s_to_rpm(lam * m.scales.omega)))


def test_implicit_jacobian_equals_ad(small):
    """The reduced model's FD-film Jacobians (implicit-function theorem on each film's Reynolds
    factorisation, hole-averaged, thermal states included) equal AD through the symbolic banded
    LDL^T elimination to round-off (1e-12 of the largest entry), for the state and the parameters,
    and so do the collocation Jacobian assembled per point (speed column included) and the Floquet
    multipliers condensed from it."""
    m, p, A, B = small
    assert A.implicit and not B.implicit
    y = B.equilibrium(p) + 0.05 * np.random.default_rng(0).standard_normal(B.n_y)
    assert np.max(np.abs(np.asarray(A.f(y, p)) - np.asarray(B.f(y, p)))) < 1e-14
    assert np.max(np.abs(np.asarray(A.outputs(y, p)) - np.asarray(B.outputs(y, p)))) < 1e-12 * np.max(
        np.abs(np.asarray(B.outputs(y, p))))
    for JA, JB in zip(A.jac_yp(y, p), B.jac_yp(y, p)):
        JA, JB = np.asarray(JA), np.asarray(JB)
        assert np.max(np.abs(JA - JB)) < 1e-12 * np.max(np.abs(JB))
    yeq = B.equilibrium(p)
    ev, V = B.eigen(yeq, p)
    k = int(np.argmax(ev.real))
    lam = lc.scaling.rpm_to_rad_s(90000.0) / m.scales.omega
    mus = []
    for auto in (A, B):
        c = lc.Collocation(auto, 5, 3)
        w0, ph = c.guess_from_eigenvector(yeq, V[:, k], abs(ev[k].imag), 0.1)
        J = c.functions(ph)[1](w0, p).sparse()
        Js = c.functions(ph, extra="speed")[1](w0, lam, p).sparse()
        mus.append(c.multipliers(lc.Orbit(c, w0, p)))
        if auto is A:
            J0, Js0 = J, Js
    assert abs(J0 - J).max() < 1e-12 * abs(J).max()
    assert abs(Js0 - Js).max() < 1e-12 * abs(Js).max()
    assert np.max(np.abs(np.sort_complex(mus[0]) - np.sort_complex(mus[1]))) < 1e-8 * np.max(np.abs(mus[1]))


def test_model_hole_treatment(small):
    """TurbochargerModel(holes="averaged"): the ring angle enters no film (the right-hand side is
    the same at two ring angles), the full-state rhs equals the reduced model's, and the
    state Jacobian of the time-domain model (the chain rule over the hole angles) equals CasADi's
    AD of its right-hand side.  holes="frozen" at phi0 equals the rotating-hole model with the
    ring at phi0."""
    m, p, A, B = small
    x = A.expand(B.equilibrium(p)) + 0.02 * np.random.default_rng(1).standard_normal(m.n_x)
    ip = [lc.ring_index(m, k, "phi") for k in range(m.n_bearings)]
    x2 = x.copy()
    x2[ip] += 0.3
    r1, r2 = (np.asarray(m.functions.rhs(v, 0.0, p)).ravel() for v in (x, x2))
    keep = [i for i in range(m.n_x) if i not in ip]
    assert np.max(np.abs(r1[keep] - r2[keep])) < 1e-14
    xr = x.copy()
    xr[ip] = A.phi0
    assert np.max(np.abs(r1[A.keep] - np.asarray(A.f(A.reduce(x), p)).ravel())) < 1e-14
    Jimp = np.asarray(m.functions.state_jacobian(x, 0.0, p))
    Jad = np.asarray(ca.Function("J", [m.x_sym, m.t_sym, m.p_sym], [ca.jacobian(m.rhs, m.x_sym)])(x, 0.0, p))
    assert np.max(np.abs(Jimp - Jad)) < 1e-12 * np.max(np.abs(Jad))
    mf = TurbochargerModel(load_preset("table1"), grid=(16, 5), holes="frozen", hole_phi0=0.4)
    mr = TurbochargerModel(load_preset("table1"), grid=(16, 5))
    xf = x.copy()
    xf[ip] = 0.4
    rf, rr = np.asarray(mf.functions.rhs(x, 0.0, p)).ravel(), np.asarray(mr.functions.rhs(xf, 0.0, p)).ravel()
    assert np.max(np.abs(rf[keep] - rr[keep])) < 1e-14
    with pytest.raises(ValueError, match="holes"):
        TurbochargerModel(load_preset("table1"), grid=(16, 5), holes="spinning")
    with pytest.raises(ValueError, match="differs from the model"):
        lc.AutonomousModel(m, holes="frozen")


def test_table1_hopf_against_linearise(coarse):
    """The inner-film Hopf point of the hole-averaged Table 1 model (thermal states included)
    against frbcas.steady.linearise of the full time-domain model at that speed: an eigenvalue on
    the imaginary axis (|Re/Im| < 1e-6 after bisection to 1 rpm) at the Hopf frequency (1e-8)."""
    m, auto, p, hopfs = coarse
    assert [h.film for h in hopfs] == ["inner"]
    h = hopfs[0]
    assert 45000 < h.speed_rpm < 52000 and 0.45 < h.whirl_ratio < 0.55     # regression: 49,500 rpm, 0.502x
    lin = linearise(m, equilibrium(m, lc.with_speed(m, p, h.speed_rpm)))
    e = lin.eigenvalues[np.argmin(np.abs(lin.eigenvalues - 1j * h.omega_whirl))]
    assert abs(e.real / e.imag) < 1e-6
    assert abs(e.imag - h.omega_whirl) / h.omega_whirl < 1e-8


def test_table1_orbit_floquet_cvodes(inner_orbit):
    """The collocation orbit is a periodic solution: CVODES on the state and the variational
    equations (rtol 1e-9) returns within 1e-5 clearances after one period, has the trivial
    multiplier 1 within 1e-4, and its largest multipliers equal those condensed from the
    collocation within 1e-4 (collocation error of 12 intervals and integration error)."""
    coll, orb = inner_orbit
    mu_c = coll.multipliers(orb)
    mu, ret = lc.floquet(orb, rtol=1e-9)
    assert ret < 1e-5
    assert np.min(np.abs(mu - 1)) < 1e-4
    assert np.max(np.abs(np.abs(mu[:4]) - np.abs(mu_c[:4]))) < 1e-4
    assert np.abs(mu[0]) > 1.1           # unstable: the outer-film modes of the equilibrium (regression 1.40)


def test_table1_orbit_interval_convergence(inner_orbit):
    """Convergence in the number of intervals (degree 4): against 32 intervals the period of the
    orbit at 8 and 12 intervals is off by < 2e-6 and its largest turbine outer eccentricity by
    < 1e-4 (measured 8e-7 and 6e-7 in the period: the floor set by the Newton tolerance on this
    small, weakly determined orbit next to the Hopf point, not by the mesh); 12 intervals are
    what the orbit checks use."""
    coll, orb = inner_orbit
    name = "turbine_eps_outer"
    ref = lc.Collocation(coll.auto, 32, 4, phase_index=coll.phase_index)
    o32 = ref.solve(ref.resample(orb), orb.p)
    for n in (8, 12):
        c = lc.Collocation(coll.auto, n, 4, phase_index=coll.phase_index)
        o = c.solve(c.resample(o32), orb.p)
        assert abs(o.T / o32.T - 1) < 2e-6
        assert abs(o.amplitude(name) - o32.amplitude(name)) < 1e-4


def transient_agreement(m, auto, orb, n_periods=6, last_periods=4, rtol=1e-9):
    """IDAS (frbcas.integrate.simulate) on the full model ``m`` from the orbit's y(0), ring angles
    phi0: relative differences of the largest turbine outer and inner eccentricities over the
    last ``last_periods`` periods and of the whirl frequency (mean-crossings of the turbine ring x)
    from the orbit's."""
    from scripts.bifurcation import whirl_frequency_hz
    from frbcas.integrate import simulate
    sol = simulate(m, solver=IDASSolver(rtol=rtol, atol=rtol), speed_rpm=orb.speed_rpm,
                   duration=n_periods * orb.period_s, x0=auto.expand(orb.y0), unbalance_scale=0.0, outputs_per_rev=64,
                   progress=False)
    last = sol.t >= sol.t[-1] - last_periods * orb.period_s
    out = {}
    for name in ("turbine_eps_outer", "turbine_eps_inner"):
        out[name] = float(np.max(sol[name][last])) / orb.amplitude(name) - 1
    out["frequency"] = whirl_frequency_hz(sol.t[last], sol["turbine_ring_x_m"][last]) / orb.frequency_hz - 1
    return out


@pytest.fixture(scope="module")
def averaged_agreement(coarse, inner_orbit):
    """The hole-averaged model's IDAS transient from the orbit against the orbit (computed once,
    checked by two tests)."""
    m, auto, p, _ = coarse
    return transient_agreement(m, auto, inner_orbit[1])


def test_table1_orbit_against_transient(averaged_agreement):
    """IDAS on the full hole-averaged model (ring angles as states) from the orbit's y(0): over
    periods 3-6 the largest turbine outer and inner eccentricities are the orbit's within 2 % and
    the whirl frequency within 1 %.  The orbit is unstable (multiplier 1.4 per period), so the
    transient is short: the integration error grows by 1.4^6 ~ 8 in it."""
    d = averaged_agreement
    assert abs(d["turbine_eps_outer"]) < 0.02 and abs(d["turbine_eps_inner"]) < 0.02
    assert abs(d["frequency"]) < 0.01


def orbit_at(inner_grid, outer_grid, speeds_rpm, n_intervals=12, amplitude=0.15):
    """Inner-film whirl orbits of the hole-averaged Table 1 model at ``speeds_rpm`` (below the
    Hopf point): the orbit of fixed amplitude next to the Hopf point (speed free), then Newton at
    each speed from the previous orbit.  Returns (model, reduced model, Hopf point, orbits)."""
    m = TurbochargerModel(load_preset("table1"), inner_grid=inner_grid, outer_grid=outer_grid, holes="averaged")
    auto = lc.AutonomousModel(m)
    p = m.default_parameters(unbalance_scale=0.0)
    h = lc.hopf_points(auto, p, np.array([48000.0, 51000.0]), tol_rpm=1.0)[0]
    coll = lc.Collocation(auto, n_intervals, 4)
    w, ph = coll.guess_from_eigenvector(h.y_eq, h.eigvec, h.omega_whirl, 0.05)
    k_pos = ct.position_of_phase(coll, ph)
    lam = lc.scaling.rpm_to_rad_s(h.speed_rpm) / m.scales.omega
    for a in (0.05, amplitude):
        w, lam = ct.amplitude_solve(coll, w, lam, lc.with_speed(m, p, h.speed_rpm), k_pos, a)
    orbits = []
    for rpm in sorted(speeds_rpm, reverse=True):
        o = coll.solve(w, lc.with_speed(m, p, rpm), phase_index=ph)
        orbits.append(o)
        w = o.w
    return m, auto, h, orbits[::-1]


def _grid_numbers(o):
    hm, _ = o.min_film()
    return dict(hz=o.frequency_hz, hmin=hm, eps=o.amplitude("turbine_eps_inner"))


def test_table1_orbit_grid_coarse():
    """Grid check of the 47,000 rpm inner-film whirl orbit (product geometry: grooved outer film,
    hole-fed inner film averaged over 4 hole angles) on two coarse grids, inner 24x7 / outer 12x5
    against 32x9 / 16x5: whirl frequency within 1.5 %, thinnest film within 5 %, largest turbine
    inner eccentricity within 25 % (the amplitude at fixed speed moves with the grid's Hopf speed:
    it grows as the square root of the distance to it).  The default grids are in the slow test."""
    res = [_grid_numbers(orbit_at(gi, go, [47000.0])[3][0]) for gi, go in (((24, 7), (12, 5)), ((32, 9), (16, 5)))]
    assert abs(res[0]["hz"] / res[1]["hz"] - 1) < 0.015
    assert abs(res[0]["hmin"] / res[1]["hmin"] - 1) < 0.05
    assert abs(res[0]["eps"] / res[1]["eps"] - 1) < 0.25


@pytest.mark.slow
def test_table1_orbit_grid_default():
    """Grid check at 47,000 rpm on inner/outer 32x9/16x5, 48x13/24x7 and the default 80x21/32x9:
    successive differences shrink, and the last is below 0.5 % in the whirl frequency, 2 % in the
    thinnest film, 12 % in the turbine inner-film amplitude (measured 0.32 %, 1.4 %, 9 %)."""
    res = [_grid_numbers(orbit_at(gi, go, [47000.0])[3][0])
           for gi, go in (((32, 9), (16, 5)), ((48, 13), (24, 7)), ((80, 21), (32, 9)))]
    for key, tol in (("hz", 0.005), ("hmin", 0.02), ("eps", 0.12)):
        d1 = abs(res[1][key] / res[0][key] - 1)
        d2 = abs(res[2][key] / res[1][key] - 1)
        assert d2 < d1 and d2 < tol


@pytest.mark.slow
def test_table1_orbits_default_grid_against_transients():
    """Default grids (80x21 / 32x9), holes averaged: orbits at 46,000, 47,000 and 48,000 rpm
    against IDAS transients of the full hole-averaged model from their y(0) (6 periods, the last
    4 compared): amplitudes within 2 %, whirl frequency within 1 %; their Floquet multipliers
    (condensed) are unstable (largest ~1.4)."""
    m, auto, h, orbits = orbit_at((80, 21), (32, 9), [46000.0, 47000.0, 48000.0])
    for o in orbits:
        d = transient_agreement(m, auto, o, rtol=1e-8)
        assert abs(d["turbine_eps_outer"]) < 0.02 and abs(d["turbine_eps_inner"]) < 0.02
        assert abs(d["frequency"]) < 0.01
        assert np.abs(o.coll.multipliers(o)[0]) > 1.1


def test_hole_passing_on_the_orbit(coarse, inner_orbit, averaged_agreement):
    """The hole-passing effect measured by transient: the full model with the feed holes turning
    with the ring (holes="rotating", the ring angle a state) started on the hole-averaged orbit at
    the Hopf side of the branch (49,109 rpm).  Over periods 3-6 it leaves the orbit by more than
    the averaged model's own transient does (whose difference is integration error, < 1e-3) but by
    less than 2 % in the inner-film amplitude and 1 % in the whirl frequency (measured: -0.63 %
    turbine inner eccentricity, +0.02 % outer, -0.23 % frequency; the averaged transient 3e-5;
    a regression bound, not a tolerance)."""
    m, auto, p, _ = coarse
    coll, orb = inner_orbit
    mr = TurbochargerModel(load_preset("table1"), inner_grid=(32, 9), outer_grid=(16, 5))
    da = averaged_agreement
    dr = transient_agreement(mr, auto, orb)
    assert max(abs(v) for v in da.values()) < 1e-3
    assert abs(dr["turbine_eps_inner"]) > 10 * abs(da["turbine_eps_inner"])
    assert abs(dr["turbine_eps_inner"]) < 0.02 and abs(dr["frequency"]) < 0.01
