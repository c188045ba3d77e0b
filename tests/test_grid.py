"""Film grid: node layout, feed regions, half domain, and convergence order of the discretisation."""

import numpy as np
import pytest

from frbcas.film import FilmGeometry, FilmModel
from frbcas.grid import AMBIENT, FEED, FREE, FilmGrid, Groove, Holes, NoFeed

R, C, MU, OMEGA = 0.025, 25e-6, 0.01, 100.0


def test_half_domain_layout_odd_and_even_n_z():
    g = FilmGrid(16, 9, NoFeed(), R, 2 * R)
    assert g.half and g.n_rows == 5 and g.mid_row == 4
    assert np.all(g.status[:, 0] == AMBIENT) and np.all(g.status[:, 1:] == FREE)
    dZ = 1.0 / 8
    assert g.n_free == 16 * 4 and g.dz_cv[-1] == pytest.approx(0.5 * dZ) and g.dz_cv[0] == pytest.approx(0.5 * dZ)
    g = FilmGrid(16, 8, NoFeed(), R, 2 * R)
    assert g.half and g.n_rows == 4 and g.mid_row is None and g.dz_cv[-1] == pytest.approx(1.0 / 7)
    full = FilmGrid(16, 8, NoFeed(), R, 2 * R, symmetric=False)
    assert not full.half and np.all(full.status[:, -1] == AMBIENT) and full.n_free == 16 * 6
    # control volumes tile the film: axial widths add up to L (full) or L/2 (half), areas to 2 pi L
    assert full.dz_cv.sum() == pytest.approx(1.0) and g.dz_cv.sum() == pytest.approx(0.5)
    assert full.cv_area.sum() == pytest.approx(2 * np.pi) and np.allclose(full.land_area, full.cv_area)


def test_full_field_mirrors_the_half_domain():
    g = FilmGrid(8, 7, NoFeed(), R, 2 * R)
    f = np.arange(8 * g.n_rows, dtype=float).reshape(8, g.n_rows)
    ff = g.full_field(f)
    assert ff.shape == (8, 7) and np.array_equal(ff, ff[:, ::-1]) and np.array_equal(ff[:, :4], f)
    assert np.allclose(g.full_zeta(), np.linspace(0, 1, 7))


@pytest.mark.parametrize("n_z", [3, 5, 9, 17, 33])
def test_groove_edges_are_grid_lines_at_any_grid(n_z):
    """A centred groove: the kept half ends on the groove edge (a feed row), no node lies inside
    the groove, and the lands and the land share of the area are exact whatever the grid."""
    L, w = 2 * R, 0.2 * 2 * R
    g = FilmGrid(24, n_z, Groove(w), R, L)
    assert g.half and g.mid_row is None
    assert g.zeta[-1] == pytest.approx(0.5 - 0.5 * w / L, abs=1e-12)
    assert np.all(g.status[:, -1] == FEED) and np.all(g.status[:, :-1] != FEED)
    assert g.dz_cv.sum() == pytest.approx(0.5 - 0.5 * w / L) and g.land_fraction == pytest.approx(1 - w / L)
    # an off-centre groove: full film, two lands of their own lengths, no z face across the groove
    g = FilmGrid(24, n_z + 2, Groove(w, position=0.35), R, L)
    lo, hi = 0.35 - 0.5 * w / L, 0.35 + 0.5 * w / L
    feed_rows = np.nonzero(np.all(g.status == FEED, axis=0))[0]
    assert np.allclose(g.zeta[feed_rows], [lo, hi], atol=1e-12)
    assert not np.any((g.zeta > lo + 1e-9) & (g.zeta < hi - 1e-9))
    jz = np.unique(g.z_faces[:, 1])
    assert feed_rows[0] not in jz and g.dz_cv.sum() == pytest.approx(1 - w / L)


@pytest.mark.parametrize("grid", [(16, 5), (36, 11), (72, 21)])
def test_hole_patches_have_the_hole_area_at_any_grid(grid):
    """Three holes: each a square feed patch of the hole's area with its edges on grid lines; the land
    share of the film is 1 - n pi d^2 / 4 / (2 pi R L) exactly on every grid."""
    L, d = 2 * R, 0.3 * R
    h = Holes.equally_spaced(3, d, first_deg=15.0)
    g = FilmGrid(*grid, h, R, L)
    area = 3 * np.pi * d**2 / 4
    assert g.land_fraction == pytest.approx(1 - area / (2 * np.pi * R * L), rel=1e-12)
    a = 0.5 * d * np.sqrt(np.pi)
    fi, fj = g.nodes_with(FEED)
    ang = np.degrees(g.theta[fi])
    off = np.min([np.abs(((ang - c) + 180) % 360 - 180) for c in (15.0, 135.0, 255.0)], axis=0)
    assert np.all(np.radians(off) * R <= 0.5 * a * (1 + 1e-9))
    assert np.all(np.abs(g.zeta[fj] - 0.5) * L <= 0.5 * a * (1 + 1e-9))
    for c in (15.0, 135.0, 255.0):   # both patch edges are node columns
        for e in (c - np.degrees(0.5 * a / R), c + np.degrees(0.5 * a / R)):
            assert np.min(np.abs(((np.degrees(g.theta) - e) + 180) % 360 - 180)) < 1e-7


