"""Whirl limit cycles computed directly (frbcas.limitcycle, frbcas.continuation).

Model: Jeffcott preset, short-bearing films (no holes: the reduced model is exactly autonomous),
24 states; every check compares two independent computations.
"""

import numpy as np
import pytest
import scipy.linalg as sla

from frbcas.solvers import IDASSolver
from frbcas import continuation as ct
from frbcas import limitcycle as lc
from frbcas.config import load_preset
from frbcas.steady import equilibrium, linearise
from frbcas.system import TurbochargerModel


@pytest.fixture(scope="module")
def setup():
    m = TurbochargerModel(load_preset("jeffcott"), film="short")
    auto = lc.AutonomousModel(m)
    p = m.default_parameters(unbalance_scale=0.0)
    return m, auto, p


@pytest.fixture(scope="module")
def hopf(setup):
    m, auto, p = setup
    return lc.hopf_points(auto, p, np.arange(15000.0, 20001.0, 2500.0), tol_rpm=0.5)


@pytest.fixture(scope="module")
def branch(setup, hopf):
    m, auto, p = setup
    coll = lc.Collocation(auto, 30, 4)
    h = next(h for h in hopf if h.film == "outer")
    return coll, ct.follow_branch(coll, h, p, speed_range_rpm=(15000, 18000), max_points=8)


def test_reduced_equilibrium_is_steady_equilibrium(setup):
    """The reduced model's Newton equilibrium equals frbcas.steady.equilibrium (its own damped
    Newton on the full model) to the steady solver's tolerance."""
    m, auto, p = setup
    y = auto.equilibrium(p, y0=auto.reduce(equilibrium(m, p).x) * 1.01)
    assert np.max(np.abs(y - auto.reduce(equilibrium(m, p).x))) < 1e-8   # scaled units (clearances)


def test_hopf_points_against_linearise(setup, hopf):
    """At each Hopf speed the full model's linearisation has an eigenvalue on the imaginary axis
    at the Hopf frequency (bisection to 0.5 rpm, then linear interpolation: |Re/Im| < 1e-6)."""
    m, auto, p = setup
    assert {h.film for h in hopf} == {"outer", "inner"}
    for h in hopf:
        lin = linearise(m, equilibrium(m, lc.with_speed(m, p, h.speed_rpm)))
        e = lin.eigenvalues[np.argmin(np.abs(lin.eigenvalues - 1j * h.omega_whirl))]
        assert abs(e.real / e.imag) < 1e-6
        assert abs(e.imag - h.omega_whirl) / h.omega_whirl < 1e-9


def test_orbit_floquet_and_return(branch):
    """A collocation orbit is a periodic solution of the ODE: CVODES (rtol 1e-10) from its y(0)
    returns within 1e-6 clearances after one period, the monodromy matrix has the multiplier 1
    within 1e-5 (integration and collocation errors), and its largest other multiplier equals the
    one condensed from the collocation equations within 1e-3."""
    coll, br = branch
    bp = br.points[-1]
    mu, ret = lc.floquet(bp.orbit)
    assert ret < 1e-6
    assert np.min(np.abs(mu - 1)) < 1e-5
    rest = np.delete(np.abs(mu), np.argmin(np.abs(mu - 1)))
    assert abs(rest.max() - bp.max_multiplier) < 1e-3


def test_supercritical_start_and_amplitude_growth(branch):
    """The outer-film branch is born stable (supercritical Hopf), its amplitude grows with speed,
    and near the Hopf point the speed offset grows as the amplitude squared: the orbits of the
    fixed amplitudes a0 and 2 a0 (offsets d0, d1) put the Hopf speed of that law, h + (4 d0 - d1)/3,
    within 0.1 rpm of the bisected one (its bracket is 0.5 rpm)."""
    coll, br = branch
    assert br.points[0].stable and br.points[1].stable
    h = br.hopf.speed_rpm
    a = np.array([p.orbit.amplitude("turbine_eps_outer") for p in br.points[:5]])
    d = np.array([p.speed_rpm - h for p in br.points[:5]])
    assert np.all(np.diff(a) > 0) and np.all(d > 0)
    assert abs((4 * d[0] - d[1]) / 3) < 0.1 and d[1] > 3 * d[0]


def test_collocation_mesh_convergence(branch):
    """The period at 15 intervals and at 60 agree to 1e-6 (degree 4 Gauss collocation is of order
    8 at the interval ends)."""
    coll, br = branch
    orb = br.points[-1].orbit
    T = []
    for n in (15, 60):
        c = lc.Collocation(coll.auto, n, 4, phase_index=coll.phase_index)
        T.append(c.solve(c.resample(orb), orb.p).T)
    assert abs(T[0] / T[1] - 1) < 1e-6
    assert abs(orb.T / T[1] - 1) < 1e-6


