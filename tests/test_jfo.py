"""Mass-conserving (JFO) cavitation, frbcas.jfo: validation against closed forms, a second method
and conservation.

Sources of the reference solutions (each derived in the test, not copied from the code):

* Long (1-D) journal bearing with the Reynolds (Swift-Stieber) rupture condition p = dp/dtheta = 0:
  h^3 p' / (12 mu) = U (h - h_c) / 2 (flow continuity), e.g. Hamrock, Schmid & Jacobson,
  *Fundamentals of Fluid Film Lubrication* (2004), ch. 10.  The JFO rupture condition reduces to it
  (Jakobsson & Floberg 1957; Olsson 1965), so a flooded JFO film must reproduce it.
* Starved long journal bearing: the film is supplied with film fraction theta_s at theta = 0 (h_max);
  the content theta h is carried unchanged by the Couette flow up to the reformation front theta_r,
  where the full film starts with p = 0; with q = U theta_s h(0) / 2 = U h_c / 2 the rupture angle
  is closed-form, h(theta_c) = theta_s h(0), and theta_r is the root of
  int_{theta_r}^{theta_c} (h - h_c) / h^3 dtheta = 0 (p back to 0 at rupture).  This is the JFO
  reformation problem of Jakobsson & Floberg (1957) and Olsson (1965) in the 1-D form used to
  verify mass-conserving algorithms by Ausas, Ragot, Leiva, Jai, Bayada & Buscaglia (2007),
  J. Tribol. 129:868 (their starved and textured 1-D cases); the numbers here are from the formulas
  above, not from that paper.
* A journal whirling on a circular orbit (eccentricity e, whirl speed w, journal speed W, bearing
  at rest) is steady in the frame turning with the whirl: there the journal surface moves at
  R (W - w), the bearing surface at -R w, so the film is the steady film of a journal at rest with
  the mean surface speed R (W - 2 w) / 2 (only W - 2 w builds pressure: the reduction of rotation
  with squeeze in J. F. Booker, "Squeeze films and bearing dynamics", CRC Handbook of
  Lubrication vol. II, 1983, and the origin of half-frequency whirl).  The fixed-frame JFO
  transient (prescribed motion, content as the IDAS state, cavity and fronts turning with the
  whirl) must settle on that steady film: for the long bearing the closed form above with
  U_m = R (W - 2 w) / 2; for a finite grooved film the steady JFO solve of the whirl-frame bearing
  (a second method: no squeeze term, another upwind speed).  The flow through a cross-section
  fixed in the bearing is then Q_w + w c(theta, t), c the content per radian and Q_w the constant
  flow through a section turning with the whirl.
* Oscillatory squeeze film between parallel surfaces (no sliding), the ambient above the
  cavitation pressure: the pure-squeeze case of Optasanu & Bonneau (2000), J. Tribol. 122:162, and
  Ausas, Jai & Buscaglia (2009), J. Tribol. 131:031702.  Its semi-analytic JFO solution (the full
  film's pressure in closed form, the cavity's content frozen, the reformation front by the JFO
  jump condition as an ODE) is derived in :func:`_oscillatory_squeeze_reference`.
"""

import functools

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from frbcas.solvers import IDASSolver
from frbcas.cavitation import JFO
from frbcas.film import OUT, FilmGeometry, FilmModel
from frbcas.grid import FilmGrid, Groove, Holes, NoFeed
from frbcas.jfo import FilmTransient

# a long bearing: L/R = 1000, side leakage (R/L)^2 ~ 1e-6 of the circumferential flow
R, C, MU, L_LONG = 0.02, 20e-6, 0.01, 20.0
EPS, OMEGA_M = 0.6, 1000.0


def _H(t):
    return 1.0 + EPS * np.cos(t)


def _long_bearing_reference(theta_s):
    """(theta_r, theta_c, H_c) of the long bearing with supply fraction theta_s at theta = 0."""
    def flooded(thc):
        return quad(lambda t: (_H(t) - _H(thc)) / _H(t) ** 3, 0.0, thc)[0]
    thc = brentq(flooded, np.pi + 1e-6, 2 * np.pi - 1e-6)
    if theta_s * (1 + EPS) >= _H(thc):
        return 0.0, thc, _H(thc)
    Hc = theta_s * (1 + EPS)
    thc = 2 * np.pi - np.arccos((Hc - 1) / EPS)
    thr = brentq(lambda a: quad(lambda t: (_H(t) - Hc) / _H(t) ** 3, a, thc)[0], 1e-9, np.pi)
    return thr, thc, Hc


def _long_bearing(n_theta, theta_s, bulk=None, smoothing=0.0):
    grid = FilmGrid(n_theta, 3, NoFeed(), R, L_LONG, ambient_columns=(0,))
    fm = FilmModel(FilmGeometry(R, L_LONG, C), grid, cavitation=JFO(bulk_modulus=bulk, supply_fraction=theta_s,
                                                                    smoothing=smoothing))
    # h = c (1 + eps cos theta): the journal displaced by -eps c along x; wedge speed OMEGA_M
    s = fm.solve(x=-EPS * C, y=0.0, omega_a=2 * OMEGA_M, omega_b=0.0, mu=MU)
    mid = grid.full_zeta().size // 2
    return grid, s, s.pressure[:, mid], s.film_fraction[:, mid]


def _reference_fields(theta, theta_s, omega_m=OMEGA_M):
    thr, thc, Hc = _long_bearing_reference(theta_s)
    K = 12 * MU * omega_m * R**2 / C**2                  # dp/dtheta = K (H - H_c) / H^3
    p = np.array([K * quad(lambda t: (_H(t) - Hc) / _H(t) ** 3, thr, t)[0] if thr < t < thc else 0.0
                  for t in theta])
    th = np.where(theta < thr, theta_s * (1 + EPS) / _H(theta), np.where(theta > thc, Hc / _H(theta), 1.0))
    return p, th, thr, thc


@pytest.mark.parametrize("n_theta", [180, 360])
def test_flooded_long_bearing_reynolds_condition(n_theta):
    """3a (1-D): a flooded JFO film is the Reynolds-condition solution: peak pressure within 0.1 %
    (measured 8e-5 at 180 angles), rupture within 2 grid angles, film fraction H_c/H in the cavity."""
    grid, s, p, th = _long_bearing(n_theta, 1.0)
    p_ref, th_ref, _, thc = _reference_fields(grid.theta, 1.0)
    assert p.max() == pytest.approx(p_ref.max(), rel=1e-3)
    assert np.sqrt(np.mean((p - p_ref) ** 2)) < 1e-3 * p_ref.max()
    first_cav = grid.theta[np.argmax(th < 1 - 1e-9)]
    assert abs(first_cav - thc) < 2 * 2 * np.pi / n_theta
    far = grid.theta > thc + 0.2                         # the cavity away from the front
    # content theta h carried from the rupture front; the discrete front sits within a cell, so
    # the content is first-order in dtheta (measured 1.1 % at 180 angles, 0.6 % at 360)
    assert np.max(np.abs(th[far] - th_ref[far])) < 2.5 * (2 * np.pi / n_theta)


def test_starved_long_bearing_reformation():
    """3b: starved supply (theta_s = 0.28): peak pressure within 2 % (measured 3e-5 at 360 angles),
    reformation and rupture fronts within 3 grid angles of the closed form / root above, and the
    fronts converge with the grid."""
    errs = []
    for n in (180, 360):
        grid, s, p, th = _long_bearing(n, 0.28)
        p_ref, th_ref, thr, thc = _reference_fields(grid.theta, 0.28)
        assert p.max() == pytest.approx(p_ref.max(), rel=0.02)
        full = grid.theta[th > 1 - 1e-9]
        dth = 2 * np.pi / n
        assert abs(full.min() - thr) < 3 * dth
        assert abs(full.max() - thc) < 3 * dth
        errs.append(abs(p.max() / p_ref.max() - 1))
        # the side flow of the long film is ~ (R/L)^2 of the Couette supply: mass goes round
        assert s["flow_supply_m3s"] == pytest.approx(s["flow_side0_m3s"] + s["flow_side1_m3s"], rel=1e-9)
    assert errs[1] < errs[0]


