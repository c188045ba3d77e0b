"""Feed grooves and holes on the film grid, and the film integrals on the lands.

The checks compare with results the film code does not produce: two separate plain lands, the
Petroff torque of the lands, the film's angular-momentum balance, and grid convergence on the
geometry the turbocharger uses (the Table 1 bearings' groove-fed outer and hole-fed inner films).
"""

import numpy as np
import pytest

from frbcas.config import load_preset
from frbcas.film import FilmGeometry, FilmModel
from frbcas.grid import FilmGrid, Groove, Holes, NoFeed
from frbcas.ring import film_geometry

R, C, MU = 0.011, 40e-6, 0.012
OMEGA = 2 * np.pi * 110000 / 60 * 0.28


@pytest.mark.parametrize("n_z", [9, 17])
def test_groove_at_ambient_pressure_is_two_separate_lands(n_z):
    """A centred groove held at ambient pressure splits the film into two independent plain lands:
    load, torques and power equal twice those of one plain film of the land's length with ambient
    sides on the same mesh (to round-off).  A groove smeared over grid rows, or shear counted over
    the groove, fails this by tens of per cent."""
    L, w = 10.2e-3, 2e-3
    land = 0.5 * (L - w)
    fed = FilmModel(FilmGeometry(R, L, C, Groove(w)), (32, n_z), cavitation="gumbel")
    n_land = (n_z - 1) // 2          # axial intervals of each land
    plain = FilmModel(FilmGeometry(R, land, C), FilmGrid(32, n_land + 1, NoFeed(), R, land, symmetric=False),
                      cavitation="gumbel")
    kw = dict(x=0.4 * C, y=-0.1 * C, xdot=0.2, ydot=0.1, omega_a=OMEGA, mu=MU, p_feed=0.0, p_cav=0.0)
    a = fed.solve(**kw)
    b = plain.solve(**{**kw, "length": land})
    assert np.allclose(a.force, 2 * b.force, rtol=1e-10, atol=1e-10 * a.load_capacity_N)
    for k in ("torque_a_Nm", "torque_b_Nm", "power_W"):
        assert a[k] == pytest.approx(2 * b[k], rel=1e-10)
    # side leakage of the fed film = what the plain lands lose through their outer sides
    assert a["flow_side0_m3s"] == pytest.approx(b["flow_side0_m3s"], rel=1e-9)


@pytest.mark.parametrize("feed", [Groove(2e-3), Groove(2e-3, depth_m=0.5e-3), Holes.equally_spaced(4, 1.5e-3)])
def test_concentric_petroff_torque_on_the_lands(feed):
    """Concentric film, no pressure gradient (p_feed = 0): the torque is Petroff's
    mu U 2 pi R^2 A_land / (2 pi R c) on the land area only, plus mu U / (c + depth) over a groove of
    finite depth; exact on every grid (the integrand is constant)."""
    L = 10.2e-3
    fm = FilmModel(FilmGeometry(R, L, C, feed), (24, 9), cavitation="gumbel")
    s = fm.solve(omega_a=OMEGA, mu=MU, p_feed=0.0)
    U = OMEGA * R
    if isinstance(feed, Groove):
        land_area = 2 * np.pi * R * (L - feed.width_m)
        groove = 0.0 if not np.isfinite(feed.depth_m) else MU * U / (C + feed.depth_m) * 2 * np.pi * R * feed.width_m * R
    else:
        land_area = 2 * np.pi * R * L - len(feed.angles_deg) * np.pi * feed.diameter_m ** 2 / 4
        groove = 0.0
    petroff = MU * U / C * land_area * R + groove
    assert -s["torque_a_Nm"] == pytest.approx(petroff, rel=1e-12)
    assert s["torque_b_Nm"] == pytest.approx(petroff, rel=1e-12)


