"""Short-bearing (Ocvirk / DuBois, Gumbel) film: closed forms, FD agreement, feeds, symmetry, AD.

Tolerances: the angular rule of ShortBearingFilm is a clustered trapezoidal rule whose only error
at the default n_theta = 72 is the kink of the positive part at the two cavitation boundaries,
O(n_theta^-2) and measured <= 0.06% for Ocvirk's load and attitude at 0.1 <= eps <= 0.95 (any
orientation); the closed-form tests allow 0.5%.  Identities that hold on the discrete rule
(flow balance, moment balance, mirror symmetry, frame-speed invariance) are checked to round-off.
"""

import math

import casadi as ca
import numpy as np
import pytest

from frbcas.film import OUT, OUTPUTS, FilmGeometry, FilmModel
from frbcas.grid import Groove, Holes
from frbcas.reynolds import N_INPUTS
from frbcas.short import ShortBearingFilm

R, C, MU, OMEGA = 0.01, 20e-6, 0.01, 3000.0
L = 0.005  # L/D = 1/4


def ocvirk(eps, length=L):
    """Ocvirk's pi-film forces along (Fr, toward the centre) and across (Ft) the line of centres."""
    s = MU * OMEGA * R * length**3 / C**2
    return s * eps**2 / (1 - eps**2) ** 2, s * math.pi * eps / (4 * (1 - eps**2) ** 1.5)


def squeeze_J(eps):
    """int over cos(theta) > 0 of cos^2 / (1 - eps cos)^3 dtheta (closed form, checked with sympy)."""
    q = math.sqrt(1 - eps**2)
    return (3 * eps * q + (1 + 2 * eps**2) * (math.pi / 2 + math.asin(eps))) / q**5


@pytest.fixture(scope="module")
def plain():
    return ShortBearingFilm(FilmGeometry(R, L, C))


@pytest.fixture(scope="module")
def grooved():
    return ShortBearingFilm(FilmGeometry(R, L, C, Groove(0.001)))


# ------------------------------------------------------------------ closed forms
@pytest.mark.parametrize("eps", [0.1, 0.3, 0.5, 0.7, 0.9, 0.95])
def test_ocvirk_load_and_attitude(plain, eps):
    Fr, Ft = ocvirk(eps)
    W, att = math.hypot(Fr, Ft), math.degrees(math.atan2(Ft, Fr))
    for psi in np.linspace(0.0, 2 * math.pi, 5, endpoint=False) + 0.013:
        s = plain.solve(x=eps * C * math.cos(psi), y=eps * C * math.sin(psi), omega_a=OMEGA, mu=MU)
        er = np.array([math.cos(psi), math.sin(psi)])
        et = np.array([-math.sin(psi), math.cos(psi)])
        # the force on the journal pushes it back toward the centre and forward, in the sense of
        # rotation (the cross-coupling that drives oil whirl)
        assert -s.force @ er == pytest.approx(Fr, rel=5e-3)
        assert s.force @ et == pytest.approx(Ft, rel=5e-3)
        assert s.load_capacity_N == pytest.approx(W, rel=5e-3)
        assert s.attitude_deg == pytest.approx(att, rel=5e-3)
        assert s["eps"] == pytest.approx(eps, rel=1e-12)
        assert s["hmin_m"] == pytest.approx(C * (1 - eps), rel=1e-12)


def test_ocvirk_side_leakage_and_cavitated_half(plain):
    """Classic short-bearing leakage Q = eps c L U (U = Omega R) out of the pressurized half; the
    signed linear solution leaks nothing net and the cavitated half is exactly half the film."""
    eps = 0.6
    s = plain.solve(x=eps * C, omega_a=OMEGA, mu=MU)
    Q = eps * C * L * OMEGA * R
    # 0.5%: the out-flow density has a kink at the cavitation boundaries (theta rule O(n^-2))
    assert s["flow_side0_m3s"] == pytest.approx(Q / 2, rel=5e-3) and s["flow_side1_m3s"] == pytest.approx(Q / 2, rel=5e-3)
    assert s["flow_supply_m3s"] == 0.0
    assert s["flow_cavity_m3s"] == pytest.approx(s["flow_side0_m3s"] + s["flow_side1_m3s"], rel=1e-12)  # the Gumbel in-flow
    signed = ShortBearingFilm(FilmGeometry(R, L, C), side_flow="signed").solve(x=eps * C, omega_a=OMEGA, mu=MU)
    assert abs(signed["flow_side0_m3s"]) < 1e-9 * Q and signed["flow_cavity_m3s"] == 0.0
    assert s["cavitation_fraction"] == pytest.approx(0.5, abs=2 / plain.n_theta)
    # Ocvirk's peak: cos(t) = (1 - sqrt(1 + 24 eps^2)) / (4 eps) from the maximum film (at theta = pi)
    t_peak = math.pi + math.acos((1 - math.sqrt(1 + 24 * eps**2)) / (4 * eps))
    assert s["theta_pmax_rad"] == pytest.approx(t_peak, abs=math.radians(2))
    p_peak = 3 * MU * OMEGA * L**2 / C**2 * eps * math.sin(t_peak - math.pi) / (1 + eps * math.cos(t_peak - math.pi)) ** 3 / 4
    assert s["pmax_Pa"] == pytest.approx(p_peak, rel=5e-3)