def test_steady_jfo_independent_of_bulk_modulus():
    """The steady JFO equations do not contain beta (it only scales the universal variable):
    two moduli a factor 100 apart give the same film to solver tolerance."""
    _, a, pa, tha = _long_bearing(180, 0.28, bulk=1e8)
    _, b, pb, thb = _long_bearing(180, 0.28, bulk=1e10)
    assert np.max(np.abs(pa - pb)) < 1e-7 * pa.max()
    assert np.max(np.abs(tha - thb)) < 1e-7


def test_smoothed_split_converges_to_the_exact_complementarity():
    """The smoothed split of s into pressure and film fraction (``JFO(smoothing=w)``: the kink of
    max(s - 1, 0) rounded by a parabola over a band of pressure width w p_ref, exact outside it) on
    the long bearing, flooded and starved: as w shrinks the load (integral of p) and the supply
    flow tend to those of the exact piecewise-linear split, and through it to the closed-form
    solutions (an independent reference).  Measured at 180 angles: load differences 4.1e-4 /
    1.9e-5 / 6.7e-7 (flooded) and 6.3e-3 / 2.5e-4 / 1.0e-5 (starved, theta_s = 0.28) at w = 1e-2 /
    1e-3 / 1e-4, about w^1.4; the bounds below allow 2-3x that.  (A split smooth everywhere left a
    pressure w^2 / (4 beta_hat (1 - theta)) in the cavity and was 32 % low on the starved film at
    w = 1e-2.)"""
    load = lambda p, th: np.trapezoid(p, th)          # noqa: E731  (uniform periodic grid)
    for theta_s, bound in ((1.0, (1e-3, 5e-5, 2e-6)), (0.28, (1.5e-2, 6e-4, 3e-5))):
        grid, s0, p0, _ = _long_bearing(180, theta_s)
        p_ref = _reference_fields(grid.theta, theta_s)[0]
        err_exact = abs(load(p0, grid.theta) / load(p_ref, grid.theta) - 1)
        assert err_exact < 3e-3                        # the exact split: the closed form to O(dtheta)
        diffs = []
        for w, b in zip((1e-2, 1e-3, 1e-4), bound):
            _, s, p, th = _long_bearing(180, theta_s, smoothing=w)
            diffs.append(abs(load(p, grid.theta) / load(p0, grid.theta) - 1))
            assert diffs[-1] < b
            assert th.max() <= 1.0 and p.min() >= 0.0
            assert s["flow_supply_m3s"] == pytest.approx(s["flow_side0_m3s"] + s["flow_side1_m3s"], rel=1e-9)   # still conservative
            assert abs(s["flow_supply_m3s"] / s0["flow_supply_m3s"] - 1) < 2 * b
        # a decade of w at least a decade in the load difference
        assert diffs[1] < 0.1 * diffs[0] and diffs[2] < 0.1 * diffs[1]
        # the smallest width: the closed form as closely as the exact split
        assert abs(load(p, grid.theta) / load(p_ref, grid.theta) - 1) < err_exact + 3e-5


@pytest.mark.parametrize("grids", [((48, 13), (96, 25))])
def test_flooded_finite_bearing_equals_swift_stieber(grids):
    """3a (2-D): a plain finite bearing (L/D = 0.5, eps 0.6) fed by a flooded axial inlet line at
    the maximum film thickness: the JFO load equals the Swift-Stieber (active-set) load within
    0.5 % on each grid (both rupture by the Reynolds condition, and the cavity ends at the inlet),
    and both converge with the grid to the same value."""
    loads = []
    for n_theta, n_z in grids:
        geo = FilmGeometry(R, R, C)
        grid = FilmGrid(n_theta, n_z, NoFeed(), R, R, ambient_columns=(0,))
        kw = dict(x=-EPS * C, y=0.0, omega_a=2 * OMEGA_M, omega_b=0.0, mu=MU)
        ss = FilmModel(geo, grid, cavitation="reynolds").solve(**kw)
        jf = FilmModel(geo, grid, cavitation="jfo").solve(**kw)
        assert jf.load_capacity_N == pytest.approx(ss.load_capacity_N, rel=5e-3)
        assert jf["flow_supply_m3s"] == pytest.approx(jf["flow_side0_m3s"] + jf["flow_side1_m3s"], rel=1e-8)
        loads.append((ss.load_capacity_N, jf.load_capacity_N))
    (s1, j1), (s2, j2) = loads
    assert abs(j2 - s2) < abs(j1 - s1) + 1e-3 * s2     # the difference does not grow with refinement
    assert j2 == pytest.approx(j1, rel=0.03)           # grid convergence


def test_groove_film_mass_balance_and_lower_load_than_swift_stieber():
    """On a grooved film (the outer FRB film) the JFO film conserves mass (supply = side leakage to
    1e-8) while Swift-Stieber takes oil in at cavitated nodes (flow_cavity != 0); the starved lands
    give JFO less load than Swift-Stieber (measured -6 %, a physical difference)."""
    geo = FilmGeometry(0.005, 0.0085, 18.5e-6, Groove(0.002))
    kw = dict(x=8e-6, y=-9e-6, omega_a=11000.0, omega_b=3000.0, mu=0.005, p_feed=2e5)
    ss = FilmModel(geo, (40, 11), cavitation="reynolds").solve(**kw)
    jf = FilmModel(geo, (40, 11), cavitation="jfo").solve(**kw)
    assert jf["flow_supply_m3s"] == pytest.approx(jf["flow_side0_m3s"] + jf["flow_side1_m3s"], rel=1e-8)
    assert jf["flow_cavity_m3s"] == 0.0
    assert abs(ss["flow_cavity_m3s"]) > 0.1 * ss["flow_supply_m3s"]
    assert 0.8 * ss.load_capacity_N < jf.load_capacity_N < ss.load_capacity_N
    assert np.all(jf.film_fraction >= 0) and np.all(jf.film_fraction <= 1)
    p, th = jf.pressure, jf.film_fraction
    assert np.max(np.abs((p - 0.0) * (1 - th))) == 0.0          # (p - p_cav)(1 - theta) = 0 exactly


def test_hole_feed_flow_and_pressure():
    """Ring-hole plenum: the flow the holes deliver equals the film's supply and side leakage at
    steady state; with a finite hole conductance G the pressure lost in the hole is Q/G (checked
    against the acting pressure on the patch); with the feed pressure below p_cav the holes
    deliver nothing and the film keeps only Couette-carried content."""
    geo = FilmGeometry(0.005, 0.0085, 18.5e-6, Holes.equally_spaced(4, 0.0015))
    kw = dict(x=6e-6, y=-8e-6, omega_a=11000.0, omega_b=3000.0, phi=0.2, mu=0.005)
    G = 2e-11
    fm = FilmModel(geo, (40, 11), cavitation=JFO(hole_conductance=G))
    s = fm.solve(p_feed=1e5, **kw)
    q = s.hole_flow
    assert q.shape == (4,)
    assert np.sum(q) == pytest.approx(s["flow_supply_m3s"], rel=1e-12)
    assert s["flow_supply_m3s"] == pytest.approx(s["flow_side0_m3s"] + s["flow_side1_m3s"], rel=1e-8)
    # pressure at each hole patch = p_feed - Q_h / G (the plenum's acting pressure)
    J = fm.jfo["pieces"]
    p_nodes = np.asarray(fm.jfo["f_field"](s.P, s.u, fm.jfo_params)[0]).ravel()
    from frbcas.jfo import hole_groups
    for k, g in enumerate(hole_groups(fm.grid)):
        assert np.allclose(p_nodes[g], 1e5 - q[k] / G, rtol=1e-9, atol=1e-6 * 1e5)
    # starved: drive below p_cav -> no inflow, no pressure
    st = fm.solve(p_feed=-0.5e5, **kw)
    assert np.max(np.abs(st.hole_flow)) < 1e-6 * abs(s["flow_supply_m3s"])
    assert st.load_capacity_N < 1e-6 * s.load_capacity_N + 1e-9
    assert J.n_holes == 4


