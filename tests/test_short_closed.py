"""Closed-form short-bearing film (ShortBearingFilm(method="closed")) against independent results:
Ocvirk's closed-form pi film, the Gauss quadrature version at high resolution, the FD Gumbel film
(frbcas.film.FilmModel) on short lands, central finite differences of its outputs, and the
groove-shear limits.

Tolerances (one reason each, at the assert): the high-resolution quadrature has its own O(n^-2)
error at the cavitation kinks (4096 angles: ~1e-7 relative); grooved lands are integrated in theta
by the rule (measured 3e-4 at 32 angles, 2e-5 at 128); the FD film differs by the physics dropped
in short-bearing theory (circumferential flow: +1 to +5% load at L/D = 1/8).
"""

import math

import casadi as ca
import numpy as np
import pytest

from frbcas.film import OUT, FilmGeometry, FilmModel
from frbcas.grid import Groove
from frbcas.reynolds import IDX, N_INPUTS
from frbcas.short import ShortBearingFilm

R, C, MU, OMEGA = 0.01, 20e-6, 0.01, 3000.0

KINEMATICS = [  # (x/c, y/c, xdot, ydot, omega_b / omega_a): pure wedge, wedge + squeeze, pure squeeze
    (0.5, 0.0, 0.0, 0.0, 0.0),
    (0.3, -0.6, 0.004, -0.002, 0.3),
    (0.2, 0.1, 0.0, 0.01, -1.0),      # omega_b = -omega_a: no wedge, squeeze only
    (-0.75, 0.35, -0.003, 0.001, 0.45),
]


def _kw(k, p_feed=0.0, p_cav=0.0):
    x, y, xd, yd, rb = k
    return dict(x=x * C, y=y * C, xdot=xd, ydot=yd, omega_a=OMEGA, omega_b=rb * OMEGA, mu=MU, p_feed=p_feed,
                p_cav=p_cav)


def ocvirk(eps, length):
    s = MU * OMEGA * R * length**3 / C**2
    return s * eps**2 / (1 - eps**2) ** 2, s * math.pi * eps / (4 * (1 - eps**2) ** 1.5)


@pytest.fixture(scope="module")
def plain():
    g = FilmGeometry(R, 0.005, C)
    return ShortBearingFilm(g, method="closed", n_theta=32), ShortBearingFilm(g, n_theta=4096, n_z=8)


@pytest.mark.parametrize("eps", [0.1, 0.5, 0.9, 0.97])
def test_closed_form_is_ocvirk_to_round_off(plain, eps):
    """Plain land, p_cav = 0: the closed form has no discretisation error (32 angles are used only
    for pmax), so Ocvirk's pi-film forces hold to round-off at any orientation."""
    cf = plain[0]
    tol = 1e-11   # round-off of ~100 operations
    Fr, Ft = ocvirk(eps, 0.005)
    for psi in (0.013, 1.9, 4.0):
        s = cf.solve(x=eps * C * math.cos(psi), y=eps * C * math.sin(psi), omega_a=OMEGA, mu=MU)
        er = np.array([math.cos(psi), math.sin(psi)])
        et = np.array([-math.sin(psi), math.cos(psi)])
        assert -s.force @ er == pytest.approx(Fr, rel=tol)
        assert s.force @ et == pytest.approx(Ft, rel=tol)
        assert s["cavitation_fraction"] == pytest.approx(0.5, abs=1e-12)
        # classic short-bearing leakage eps c L U, U = Omega R, out of the pressurized half
        assert s["flow_side0_m3s"] + s["flow_side1_m3s"] == pytest.approx(eps * C * 0.005 * OMEGA * R, rel=1e-9)


