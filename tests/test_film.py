"""Film model against closed forms, conservation, symmetry, derivatives and input checks."""

import numpy as np
import casadi as ca
import pytest

from frbcas.film import FilmGeometry, FilmModel, OUTPUTS
from frbcas.grid import Groove, Holes
from frbcas.plain import long_bearing_gumbel, sommerfeld_pressure

R, C, MU, OMEGA = 0.025, 25e-6, 0.01, 100.0


def _plain(l_over_d, grid, cavitation="reynolds", **kw):
    return FilmModel(FilmGeometry(R, 2 * R * l_over_d, C), grid, cavitation=cavitation, **kw)


# --------------------------------------------------------------------------- long bearing
@pytest.mark.parametrize("eps", [0.3, 0.6, 0.8])
def test_long_bearing_midplane_matches_sommerfeld_and_gumbel_loads(eps):
    """Mid-plane of an L/D = 8 film against the infinitely long (Sommerfeld) bearing.

    End effects decay like exp(-z/R) from each side, so at the mid-plane (z = 8R from the sides)
    they are below 1e-3; with 72 nodes round the film the discretisation error of the pressure is
    about 0.4% of p_max at eps = 0.8 (0.15% at 0.6), and the Guembel load per unit length integrated
    from the row (positive part, trapezoid) agrees with the closed form to 0.06%, attitude to
    0.06 deg.  Tolerances: 1% (pressure, load, attitude) as asked, several times the measured error.
    """
    fm = _plain(8.0, (72, 33), "gumbel")
    s = fm.solve(x=eps * C, omega_a=OMEGA, mu=MU)
    th = fm.grid.theta                      # from +X = minimum film thickness
    row = s.pressure_raw[:, 16]             # mid-plane (33 nodes: index 16)
    p_ref = 6 * MU * OMEGA * (R / C) ** 2
    p_exact = p_ref * sommerfeld_pressure(th - np.pi, eps)   # theta measured from h_max
    assert np.max(np.abs(row - p_exact)) < 0.01 * p_exact.max()
    pp = np.maximum(row, 0.0)
    fx = -np.sum(pp * np.cos(th)) * fm.grid.dtheta * R      # N/m on the journal
    fy = -np.sum(pp * np.sin(th)) * fm.grid.dtheta * R
    lb = long_bearing_gumbel(eps)
    w_exact = p_ref * R * np.hypot(lb["w_radial"], lb["w_tangential"])
    assert abs(np.hypot(fx, fy) / w_exact - 1) < 0.01
    # attitude: angle between the load line (-F) and the line of centres (+X)
    att = abs(np.degrees(np.arctan2(-fy, -fx)))
    assert abs(att / lb["attitude_deg"] - 1) < 0.01


def test_long_bearing_closed_form_equals_quadrature_of_sommerfeld_pressure():
    """The closed-form Guembel load is the integral of the Sommerfeld pressure over 0 < theta < pi
    (quadrature to 1e-10; checks the formulas the film is compared with)."""
    from scipy.integrate import quad
    for eps in (0.2, 0.7):
        wr = quad(lambda t: -sommerfeld_pressure(t, eps) * np.cos(t), 0, np.pi, epsabs=1e-13)[0]
        wt = quad(lambda t: sommerfeld_pressure(t, eps) * np.sin(t), 0, np.pi, epsabs=1e-13)[0]
        lb = long_bearing_gumbel(eps)
        assert abs(wr - lb["w_radial"]) < 1e-10 and abs(wt - lb["w_tangential"]) < 1e-10