def test_film_without_supply_carries_no_load():
    """A plain film with its sides at p_cav and no feed loses oil at the sides and gets none: its
    steady state is a ruptured film with no pressure (the Gumbel film carries full load)."""
    geo = FilmGeometry(R, R, C)
    kw = dict(x=0.5 * C, y=0.0, omega_a=2 * OMEGA_M, mu=MU)
    jf = FilmModel(geo, (32, 9), cavitation="jfo").solve(**kw)
    gu = FilmModel(geo, (32, 9), cavitation="gumbel").solve(**kw)
    assert jf.load_capacity_N < 1e-6 * gu.load_capacity_N
    assert abs(jf["flow_side0_m3s"]) < 1e-9 * C * OMEGA_M * R**2
    assert gu.load_capacity_N > 0


def _whirling_inner_film(bulk=None, grid=(32, 9)):
    c = 18.5e-6
    geo = FilmGeometry(0.005, 0.0085, c, Holes.equally_spaced(4, 0.0015))
    fm = FilmModel(geo, grid, cavitation=JFO(bulk_modulus=bulk, hole_conductance=2e-9))
    wj, wr = 11519.0, 3500.0
    nu = 0.45 * wj

    def u_of_t(t):
        e = c * (0.5 + 0.3 * ca.sin(2 * nu * t))
        ed = c * 0.6 * nu * ca.cos(2 * nu * t)
        x, y = e * ca.cos(nu * t), e * ca.sin(nu * t)
        xd = ed * ca.cos(nu * t) - e * nu * ca.sin(nu * t)
        yd = ed * ca.sin(nu * t) + e * nu * ca.cos(nu * t)
        return ca.vertcat(x, y, xd, yd, wj, wr, wr * t, wr, 0.005, 0.5e5, 0.0, 0.005, 0.0085, c)
    return fm, u_of_t, 2 * np.pi / nu


def test_transient_mass_balance_and_fraction_bounds():
    """3c/3d: an inner FRB film (4 ring holes, the ring turning) under a prescribed whirl whose
    eccentricity swings 0.2-0.8 (squeeze and stretch): over two whirl periods the content change
    equals the integrated hole inflow minus side leakage (IDAS quadratures) to the solver tolerance
    -- the error falls with the tolerance -- and 0 <= theta <= 1 at every output."""
    fm, u_of_t, T = _whirling_inner_film()
    errs = []
    for rtol in (1e-5, 1e-8):
        tr = FilmTransient(fm, u_of_t, rtol=rtol, atol=rtol * 1e-1)
        tr.opts["quad_err_con"] = True
        times = np.linspace(0.0, 2 * T, 41)
        Y, Q = tr.run(times)
        m = np.array([tr.content_m3(Y[k], times[k]) for k in range(times.size)])
        through = Q[-1, 0] + Q[-1, 1]                    # oil that passed through the film
        errs.append(np.max(np.abs((m - m[0]) - (Q[:, 0] - Q[:, 1]))) / through)
        content_over_through = np.max(m) / through
        for k in range(times.size):
            s = np.asarray(tr.f_s(Y[k], times[k])).ravel()
            th = np.asarray(fm.f_fraction(s, np.asarray(tr.f_u(times[k])).ravel())).ravel()
            assert th.min() >= -1e-9 and th.max() <= 1.0
            assert s.min() >= -1e-6                      # content never negative
        assert Q[-1, 1] > 0 and Q[-1, 0] > 0
    # the balance is limited by IDAS's global error: local errors of rtol x the content accumulate
    # over the run's steps (measured 2.9e3 to 9.2e3 x rtol x the largest content at rtol 1e-5 to 1e-8,
    # the same on two CPUs); the bound allows 3e4 x rtol x content, relative to the oil through
    # the film, and the error must fall with the tolerance
    assert errs[1] < 0.05 * errs[0]
    assert errs[1] < 3e4 * 1e-8 * content_over_through


def test_full_film_transient_matches_reynolds_squeeze():
    """Time-dependent content equation against the linear Reynolds equation with its squeeze term
    (the Gumbel film's pressure solve, a second method): a flooded film (feed at 40 bar, no
    cavitation) under the prescribed whirl gives the same force after one whirl period within the
    compressibility error of the bulk modulus (beta = 1e11 Pa: 0.3 %)."""
    fm, u_of_t, T = _whirling_inner_film(bulk=1e11, grid=(24, 7))
    u40 = lambda t: ca.vertcat(u_of_t(t)[:9], 40e5, u_of_t(t)[10:])          # noqa: E731
    tr = FilmTransient(fm, u40, rtol=1e-8, atol=1e-10)
    times = np.linspace(0.0, T, 11)
    Y, _ = tr.run(times)
    geo = fm.geometry
    gum = FilmModel(geo, (24, 7), cavitation="gumbel")
    for k in (5, 10):
        u = np.asarray(tr.f_u(times[k])).ravel()
        s = np.asarray(tr.f_s(Y[k], times[k])).ravel()
        th = np.asarray(fm.f_fraction(s, u)).ravel()
        assert th.min() == 1.0                           # full film everywhere
        F_jfo = np.asarray(tr.f_out(Y[k], times[k])).ravel()[[OUT["force_x"], OUT["force_y"]]]
        g = gum.solve(u)
        assert np.min(g.pressure_raw) >= 0.0             # no cavitation in the linear solution
        assert np.linalg.norm(F_jfo - g.force) < 3e-3 * np.linalg.norm(g.force)


W_JOURNAL, W_WHIRL = 2000.0, 400.0   # rad/s: whirl-frame mean speed (W - 2 w) / 2 = 600 rad/s


def _whirl(e, w, W, *, p_feed=0.0, R_=R, L_=L_LONG, c=C, mu=MU):
    """Film inputs of a journal on a circular whirl orbit of radius e at speed w (journal speed W,
    bearing at rest): centre at e (cos wt, sin wt)."""
    def u_of_t(t):
        a = w * t
        return ca.vertcat(e * ca.cos(a), e * ca.sin(a), -e * w * ca.sin(a), e * w * ca.cos(a), W, 0.0, 0.0, 0.0,
                          mu, p_feed, 0.0, R_, L_, c)
    return u_of_t


