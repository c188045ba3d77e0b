"""Film maps (frbcas.filmmap): the tabulated Gumbel films against their FD source films.

The default tests use coarse maps of coarse source films (built in seconds, cached in the test
cache); the full-resolution maps of the default turbocharger are checked under ``--runslow``
(accuracy on the default run's states and the transient against the FD transient)."""

from __future__ import annotations

import math
import warnings

import casadi as ca
import numpy as np
import pytest

from frbcas.solvers import IDASSolver
from frbcas import scaling
from frbcas.config import load_preset
from frbcas.film import FilmModel
from frbcas.filmmap import EPS_MAX, MapFilm, MapRangeWarning, MapResolution, map_key
from frbcas.reynolds import IDX, OUT, grid_frame_kinematics
from frbcas.ring import film_geometry

TC = load_preset("table1")
G_IN = film_geometry(TC.bearings[0], "inner")
G_OUT = film_geometry(TC.bearings[0], "outer")
#: coarse but representative: the outer film on its transient grid, the inner on a 40-angle grid
#: (hole edges on grid lines), maps a third of the default resolution in each direction
SRC_IN, RES_IN = (40, 11), (16, 24, 12, 6)
SRC_OUT, RES_OUT = (32, 9), (20, 24, 16)


@pytest.fixture(scope="module")
def maps():
    return {"inner": (MapFilm(G_IN, source_grid=SRC_IN, resolution=RES_IN, progress=False),
                      FilmModel(G_IN, SRC_IN, cavitation="gumbel")),
            "outer": (MapFilm(G_OUT, source_grid=SRC_OUT, resolution=RES_OUT, progress=False),
                      FilmModel(G_OUT, SRC_OUT, cavitation="gumbel"))}


def random_inputs(film, which, rng, eps_max=0.9):
    """A random state in the operating box of the Table 1 films: eccentricity up to ``eps_max``,
    journal and ring speeds up to 115,000 and 40,000 rpm, whirl and squeeze velocities up to the
    journal's surface speed times the clearance ratio, viscosity 3-30 mPa s, feed 0-5 bar; the
    inner film's grid frame turning with the ring at a random angle."""
    c = film.geometry.clearance_m
    eps, ang = rng.uniform(0, eps_max), rng.uniform(-np.pi, np.pi)
    om_a = rng.uniform(0, 12000)
    om_b = rng.uniform(0, 4000) if which == "inner" else 0.0
    vel = rng.normal(size=2) * 0.3 * c * om_a * rng.uniform(0, 1)
    kw = dict(x=eps * c * np.cos(ang), y=eps * c * np.sin(ang), xdot=vel[0], ydot=vel[1], omega_a=om_a,
              omega_b=om_b, mu=rng.uniform(0.003, 0.03), p_feed=rng.uniform(0, 5e5))
    if which == "inner":
        kw.update(phi=rng.uniform(-10, 10), omega_frame=om_b)
    return film.inputs(**kw)


def force_scale(u, omega_ref):
    """p_ref R^2 D / (1 - eps^2)^(3/2) of the state ``u``: the scale of the map (its table holds the
    force over this scale), which grows with the eccentricity as the film's forces do."""
    xg, yg, xgd, ygd, om, _, _ = (float(v) for v in grid_frame_kinematics(ca.DM(u)))
    c, R = u[IDX["clearance"]], u[IDX["radius"]]
    e = math.hypot(xg, yg)
    vr, vt = (xg * xgd + yg * ygd) / e, (xg * ygd - yg * xgd) / e
    va, vb = (om * e / c - vt / c) / omega_ref, -vr / (c * omega_ref)
    p_ref = scaling.pressure_scale(u[IDX["mu"]], omega_ref, R, c)
    pf = u[IDX["p_feed"]] / p_ref
    return p_ref * R * R * math.sqrt(va * va + vb * vb + pf * pf) / (1 - (e / c) ** 2) ** 1.5


def compare(m, f, U):
    """Errors of the map against its source film at the states U: force (relative to the force
    and to the scale), torques, power and flows (relative)."""
    rows = []
    for u in U:
        y = np.asarray(f.f_outputs_smooth(f.f_pressure_linear(u), u)).ravel()
        ym = np.asarray(m.f_outputs(u)).ravel()
        d = math.hypot(*(ym[:2] - y[:2]))
        rows.append((d / math.hypot(*y[:2]), d / force_scale(u, m.omega_ref),
                     max(abs(ym[2] / y[2] - 1), abs(ym[3] / y[3] - 1)), abs(ym[4] / y[4] - 1),
                     abs(ym[5] - y[5]) / max(abs(y[5]), 1e-30)))
    return np.array(rows)