# --------------------------------------------------------------------------- squeeze film
def test_pure_squeeze_at_centre_matches_finite_length_closed_form():
    """Centred journal moving at ydot, full film (no cavitation): p = g(z) sin(theta) with
    g'' - g/R^2 = -12 mu ydot / c^3, so exactly F_y = -12 pi mu ydot R^3 (L - 2R tanh(L/2R)) / c^3
    (tends to Ocvirk's -pi mu R L^3 ydot / c^3 for short films).  The FD error is second order
    (dominated by the trapezoidal axial integral of the near-parabolic pressure, ~1/n_z^2): measured
    -3.0% on 24 x 7 and -0.75% on 48 x 13 nodes, observed order 2.00, Richardson estimate within
    0.01%.  Tolerances: order in [1.7, 2.3]; 1% on the finer grid; 0.1% after extrapolation."""
    ld = 0.5
    L = 2 * R * ld
    ydot = 1e-3
    exact = -12 * np.pi * MU * ydot * R**3 * (L - 2 * R * np.tanh(L / (2 * R))) / C**3
    f = []
    for grid in [(24, 7), (48, 13)]:
        s = _plain(ld, grid, "gumbel").solve(ydot=ydot, mu=MU, p_cav=-1e12)  # p_cav far below: full film
        assert abs(s["force_x_N"]) < 1e-9 * abs(exact)
        f.append(s["force_y_N"])
    order = np.log2((f[0] - exact) / (f[1] - exact))
    assert 1.7 < order < 2.3
    assert abs(f[1] / exact - 1) < 1e-2
    richardson = f[1] + (f[1] - f[0]) / 3.0
    assert abs(richardson / exact - 1) < 1e-3


# --------------------------------------------------------------------------- flow conservation
def test_flow_balance_full_film_with_groove():
    """A high feed pressure keeps the whole film pressurised: what the groove supplies leaves
    through the sides.  The discrete balance is exact by construction; 0.1% as asked (measured
    4e-16)."""
    fm = FilmModel(FilmGeometry(R, R, C, Groove(2e-3)), (36, 15))
    s = fm.solve(x=0.3 * C, omega_a=OMEGA, mu=MU, p_feed=5e6)
    assert s["cavitation_fraction"] == 0.0
    assert s["flow_supply_m3s"] > 0
    assert abs(s["flow_cavity_m3s"]) < 1e-12 * s["flow_supply_m3s"]   # round-off of the free-node balances
    assert abs(s["flow_supply_m3s"] - (s["flow_side0_m3s"] + s["flow_side1_m3s"])) < 1e-3 * s["flow_supply_m3s"]


def test_flow_balance_swift_stieber_to_round_off():
    """With a cavitated zone the Swift-Stieber model takes in flow at cavitated nodes; the discrete
    balance flow_supply = side0 + side1 - cavity holds to round-off (1e-10 relative; measured 9e-16)."""
    fm = FilmModel(FilmGeometry(R, R, C, Groove(2e-3)), (36, 15))
    s = fm.solve(x=0.7 * C, omega_a=OMEGA, mu=MU, p_feed=2e4)
    assert s["cavitation_fraction"] > 0.1 and s["flow_cavity_m3s"] > 0
    bal = s["flow_supply_m3s"] - (s["flow_side0_m3s"] + s["flow_side1_m3s"] - s["flow_cavity_m3s"])
    assert abs(bal) < 1e-10 * (s["flow_side0_m3s"] + s["flow_side1_m3s"])


# --------------------------------------------------------------------------- derivatives
def test_force_jacobian_against_finite_differences():
    """Exact (active-set) force Jacobian wrt (x, y) on the converged set against central differences
    of the pressure solve on that set (h = 1e-6 c: truncation ~1e-12, round-off ~1e-10 relative);
    and the smoothed-path Jacobian (implicit function theorem) against differences of the smoothed
    solve.  Tolerance 1e-6 relative to the largest entry."""
    fm = _plain(0.5, (24, 8))
    u = fm.inputs(x=0.5 * C, y=0.2 * C, omega_a=OMEGA, mu=MU)
    P, mask = fm._solve(u)
    F, J = fm.force_and_jacobian(u, P, mask)
    h = 1e-6 * C
    J_fd = np.zeros((2, 2))
    for k in range(2):
        up, um = u.copy(), u.copy()
        up[k] += h
        um[k] -= h
        Fp = fm.force(up, np.asarray(fm.f_masked_solve(up, mask)[0]).ravel())
        Fm = fm.force(um, np.asarray(fm.f_masked_solve(um, mask)[0]).ravel())
        J_fd[:, k] = (Fp - Fm) / (2 * h)
    assert np.max(np.abs(J - J_fd)) < 1e-6 * np.max(np.abs(J))
    # smoothed path
    Ps = fm.solve_pressure(u, exact=False)
    Fs, Js = fm.force_and_jacobian(u, Ps, None)
    J_fd = np.zeros((2, 2))
    for k in range(2):
        up, um = u.copy(), u.copy()
        up[k] += h
        um[k] -= h
        Fp = fm.force(up, fm.solve_pressure(up, exact=False, guess=Ps), smooth=True)
        Fm = fm.force(um, fm.solve_pressure(um, exact=False, guess=Ps), smooth=True)
        J_fd[:, k] = (Fp - Fm) / (2 * h)
    assert np.max(np.abs(Js - J_fd)) < 1e-5 * np.max(np.abs(Js))