def test_grid_errors():
    with pytest.raises(ValueError, match="n_theta must be an integer >= 8"):
        FilmGrid(7, 5)
    with pytest.raises(ValueError, match="n_z must be an integer >= 3"):
        FilmGrid(8, 2)
    with pytest.raises(ValueError, match="symmetric=True needs a feed symmetric"):
        FilmGrid(12, 5, Groove(1e-3, position=0.3), R, 2 * R, symmetric=True)
    with pytest.raises(ValueError, match="feed groove width_m must be > 0"):
        FilmGrid(12, 5, Groove(0.0), R, 2 * R)
    with pytest.raises(ValueError, match="feed holes overlap"):
        FilmGrid(12, 5, Holes.equally_spaced(8, 0.9 * R), R, 2 * R)
    with pytest.raises(ValueError, match="intervals cannot mesh"):
        FilmGrid(8, 5, Holes.equally_spaced(6, 0.1 * R), R, 2 * R)
    with pytest.raises(ValueError, match="depth_m must be > 0"):
        FilmGrid(12, 5, Groove(1e-3, depth_m=0.0), R, 2 * R)
    with pytest.raises(ValueError, match="feed hole count must be >= 1"):
        Holes.equally_spaced(0, 1e-3)


def _full_sommerfeld(grid, eps=0.5, ld=0.5):
    fm = FilmModel(FilmGeometry(R, 2 * R * ld, C), grid, cavitation="gumbel")
    # p_cav far below every pressure: the full (smooth, uncavitated) Sommerfeld film acts
    s = fm.solve(x=eps * C, omega_a=OMEGA, mu=MU, p_cav=-1e12)
    return np.array([s["force_y_N"], s["torque_a_Nm"]])


def test_second_order_convergence_smooth_full_film():
    """Full film (no cavitation), three grids refined by 2 in both directions (16 x 5, 32 x 9,
    64 x 17).  The scheme is second order in dtheta and dz: observed order of the load and the torque
    measured 1.98 / 1.97; required within [1.7, 2.3].  (p_max is a nodal maximum, not a smooth
    function of the grid, so it is not used.)"""
    f = np.array([_full_sommerfeld(g) for g in [(16, 5), (32, 9), (64, 17)]])
    order = np.log2((f[0] - f[1]) / (f[1] - f[2]))
    assert np.all((order > 1.7) & (order < 2.3)), order


@pytest.mark.slow
def test_second_order_convergence_finer_grids():
    """Same study one level finer (32 x 9 to 128 x 33): order closer to 2 (asymptotic range;
    measured 1.995 / 1.993, required within 0.05 of 2)."""
    f = np.array([_full_sommerfeld(g) for g in [(32, 9), (64, 17), (128, 33)]])
    order = np.log2((f[0] - f[1]) / (f[1] - f[2]))
    assert np.all(np.abs(order - 2.0) < 0.05), order


def test_ambient_columns_hold_whole_axial_lines_at_ambient():
    """ambient_columns: every node of the named grid columns is AMBIENT (no unknown), also over a
    feed; duplicates collapse; indices outside [0, n_theta) are rejected with the range."""
    g = FilmGrid(16, 9, NoFeed(), R, 2 * R, ambient_columns=(3, 3, 0))
    assert g.ambient_columns == (0, 3)
    assert np.all(g.status[[0, 3], :] == AMBIENT) and np.all(g.status[1:3, 1:] == FREE)
    assert g.n_free == 14 * 4 and np.all(g.index[[0, 3], :] == -1)
    f = FilmGrid(24, 21, Groove(0.2 * 2 * R), R, 2 * R, ambient_columns=(5,))
    assert np.all(f.status[5] == AMBIENT) and np.any(f.status[6] == FEED)
    with pytest.raises(ValueError, match=r"ambient_columns must be column indices in \[0, n_theta=16\)"):
        FilmGrid(16, 9, NoFeed(), R, 2 * R, ambient_columns=(16,))
    with pytest.raises(ValueError, match="ambient_columns"):
        FilmGrid(16, 9, NoFeed(), R, 2 * R, ambient_columns=(-1,))


def test_ambient_column_follows_the_frame_rotation():
    """An inlet line is a property of the grid frame: the film with the ambient column 0 and the
    frame at phi = pi equals, to round-off, the film with ambient column n/2 and phi = 0 (both put
    the line at theta = pi of the fixed frame), and turning journal and frame together by 1 rad
    turns the force with them (the discrete equations are invariant to a rotation of the frame).
    The line changes the solution (a Swift-Stieber film without it reforms elsewhere)."""
    nt, nz, ecc = 24, 9, 0.5
    L = 2 * R
    a = FilmModel(FilmGeometry(R, L, C), FilmGrid(nt, nz, NoFeed(), R, L, ambient_columns=(0,)))
    b = FilmModel(FilmGeometry(R, L, C), FilmGrid(nt, nz, NoFeed(), R, L, ambient_columns=(nt // 2,)))
    plain = FilmModel(FilmGeometry(R, L, C), (nt, nz))
    sa = a.solve(x=ecc * C, omega_a=OMEGA, mu=MU, phi=np.pi)
    sb = b.solve(x=ecc * C, omega_a=OMEGA, mu=MU, phi=0.0)
    assert np.allclose(sa.force, sb.force, rtol=1e-10, atol=0)
    assert sa["torque_a_Nm"] == pytest.approx(sb["torque_a_Nm"], rel=1e-10)
    rot = 1.0
    sr = a.solve(x=ecc * C * np.cos(rot), y=ecc * C * np.sin(rot), omega_a=OMEGA, mu=MU, phi=np.pi + rot)
    cr, sn = np.cos(rot), np.sin(rot)
    assert np.allclose(sr.force, [cr * sa.force[0] - sn * sa.force[1], sn * sa.force[0] + cr * sa.force[1]],
                       rtol=1e-10, atol=1e-9 * sa.load_capacity_N)
    assert abs(plain.solve(x=ecc * C, omega_a=OMEGA, mu=MU).attitude_deg - sa.attitude_deg) > 1.0