@pytest.mark.parametrize("feed", [NoFeed(), Groove(2e-3), Groove(2e-3, 0.35), Holes.equally_spaced(4, 1.5e-3)])
def test_moment_balance_of_the_film(feed):
    """The film carries no net moment: T_a + T_b + (x F_y - y F_x) = 0 (the pressure's moment about
    the outer centre balances the two shear torques).  Holds on the grid to round-off, with squeeze,
    a rotating grid frame and a cavitated (Gumbel) film."""
    L = 10.2e-3
    fm = FilmModel(FilmGeometry(R, L, C, feed), (32, 9), cavitation="gumbel")
    s = fm.solve(x=0.5 * C, y=-0.3 * C, xdot=0.3, ydot=-0.5, omega_a=OMEGA, omega_b=0.2 * OMEGA, phi=0.7,
                 omega_frame=0.2 * OMEGA, mu=MU, p_feed=2e5, p_cav=0.0)
    x, y = s.u[0], s.u[1]
    assert abs(s["torque_a_Nm"] + s["torque_b_Nm"] + x * s["force_y_N"] - y * s["force_x_N"]) < 1e-12 * abs(s["torque_a_Nm"])
    assert abs(x * s["force_y_N"] - y * s["force_x_N"]) > 1e-3 * abs(s["torque_a_Nm"])   # the balance is not trivial


def _table1_films():
    tc = load_preset("table1")
    b = tc.bearings[1]
    return film_geometry(b, "outer"), film_geometry(b, "inner")


@pytest.mark.parametrize("eps", [0.3, 0.7])
def test_default_grid_converged_on_the_table1_outer_film(eps):
    """Grid convergence on the product's groove-fed outer film (regression of the convergence
    study): the coupled default grid 32 x 9 against 128 x 65 (within 0.03 % of 128 x 129).  Load
    within 1 % (measured 0.3 / 0.4 %), attitude within 1 deg, supply flow within 0.5 %, torques within
    0.3 %.  Ring speed ratio 0.25 at 110,000 rpm, 3 bar."""
    go, _ = _table1_films()
    w = 2 * np.pi * 110000 / 60
    kw = dict(x=eps * go.clearance_m, omega_a=0.25 * w, mu=MU, p_feed=3e5, p_cav=0.0)
    coarse = FilmModel(go, (32, 9), cavitation="gumbel").solve(**kw)
    fine = FilmModel(go, (128, 65), cavitation="gumbel").solve(**kw)
    assert coarse.load_capacity_N == pytest.approx(fine.load_capacity_N, rel=0.01)
    assert abs(coarse.attitude_deg - fine.attitude_deg) < 1.0
    assert coarse["flow_supply_m3s"] == pytest.approx(fine["flow_supply_m3s"], rel=0.005)
    assert coarse["torque_a_Nm"] == pytest.approx(fine["torque_a_Nm"], rel=3e-3)


@pytest.mark.parametrize("p_feed", [1e5, 0.0])
def test_hole_fed_inner_film_converges_with_the_grid(p_feed):
    """The hole-fed inner film converges more slowly (the square feed patches have re-entrant
    corners; observed order about 1.5): with the four holes in the pressure zone, eps = 0.4, the load
    is 6.2 % / 2.1 % / 0.6 % below the 256 x 129 value at 32 x 9 / 64 x 17 / 128 x 65 (measured).  The
    test checks that refining by 2 in both directions cuts the load error by more than 2.5 and that
    32 x 9 is within 7 % (a regression bound on the documented default-grid error); torques, which do
    not depend on the pressure field's detail near the holes, within 0.1 %."""
    _, gi = _table1_films()
    w = 2 * np.pi * 110000 / 60
    kw = dict(x=0.4 * gi.clearance_m, omega_a=w, omega_b=0.25 * w, mu=MU, p_feed=p_feed, p_cav=0.0)
    s = [FilmModel(gi, g, cavitation="gumbel").solve(**kw) for g in [(32, 9), (64, 17), (128, 33)]]
    e1, e2 = s[1].load_capacity_N - s[0].load_capacity_N, s[2].load_capacity_N - s[1].load_capacity_N
    assert e1 > 0 and e2 > 0 and e1 / e2 > 2.5
    assert s[0].load_capacity_N == pytest.approx(s[2].load_capacity_N, rel=0.07)
    assert s[0]["torque_a_Nm"] == pytest.approx(s[2]["torque_a_Nm"], rel=1e-3)