def test_resolution_and_source_validated():
    with pytest.raises(ValueError, match=r"n_eps must be an integer in \[8, 96\]"):
        MapResolution(4, 24, 16)
    with pytest.raises(ValueError, match=r"n_phase must be an integer in \[4, 48\]"):
        MapResolution(16, 24, 16, 100)
    with pytest.raises(ValueError, match="resolution must be"):
        MapFilm(G_OUT, source_grid=SRC_OUT, resolution=(16, 24), progress=False)
    with pytest.raises(ValueError, match="source_grid"):
        MapFilm(G_OUT, source_grid=32, resolution=RES_OUT, progress=False)


def test_map_interpolates_its_samples(maps):
    """At the table's nodes the spline returns the sampled source outputs (the coefficient layout
    of CasADi's B-spline and the periodic fits)."""
    for which, (m, _) in maps.items():
        s = m.samples
        axes = [s["xi"], s["psi"], s["chi"]] + ([s["phase"]] if which == "inner" else [])
        rng = np.random.default_rng(3)
        for _ in range(20):
            idx = [int(rng.integers(1, a.size - 1)) for a in axes]
            pt = [a[i] for a, i in zip(axes, idx)]
            val = np.asarray(m.f_force_table(ca.DM(pt))).ravel()
            assert np.allclose(val, s["force"][tuple(idx)], rtol=1e-9, atol=1e-12 * np.abs(s["force"]).max())


def test_periodic_across_psi_and_hole_pitch(maps):
    """The splines are periodic: the same value and slope at psi = -pi and pi, and at hole phase 0
    and one pitch."""
    m, _ = maps["inner"]
    pitch = m.pattern[1]
    x = ca.MX.sym("x", 4)
    f = ca.Function("f", [x], [m.f_force_table(x), ca.jacobian(m.f_force_table(x), x)])
    for base in ([0.7, 0.3, 0.2, 0.4], [2.0, -1.0, 0.8, 0.9]):
        a, b = list(base), list(base)
        a[1], b[1] = -np.pi, np.pi - 1e-12
        (va, ja), (vb, jb) = (tuple(np.asarray(v) for v in f(pt)) for pt in (a, b))
        assert np.allclose(va, vb, atol=1e-9) and np.allclose(ja, jb, atol=1e-6)
        a, b = list(base), list(base)
        a[3], b[3] = 0.0, pitch - 1e-12
        (va, ja), (vb, jb) = (tuple(np.asarray(v) for v in f(pt)) for pt in (a, b))
        assert np.allclose(va, vb, atol=1e-9) and np.allclose(ja, jb, atol=1e-6)
    # and through the film: a state turned by one hole pitch in the grid frame gives the same force
    u = maps["inner"][1].inputs(x=0.4 * G_IN.clearance_m, y=0.1 * G_IN.clearance_m, omega_a=9000, mu=0.01,
                                p_feed=2e5, phi=0.3)
    u2 = u.copy()
    u2[IDX["phi"]] += pitch
    r = np.array([[math.cos(pitch), -math.sin(pitch)], [math.sin(pitch), math.cos(pitch)]])
    for v in (slice(0, 2), slice(2, 4)):
        u2[v] = r @ u[v]
    y, y2 = (np.asarray(m.f_outputs(v)).ravel() for v in (u, u2))
    assert np.allclose(r @ y[:2], y2[:2], rtol=1e-9)