@pytest.mark.parametrize("k", KINEMATICS)
def test_plain_closed_form_equals_fine_quadrature(plain, k):
    """Forces (with squeeze), both torques, power, flows, pmean: the closed form against the
    Gauss/trapezoid version on 4096 angles (its own error at the two kinks ~1e-7 relative)."""
    cf, qd = plain
    a, b = cf.solve(**_kw(k)), qd.solve(**_kw(k))
    F = np.hypot(*b.force)
    assert np.max(np.abs(a.force - b.force)) < 1e-6 * F
    T = abs(b["torque_a_Nm"]) + abs(b["torque_b_Nm"])
    assert a["torque_a_Nm"] == pytest.approx(b["torque_a_Nm"], abs=1e-6 * T)
    assert a["torque_b_Nm"] == pytest.approx(b["torque_b_Nm"], abs=1e-6 * T)
    assert a["power_W"] == pytest.approx(b["power_W"], abs=1e-6 * (abs(b["power_W"]) + abs(b["torque_a_Nm"] * OMEGA)))
    Q = abs(b["flow_side0_m3s"]) + abs(b["flow_cavity_m3s"])
    for name in ("flow_side0_m3s", "flow_side1_m3s", "flow_cavity_m3s"):
        assert a[name] == pytest.approx(b[name], abs=1e-6 * Q)
    assert a["pmean_Pa"] == pytest.approx(b["pmean_Pa"], rel=1e-6)
    # the moment balance of the film holds identically
    Tb = a["torque_a_Nm"] + a["torque_b_Nm"] + (a.u[0] * a["force_y_N"] - a.u[1] * a["force_x_N"])
    assert abs(Tb) < 1e-12 * T


FEEDS = {"centred": Groove(0.0005, 0.5), "off-centre": Groove(0.0008, 0.4)}


@pytest.fixture(scope="module")
def grooved_pairs():
    # reference: 2048 angles x 24 Gauss points per land (its own error ~3e-7 of the load, O(n^-2))
    out = {}
    for name, feed in FEEDS.items():
        g = FilmGeometry(R, 0.005, C, feed)
        out[name] = ShortBearingFilm(g, method="closed", n_theta=128), ShortBearingFilm(g, n_theta=2048, n_z=24)
    return out


@pytest.mark.parametrize("k", KINEMATICS)
@pytest.mark.parametrize("feed", list(FEEDS))
def test_grooved_closed_form_equals_fine_quadrature(grooved_pairs, k, feed):
    """Grooved lands at 3 bar (p > 0 in part of a land only): exact in z, clustered rule in theta.
    128 angles against the fine quadrature: 1e-4 of the load (measured <= 3e-5)."""
    cf, qd = grooved_pairs[feed]
    a = cf.solve(**_kw(k, p_feed=3e5))
    b = qd.solve(**_kw(k, p_feed=3e5))
    F = np.hypot(*b.force)
    assert np.max(np.abs(a.force - b.force)) < 1e-4 * F
    assert a["flow_supply_m3s"] == pytest.approx(b["flow_supply_m3s"], rel=1e-9)   # linear in K: exact on both rules
    assert a["flow_side0_m3s"] + a["flow_side1_m3s"] == pytest.approx(b["flow_side0_m3s"] + b["flow_side1_m3s"], rel=1e-3)  # O(n^-2) kinks
    assert a["torque_a_Nm"] == pytest.approx(b["torque_a_Nm"], rel=1e-4)
    assert a["cavitation_fraction"] == pytest.approx(b["cavitation_fraction"], abs=2e-3)


def test_negative_cavitation_pressure(plain):
    """p_cav = -0.2 bar (general quadratic roots): 128 angles within 1e-4 of the 4096 x 8 rule
    (8 Gauss points: the z kinks of p_cav != 0 cost it ~1e-5)."""
    g = FilmGeometry(R, 0.005, C)
    kw = _kw(KINEMATICS[1], p_cav=-2e4)
    a = ShortBearingFilm(g, method="closed", n_theta=128).solve(**kw)
    b = plain[1].solve(**kw)
    assert np.max(np.abs(a.force - b.force)) < 1e-4 * np.hypot(*b.force)
    # below-ambient cavitation pressure: the film holds p > p_cav over more than the half circle
    assert a["cavitation_fraction"] < 0.5 - 1e-3
    assert a["cavitation_fraction"] == pytest.approx(b["cavitation_fraction"], abs=2e-3)