def test_smooth_residual_jacobian_against_finite_differences():
    """CasADi Jacobian of the smoothed residual wrt P and u against central differences
    (relative steps 1e-6; tolerance 1e-6 of the largest entry, truncation is ~1e-12)."""
    fm = _plain(0.5, (16, 6))
    u = fm.inputs(x=0.4 * C, y=-0.3 * C, xdot=1e-3, ydot=-2e-3, omega_a=OMEGA, mu=MU, p_feed=0.0)
    P = np.maximum(fm._solve(u)[0], 0.0) + 0.01 * np.random.default_rng(1).standard_normal(fm.grid.n_free)
    Ps, us = ca.SX.sym("P", fm.grid.n_free), ca.SX.sym("u", 14)
    Rs = fm.f_res_smooth(Ps, us)
    jac = ca.Function("j", [Ps, us], [ca.jacobian(Rs, Ps), ca.jacobian(Rs, us)])
    JP, Ju = (np.asarray(v.full()) for v in jac(P, u))
    res = lambda P_, u_: np.asarray(fm.f_res_smooth(P_, u_)).ravel()  # noqa: E731
    hP = 1e-6
    JP_fd = np.column_stack([(res(P + hP * e, u) - res(P - hP * e, u)) / (2 * hP) for e in np.eye(P.size)])
    assert np.max(np.abs(JP - JP_fd)) < 1e-6 * np.max(np.abs(JP))
    for k in (0, 1, 2, 3, 4, 8, 11, 12, 13):   # x, y, xdot, ydot, omega_a, mu, R, L, c
        hk = 1e-6 * max(abs(u[k]), C if k < 2 else 1e-3)
        e = np.zeros(14)
        e[k] = hk
        col = (res(P, u + e) - res(P, u - e)) / (2 * hk)
        assert np.max(np.abs(Ju[:, k] - col)) < 1e-6 * max(np.max(np.abs(Ju[:, k])), 1e-300), k


# --------------------------------------------------------------------------- symmetry
def test_half_domain_equals_full_domain():
    """Symmetric film solved on the half domain and on the whole film: same outputs (1e-10
    relative: both solve the same discrete equations up to round-off) and a mirror-symmetric
    pressure field."""
    geom = FilmGeometry(R, R, C, Groove(1e-3))
    half = FilmModel(geom, (24, 11))
    full = FilmModel(geom, (24, 11), symmetric=False)
    assert half.grid.half and not full.grid.half
    kw = dict(x=0.6 * C, y=0.1 * C, omega_a=OMEGA, mu=MU, p_feed=3e4)
    sh, sf = half.solve(**kw), full.solve(**kw)
    scale = np.abs(sf._out) + 1e-30
    for name, a, b, sc in zip(OUTPUTS, sh._out, sf._out, scale):
        if name == "theta_pmax":
            continue  # equal maxima on mirrored nodes: same angle, checked below
        assert abs(a - b) <= 1e-10 * max(sc, abs(sf["force_x_N"]) * 0 + sc), name
    assert abs(sh["theta_pmax_rad"] - sf["theta_pmax_rad"]) < 1e-12
    p = sf.pressure
    assert np.max(np.abs(p - p[:, ::-1])) < 1e-10 * p.max()
    assert np.max(np.abs(sh.pressure - p)) < 1e-10 * p.max()