def test_jacobian_matches_finite_differences(maps):
    """d outputs / d u of the map (CasADi's exact spline derivatives) against central differences
    of the map itself."""
    rng = np.random.default_rng(5)
    for which, (m, f) in maps.items():
        fvj = m.f_value_and_jacobian
        for _ in range(10):
            u = random_inputs(f, which, rng)
            y, J = (np.asarray(v) for v in fvj(u))
            for k in range(8):           # kinematic inputs (x, y, velocities, speeds, frame)
                h = 1e-6 * max(abs(u[k]), 1e-3 * (u[IDX["clearance"]] if k < 2 else 1.0))
                up, um = u.copy(), u.copy()
                up[k] += h
                um[k] -= h
                dn = (np.asarray(m.f_outputs(up)).ravel() - np.asarray(m.f_outputs(um)).ravel()) / (2 * h)
                rows = [OUT[n] for n in ("force_x", "force_y", "torque_a", "torque_b", "power", "flow_supply")]
                scale = np.abs(J[rows, :8]).max(axis=1) * np.abs(u[:8]).max() / max(abs(u[k]), h) + 1e-30
                err = np.abs(J[rows, k] - dn[rows]) / np.maximum(np.abs(J[rows, k]), 1e-6 * scale)
                assert np.all(err < 1e-4), (which, k, err)


def test_no_zero_outside_table(maps):
    """Beyond EPS_MAX the force keeps growing (the (1 - eps^2)^(-3/2) continuation), finite up to
    contact, never the zero of a B-spline outside its knots; solve() warns there."""
    for which, (m, f) in maps.items():
        c = f.geometry.clearance_m
        loads = []
        for eps in (0.9, 0.95, 0.99, EPS_MAX, 0.997, 0.999, 0.9999, 1 - 1e-8):
            u = f.inputs(x=eps * c, omega_a=10000, mu=0.01, p_feed=3e5)
            y = np.asarray(m.f_outputs(u)).ravel()
            assert np.all(np.isfinite(y))
            loads.append(math.hypot(y[0], y[1]))
        assert np.all(np.diff(loads) > 0), loads
        with pytest.warns(MapRangeWarning, match="continued"):
            m.solve(f.inputs(x=0.998 * c, omega_a=10000, mu=0.01, p_feed=3e5))
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            m.solve(f.inputs(x=0.99 * c, omega_a=10000, mu=0.01, p_feed=3e5))


def test_accuracy_on_random_states(maps):
    """1000 random states per film in the operating box (eps <= 0.9): the coarse maps within
    2 % of the scale p_ref R^2 D (1 - eps^2)^(-3/2) at most (median 0.1 %); the torques by the
    moment balance and the exact Couette sum of the source grid."""
    rng = np.random.default_rng(0)
    for which, (m, f) in maps.items():
        U = [random_inputs(f, which, rng) for _ in range(1000)]
        e = compare(m, f, U)
        assert e[:, 1].max() < 2e-2 and np.median(e[:, 1]) < 1e-3, (which, e[:, 1].max(), np.median(e[:, 1]))
        # torques: the map's moment balance exact, its Couette part T_a - T_b equal to the source
        # film's (the sum over the source grid, exact); the pressure part is the mapped force's moment
        for u in U[:50]:
            y = np.asarray(f.f_outputs_smooth(f.f_pressure_linear(u), u)).ravel()
            ym = np.asarray(m.f_outputs(u)).ravel()
            M = u[0] * ym[OUT["force_y"]] - u[1] * ym[OUT["force_x"]]
            T = abs(ym[OUT["torque_a"]]) + abs(M)
            assert abs(ym[OUT["torque_a"]] + ym[OUT["torque_b"]] + M) < 1e-12 * T
            assert abs((ym[2] - ym[3]) - (y[2] - y[3])) < 1e-12 * abs(y[2] - y[3])
            assert abs(ym[OUT["power"]] + ym[2] * u[IDX["omega_a"]] + ym[3] * u[IDX["omega_b"]]) < 1e-12 * abs(ym[4]) + 1e-18


def test_map_is_independent_of_clearance_viscosity_and_speed(maps):
    """The map is non-dimensional: scaling clearance, viscosity and speeds (and the feed with the
    pressure scale) scales the force by the pressure scale (the FD film does the same)."""
    m, f = maps["outer"]
    c = G_OUT.clearance_m
    u = f.inputs(x=0.5 * c, y=0.2 * c, xdot=0.02, omega_a=8000, mu=0.01, p_feed=3e5)
    u2 = u.copy()
    k = 1.3
    u2[[0, 1, 2, 3]] *= k
    u2[IDX["clearance"]] *= k
    u2[IDX["mu"]] *= 0.5
    u2[IDX["omega_a"]] *= 2.0
    u2[[2, 3]] *= 2.0
    s = scaling.pressure_scale(u2[IDX["mu"]], 1.0, 1.0, u2[IDX["clearance"]]) * 2.0 / scaling.pressure_scale(
        u[IDX["mu"]], 1.0, 1.0, u[IDX["clearance"]])
    u2[IDX["p_feed"]] *= s
    y, y2 = (np.asarray(m.f_outputs(v)).ravel() for v in (u, u2))
    assert np.allclose(y2[:2], s * y[:2], rtol=1e-9)
    yf, yf2 = (np.asarray(f.f_outputs_smooth(f.f_pressure_linear(v), v)).ravel() for v in (u, u2))
    assert np.allclose(yf2[:2], s * yf[:2], rtol=1e-6)