def test_whirling_long_bearing_settles_on_the_closed_form_of_the_whirl_frame():
    """Dynamically loaded long bearing (L/R = 1000, no supply: its oil stays in the film): the
    journal whirls at w = 400 rad/s on an orbit of eccentricity 0.6 while turning at W = 2000
    rad/s.  Started from the film at rest (uniform film fraction, content M), the fixed-frame JFO
    transient (IDAS, 3 whirl periods) settles on a periodic state that, in the frame turning with
    the whirl, is the closed-form starved long bearing (module docstring) with the mean speed
    (W - 2 w) / 2 and the cavity content H_c that holds the same oil M.  Checked: the state is
    periodic; peak pressure and the two load components within 2 % (discretisation: first-order
    fronts, measured -0.40 % / -0.53 % / -0.82 % at 180 angles, about half that at 360);
    reformation and rupture within 3 grid angles (measured 1.2 and 2.0); the flow through a
    section turning with the whirl is the constant U_m h_c within 1 % (measured 1.6e-3) at every
    section away from the fronts, while the flow through a fixed section is not constant; the
    oil is kept to the side leakage.  The liquid's bulk modulus is 1e11 Pa: the closed form is
    incompressible, and at the oil's 1.5 GPa the full film stores 3.6 % more oil under 55 MPa,
    which the conserved content feels (the peak falls by 3 %)."""
    theta_s = 0.3
    thr, thc, Hc = _long_bearing_reference(theta_s)
    M = quad(_H, thr, thc)[0] + Hc * (2 * np.pi - thc + thr)     # oil per unit length / (R c)
    grid = FilmGrid(180, 3, NoFeed(), R, L_LONG)
    fm = FilmModel(FilmGeometry(R, L_LONG, C), grid, cavitation=JFO(bulk_modulus=1e11))
    e, w, W = EPS * C, W_WHIRL, W_JOURNAL
    # rtol 1e-8: the period-to-period change after 2 periods is then 1.2e-5 (the settling); at
    # 1e-7 it is 2e-4 to 1.2e-3 depending on the state order IDAS integrates in (its own error)
    tr = FilmTransient(fm, _whirl(e, w, W), rtol=1e-8, atol=1e-10)
    _, V_rel = fm.jfo["f_volume"](np.asarray(tr.f_u(0.0)).ravel())
    y0 = M / (2 * np.pi) * np.asarray(V_rel).ravel()            # film fraction M / 2 pi everywhere
    T = 2 * np.pi / w
    times = np.linspace(0.0, 3 * T, 13)
    Y, _ = tr.run(times, y0=y0)
    forces = [np.asarray(tr.f_out(Y[k], times[k])).ravel()[[OUT["force_x"], OUT["force_y"]]] for k in (8, 12)]
    assert np.linalg.norm(forces[1] - forces[0]) < 1e-3 * np.linalg.norm(forces[1])      # periodic
    V0 = fm.jfo["V0"]
    assert np.dot(V0, Y[-1]) == pytest.approx(np.dot(V0, Y[0]), rel=1e-4)                # oil kept
    # the state at t = 3 T: the journal centre at angle 0, h = c H(psi), psi = theta - pi
    u = np.asarray(tr.f_u(times[-1])).ravel()
    s = np.asarray(tr.f_s(Y[-1], times[-1])).ravel()
    p_all, th_all, h = (np.asarray(v).ravel() for v in fm.jfo["f_field"](s, u, fm.jfo_params))
    nt, mid = grid.n_theta, grid.mid_row
    p, th = p_all.reshape(-1, nt)[mid], th_all.reshape(-1, nt)[mid]
    psi = np.mod(grid.theta - np.pi, 2 * np.pi)
    om = 0.5 * (W - 2 * w)
    p_ref, _, _, _ = _reference_fields(psi, theta_s, omega_m=om)
    assert p.max() == pytest.approx(p_ref.max(), rel=0.02)
    assert np.sqrt(np.mean((p - p_ref) ** 2)) < 0.02 * p_ref.max()
    full = psi[th > 1 - 1e-9]
    dth = 2 * np.pi / nt
    assert abs(full.min() - thr) < 3 * dth and abs(full.max() - thc) < 3 * dth
    # load per unit length of the mid-plane pressure (the 3-row film's axial rule weights the mid
    # row for a parabolic profile, the long film's is flat) against the closed form; at this
    # instant x is along the line of centres and y across it
    F = -R * np.array([np.sum(p * np.cos(grid.theta)), np.sum(p * np.sin(grid.theta))]) * dth
    K = 12 * MU * om * R**2 / C**2

    def p_cf(t):
        return K * quad(lambda a: (_H(a) - Hc) / _H(a) ** 3, thr, t)[0]
    F_ref = R * np.array([quad(lambda t: p_cf(t) * np.cos(t), thr, thc, limit=200)[0],
                          quad(lambda t: p_cf(t) * np.sin(t), thr, thc, limit=200)[0]])
    assert F == pytest.approx(F_ref, rel=0.02)
    # flow through sections, per unit width of the mid row: fixed section q = q_w + w c, c the
    # content per radian (theta h R, interpolated to the face), q_w the whirl-frame flow U_m h_c
    width = grid.sym_factor * grid.dz_cv[mid] * L_LONG
    q = np.asarray(fm.jfo["f_theta_flux"](s, u, fm.jfo_params)).ravel().reshape(nt, -1)[:, mid] / width
    c_node = th * h * R
    q_w = q - w * 0.5 * (c_node + np.roll(c_node, -1))
    psi_f = np.mod(grid.theta_face - np.pi, 2 * np.pi)
    away = (np.abs(psi_f - thr) > 3 * dth) & (np.abs(psi_f - thc) > 3 * dth)
    q_ref = om * R * C * Hc
    assert np.max(np.abs(q_w[away] / q_ref - 1)) < 0.01
    assert (q.max() - q.min()) > 0.3 * q_ref        # a fixed section sees the whirling film


@pytest.mark.parametrize("w", [3000.0, -3000.0])
def test_whirling_grooved_film_equals_the_steady_film_of_the_whirl_frame(w):
    """A finite grooved film (the outer FRB film's geometry, L/D = 0.85, 2 mm central groove at
    2 bar, 40x11) under a journal whirling at w = +-3000 rad/s (eccentricity 0.6, journal 11000
    rad/s): after 3 whirl periods of the fixed-frame JFO transient, the film at t = 3 T equals the
    steady JFO film (semismooth Newton, no squeeze term) of the whirl-frame bearing -- journal at
    rest at the same position, journal surface W - w, bearing surface -w: force within 1 %
    (measured 0.39 % / 0.48 %: the two upwind schemes transport the content at different speeds
    relative to the grid, first order in the cell), cavitated share within one grid column, and
    the supply and side leakage averaged over the last whirl period (IDAS quadratures) within
    0.1 % of the steady film's (measured 1e-4; the instantaneous flows ripple by 2 % as the fronts
    cross grid columns)."""
    c = 18.5e-6
    geo = FilmGeometry(0.005, 0.0085, c, Groove(0.002))
    fm = FilmModel(geo, (40, 11), cavitation=JFO(bulk_modulus=1e11))
    e, W, mu, pf = 0.6 * c, 11000.0, 0.005, 2e5
    tr = FilmTransient(fm, _whirl(e, w, W, p_feed=pf, R_=0.005, L_=0.0085, c=c, mu=mu), rtol=1e-7, atol=1e-9)
    T = 2 * np.pi / abs(w)
    times = np.linspace(0.0, 3 * T, 3 * 8 + 1)
    Y, Q = tr.run(times)
    st = fm.solve(x=e, y=0.0, omega_a=W - w, omega_b=-w, mu=mu, p_feed=pf)
    out = np.asarray(tr.f_out(Y[-1], times[-1])).ravel()
    F = out[[OUT["force_x"], OUT["force_y"]]]
    assert np.linalg.norm(F - st.force) < 0.01 * np.linalg.norm(st.force)
    assert abs(out[OUT["cavitation_fraction"]] - st["cavitation_fraction"]) <= 1.0 / 40 + 1e-9
    q_mean = (Q[-1] - Q[-9]) / T
    assert q_mean[0] == pytest.approx(st["flow_supply_m3s"], rel=1e-3)
    assert q_mean[1] == pytest.approx(st["flow_side0_m3s"] + st["flow_side1_m3s"], rel=1e-3)
    # the whirl matters: the steady film of the journal at rest with W alone differs
    st0 = fm.solve(x=e, y=0.0, omega_a=W, omega_b=0.0, mu=mu, p_feed=pf)
    assert np.linalg.norm(st0.force - st.force) > 0.2 * np.linalg.norm(st.force)


def _tc_film(which, grid, smoothing=1e-2):
    """A film of the default turbocharger's turbine bearing (Table 1 preset) at the kinematics of
    its isothermal JFO equilibrium at 110,000 rpm (inputs rounded from the 40x11 equilibrium; the
    ring turning at 0.275x the journal, the holes at the supply pressure less the centrifugal
    change, 6.7 kPa): ``"inner"`` (4 ring holes of 1.5 mm, a starved film) or ``"outer"`` (the
    2 mm groove at 3 bar)."""
    from frbcas.config import load_preset
    from frbcas.ring import film_geometry, ring_hole_conductance
    tc = load_preset("table1")
    b = tc.bearings[1]
    geo = film_geometry(b, which)
    if which == "inner":
        cav = JFO(hole_conductance=ring_hole_conductance(b, tc.oil), smoothing=smoothing)
        kw = dict(x=8.99e-7, y=-9.12e-7, omega_a=11519.17, omega_b=3170.80, omega_frame=3170.80, mu=7.792e-3,
                  p_feed=6673.0)
    else:
        cav = JFO(smoothing=smoothing)
        kw = dict(x=6.859e-6, y=-9.8e-9, omega_a=3170.80, omega_b=0.0, mu=1.2092e-2, p_feed=3e5)
    fm = FilmModel(geo, grid, cavitation=cav)
    return fm, fm.solve(**kw)