def test_mirrored_squeeze_gives_mirrored_force():
    """Non-rotating squeeze film: mirroring (y, ydot) -> (-y, -ydot) maps theta -> -theta, which maps
    grid nodes onto nodes, so (Fx, Fy) -> (Fx, -Fy) to round-off (1e-12 relative)."""
    fm = _plain(0.5, (30, 8))
    a = fm.solve(x=0.3 * C, y=0.4 * C, xdot=2e-3, ydot=-3e-3, mu=MU)
    b = fm.solve(x=0.3 * C, y=-0.4 * C, xdot=2e-3, ydot=3e-3, mu=MU)
    F = np.abs(a.force).max()
    assert abs(a["force_x_N"] - b["force_x_N"]) < 1e-12 * F and abs(a["force_y_N"] + b["force_y_N"]) < 1e-12 * F


# --------------------------------------------------------------------------- smoothed vs exact
@pytest.mark.parametrize("eps", [0.08, 0.9])
def test_fischer_burmeister_close_to_exact_complementarity(eps):
    """The smoothed FB solution (delta = 1e-4 of the pressure level) against the exact
    Swift-Stieber solution at light and heavy load.  FB = 0 means a w = delta^2 node by node, so
    the pressure perturbation at cavitated nodes is O(delta^2 / W), about 1e-8 of the level: forces
    measured 2e-10 (eps = 0.08) and 1e-8 (eps = 0.9) apart.  Asked: 0.5%; tested at 1e-6, which
    still leaves two orders of margin and would catch an O(delta) error."""
    fm = _plain(0.5, (36, 10))
    u = fm.inputs(x=eps * C, omega_a=OMEGA, mu=MU)
    ex, sm = fm.solve(u), fm.solve(u, exact=False)
    assert np.linalg.norm(sm.force - ex.force) < 1e-6 * ex.load_capacity_N


# --------------------------------------------------------------------------- rotating frame, holes
def test_rotating_feed_holes_at_phi_equal_holes_placed_at_phi():
    """Holes given in the grid frame with the frame at angle phi (omega_frame = 0) are the same film
    as holes placed at +phi in a fixed grid.  phi is a multiple of the grid spacing so both grids
    mark the same nodes; outputs agree to 1e-10 relative."""
    nt = 30
    phi_deg = 7 * 360.0 / nt
    holes = Holes.equally_spaced(3, 1.5e-3)
    placed = Holes(tuple(a + phi_deg for a in holes.angles_deg), 1.5e-3)
    f_rot = FilmModel(FilmGeometry(R, R, C, holes), (nt, 9))
    f_fix = FilmModel(FilmGeometry(R, R, C, placed), (nt, 9))
    kw = dict(x=0.5 * C, y=-0.2 * C, omega_a=OMEGA, mu=MU, p_feed=5e4)
    a = f_rot.solve(phi=np.deg2rad(phi_deg), **kw)
    b = f_fix.solve(**kw)
    for name in ("force_x_N", "force_y_N", "torque_a_Nm", "flow_supply_m3s", "flow_side0_m3s", "pmax_Pa", "pmean_Pa"):
        va, vb = a[name], b[name]
        assert abs(va - vb) < 1e-10 * abs(vb), name
    assert abs(a["theta_pmax_rad"] - b["theta_pmax_rad"]) < 1e-9


def test_frame_rotation_leaves_featureless_film_unchanged():
    """With no feed the grid frame is arbitrary: a frame turning at omega_frame (angle phi on the
    grid) changes the wedge speed and the squeeze terms seen in that frame, and the two cancel
    (dh/dt|rot = dh/dt|fixed + omega_frame dh/dtheta).  They cancel exactly in the discrete
    equations too, because the volume-change term is the exact integral of dH/dt over the control
    volume, like the Couette fluxes (a midpoint rule for it left a 2e-4 relative difference at 30
    nodes).  Forces agree to 1e-10 relative."""
    fm = _plain(0.5, (30, 8))
    kw = dict(x=0.5 * C, y=0.2 * C, xdot=1e-3, omega_a=OMEGA, mu=MU)
    a = fm.solve(**kw)
    b = fm.solve(phi=2 * np.pi * 4 / 30, omega_frame=0.37 * OMEGA, **kw)
    assert np.max(np.abs(a.force - b.force)) < 1e-10 * a.load_capacity_N