@pytest.mark.parametrize("eps", [0.0, 0.3, 0.6, 0.9])
@pytest.mark.parametrize("v", [0.02, -0.02])
def test_pure_squeeze_closed_form(plain, eps, v):
    """x = eps c, xdot = v, no rotation: p = (6 mu v cos / h^3)(L^2/4 - z^2) where positive, so
    Fx = -sign(v) mu R L^3 |v| / c^3 J(sign(v) eps) and Fy = 0."""
    s = plain.solve(x=eps * C, xdot=v, mu=MU)
    sgn = math.copysign(1.0, v)
    Fx = -sgn * MU * R * L**3 * abs(v) / C**3 * squeeze_J(sgn * eps)
    assert s["force_x_N"] == pytest.approx(Fx, rel=5e-3)
    assert abs(s["force_y_N"]) < 1e-10 * abs(Fx)
    assert s["torque_a_Nm"] == pytest.approx(0.0, abs=1e-12 * abs(Fx) * C)


def test_petroff_and_couette_torques():
    m = ShortBearingFilm(FilmGeometry(R, L, C))
    s = m.solve(omega_a=OMEGA, omega_b=0.3 * OMEGA, mu=MU)
    T = 2 * math.pi * MU * R**3 * L * 0.7 * OMEGA / C
    assert s["torque_a_Nm"] == pytest.approx(-T, rel=1e-12) and s["torque_b_Nm"] == pytest.approx(T, rel=1e-12)
    assert s["power_W"] == pytest.approx(T * 0.7 * OMEGA, rel=1e-12)
    assert s["force_x_N"] == 0.0 and s["force_y_N"] == 0.0
    # eccentric: full film 2 pi / sqrt(1 - eps^2); pressurized half exactly half of it (pi film)
    eps = 0.7
    s = m.solve(x=eps * C, omega_a=OMEGA, mu=MU)
    Tc = 2 * math.pi * MU * R**3 * L * OMEGA / (C * math.sqrt(1 - eps**2))
    Tp = -0.5 * (s.u[0] * s["force_y_N"] - s.u[1] * s["force_x_N"])
    assert s["torque_a_Nm"] == pytest.approx(Tp - Tc, rel=1e-12)
    # moment balance of the film about the outer centre
    assert s["torque_a_Nm"] + s["torque_b_Nm"] + (s.u[0] * s["force_y_N"] - s.u[1] * s["force_x_N"]) == pytest.approx(0.0, abs=1e-12 * Tc)
    # pressurized shear: the pi film's Couette torque is exactly half.  The indicator integral is
    # O(1/n_theta) in general; on the line of centres the boundaries fall on nodes counted half.
    mp = ShortBearingFilm(FilmGeometry(R, L, C), shear="pressurized")
    sp = mp.solve(x=eps * C, omega_a=OMEGA, mu=MU)
    assert sp["torque_a_Nm"] - Tp == pytest.approx(-Tc / 2, rel=1e-9)
    assert sp["power_W"] == pytest.approx(-(sp["torque_a_Nm"] * OMEGA), rel=1e-12)
    sp = mp.solve(x=eps * C * math.cos(0.3), y=eps * C * math.sin(0.3), omega_a=OMEGA, mu=MU)
    Tp = -0.5 * (sp.u[0] * sp["force_y_N"] - sp.u[1] * sp["force_x_N"])
    assert sp["torque_a_Nm"] - Tp == pytest.approx(-Tc / 2, rel=1.0 / mp.n_theta)