def test_whirling_frame_equals_collocation(setup):
    """Gravity off: the circular whirl solved as a steady state of the whirling frame and the
    collocation orbit started from it (perturbed by 1e-3) are the same orbit: period to 1e-6 and
    states to 1e-5 clearances (the discretisation error of 30 intervals of degree 4, 8e-8 in the
    period as measured; the whirling-frame solution has none)."""
    m, auto, p = setup
    p0 = lc.with_speed(m, p, 60000.0)
    p0[lc.global_index(m, "gravity")] = 0.0
    J = lc.rotation_generator(auto)
    # the model commutes with the rotation (axisymmetric short films, no gravity)
    y = auto.equilibrium(p0) + 0.2 * np.random.default_rng(1).standard_normal(auto.n_y) * 0.1
    R = sla.expm(0.7 * J)
    f = lambda v: np.asarray(auto.f(v, p0)).ravel()  # noqa: E731
    assert np.max(np.abs(f(R @ y) - R @ f(y))) < 1e-9 * max(1, np.max(np.abs(f(y))))
    yeq = auto.equilibrium(p0)
    ev, V = auto.eigen(yeq, p0)
    k = int(np.argmin(np.abs(ev.imag / p0[0] - 0.61) + 10 * (ev.imag < 0)))
    ix = auto.y_index(lc.ring_index(m, 1, "x"))
    pin = auto.y_index(lc.ring_index(m, 1, "y"))
    v = V[:, k] / V[ix, k] * abs(V[ix, k]) / np.max(np.abs(V[:, k]))
    yb = yeq + 0.3 * np.real(v)
    yb = sla.expm(-np.arctan2(yb[pin], yb[ix]) * J) @ yb
    cw = lc.circular_whirl(auto, p0, yb, ev[k].imag, pin_index=pin, max_iter=60)
    assert np.max(np.abs(cw.y - yeq)) > 0.05      # not the trivial (centred) solution
    coll = lc.Collocation(auto, 30, 4)
    s = np.arange(300) / 300
    w0 = coll.guess_from_samples(s, lc.whirl_orbit_states(auto, cw, s), cw.period_scaled(m))
    orb = coll.solve(w0 * (1 + 1e-3), p0, phase_index=coll.velocity_of(ix))
    assert abs(orb.period_s * cw.omega_whirl / (2 * np.pi) - 1) < 1e-6
    ang = np.arctan2(orb.y0[pin], orb.y0[ix]) - np.arctan2(cw.y[pin], cw.y[ix])
    Yc = sla.expm(ang * J) @ lc.whirl_orbit_states(auto, cw, coll.s_points)
    assert np.max(np.abs(orb.states - Yc)) < 1e-5


def test_orbit_attracts_transient(setup, branch):
    """A stable orbit attracts an IDAS transient of the full model (ring angles as states) started
    5 % off it: after 20 periods the largest outer eccentricity over the last 5 periods is closer
    to the orbit's than at the start by a factor > 2, and within 2 %."""
    from frbcas.integrate import simulate
    m, auto, p = setup
    coll, br = branch
    bp = min((b for b in br.points if b.stable), key=lambda b: b.max_multiplier)
    orb = bp.orbit
    mean = orb.states.mean(axis=1)
    y0 = mean + 1.05 * (orb.y0 - mean)
    sol = simulate(m, solver=IDASSolver(rtol=1e-8, atol=1e-8), speed_rpm=orb.speed_rpm, duration=20 * orb.period_s,
                   x0=auto.expand(y0), unbalance_scale=0.0, outputs_per_rev=64)
    e = sol["turbine_eps_outer"]
    a_orb = orb.amplitude("turbine_eps_outer")
    first = sol.t <= orb.period_s
    last = sol.t >= sol.t[-1] - 5 * orb.period_s
    err0 = abs(np.max(e[first]) - a_orb)
    err1 = abs(np.max(e[last]) - a_orb)
    assert err1 < 0.5 * err0
    assert err1 / a_orb < 0.02


def test_bad_input(setup):
    m, auto, p = setup
    with pytest.raises(ValueError, match="unbalance_scale"):
        lc.check_autonomous(m, m.default_parameters(unbalance_scale=1.0))
    with pytest.raises(ValueError, match="holes"):
        lc.AutonomousModel(m, holes="rotating")
    with pytest.raises(ValueError, match="gravity"):
        lc.circular_whirl(auto, p, np.zeros(auto.n_y), 100.0, pin_index=0)
    with pytest.raises(ValueError, match="n_intervals"):
        lc.Collocation(auto, 2)