# --------------------------------------------------------------------------- compiled path
def test_compiled_solver_agrees_with_uncompiled(tmp_path, monkeypatch):
    """FilmModel(compiled=True) (C, banded LDL active-set sweeps) against the MX ldl path: pressures
    and outputs to 1e-12 relative (both are direct solves of the same equations on the same set)."""
    pytest.importorskip("ctypes")
    import shutil
    if not (shutil.which("gcc") or shutil.which("cc")):
        pytest.skip("no C compiler")
    monkeypatch.setenv("FRBCAS_CACHE", str(tmp_path))
    geom = FilmGeometry(R, R, C, Groove(2e-3))
    fm = FilmModel(geom, (12, 5))
    fc = FilmModel(geom, (12, 5), compiled=True)
    for eps in (0.2, 0.85):
        u = fm.inputs(x=eps * C, y=0.1 * C, omega_a=OMEGA, mu=MU, p_feed=1e4)
        a, b = fm.solve(u), fc.solve(u)
        assert np.max(np.abs(a.P - b.P)) < 1e-12 * np.max(np.abs(a.P))
        # every output relative to itself (1e-20 absolute only guards exact zeros)
        assert np.all(np.abs(a._out - b._out) <= 1e-12 * np.abs(a._out) + 1e-20)
        assert np.array_equal(a.mask, b.mask)
    assert list(tmp_path.glob("*.so")), "the compiled library is cached on disk"


# --------------------------------------------------------------------------- input checks
def test_bad_inputs_raise_value_errors_naming_the_parameter():
    with pytest.raises(ValueError, match="clearance_m.*> 0"):
        FilmGeometry(R, R, 0.0)
    with pytest.raises(ValueError, match="clearance_m.*< 0.05"):
        FilmGeometry(R, R, 0.1 * R)
    fm = _plain(0.5, (12, 5))
    with pytest.raises(ValueError, match="clearance must be > 0"):
        fm.inputs(clearance=-1e-6, mu=MU)
    with pytest.raises(ValueError, match=r"eccentricity ratio must be in \[0, 1\)"):
        fm.solve(x=C, mu=MU)
    with pytest.raises(ValueError, match="mu must be > 0"):
        fm.solve(x=0.1 * C, mu=0.0)
    with pytest.raises(ValueError, match="mu"):
        fm.solve(x=0.1 * C)          # viscosity not set
    with pytest.raises(ValueError, match="n_theta must be an integer >= 8"):
        _plain(0.5, (4, 5))
    with pytest.raises(ValueError, match="n_z must be an integer >= 3"):
        _plain(0.5, (12, 2))
    with pytest.raises(ValueError, match="feed region outside the film"):
        FilmModel(FilmGeometry(R, R, C, Groove(2e-3, position=0.02)), (12, 5))
    with pytest.raises(ValueError, match="feed region outside the film"):
        FilmModel(FilmGeometry(R, R, C, Holes((0.0,), 2e-3, position=0.99)), (12, 5))
    with pytest.raises(ValueError, match="unknown film input"):
        fm.inputs(speed=1.0)


def test_film_at_rest_without_feed_has_no_pressure():
    # no speed, no squeeze, no feed: the exact Swift-Stieber solution is P = 0 (every node a tie
    # of P = P_cav and W = 0); the active-set iteration must not cycle on the ties
    fm = FilmModel(FilmGeometry(0.0072, 0.0085, 18.5e-6), (30, 10))
    s = fm.solve(x=6e-6, mu=0.008)
    assert s.load_capacity_N == 0.0 and s["pmax_Pa"] == 0.0


@pytest.fixture(scope="module")
def default_frb_films():
    """The inner (80x21, ring feed holes) and outer (32x9, groove) films of the Table 1 turbine
    bearing at the coupled model's default grids, Gumbel as in the time domain."""
    from frbcas.config import load_preset
    from frbcas.ring import FloatingRingBearing
    from frbcas.system import DEFAULT_INNER_GRID, DEFAULT_OUTER_GRID
    tc = load_preset("table1")
    brg = FloatingRingBearing.build(tc.bearings[0], tc.oil, inner_grid=DEFAULT_INNER_GRID,
                                    outer_grid=DEFAULT_OUTER_GRID)
    return tc, brg