# ------------------------------------------------------------------ FD agreement
@pytest.fixture(scope="module")
def fd_pair():
    out = {}
    for ld, grid in ((0.125, (144, 25)), (0.5, (96, 25))):
        g = FilmGeometry(R, ld * 2 * R, C)
        out[ld] = ShortBearingFilm(g), FilmModel(g, grid, cavitation="gumbel")
    return out


@pytest.mark.parametrize("eps", [0.3, 0.5])
def test_agrees_with_fd_at_small_l_over_d(fd_pair, eps):
    """L/D = 1/8: short-bearing load within 3% of the converged FD Gumbel film (measured +1.2% at
    eps = 0.3, +2.2% at 0.5; 4.5% at 0.7), attitude within 1 degree, Couette-dominated torque 0.1%."""
    sb, fd = fd_pair[0.125]
    kw = dict(x=eps * C * math.cos(0.3), y=eps * C * math.sin(0.3), omega_a=OMEGA, mu=MU)
    a, b = sb.solve(**kw), fd.solve(**kw)
    assert a.load_capacity_N == pytest.approx(b.load_capacity_N, rel=0.03)
    assert a.attitude_deg == pytest.approx(b.attitude_deg, abs=1.0)
    assert a["torque_a_Nm"] == pytest.approx(b["torque_a_Nm"], rel=1e-3)
    assert a["power_W"] == pytest.approx(b["power_W"], rel=1e-3)
    # short-bearing theory drops the circumferential flow, which relieves pressure: it over-predicts
    assert a.load_capacity_N > b.load_capacity_N


def test_groove_fed_film_agrees_with_fd():
    """L/D = 1/8 with a 0.5 mm groove at 3 bar: load within 3% (measured +0.6%); the supply and side
    flows are exact in both models (linear ramp in z, h^3 a trigonometric polynomial in theta)."""
    g = FilmGeometry(R, 0.0025, C, Groove(0.0005))
    kw = dict(x=0.5 * C, y=0.1 * C, omega_a=OMEGA, mu=MU, p_feed=3e5)
    a, b = ShortBearingFilm(g, side_flow="signed").solve(**kw), FilmModel(g, (72, 21), cavitation="gumbel").solve(**kw)
    assert a.load_capacity_N == pytest.approx(b.load_capacity_N, rel=0.03)
    assert a["flow_supply_m3s"] == pytest.approx(b["flow_supply_m3s"], rel=1e-9)
    assert a["flow_side0_m3s"] == pytest.approx(b["flow_side0_m3s"], rel=1e-9)


def test_short_bearing_limit_at_l_over_d_half(fd_pair):
    """The known limit: at L/D = 1/2, eps = 0.5 short-bearing theory over-predicts the load by
    about 27% (measured against FD 96x25 and 144x49: +26.8 to +27.0%) and the attitude by ~4.6 deg."""
    sb, fd = fd_pair[0.5]
    kw = dict(x=0.5 * C * math.cos(0.3), y=0.5 * C * math.sin(0.3), omega_a=OMEGA, mu=MU)
    a, b = sb.solve(**kw), fd.solve(**kw)
    assert 1.24 < a.load_capacity_N / b.load_capacity_N < 1.31
    assert -6.0 < a.attitude_deg - b.attitude_deg < -3.5


# ------------------------------------------------------------------ feeds
def test_groove_pressure_field_and_reduced_reynolds(grooved):
    """The field is p = 0 at the sides, p_feed on the groove, and satisfies
    d^2p/dz^2 = 12 mu G / h^3 with G = Omega_m dh/dtheta + dh/dt (fixed frame) in the lands."""
    kw = dict(x=0.4 * C, y=-0.2 * C, xdot=0.01, ydot=-0.02, omega_a=OMEGA, omega_b=0.4 * OMEGA, mu=MU,
              p_feed=2e5, phi=0.7, omega_frame=0.4 * OMEGA)
    s = grooved.solve(**kw)
    th = np.linspace(0, 2 * np.pi, 13)
    for z in (0.5 * L, 0.5 * L - 0.0005, 0.5 * L + 0.0005):  # groove edges at L/2 -+ 0.5 mm
        np.testing.assert_allclose(s.pressure_at(th, z, effective=False), 2e5, rtol=1e-12)
    np.testing.assert_allclose(s.pressure_at(th, 0.0, effective=False), 0.0, atol=1e-9)
    np.testing.assert_allclose(s.pressure_at(th, L, effective=False), 0.0, atol=1e-9)
    x, y, xd, yd = kw["x"], kw["y"], kw["xdot"], kw["ydot"]
    om_m = 0.5 * (kw["omega_a"] + kw["omega_b"])
    h = C - x * np.cos(th) - y * np.sin(th)
    G = om_m * (x * np.sin(th) - y * np.cos(th)) - (xd * np.cos(th) + yd * np.sin(th))
    dz = L / 200
    for z in (0.0011, 0.0038):
        p = [s.pressure_at(th, z + k * dz, effective=False) for k in (-1, 0, 1)]
        d2 = (p[0] - 2 * p[1] + p[2]) / dz**2
        np.testing.assert_allclose(d2, 12 * MU * G / h**3, rtol=1e-5, atol=1e-5 * np.max(np.abs(d2)))