def test_force_through_pure_whirl_is_continuous_and_exact():
    """Through pure whirl (G -> 0: the journal at (eps c, 0) whirling at the film's mean speed) the
    half-Sommerfeld force is continuous and equals the fine quadrature on both sides (Gumbel's
    condition: homogeneous of degree 1 in G, so not differentiable at G = 0 itself)."""
    g = FilmGeometry(R, 0.005, C)
    m = ShortBearingFilm(g, method="closed", n_theta=32)
    qd = ShortBearingFilm(g, n_theta=4096, n_z=8)
    eps = 0.8
    v_whirl = 0.5 * OMEGA * eps * C          # ydot of a whirl at Omega_m = OMEGA / 2
    for dv in (-1e-3, -1e-6, 0.0, 1e-6, 1e-3):
        kw = dict(x=eps * C, ydot=v_whirl * (1 + dv), xdot=1e-4 * v_whirl, omega_a=OMEGA, mu=MU)
        a, b = m.solve(**kw), qd.solve(**kw)
        assert np.all(np.isfinite(a.force))
        assert np.max(np.abs(a.force - b.force)) < 1e-6 * np.hypot(*b.force) + 1e-12
    # at exactly zero G the force vanishes (no wedge, no squeeze)
    z = m.solve(x=eps * C, ydot=v_whirl, omega_a=OMEGA, mu=MU)
    assert np.hypot(*z.force) < 1e-9 * np.hypot(*m.solve(x=eps * C, omega_a=OMEGA, mu=MU).force)


def test_built_model_branch_equals_general_one():
    """With p_cav the constant 0 (a built model) symbolic_outputs uses the graph built for p_cav = 0
    (roots 0 and 1 - Pe/K: _pos_quadratic_integral_pc0), without the p_cav != 0 branches; it gives
    the same outputs as the general function (the general roots formula) evaluated at p_cav = 0."""
    for feed in (None, Groove(0.0005, 0.5), Groove(0.0005, 0.35)):
        g = FilmGeometry(R, 0.005, C) if feed is None else FilmGeometry(R, 0.005, C, feed)
        m = ShortBearingFilm(g, method="closed", n_theta=32)
        u = ca.SX.sym("u", N_INPUTS)
        uu = ca.vertcat(*[u[i] if i != IDX["p_cav"] else ca.SX(0) for i in range(N_INPUTS)])
        f = ca.Function("f", [u], [m.symbolic_outputs(uu)])
        if feed is not None:   # grooved lands: the specialised graph is the smaller one (~40% fewer operations)
            assert f.n_instructions() < 0.8 * ca.Function("g", [u], [m.f_outputs(uu)]).n_instructions()
        for k in KINEMATICS:
            for pf in (0.0, 2e5, -1e4):
                un = m.inputs(**_kw(k, p_feed=pf))
                a, b = np.asarray(f(un)).ravel(), m.solve(un)._out
                assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.max(np.abs(b)))


@pytest.fixture(scope="module")
def short_land():
    g = FilmGeometry(R, 0.0025, C)
    return ShortBearingFilm(g, method="closed"), FilmModel(g, (96, 25), cavitation="gumbel")


@pytest.mark.parametrize("eps", [0.3, 0.5, 0.7])
@pytest.mark.parametrize("squeeze", [False, True])
def test_closed_form_against_fd_film_on_a_short_land(short_land, eps, squeeze):
    """L/D = 1/8: the FD Gumbel film (96 x 25) carries slightly less than short-bearing theory (the
    circumferential flow it keeps relieves pressure): load within 6% and larger (measured +1.2 /
    +2.2 / +4.4% without squeeze), attitude within 2 degrees, Couette-dominated torque 0.5%."""
    cf, fd = short_land
    kw = dict(x=eps * C * math.cos(0.3), y=eps * C * math.sin(0.3), omega_a=OMEGA, mu=MU)
    if squeeze:   # radial squeeze of the order of the wedge velocity eps c Omega / 2
        kw.update(xdot=0.3 * eps * C * OMEGA * math.cos(0.3), ydot=0.3 * eps * C * OMEGA * math.sin(0.3))
    a, b = cf.solve(**kw), fd.solve(**kw)
    assert a.load_capacity_N == pytest.approx(b.load_capacity_N, rel=0.06)
    assert a.load_capacity_N > b.load_capacity_N
    assert a.attitude_deg == pytest.approx(b.attitude_deg, abs=2.0)
    assert a["torque_a_Nm"] == pytest.approx(b["torque_a_Nm"], rel=5e-3)