def test_smoothed_split_keeps_the_cavity_of_a_starved_film_at_p_cav():
    """The smoothed JFO split (smoothing 1e-2, the turbocharger runs' setting) on the starved
    inner film of the turbocharger's equilibrium: every node whose film fraction is below the
    band (theta < 1 - smoothing p_ref / beta) is exactly at p_cav, so nothing leaks at the film
    sides from the cavity, and the film equals the exact complementarity (a second solve with the
    piecewise-linear split): torque, force and each hole's flow within 1 % (measured 3e-4, 5.4e-3
    and 1.6e-3 at 40x11: the rounded kink only moves the fronts within the band)."""
    fm, sm = _tc_film("inner", (40, 11))
    _, ex = _tc_film("inner", (40, 11), smoothing=0.0)
    p_ref = fm.jfo["pieces"].d.p_ref
    P, th, _ = (np.asarray(v).ravel() for v in fm.jfo["f_field"](sm.P, sm.u, fm.jfo_params))
    band = 1e-2 * float(ca.Function("pref", [fm.jfo["pieces"].u], [p_ref])(sm.u)) / fm.jfo_params[0]
    cav = th < 1.0 - band
    assert cav.sum() > 0.5 * th.size                     # a starved film: mostly cavity
    assert np.all(P[cav] == 0.0)
    assert sm["torque_a_Nm"] == pytest.approx(ex["torque_a_Nm"], rel=0.01)
    assert np.linalg.norm(sm.force - ex.force) < 0.01 * np.linalg.norm(ex.force)
    assert np.max(np.abs(sm.hole_flow - ex.hole_flow)) < 0.01 * np.max(np.abs(ex.hole_flow))


def test_turbocharger_films_converge_with_the_grid_at_the_default():
    """Grid study behind the default grids (inner 80x21, outer 32x9) on the product geometry --
    the turbine bearing's hole-fed inner film and grooved outer film at the kinematics of the JFO
    equilibrium (fixed kinematics, so that the film discretisation is seen alone).  Measured
    against 320x81 (inner) and 128x33 (outer):

    inner film   torque    load      net hole flow   largest hole's flow
    40x11        +0.39 %   +15.1 %   +19.7 %         +34.5 %
    80x21        +0.10 %   +2.1 %    +3.0 %          +10.6 %
    120x31       +0.03 %   +0.5 %    +1.1 %          +2.8 %
    160x41       +0.02 %   +1.3 %    +1.8 %          +0.5 %
    outer film   load at 16x5 / 32x9 / 64x17: -1.6 % / -0.37 % / -0.07 %; torque within 1e-4

    The torque (which sets the ring speed) is converged at the default, the load and the net flow
    within 3 %; a hole's own flow converges slowly in z (+10.6 % at 80x21, +1.8 % at 80x41): the
    full-film halo that a hole in the cavity spreads sideways along its patch is a few tenths of a
    millimetre wide, below the axial land cell (0.45 mm), and the plenum's edge-row nodes reach
    half a cell beyond the patch.  The net flow the film takes from its four holes converges
    faster.  Tolerances: the measured differences to 120x31 with a margin of about 1.5."""
    res = {g: _tc_film("inner", g)[1] for g in ((40, 11), (80, 21), (120, 31))}
    a, b, c = (res[g] for g in ((40, 11), (80, 21), (120, 31)))

    def q(s, k):
        return {"torque": s["torque_a_Nm"], "load": s.load_capacity_N, "net": s["flow_supply_m3s"],
                "hole": s.hole_flow[np.argmax(np.abs(s.hole_flow))]}[k]
    for k in ("torque", "load", "net", "hole"):
        assert abs(q(b, k) - q(c, k)) < abs(q(a, k) - q(b, k)), k      # the differences fall
    assert q(b, "torque") == pytest.approx(q(c, "torque"), rel=2e-3)
    assert q(b, "load") == pytest.approx(q(c, "load"), rel=0.03)
    assert q(b, "net") == pytest.approx(q(c, "net"), rel=0.03)
    assert q(b, "hole") == pytest.approx(q(c, "hole"), rel=0.12)
    outer = {g: _tc_film("outer", g)[1] for g in ((16, 5), (32, 9), (64, 17))}
    a, b, c = (outer[g] for g in ((16, 5), (32, 9), (64, 17)))
    assert abs(b.load_capacity_N - c.load_capacity_N) < abs(a.load_capacity_N - b.load_capacity_N)
    assert b.load_capacity_N == pytest.approx(c.load_capacity_N, rel=0.01)
    assert b["torque_a_Nm"] == pytest.approx(c["torque_a_Nm"], rel=1e-4)


@pytest.fixture(scope="module")
def jfo_turbocharger():
    from frbcas.config import load_preset
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel
    m = TurbochargerModel(load_preset("table1"), grid=(32, 9), cavitation=JFO(smoothing=1e-2))
    return m, equilibrium(m)


def test_turbocharger_equilibrium_conserves_mass_and_starves_inner_film(jfo_turbocharger):
    """The default turbocharger (32x9 films) at 110,000 rpm with JFO films: every film's supply
    equals its side leakage at the equilibrium (the ring holes deliver what the inner film loses),
    the contents are states of the layout, and the rings spin slower than with Gümbel films --
    their holes lose p_s - rho Omega_r^2 (R_o^2 - R_b^2)/2 to the centrifugal change, so the
    inner films settle where the holes still deliver a little oil (regression values of this
    grid with the Table 1 thermal model: hole flows 1.0e-7 and 3.2e-7 m^3/s; the Gümbel films get
    none at 110,000 rpm)."""
    from frbcas.ring import centrifugal_pressure_drop
    m, eq = jfo_turbocharger
    o = dict(eq)
    assert m.layout.group("content").sizes[0] == tuple(f.jfo["n_content"] for f in (m.bearings[0].inner, m.bearings[0].outer))
    for b in m.bearing_names:
        for tag in ("inner", "outer"):
            q_in = o[f"{b}_flow_supply_{tag}_m3s"]
            q_out = o[f"{b}_flow_side0_{tag}_m3s"] + o[f"{b}_flow_side1_{tag}_m3s"]
            assert q_in == pytest.approx(q_out, rel=1e-6)
        assert o[f"{b}_flow_supply_inner_m3s"] > 0
        assert o[f"{b}_ring_speed_ratio"] < 0.284                  # Gümbel: 0.284-0.287 here
        brg = m.bearings[m.bearing_names.index(b)]
        om_r = o[f"{b}_ring_speed_rpm"] * 2 * np.pi / 60
        drop = centrifugal_pressure_drop(brg.rho_feed, om_r, brg.r_outer, brg.inner.geometry.radius_m
                                         + brg.inner.geometry.clearance_m)
        # the holes deliver only while p_s exceeds the centrifugal change (p_cav = 0 gauge)
        assert drop < m.tc.oil.supply_pressure_Pa


def test_turbocharger_transient_content_balance(jfo_turbocharger):
    """A short JFO transient of the coupled model from its equilibrium: 0 <= theta <= 1 at every
    output and the content rate equals supply minus side leakage (discrete conservation, to
    round-off) for every film at every output."""
    from frbcas.integrate import simulate
    from frbcas.jfo import content_m3
    m, eq = jfo_turbocharger
    sol = simulate(m, revolutions=0.5, x0=eq.x, outputs_per_rev=8)
    X, t = sol.x, sol.t
    films = [f for b in m.bearings for f in (b.inner, b.outer)]
    names = m.output_names
    for j in range(t.size):
        tau = t[j] * m.scales.omega
        y = np.asarray(m.f_out(X[j], [], tau, sol.p)).ravel()
        dx = np.asarray(m.functions.rhs(X[j], tau, sol.p)).ravel() * m.scales.omega
        U = np.asarray(m.f_film_inputs(X[j], tau, sol.p))
        for (b, tag, film), sl in zip(m.content_films, m.content_slices):
            u = U[:, films.index(film)]
            s = X[j, sl] / np.asarray(film.jfo["f_volume"](u)[1]).ravel()
            th = np.asarray(film.f_fraction(s, u)).ravel()
            assert th.min() >= -1e-9 and th.max() <= 1.0
            q = y[names.index(f"{b}_flow_supply_{tag}_m3s")] - y[names.index(f"{b}_flow_side0_{tag}_m3s")] \
                - y[names.index(f"{b}_flow_side1_{tag}_m3s")]
            scale = abs(y[names.index(f"{b}_flow_side0_{tag}_m3s")]) + abs(y[names.index(f"{b}_flow_supply_{tag}_m3s")])
            assert content_m3(film, dx[sl], u) == pytest.approx(q, abs=1e-9 * scale)