def test_groove_force_matches_fine_integration_of_the_field(grooved):
    """Force, pmean and cavitated share from the Gauss/clustered rules agree with a brute-force
    720 x 401 trapezoidal integration of the acting pressure field (p_feed makes the positive part
    depend on z inside the lands): 0.5% on the force, 0.5% on pmean, 0.01 on the cavitated share."""
    kw = dict(x=0.5 * C, y=0.2 * C, omega_a=OMEGA, mu=MU, p_feed=2e5, p_cav=-0.3e5)
    s = grooved.solve(**kw)
    th = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    z = np.linspace(0, L, 401)
    p = s.pressure_at(th[:, None], z[None, :])
    pz = np.trapezoid(p, z, axis=1)
    dth = 2 * np.pi / th.size
    F = -R * dth * np.array([np.sum(pz * np.cos(th)), np.sum(pz * np.sin(th))])
    np.testing.assert_allclose(s.force, F, rtol=0, atol=5e-3 * np.hypot(*F))
    assert s["pmean_Pa"] == pytest.approx(np.sum(pz) * dth / (2 * np.pi * L), rel=5e-3)
    raw = s.pressure_at(th[:, None], z[None, :], effective=False)
    cav = np.trapezoid((raw <= -0.3e5).astype(float), z, axis=1).sum() * dth / (2 * np.pi * L)
    assert s["cavitation_fraction"] == pytest.approx(cav, abs=0.01)
    assert s["pmax_Pa"] == pytest.approx(p.max(), rel=5e-3)


def test_groove_flows_balance_and_closed_form(grooved):
    eps = 0.6
    for kw in (dict(x=eps * C, omega_a=OMEGA, mu=MU, p_feed=1e5),       # cavitating
               dict(x=0.3 * C, ydot=0.01, omega_a=OMEGA, mu=MU, p_feed=3e5, phi=0.3, omega_frame=900.0)):
        s = grooved.solve(**kw)
        assert s["flow_supply_m3s"] == pytest.approx(s["flow_side0_m3s"] + s["flow_side1_m3s"] - s["flow_cavity_m3s"], rel=1e-10)
        assert s["flow_side0_m3s"] == pytest.approx(s["flow_side1_m3s"], rel=1e-12)
        assert s["flow_cavity_m3s"] >= 0.0
    assert grooved.solve(x=eps * C, omega_a=OMEGA, mu=MU, p_feed=1e5)["flow_cavity_m3s"] > 0.01 * s["flow_supply_m3s"]
    # concentric, no motion: Poiseuille from the groove through two lands of 2 mm
    s = grooved.solve(mu=MU, p_feed=2e5)
    ell = 0.002
    q = 2 * 2 * math.pi * R * C**3 * 2e5 / (12 * MU * ell)
    assert s["flow_supply_m3s"] == pytest.approx(q, rel=1e-12) and s["flow_side0_m3s"] == pytest.approx(q / 2, rel=1e-12)
    assert s["flow_cavity_m3s"] == pytest.approx(0.0, abs=1e-12 * q)
    assert s["pmean_Pa"] == pytest.approx(2e5 * (ell + 0.001) / L, rel=1e-12)
    assert s["pmax_Pa"] == pytest.approx(2e5, rel=1e-12)
    assert abs(s["force_x_N"]) < 1e-9 and abs(s["force_y_N"]) < 1e-9
    # an off-centre groove: side flows in the inverse ratio of the land lengths
    g = ShortBearingFilm(FilmGeometry(R, L, C, Groove(0.001, position=0.4))).solve(mu=MU, p_feed=2e5)
    assert g["flow_side0_m3s"] / g["flow_side1_m3s"] == pytest.approx(2.5 / 1.5, rel=1e-12)