def test_jacobian_matches_central_differences():
    """The closed form is C1 (no smoothing): its AD Jacobian equals central differences (step 1e-6
    relative; the second-derivative jumps at the cavitation boundaries make the FD error O(h))."""
    g = FilmGeometry(R, 0.005, C, Groove(0.0005, 0.45))
    m = ShortBearingFilm(g, method="closed", n_theta=32)
    u0 = m.inputs(**_kw(KINEMATICS[1], p_feed=1.5e5))
    J = np.asarray(m.f_value_and_jacobian(u0)[1])
    for j in (IDX["x"], IDX["y"], IDX["xdot"], IDX["ydot"]):
        h = 1e-6 * (C if j < 2 else 0.01)
        up, um = u0.copy(), u0.copy()
        up[j] += h
        um[j] -= h
        d = (np.asarray(m.f_outputs(up)).ravel() - np.asarray(m.f_outputs(um)).ravel()) / (2 * h)
        for o in ("force_x", "force_y", "torque_a", "flow_supply"):
            k = OUT[o]
            assert J[k, j] == pytest.approx(d[k], rel=1e-4, abs=1e-6 * np.max(np.abs(J[k, :4])))


@pytest.mark.parametrize("method", ["quadrature", "closed"])
def test_groove_shear_depth_limits(method):
    """Couette torque over the lands only for a deep groove; a groove of depth -> 0 is film again
    (the full-length Petroff value 2 pi mu R^3 dOmega L / (c sqrt(1 - eps^2))); depth d gives the
    strip w 2 pi / sqrt((1 + d/c)^2 - eps^2) per c (the exact integral of 1 / (h + d))."""
    L, w, eps = 0.005, 0.001, 0.6
    g = FilmGeometry(R, L, C, Groove(w, 0.5))
    kw = dict(x=eps * C, omega_a=OMEGA, mu=MU, p_feed=1e5)
    # Couette part = torque_a minus the pressure part -(x F_y - y F_x)/2
    def couette(s):
        return s["torque_a_Nm"] + 0.5 * (s.u[0] * s["force_y_N"] - s.u[1] * s["force_x_N"])

    k = 2 * math.pi * MU * R**3 * OMEGA / (C * math.sqrt(1 - eps**2))
    deep = ShortBearingFilm(g, method=method, groove_depth="deep").solve(**kw)
    assert couette(deep) == pytest.approx(-k * (L - w), rel=1e-12)
    thin = ShortBearingFilm(g, method=method, groove_depth=0.0).solve(**kw)
    assert couette(thin) == pytest.approx(-k * L, rel=1e-12)
    d = 5e-4
    sd = ShortBearingFilm(g, method=method, groove_depth=d).solve(**kw)
    strip = 2 * math.pi * MU * R**3 * OMEGA / C * w / math.sqrt((1 + d / C) ** 2 - eps**2)
    assert couette(sd) == pytest.approx(-k * (L - w) - strip, rel=1e-12)
    # numerically: the mean of 1 / (h + d) over the circumference
    th = np.linspace(0, 2 * np.pi, 20001)[:-1]
    num = MU * R**3 * OMEGA * w * np.mean(1.0 / (C * (1 - eps * np.cos(th)) + d)) * 2 * np.pi
    assert strip == pytest.approx(num, rel=1e-10)
    with pytest.raises(ValueError, match="groove_depth"):
        ShortBearingFilm(g, groove_depth=-1e-3)


def test_coupled_model_uses_the_closed_form():
    from frbcas.config import load_preset
    from frbcas.system import TurbochargerModel
    m = TurbochargerModel(load_preset("jeffcott"), film="short")
    assert all(f.method == "closed" for f in m.films)
    assert all("closed form" in f.describe() for f in m.films)