def test_turbocharger_transient_mass_balance_over_the_whole_run():
    """3c over a whole coupled transient: with the film flow volumes integrated as states
    (frbcas.layout.film_flow_group), every JFO film's content change equals the volume supplied
    minus the volume leaked at its sides at every output, to round-off (1e-12 of the film's volume),
    at two tolerances: the content rates sum exactly to supply minus leakage (discrete conservation)
    and IDAS's BDF preserves linear invariants, so the balance holds whatever the step sizes."""
    from frbcas.config import load_preset
    from frbcas.integrate import simulate
    from frbcas.jfo import content_m3
    from frbcas.layout import FLOW_VOLUME_UNIT, film_flow_group
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel
    m = TurbochargerModel(load_preset("table1"), grid=(32, 9), cavitation=JFO(smoothing=1e-2),
                          groups=(film_flow_group(),))
    eq = equilibrium(m)
    films = [f for b in m.bearings for f in (b.inner, b.outer)]
    for rtol in (1e-5, 1e-7):
        sol = simulate(m, solver=IDASSolver(rtol=rtol, atol=rtol), revolutions=0.5, x0=eq.x, outputs_per_rev=8)
        X, t = sol.x, sol.t
        for (b, tag, film), sl in zip(m.content_films, m.content_slices):
            k = films.index(film)
            ii = m.layout.group_indices("film_flow", b, f"{tag}_supplied", f"{tag}_leaked")
            U = [np.asarray(m.f_film_inputs(X[j], t[j] * m.scales.omega, sol.p))[:, k] for j in range(t.size)]
            C = np.array([content_m3(film, X[j, sl], U[j]) for j in range(t.size)])
            V_in, V_out = (X[:, ii] * FLOW_VOLUME_UNIT).T
            volume = content_m3(film, np.asarray(film.jfo["f_volume"](U[0])[1]).ravel(), U[0])
            assert V_in[-1] > 0 and V_out[-1] > 0                       # oil passed through the film
            np.testing.assert_allclose(C - C[0], V_in - V_out, rtol=0, atol=1e-12 * volume)


def test_turbocharger_equilibrium_solves_the_thermal_states_with_the_contents(jfo_turbocharger):
    """With the Table 1 thermal model and JFO films, the equilibrium's Newton (contents eliminated)
    also solves the film and ring temperatures: every steady residual -- mechanics, temperatures
    and contents -- vanishes at the equilibrium, and the inner films are hotter than the outer
    films (the inner film dissipates more and its oil flow through the holes is small)."""
    from frbcas.steady import _functions, _unknown_index, residual_scale
    m, eq = jfo_turbocharger
    assert m.thermal is not None and m.layout.group("thermal") is not None
    ui = _unknown_index(m)
    r = np.asarray(_functions(m)(eq.x[ui], eq.x, eq.p)[0]).ravel() / residual_scale(m)
    ts, cs = m.layout.group_slice("thermal"), m.layout.group_slice("content")
    thermal = (ui >= ts.start) & (ui < ts.stop)
    content = (ui >= cs.start) & (ui < cs.stop)
    # residuals in the layout's units (1 g, 1e3 rad/s^2, the thermal rate unit, the content rate
    # unit): the temperatures' rows vanish (measured 1e-9; unsolved temperatures leave O(1));
    # the contents are solved film by film to their own Newton tolerance (measured 3e-7), which
    # limits the mechanical rows (measured 7e-9)
    assert np.max(np.abs(r[thermal])) < 1e-7
    assert np.max(np.abs(r[~thermal & ~content])) < 1e-7
    assert np.max(np.abs(r[content])) < 1e-5
    o = dict(eq)
    for b in m.bearing_names:
        assert o[f"{b}_T_inner_C"] > o[f"{b}_T_outer_C"] + 10.0


def test_turbocharger_chain_rule_jacobian_equals_ad(jfo_turbocharger):
    """The JFO model's state Jacobian by the chain rule through the film outputs
    (ModelFunctions.content_jacobian, which IDAS's linearisation, Newmark and the equilibrium use)
    equals CasADi's AD of the substituted right-hand side (a second method) to round-off, at a
    point off the equilibrium (a whirling journal, cavitated and full nodes); so does the steady
    Jacobian of the equilibrium (holes frozen) against AD of the steady residual."""
    from frbcas.steady import _functions, _unknown_index
    m, eq = jfo_turbocharger
    x = eq.x.copy()
    lay = m.layout
    x[lay.v] += 0.3                                     # journal and modal velocities (scaled)
    x[lay.field_indices("ring", "vx")] -= 0.2
    J = np.asarray(m.functions.content_jacobian(x, 0.7, eq.p))
    J_ad = np.asarray(ca.Function("ad", [m.x_sym, m.t_sym, m.p_sym], [ca.jacobian(m.rhs, m.x_sym)])(x, 0.7, eq.p))
    # round-off of sums of O(|J|) terms
    assert np.max(np.abs(J - J_ad)) < 1e-12 * np.max(np.abs(J_ad))
    ui = _unknown_index(m)
    w = ca.SX.sym("w", ui.size)
    xs = ca.SX(ca.DM(x))
    for k, i in enumerate(ui):
        xs[int(i)] = w[k]
    r = ca.substitute(ca.substitute(m.rhs_steady, m.x_sym, xs), m.t_sym, 0.0)[m.layout.steady_residuals()]
    Js_ad = np.asarray(ca.Function("sad", [w, m.p_sym], [ca.jacobian(r, w)])(x[ui], eq.p))
    Js = np.asarray(_functions(m)(x[ui], x, eq.p)[1])
    assert np.max(np.abs(Js - Js_ad)) < 1e-12 * np.max(np.abs(Js_ad))


def test_turbocharger_transient_in_fill_reducing_order_equals_layout_order(jfo_turbocharger):
    """simulate() integrates a JFO model in the fill-reducing state order of
    ModelFunctions.content_order (IDAS with csparse): the trajectory equals an IDAS integration
    of the model's right-hand side in the layout's order (built here, CasADi's sparse QR) to 100x the
    integration tolerance (rtol = atol = 1e-8; different step sequences), and the order is a
    permutation that puts the contents first with a small bandwidth."""
    import scipy.sparse as sp
    from frbcas.integrate import simulate
    m, eq = jfo_turbocharger
    order = m.functions.content_order
    cs = m.layout.group_slice("content")
    assert np.array_equal(np.sort(order), np.arange(m.n_x))
    assert np.array_equal(np.sort(order[:cs.stop - cs.start]), np.arange(cs.start, cs.stop))
    rows, cols = m.functions.content_jacobian.sparsity_out(0).get_triplet()
    A = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(m.n_x, m.n_x))
    inv = np.argsort(order)
    c = np.arange(cs.start, cs.stop)
    B = A[c][:, c].tocoo()
    assert np.max(np.abs(inv[c][B.row] - inv[c][B.col])) < 0.2 * np.max(np.abs(B.row - B.col))
    sol = simulate(m, solver=IDASSolver(rtol=1e-8, atol=1e-8), revolutions=0.25, x0=eq.x, outputs_per_rev=8)
    t = sol.t * m.scales.omega
    F = ca.integrator("ref", "idas", {"x": m.x_sym, "t": m.t_sym, "p": m.p_sym, "ode": m.rhs}, 0.0, list(t[1:]),
                      {"reltol": 1e-8, "abstol": 1e-8, "linear_solver": "qr", "max_num_steps": 20000})
    X_ref = np.asarray(F(x0=eq.x, p=sol.p)["xf"]).T
    mech = np.arange(cs.start)
    # scaled states (clearances, reference speeds, concentric contents): O(1)
    assert np.max(np.abs(sol.x[1:, mech] - X_ref[:, mech])) < 1e-6
    assert np.max(np.abs(sol.x[1:, cs] - X_ref[:, cs])) < 1e-6