def test_hole_feed_approximations():
    holes = Holes.equally_spaced(4, 0.001)
    line = ShortBearingFilm(FilmGeometry(R, L, C, holes), hole_feed="line")
    eq = ShortBearingFilm(FilmGeometry(R, L, C, Groove(4 * 0.001**2 / (8 * R))))
    ign = ShortBearingFilm(FilmGeometry(R, L, C, holes))  # default: ignore
    kw = dict(x=0.5 * C, y=0.1 * C, omega_a=OMEGA, mu=MU, p_feed=2e5)
    np.testing.assert_allclose(line.solve(**kw)._out, eq.solve(**kw)._out, rtol=1e-12, atol=1e-30)
    np.testing.assert_allclose(ign.solve(**kw).force, ShortBearingFilm(FilmGeometry(R, L, C)).solve(**kw).force,
                               rtol=1e-12)
    assert ign.solve(**kw)["flow_supply_m3s"] == 0.0
    assert "line source" in line.describe() and "ignored" in ign.describe()


# ------------------------------------------------------------------ symmetry and frames
def test_mirror_symmetry(grooved):
    """Reflection y -> -y (with ydot, and the speeds reversed) mirrors the film exactly."""
    kw = dict(x=0.4 * C, y=0.3 * C, xdot=0.01, ydot=0.02, omega_a=OMEGA, omega_b=0.2 * OMEGA, mu=MU, p_feed=1e5)
    a = grooved.solve(**kw)
    b = grooved.solve(**{**kw, "y": -kw["y"], "ydot": -kw["ydot"], "omega_a": -OMEGA, "omega_b": -0.2 * OMEGA})
    tol = 1e-10 * a.load_capacity_N
    assert b["force_x_N"] == pytest.approx(a["force_x_N"], abs=tol) and b["force_y_N"] == pytest.approx(-a["force_y_N"], abs=tol)
    for n in ("torque_a_Nm", "torque_b_Nm"):
        assert b[n] == pytest.approx(-a[n], rel=1e-10)
    for n in ("power_W", "flow_supply_m3s", "flow_side0_m3s", "flow_cavity_m3s", "pmax_Pa", "pmean_Pa", "cavitation_fraction"):
        assert b[n] == pytest.approx(a[n], rel=1e-10)
    # pure squeeze mirror: (y, ydot) -> -(y, ydot), no rotation
    sq = dict(x=0.2 * C, y=0.5 * C, xdot=-0.01, ydot=0.03, mu=MU)
    a = grooved.solve(**sq)
    b = grooved.solve(**{**sq, "y": -sq["y"], "ydot": -sq["ydot"]})
    np.testing.assert_allclose(b.force, a.force * [1, -1], rtol=1e-10)
    assert b["theta_pmax_rad"] == pytest.approx((2 * math.pi - a["theta_pmax_rad"]) % (2 * math.pi), abs=1e-9)


def test_frame_invariance(grooved):
    """G is frame invariant: the grid-frame speed changes nothing; a rotated grid changes only
    the placement of the quadrature nodes; rotating everything rotates the force exactly."""
    kw = dict(x=0.5 * C, y=0.2 * C, xdot=0.01, ydot=-0.01, omega_a=OMEGA, omega_b=0.4 * OMEGA, mu=MU,
              p_feed=1e5, p_cav=-2e4)
    a = grooved.solve(**kw)
    b = grooved.solve(**kw, omega_frame=0.4 * OMEGA)
    np.testing.assert_allclose(b._out, a._out, rtol=1e-9, atol=1e-20)
    c = grooved.solve(**kw, phi=0.123)
    np.testing.assert_allclose(c.force, a.force, rtol=0, atol=2e-3 * a.load_capacity_N)
    alpha = 0.9
    Rm = np.array([[math.cos(alpha), -math.sin(alpha)], [math.sin(alpha), math.cos(alpha)]])
    xy, v = Rm @ [kw["x"], kw["y"]], Rm @ [kw["xdot"], kw["ydot"]]
    d = grooved.solve(**{**kw, "x": xy[0], "y": xy[1], "xdot": v[0], "ydot": v[1]}, phi=alpha)
    np.testing.assert_allclose(d.force, Rm @ a.force, rtol=0, atol=1e-10 * a.load_capacity_N)
    assert d["torque_a_Nm"] == pytest.approx(a["torque_a_Nm"], rel=1e-10)
    assert d["theta_pmax_rad"] == pytest.approx((a["theta_pmax_rad"] + alpha) % (2 * math.pi), abs=1e-9)