def test_cache_and_key(maps, tmp_path, monkeypatch):
    """A second map of the same key loads the table from the disk cache (same outputs); the key
    changes with the source grid and the resolution, not with the clearance."""
    import frbcas.filmmap as fm
    m, f = maps["outer"]
    monkeypatch.setenv("FRBCAS_CACHE", str(tmp_path))
    monkeypatch.setattr(fm, "_LOADED", {})
    a = MapFilm(G_OUT, source_grid=SRC_OUT, resolution=RES_OUT, progress=False)
    assert not a.samples["loaded"] and list((tmp_path / "filmmaps").glob("*.npz"))
    monkeypatch.setattr(fm, "_LOADED", {})
    b = MapFilm(G_OUT, source_grid=SRC_OUT, resolution=RES_OUT, progress=False)
    assert b.samples["loaded"]
    u = f.inputs(x=0.5 * G_OUT.clearance_m, omega_a=9000, mu=0.01, p_feed=3e5)
    assert np.array_equal(np.asarray(a.f_outputs(u)), np.asarray(b.f_outputs(u)))
    res = MapResolution(*RES_OUT)
    k0 = map_key(G_OUT, SRC_OUT, res)
    from dataclasses import replace
    assert map_key(replace(G_OUT, clearance_m=2 * G_OUT.clearance_m), SRC_OUT, res) == k0
    assert map_key(G_OUT, (64, 9), res) != k0
    assert map_key(G_OUT, SRC_OUT, MapResolution(20, 24, 18)) != k0


def test_inputs_outside_the_map_rejected(maps):
    m, f = maps["outer"]
    c = G_OUT.clearance_m
    with pytest.raises(ValueError, match="p_cav = 0"):
        m.solve(f.inputs(x=0.3 * c, omega_a=1e4, mu=0.01, p_cav=-1e4))
    with pytest.raises(ValueError, match="L/R"):
        m.solve(f.inputs(x=0.3 * c, omega_a=1e4, mu=0.01, length=2 * G_OUT.length_m))
    u = ca.SX.sym("u", 14)
    with pytest.raises(ValueError, match="p_cav = 0"):
        m.symbolic_outputs(u)


def test_load_solve_matches_source(maps):
    """The inverse problem on the map: the eccentricity of a given load within the map's accuracy
    of the FD film's."""
    m, f = maps["outer"]
    kw = dict(omega_a=9000, mu=0.01, p_feed=3e5)
    a = m.solve_load(0.0, -200.0, **kw)
    b = f.solve_load(0.0, -200.0, **kw)
    assert abs(a["eps"] - b["eps"]) < 5e-3 * b["eps"]
    # the 32 x 9 source film's force varies by several per cent (about a degree in attitude) with
    # where the line of centres falls between its nodes; the map holds the mean over a node pitch
    assert abs(a.attitude_deg - b.attitude_deg) < 2.0