# Oscillatory squeeze film with rupture and reformation: parallel surfaces h(t) = hbar + a cos(w t),
# 1-D (flow along z only), the ambient at both sides P_a above the cavitation pressure.
SQ_MU, SQ_L, SQ_PA, SQ_R = 0.01, 10e-3, 1e5, 0.02
SQ_HBAR, SQ_AMP, SQ_W = 15e-6, 5e-6, 2 * np.pi * 100


def _oscillatory_squeeze_reference(t_end, n_x=8001):
    """Semi-analytic JFO solution of the oscillatory squeeze film on the half film x in [0, l]
    (side x = 0 at P = P_a above p_cav, symmetry at x = l), starting full at t = 0 (h maximal).
    Returns t -> (Sigma, mean over [0, l] of P, oil volume per unit width of the half film, the
    outflow at its side per unit width).

    With P the pressure above p_cav and k = 6 mu hdot / h^3, the full film x < Sigma has
    P'' = 2 k (Reynolds with the squeeze term), so P = P_a + A x + k x^2 with P(Sigma) = 0:
    * full film (Sigma = l, P'(l) = 0): A = -2 k l; the cavity opens when P(l) = P_a - k l^2 = 0;
    * rupture (the cavity growing): P(Sigma) = P'(Sigma) = 0, so P = k (x - Sigma)^2 and
      Sigma = sqrt(P_a / k) while k grows; the cavity keeps, at each x, the film h it had when the
      front passed (no flow in a cavity between surfaces without sliding: theta h frozen);
    * reformation: the front advances over the frozen content c(x); the mass balance of a control
      volume riding the front gives (h - c(Sigma)) dSigma/dt = -(h^3 / 12 mu) P'(Sigma)
      = (h^3 / 12 mu) (P_a - k Sigma^2) / Sigma (the JFO jump condition), integrated by LSODA,
      until Sigma = l (the cavity closed).
    """
    from scipy.integrate import solve_ivp
    ell = SQ_L / 2
    h = lambda t: SQ_HBAR + SQ_AMP * np.cos(SQ_W * t)                          # noqa: E731
    k = lambda t: -6 * SQ_MU * SQ_AMP * SQ_W * np.sin(SQ_W * t) / h(t) ** 3      # noqa: E731
    kd = lambda t: (k(t + 1e-7 / SQ_W) - k(t - 1e-7 / SQ_W)) / (2e-7 / SQ_W)      # noqa: E731
    xs = np.linspace(0.0, ell, n_x)
    cont = np.zeros(n_x)
    segs, t, phase, sig = [], 0.0, "full", ell

    def first_root(g, a, b, rising=True):
        ts = np.linspace(a, b, 4001)
        v = np.array([g(s) for s in ts])
        i = np.nonzero((v[:-1] < 0) & (v[1:] >= 0) if rising else (v[:-1] > 0) & (v[1:] <= 0))[0]
        return brentq(g, ts[i[0]], ts[i[0] + 1], xtol=1e-16) if i.size else None

    while t < t_end:
        if phase == "full":
            t1 = first_root(lambda s: k(s) * ell**2 - SQ_PA, t, t_end)
            segs.append((t, t_end if t1 is None else t1, "full", None))
            if t1 is None:
                break
            t, phase = t1, "rupture"
        elif phase == "rupture":
            t1 = first_root(kd, t, t_end, rising=False)
            t1 = t_end if t1 is None else t1
            s1 = np.sqrt(SQ_PA / k(t1))
            for j in np.nonzero((xs >= s1) & (xs <= sig))[0]:
                tr = brentq(lambda s: np.sqrt(SQ_PA / k(s)) - xs[j], t - 1e-9 / SQ_W, t1, xtol=1e-16) \
                    if xs[j] < ell else t
                cont[j] = h(tr)
            cont[xs < s1] = h(t1)
            segs.append((t, t1, "rupture", None))
            t, phase, sig = t1, "reform", s1
        else:
            c_of = lambda x: np.interp(x, xs, cont)                               # noqa: E731

            def rhs(s, y):
                gap = h(s) - c_of(y[0])
                assert gap > 0, "content above the gap inside the cavity: not this solution's regime"
                return [h(s) ** 3 / (12 * SQ_MU) * (SQ_PA - k(s) * y[0] ** 2) / (y[0] * gap)]

            def closed(s, y):
                return y[0] - ell
            closed.terminal = True
            t0 = t + 1e-6 * 2 * np.pi / SQ_W          # the front starts from rest: h - c = 0 at t
            sol = solve_ivp(rhs, (t0, t_end), [sig], events=closed, rtol=1e-10, atol=1e-13 * ell,
                            dense_output=True, method="LSODA")
            assert sol.status in (0, 1)
            segs.append((t, sol.t[-1], "reform", sol))
            t, phase, sig = sol.t[-1], "full", ell
            if sol.status != 1:
                break
    snap = cont.copy()      # the frozen content of the last cavity (the solution is periodic from the first)

    def at(tq):
        for (a, b, kind, sol) in segs:
            if a <= tq <= b:
                kk, hh = k(tq), h(tq)
                if kind == "full":
                    S, A = ell, -2 * kk * ell
                else:
                    S = np.sqrt(SQ_PA / kk) if kind == "rupture" else float(sol.sol(max(tq, sol.t[0]))[0])
                    A = -(SQ_PA + kk * S**2) / S
                I = SQ_PA * S + A * S**2 / 2 + kk * S**3 / 3
                cav = xs > S
                vol = hh * S + (np.trapezoid(snap[cav], xs[cav]) if cav.sum() > 1 else 0.0)
                return S, I / ell, vol, hh**3 / (12 * SQ_MU) * A     # outflow at the side x = 0: h^3 P'(0) / 12 mu

        raise ValueError(tq)
    return at


@functools.lru_cache(maxsize=8)
def _oscillatory_squeeze_errors(n_z, bulk=None):
    """The FD JFO squeeze film on an 8 x n_z grid over two periods against
    :func:`_oscillatory_squeeze_reference`, at 80 outputs: front errors (units of l), mean pressure
    errors (relative to the peak), oil volume errors (relative), side outflow errors (relative to
    the peak), the row spacing (units of l), and whether the cavity exists (FD, reference)."""
    grid = FilmGrid(8, n_z, NoFeed(), SQ_R, SQ_L)
    fm = FilmModel(FilmGeometry(SQ_R, SQ_L, SQ_HBAR + SQ_AMP), grid, cavitation=JFO(bulk_modulus=bulk))

    def u_of_t(t):
        return ca.vertcat(0, 0, 0, 0, 0, 0, 0, 0, SQ_MU, 0.0, -SQ_PA, SQ_R, SQ_L, SQ_HBAR + SQ_AMP * ca.cos(SQ_W * t))

    tr = FilmTransient(fm, u_of_t, rtol=1e-7, atol=1e-9)
    T = 2 * np.pi / SQ_W
    times = np.linspace(0.0, 2 * T, 81)
    u0 = np.asarray(tr.f_u(0.0)).ravel()
    # at rest the film is full at the ambient pressure: s = 1 + P_a / beta (jfo module docstring)
    y0 = (1.0 + SQ_PA / fm.jfo_params[0]) * np.asarray(fm.jfo["f_volume"](u0)[1]).ravel()
    Y, _ = tr.run(times, y0=y0)
    ref = _oscillatory_squeeze_reference(2 * T)
    ell = SQ_L / 2
    z = grid.zeta * SQ_L                                 # the half film's rows, side first
    w = ca.DM(fm.jfo_params)
    e_front, e_p, e_vol, e_q, p_peak, q_peak, cav_fd, cav_ref = [], [], [], [], 0.0, 0.0, [], []
    for kk in range(1, times.size):
        t = times[kk]
        u = np.asarray(tr.f_u(t)).ravel()
        s = np.asarray(tr.f_s(Y[kk], t)).ravel()
        th = np.asarray(fm.jfo["f_field"](s, u, w)[1]).ravel().reshape(grid.n_rows, grid.n_theta)[:, 0]
        full = th >= 1.0
        j = np.argmin(full) if not full.all() else grid.n_rows
        S_fd = ell if j == grid.n_rows else 0.5 * (z[j - 1] + z[j])
        S, P_mean, vol, q_side = ref(t)
        out = np.asarray(tr.f_out(Y[kk], t)).ravel()
        p_peak = max(p_peak, abs(P_mean - SQ_PA))
        e_front.append(abs(S_fd - S) / ell)
        e_p.append(out[OUT["pmean"]] - (P_mean - SQ_PA))
        vol_fd = tr.content_m3(Y[kk], t) / (2 * 2 * np.pi * SQ_R)   # per unit width of one half film
        # the side row's half control volume is the ambient (a fixed node, no content): always full
        vol -= (SQ_HBAR + SQ_AMP * np.cos(SQ_W * t)) * grid.dz_cv[0] * SQ_L
        e_vol.append(abs(vol_fd - vol) / vol)
        q_fd = (out[OUT["flow_side0"]] + out[OUT["flow_side1"]]) / (2 * 2 * np.pi * SQ_R)
        q_peak = max(q_peak, abs(q_side))
        e_q.append(q_fd - q_side)
        cav_fd.append(not full.all())
        cav_ref.append(S < ell * (1 - 1e-9))
    q_peak = max(q_peak, 1e-300)
    return dict(front=np.array(e_front), p=np.abs(e_p) / p_peak, vol=np.array(e_vol), q=np.abs(e_q) / q_peak,
                cell=(z[1] - z[0]) / ell, cav_fd=cav_fd, cav_ref=cav_ref)