# ------------------------------------------------------------------ DAE interface
def test_symbolic_outputs_smooth_and_ad_jacobian(grooved):
    u = ca.SX.sym("u", N_INPUTS)
    out = grooved.symbolic_outputs(u)
    assert out.shape == (len(OUTPUTS), 1)
    f = ca.Function("f", [u], [out, ca.jacobian(out, u)])
    u0 = grooved.inputs(x=0.45 * C, y=-0.25 * C, xdot=0.012, ydot=0.007, omega_a=OMEGA, omega_b=0.35 * OMEGA,
                        phi=0.4, omega_frame=0.3 * OMEGA, mu=MU, p_feed=1.5e5, p_cav=-2e4)
    y0, J = (np.asarray(v) for v in f(u0))
    # smoothed outputs within 0.2% of the exact positive part (smoothing 1e-3 of the pressure level)
    ex = grooved.solve(u0)
    np.testing.assert_allclose(y0.ravel()[:2], ex.force, rtol=0, atol=2e-3 * ex.load_capacity_N)
    scales = np.array([C, C, C * OMEGA, C * OMEGA, OMEGA, OMEGA, 1.0, OMEGA, MU, 1e5, 1e5, R, L, C])
    rows = [OUT[n] for n in OUTPUTS if n not in ("theta_pmax", "pmax")]  # piecewise (max over nodes)
    for k in range(N_INPUTS):
        h = 1e-5 * scales[k]
        up, um = u0.copy(), u0.copy()
        up[k] += h
        um[k] -= h
        fd = (np.asarray(f(up)[0]).ravel() - np.asarray(f(um)[0]).ravel()) / (2 * h)
        for r in rows:
            ref = max(abs(y0[r, 0]) / scales[k], 1e-30)
            # the cavitated share is a sum of steep smooth steps: central differences are less accurate
            rel = 1e-3 if OUTPUTS[r] == "cavitation_fraction" else 1e-6
            assert abs(J[r, k] - fd[r]) <= 1e-5 * ref + rel * abs(fd[r]), (OUTPUTS[r], k, J[r, k], fd[r])
    assert np.all(np.isfinite(np.asarray(f(grooved.inputs(mu=MU))[1])))  # concentric, at rest


def test_solve_load_inverts_ocvirk(plain):
    eps = 0.55
    Fr, Ft = ocvirk(eps)
    W = math.hypot(Fr, Ft)
    s = plain.solve_load(0.0, -W, omega_a=OMEGA, mu=MU)
    assert np.linalg.norm(s.force + [0.0, -W]) <= 1e-9 * W
    assert s["eps"] == pytest.approx(eps, rel=2e-3)
    assert s.attitude_deg == pytest.approx(math.degrees(math.atan2(Ft, Fr)), rel=5e-3)


def test_bad_inputs():
    g = FilmGeometry(R, L, C)
    for kw, word in ((dict(n_theta=8), "n_theta"), (dict(n_theta=40.5), "n_theta"), (dict(n_z=0), "n_z"),
                     (dict(n_z=100), "n_z"), (dict(cavitation="reynolds"), "cavitation"),
                     (dict(cavitation="nope"), "cavitation"), (dict(shear="half"), "shear"),
                     (dict(side_flow="net"), "side_flow"), (dict(hole_feed="x"), "hole_feed"),
                     (dict(omega_ref=0.0), "omega_ref")):
        with pytest.raises(ValueError, match=word):
            ShortBearingFilm(g, **kw)
    with pytest.raises(TypeError, match="geometry"):
        ShortBearingFilm((R, L, C))
    m = ShortBearingFilm(g)
    with pytest.raises(ValueError, match="unknown film input 'speed'"):
        m.inputs(speed=1.0)
    with pytest.raises(ValueError, match="mu"):
        m.solve(omega_a=OMEGA)
    with pytest.raises(ValueError, match=r"eccentricity ratio must be in \[0, 1\)"):
        m.solve(x=C, mu=MU)
    with pytest.raises(ValueError, match="clearance must be > 0"):
        m.solve(mu=MU, clearance=-1.0)
    with pytest.raises(ValueError, match="u must have 14 entries"):
        m.solve(np.zeros(3))
    with pytest.raises(ValueError, match="load must be a finite, non-zero"):
        m.solve_load(0.0, 0.0, omega_a=OMEGA, mu=MU)
