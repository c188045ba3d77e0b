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
    assert g.n_free == 16 * 4 and g.wz[-1] == 0.5 and g.wz[0] == 0.5
    g = FilmGrid(16, 8, NoFeed(), R, 2 * R)
    assert g.half and g.n_rows == 4 and g.mid_row is None and g.wz[-1] == 1.0
    full = FilmGrid(16, 8, NoFeed(), R, 2 * R, symmetric=False)
    assert not full.half and np.all(full.status[:, -1] == AMBIENT) and full.n_free == 16 * 6
    # control-volume weights of the full film add up to the film length (in units of dZ)
    assert full.wz.sum() == pytest.approx(full.n_z - 1)
    assert 2 * g.wz.sum() == pytest.approx(g.n_z - 1)


def test_full_field_mirrors_the_half_domain():
    g = FilmGrid(8, 7, NoFeed(), R, 2 * R)
    f = np.arange(8 * g.n_rows, dtype=float).reshape(8, g.n_rows)
    ff = g.full_field(f)
    assert ff.shape == (8, 7) and np.array_equal(ff, ff[:, ::-1]) and np.array_equal(ff[:, :4], f)


def test_feed_masks():
    L = 2 * R
    g = FilmGrid(24, 21, Groove(0.2 * L), R, L)
    z = np.linspace(0, 1, 21)[g.rows] * L
    feed_rows = np.nonzero(np.all(g.status == FEED, axis=0))[0]
    assert np.allclose(np.abs(z[feed_rows] - 0.5 * L) <= 0.1 * L + 1e-12, True)
    assert len(feed_rows) == 3  # z/L = 0.4, 0.45, 0.5 on the kept half
    # a groove narrower than the axial spacing still takes the nearest row
    g = FilmGrid(24, 5, Groove(1e-4), R, L)
    assert np.all(g.status[:, -1] == FEED)
    # three holes: nodes inside each circle on the unrolled surface, one at least per hole
    h = Holes.equally_spaced(3, 0.3 * R, first_deg=15.0)
    g = FilmGrid(36, 11, h, R, L)
    fi, fj = g.nodes_with(FEED)
    assert len(fi) >= 3
    ang = np.degrees(g.theta[fi])
    for a in (15.0, 135.0, 255.0):
        assert np.any(np.abs(((ang - a) + 180) % 360 - 180) <= np.degrees(0.15) + 1e-9)
    # and nothing far from a hole
    d = np.min([np.abs(((ang - a) + 180) % 360 - 180) for a in (15.0, 135.0, 255.0)], axis=0)
    assert np.all(np.radians(d) * R <= 0.15 * R + 1e-12)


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
    with pytest.raises(ValueError, match="feed hole count must be >= 1"):
        Holes.equally_spaced(0, 1e-3)


def _full_sommerfeld(grid, eps=0.5, ld=0.5):
    fm = FilmModel(FilmGeometry(R, 2 * R * ld, C), grid, cavitation="gumbel")
    # p_cav far below every pressure: the full (smooth, uncavitated) Sommerfeld film acts
    s = fm.solve(x=eps * C, omega_a=OMEGA, mu=MU, p_cav=-1e12)
    return np.array([s.force_y, s.torque_a])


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
    assert sa.torque_a == pytest.approx(sb.torque_a, rel=1e-10)
    rot = 1.0
    sr = a.solve(x=ecc * C * np.cos(rot), y=ecc * C * np.sin(rot), omega_a=OMEGA, mu=MU, phi=np.pi + rot)
    cr, sn = np.cos(rot), np.sin(rot)
    assert np.allclose(sr.force, [cr * sa.force[0] - sn * sa.force[1], sn * sa.force[0] + cr * sa.force[1]],
                       rtol=1e-10, atol=1e-9 * sa.load)
    assert abs(plain.solve(x=ecc * C, omega_a=OMEGA, mu=MU).attitude_deg - sa.attitude_deg) > 1.0