def test_oscillatory_squeeze_film_rupture_and_reformation():
    """3b, the squeezed film of the mass-conserving literature: two parallel surfaces, the gap
    oscillating as h = hbar + a cos(w t) (10 to 20 um at 100 Hz), the ambient at both sides 1 bar
    above the cavitation pressure.  Each period the separating surfaces open a cavity in the
    middle whose content is frozen (no sliding, no Couette transport); the ambient oil refills it
    from the sides as the fronts advance, and the cavity closes as the surfaces approach.  This is
    the pure-squeeze test case of Optasanu & Bonneau (2000), J. Tribol. 122:162, and of Ausas, Jai &
    Buscaglia (2009), J. Tribol. 131:031702, with a semi-analytic solution (the front ODE of
    :func:`_oscillatory_squeeze_reference`); the parameters and numbers here are from that
    derivation, not from those papers.  The FD JFO film (8 x 81, the half film's 41 rows, the
    clearance of the inputs varying in time; content as the IDAS state) over two periods:

    * the oil volume in the film within 0.5 % of the reference's at every output (measured
      0.11 %, the same at twice the rows: the liquid's compressibility, p / beta = 0.1 % at
      1.5 MPa): the mass-conserving content follows the rupture, the frozen cavity and the refill;
    * the mean film pressure within 2 % of its peak (measured 1.07 %, at the cavity's opening; the
      same at twice the rows);
    * the oil drawn in and squeezed out at the sides within 2 % of its peak (measured 1.72 %);
    * the front Sigma within one row spacing (2.5 % of the half length l at this grid; a front
      between two rows is placed midway; measured 2.56 % at most, the median below half of it);
    * the cavity exists at the same outputs as in the reference (measured: all 80), and opens and
      closes in both periods."""
    e = _oscillatory_squeeze_errors(81)
    assert e["front"].max() < 1.1 * e["cell"]
    assert np.median(e["front"]) < 0.5 * e["cell"]
    assert e["p"].max() < 0.02
    assert e["vol"].max() < 0.005
    assert e["q"].max() < 0.02
    # the cavity exists at the same outputs (one output of slack at its opening and its closing)
    cav_fd, cav_ref = e["cav_fd"], e["cav_ref"]
    assert sum(a != b for a, b in zip(cav_fd, cav_ref)) <= 2
    assert any(cav_ref[: len(cav_ref) // 2]) and any(cav_ref[len(cav_ref) // 2:]) and not all(cav_ref)


def test_oscillatory_squeeze_film_converges_with_the_grid():
    """The squeeze film of :func:`test_oscillatory_squeeze_film_rupture_and_reformation` at 8 x 81,
    8 x 161 and 8 x 321 (41, 81 and 161 rows over the half film; about 12 s): the side outflow
    converges at first order (the upwind content at the reformation front), measured 1.72 / 0.89 /
    0.46 % of its peak at most; the front's median error 0.59 / 0.29 / 0.21 % of l (its largest,
    2.56 / 1.18 / 0.95 %, is at the cavity's opening, where the front sweeps 70 % of l within
    0.05 of a period).  The oil volume (0.106 / 0.106 / 0.105 %) and the mean pressure (1.07 %)
    do not depend on the grid: they are the liquid's compressibility (at beta = 10 GPa instead of
    1.5 GPa: 0.019 % and 0.54 % at 8 x 81)."""
    a, b, c = (_oscillatory_squeeze_errors(n) for n in (81, 161, 321))
    assert b["q"].max() < 0.6 * a["q"].max() and c["q"].max() < 0.6 * b["q"].max()
    assert np.median(c["front"]) < 0.5 * np.median(a["front"]) and c["front"].max() < 0.5 * a["front"].max()
    for e in (b, c):
        assert e["vol"].max() < 0.005 and e["p"].max() < 0.02 and e["q"].max() < 0.02
        assert sum(x != y for x, y in zip(e["cav_fd"], e["cav_ref"])) <= 2



@pytest.mark.parametrize("p_cav", [-1e3, -1e5])
def test_film_at_rest_is_full_at_the_ambient_pressure(p_cav):
    """A JFO film at rest (no surface speed, no squeeze) with its sides at an ambient pressure above
    the cavitation pressure has one steady state, p = ambient and theta = 1 everywhere (a cavity
    at p_cav would draw oil in from the sides): the steady solve finds it although the residual's
    scale (the Couette flow) is zero.  (With the ambient at p_cav any film fraction is steady.)"""
    # 8 x 161: the finest axial grid of the squeeze film, whose residual at rest sits at round-off
    # above the Couette-scaled tolerance
    grid = FilmGrid(8, 161, NoFeed(), SQ_R, SQ_L)
    fm = FilmModel(FilmGeometry(SQ_R, SQ_L, 20e-6), grid, cavitation=JFO())
    u = np.array([0, 0, 0, 0, 0, 0, 0, 0, SQ_MU, 0.0, p_cav, SQ_R, SQ_L, 20e-6])
    s = fm.solve_pressure(u)
    p, th, _ = (np.asarray(v).ravel() for v in fm.jfo["f_field"](s, u, ca.DM(fm.jfo_params)))
    assert np.max(np.abs(p)) < 1e-6 * max(abs(p_cav), 1.0)
    assert th.min() == pytest.approx(1.0, abs=1e-12)


def test_film_transient_failure_says_when_and_why():
    """An IDAS failure in a film transient raises FilmTransientError naming the grid, the time it
    reached and IDAS's reason (here: too few steps allowed between two outputs)."""
    from frbcas.jfo import FilmTransientError
    grid = FilmGrid(8, 21, NoFeed(), SQ_R, SQ_L)
    fm = FilmModel(FilmGeometry(SQ_R, SQ_L, SQ_HBAR + SQ_AMP), grid, cavitation=JFO())
    tr = FilmTransient(fm, lambda t: ca.vertcat(0, 0, 0, 0, 0, 0, 0, 0, SQ_MU, 0.0, -SQ_PA, SQ_R, SQ_L,
                                                SQ_HBAR + SQ_AMP * ca.cos(SQ_W * t)))
    tr.opts["max_num_steps"] = 5
    u0 = np.asarray(tr.f_u(0.0)).ravel()
    y0 = (1.0 + SQ_PA / fm.jfo_params[0]) * np.asarray(fm.jfo["f_volume"](u0)[1]).ravel()
    with pytest.raises(FilmTransientError, match=r"8x21 film grid.* failed at t = .* s .*IDAS: .*max_num_steps is 5"):
        tr.run(np.linspace(0.0, 2 * np.pi / SQ_W, 5), y0=y0)