def _film_states(brg, tc):
    """Input vectors of both films at eccentric, moving states with a turning ring (feed holes at
    several angles): (inner u, outer u) pairs."""
    rng = np.random.default_rng(7)
    ci, co = brg.inner.geometry.clearance_m, brg.outer.geometry.clearance_m
    om = 110000 * np.pi / 30
    out = []
    for eps_i, eps_o, phi in ((0.3, 0.5, 0.0), (0.75, 0.2, 0.4), (0.05, 0.85, 2.9)):
        a, b = rng.uniform(0, 2 * np.pi, 2)
        vj, vr = rng.normal(size=2) * 0.05 * om * ci, rng.normal(size=2) * 0.05 * om * co
        ring = (eps_o * co * np.cos(b), eps_o * co * np.sin(b), vr[0], vr[1])
        jour = (ring[0] + eps_i * ci * np.cos(a), ring[1] + eps_i * ci * np.sin(a), ring[2] + vj[0], ring[3] + vj[1])
        out.append(brg.film_inputs(jour, ring, om, 0.3 * om, phi, tc.oil.supply_pressure_Pa))
    return out


def _output_scale(y):
    """A magnitude per output for relative comparisons: forces by the load, torques by the larger
    torque, the flows (and flow_cavity, zero to round-off for Gumbel) by the supply flow."""
    s = np.abs(np.asarray(y, float)).copy()
    i = {n: k for k, n in enumerate(OUTPUTS)}
    s[[i["force_x"], i["force_y"]]] = np.hypot(y[i["force_x"]], y[i["force_y"]])
    s[[i["torque_a"], i["torque_b"]]] = max(abs(y[i["torque_a"]]), abs(y[i["torque_b"]]))
    for n in ("flow_supply", "flow_side0", "flow_side1", "flow_cavity"):
        s[i[n]] = max(abs(y[i["flow_supply"]]), abs(y[i["flow_side0"]]))
    return np.where(s > 0, s, 1.0)


def test_loop_form_equals_banded_ldl_and_scipy_on_the_default_grids(default_frb_films):
    """The loop form of the eliminated film (MX vectors, sparse LDL^T) against the SX banded LDL^T
    and against scipy's sparse LU of the same assembled system followed by the smooth outputs:
    three solvers of the same linear system, so equal to round-off (1e-12 of each output's
    magnitude); and its assembly (A and b
    from constant maps of the conductances) equals the SX assembly by AD to 1e-13."""
    import scipy.sparse as sps
    import scipy.sparse.linalg as spla
    from frbcas.reynolds import discretise
    tc, brg = default_frb_films
    for u_pair in _film_states(brg, tc):
        for film, u in zip((brg.inner, brg.outer), u_pair):
            y_loop = np.asarray(film.f_outputs_loop(u)).ravel()
            y_band = np.asarray(film.f_outputs_eliminated(u)).ravel()
            A, b = film.f_assemble(u)
            P = spla.spsolve(sps.csc_matrix(A), np.asarray(b).ravel())
            y_sp = np.asarray(film.f_outputs_smooth(P, u)).ravel()
            # the flows are net sums of nodal flux balances much larger than the net flow: 1e-10 of
            # the supply flow (measured: up to 3e-12 between the banded LDL^T and scipy, too)
            tol = np.where(np.isin(OUTPUTS, ["flow_supply", "flow_side0", "flow_side1", "flow_cavity"]), 1e-10, 1e-12)
            s = _output_scale(y_sp)
            assert np.all(np.abs(y_loop - y_band) / s < tol), film.grid.describe()
            assert np.all(np.abs(y_loop - y_sp) / s < tol), film.grid.describe()
            d = discretise(film.grid, film.omega_ref, sym=ca.MX)
            A_m, b_m = ca.Function("asm_mx", [d.u], [d.A, d.b])(u)
            assert A_m.sparsity() == A.sparsity()
            assert np.max(np.abs((A_m - A).nonzeros())) < 1e-13 * np.max(np.abs(A.nonzeros()))
            assert np.max(np.abs(np.asarray(b_m - b))) < 1e-13 * np.max(np.abs(np.asarray(b)))
    from frbcas.grid import FEED
    assert isinstance(brg.inner.grid.feed, Holes) and (brg.inner.grid.status == FEED).any()