def test_turbocharger_on_map_films(monkeypatch):
    """TurbochargerModel(film="map"): the equilibrium within 1e-2 clearances of the FD model on the
    maps' source grids (coarse maps here: 4e-3 measured), and a transient runs (right-hand side
    compiled)."""
    import frbcas.filmmap as fm
    from frbcas.integrate import simulate
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel
    monkeypatch.setattr(fm, "INNER_SOURCE_GRID", SRC_IN)
    monkeypatch.setattr(fm, "OUTER_SOURCE_GRID", SRC_OUT)
    monkeypatch.setattr(fm, "INNER_RESOLUTION", MapResolution(*RES_IN))
    monkeypatch.setattr(fm, "OUTER_RESOLUTION", MapResolution(*RES_OUT))
    mm = TurbochargerModel(TC, film="map")
    assert "map films" in mm.describe()
    fd = TurbochargerModel(TC, grid=(SRC_IN, SRC_OUT))
    p = fd.default_parameters()
    xm, xf = equilibrium(mm, p).x, equilibrium(fd, p).x
    assert np.max(np.abs(xm - xf)[:mm.n_q]) < 1e-2
    s = simulate(mm, revolutions=2, x0=xm, outputs_per_rev=8, progress=False)
    assert s.status == "ok" and len(s.t) == 17      # t = 0 and 2 x 8 outputs
    from frbcas.ring import FloatingRingBearing
    with pytest.raises(ValueError, match="cavitation must be 'gumbel'"):
        FloatingRingBearing.build(TC.bearings[0], TC.oil, film="map", cavitation="reynolds")
    with pytest.raises(ValueError, match="map films have no pressure unknowns"):
        TurbochargerModel(TC, film="map", formulation="algebraic")
    # frozen and averaged feed holes: the hole angle is an input of the inner maps (a table axis),
    # so the equilibrium follows the FD film's with the same treatment
    for holes in ("frozen", "averaged"):
        mh = TurbochargerModel(TC, film="map", holes=holes, hole_phi0=0.3)
        fh = TurbochargerModel(TC, grid=(SRC_IN, SRC_OUT), holes=holes, hole_phi0=0.3)
        xa, xb = equilibrium(mh, p).x, equilibrium(fh, p).x
        assert np.max(np.abs(xa - xb)[:mh.n_q]) < 1e-2, holes


# ------------------------------------------------------------------------------ full resolution
def default_run_states(revs=20):
    """The film inputs along the default FD transient (110,000 rpm from the equilibrium, default
    grids): per film a list of u."""
    from frbcas.integrate import simulate
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel
    fd = TurbochargerModel(TC)
    p = fd.default_parameters()
    s = simulate(fd, solver=IDASSolver(compiled=True), revolutions=revs, x0=equilibrium(fd, p).x, outputs_per_rev=24,
                 progress=False)
    x = np.asarray(s.x)
    U = np.stack([np.asarray(fd.f_film_inputs(xi, 0.0, p)) for xi in x])
    return [U[:, :, k] for k in range(U.shape[2])]


@pytest.mark.slow
def test_full_maps_on_default_run_states():
    """The default maps against their source films on the states of the default run (20
    revolutions, 481 states per film): outer within 0.3 % of the force (max), inner within 0.6 %
    (max) and 0.05 % (median); torques, power within 1e-4 and the supply flows within 1e-3
    (relative); and 1000 random states per film within 1 % of the scale p_ref R^2 D (1 - eps^2)^(-3/2)."""
    states = default_run_states()
    rng = np.random.default_rng(0)
    for k, U in enumerate(states):
        which = "inner" if k % 2 == 0 else "outer"
        g = film_geometry(TC.bearings[k // 2], which)
        m = MapFilm(g, progress=False)
        f = FilmModel(g, m.source_grid, cavitation="gumbel")
        e = compare(m, f, U)
        if which == "outer":
            assert e[:, 0].max() < 3e-3, e[:, 0].max()
        else:
            assert e[:, 0].max() < 6e-3 and np.median(e[:, 0]) < 5e-4, (e[:, 0].max(), np.median(e[:, 0]))
        assert e[:, 2].max() < 1e-4 and e[:, 3].max() < 1e-4, (e[:, 2].max(), e[:, 3].max())
        assert e[:, 4].max() < 1e-3, e[:, 4].max()
        er = compare(m, f, [random_inputs(f, which, rng, eps_max=0.8) for _ in range(1000)])
        assert er[:, 1].max() < 1e-2, er[:, 1].max()


def test_every_film_kind_implements_the_interface(maps):
    """FD, short-bearing and map films are FilmKinds (frbcas.filmkind) with the same outputs."""
    from frbcas.filmkind import FilmKind
    from frbcas.short import ShortBearingFilm
    m, f = maps["outer"]
    s = ShortBearingFilm(G_OUT, method="closed")
    u = f.inputs(x=0.4 * G_OUT.clearance_m, omega_a=9000, mu=0.01, p_feed=3e5)
    for film in (f, s, m):
        assert isinstance(film, FilmKind), type(film)
        y, J = film.f_value_and_jacobian(u)
        assert y.shape == (len(OUT), 1) and J.shape == (len(OUT), 14)
        assert film.solve(u).load_capacity_N > 0 and film.describe()


@pytest.mark.slow
def test_map_transient_against_fd_on_the_source_grids():
    """The default transient (110,000 rpm, 10 revolutions of the growing whirl from the
    equilibrium) on map films against FD films on the maps' source grids (80x21 inner, 128x17
    outer).  The model error of the maps -- both runs integrated tightly (rtol 1e-8), so that the
    difference is that of the films, not of the two runs' step sequences -- is no larger than the
    FD run's own integration error at the default tolerance (its change from rtol 1e-5 to 1e-7);
    at the default tolerance the maps' run is as far from the FD run as the two runs' integration
    errors (each of the order of the FD run's own change: the orbit difference within 4x it); the
    maximum eccentricities and the largest film powers within 0.3 %."""
    from frbcas.integrate import simulate
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel
    import frbcas.filmmap as fm
    mm = TurbochargerModel(TC, film="map")
    fd = TurbochargerModel(TC, grid=(fm.INNER_SOURCE_GRID, fm.OUTER_SOURCE_GRID))
    p = fd.default_parameters()
    kw = dict(revolutions=10, outputs_per_rev=24, progress=False)
    xm = equilibrium(mm, p).x
    sm = simulate(mm, solver=IDASSolver(rtol=1e-5, atol=1e-5), x0=xm, **kw)
    sm8 = simulate(mm, solver=IDASSolver(rtol=1e-8, atol=1e-8), x0=xm, **kw)
    x0 = equilibrium(fd, p).x
    sf = simulate(fd, solver=IDASSolver(rtol=1e-5, atol=1e-5, compiled=True), x0=x0, **kw)
    sf7 = simulate(fd, solver=IDASSolver(rtol=1e-7, atol=1e-7, compiled=True), x0=x0, **kw)
    sf8 = simulate(fd, solver=IDASSolver(rtol=1e-8, atol=1e-8, compiled=True), x0=x0, **kw)
    cols = [f"{b}_journal_{a}_m" for b in fd.bearing_names for a in ("x", "y")]
    track = lambda s: np.column_stack([s[c] for c in cols])      # noqa: E731
    c = fd.scales.length
    d_model = np.max(np.abs(track(sm8) - track(sf8))) / c
    d_tol = np.max(np.abs(track(sf7) - track(sf))) / c
    d_default = np.max(np.abs(track(sm) - track(sf))) / c
    assert d_model <= d_tol, (d_model, d_tol)
    assert d_default <= 4 * d_tol, (d_default, d_tol)
    for b in fd.bearing_names:
        for n in (f"{b}_eps_inner", f"{b}_eps_outer", f"{b}_power_inner_W", f"{b}_power_outer_W"):
            assert abs(np.max(sm[n]) / np.max(sf[n]) - 1) < 3e-3, n


@pytest.mark.slow
def test_isothermal_breakdown_and_whirl_on_maps():
    """Fixed film temperatures, the default run to the film breakdown: on map films the breakdown
    within one output spacing of the FD films on the maps' source grids, the whirl frequencies
    (dominant peak of each journal's motion) within 0.3 %."""
    import dataclasses
    import frbcas.filmmap as fm
    from frbcas.integrate import TransientError, simulate
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel
    tci = dataclasses.replace(TC, thermal=dataclasses.replace(TC.thermal, model="isothermal"))
    runs = {}
    for tag, kw in (("map", dict(film="map")), ("fd", dict(grid=(fm.INNER_SOURCE_GRID, fm.OUTER_SOURCE_GRID)))):
        m = TurbochargerModel(tci, **kw)
        p = m.default_parameters()
        try:
            s = simulate(m, solver=IDASSolver(compiled=True), revolutions=40, x0=equilibrium(m, p).x,
                         outputs_per_rev=24, progress=False)
        except TransientError as err:
            s = err.solution
        assert s.status == "film_breakdown"
        runs[tag] = s
    a, b = runs["map"], runs["fd"]
    assert abs(a.t[-1] - b.t[-1]) <= (b.t[1] - b.t[0]) * 1.0001
    for name in ("compressor", "turbine"):
        fa = a.dominant_frequencies(f"{name}_journal_x_m", n=1)[0][0]
        fb = b.dominant_frequencies(f"{name}_journal_x_m", n=1)[0][0]
        assert abs(fa / fb - 1) < 3e-3, (name, fa, fb)
