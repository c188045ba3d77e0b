"""Plain bearing characteristics: scale independence, short-bearing limit, Petroff, Raimondi & Boyd."""

import numpy as np
import pytest

from frbcas.plain import (petroff_friction_variable, plain_bearing_characteristics, short_bearing_ocvirk)

FIELDS = ("sommerfeld", "attitude_deg", "friction_variable", "flow_variable", "side_flow_ratio", "pressure_ratio")


def test_results_do_not_depend_on_the_dimensional_values_used():
    """Two evaluations with R, c, mu, N differing by factors 2-40: the dimensionless results agree
    to 1e-9 relative (the discrete equations are identical after scaling; the difference is
    round-off, ~1e-13 measured)."""
    a = plain_bearing_characteristics(0.5, [0.3, 0.7], n_theta=24, n_z=8)
    b = plain_bearing_characteristics(0.5, [0.3, 0.7], n_theta=24, n_z=8, radius_m=0.007, clearance_m=12e-6,
                                      viscosity_pa_s=0.9, speed_rev_s=2000.0)
    for f in FIELDS:
        assert np.allclose(getattr(a, f), getattr(b, f), rtol=1e-9, atol=0), f


def test_array_eccentricities_match_scalar_calls():
    arr = plain_bearing_characteristics(1.0, np.array([0.2, 0.6]), n_theta=24, n_z=8)
    for k, e in enumerate((0.2, 0.6)):
        one = plain_bearing_characteristics(1.0, e, n_theta=24, n_z=8)
        for f in FIELDS:
            assert getattr(one, f)[0] == pytest.approx(getattr(arr, f)[k], rel=1e-13), f
    assert arr.grid == (24, 8) and arr.cavitation == "reynolds"


@pytest.mark.parametrize("eps", [0.3, 0.6])
def test_short_bearing_limit_ocvirk(eps):
    """Guembel film at L/D = 1/16 against Ocvirk's short bearing.  Measured on 96 x 17 nodes:
    S +0.7% / +1.2%, attitude +0.09 / +0.20 deg at eps = 0.3 / 0.6 (short-bearing theory neglects
    circumferential pressure flow, an O((L/D)^2) error that grows with eps; the axial trapezoid
    integral adds ~0.4%).  Tolerance 2% on S and attitude as asked.  The error must also fall from
    L/D = 1/8 to 1/16 (the limit is approached, not matched by chance)."""
    ld = 1 / 16
    r = plain_bearing_characteristics(ld, eps, n_theta=96, n_z=17, cavitation="gumbel")
    o = short_bearing_ocvirk(eps, ld)
    err = abs(r.sommerfeld[0] / o["sommerfeld"] - 1)
    assert err < 0.02
    assert abs(r.attitude_deg[0] / o["attitude_deg"] - 1) < 0.02
    r8 = plain_bearing_characteristics(1 / 8, eps, n_theta=96, n_z=17, cavitation="gumbel")
    err8 = abs(r8.sommerfeld[0] / short_bearing_ocvirk(eps, 1 / 8)["sommerfeld"] - 1)
    assert err < err8


@pytest.mark.parametrize("ld", [0.25, 1.0])
def test_petroff_friction_at_small_eccentricity(ld):
    """(R/c) f = 2 pi^2 S for a concentric journal (Petroff).  At eps = 0.01 the full-film Couette
    shear differs from Petroff by the factor 1/sqrt(1 - eps^2) - 1 = 5e-5 and the pressure-gradient
    shear by O(eps^2); the nodal sum of 1/H is spectrally accurate.  The load cancels from the ratio,
    so a coarse grid suffices.  Tolerance 0.5% as asked (measured 5e-5 / 7e-5)."""
    r = plain_bearing_characteristics(ld, 0.01, n_theta=24, n_z=8)
    assert r.friction_variable[0] / petroff_friction_variable(r.sommerfeld[0]) == pytest.approx(1.0, rel=5e-3)


def test_pressurized_shear_convention_gives_less_friction():
    """Dropping the Couette shear of the cavitated zone lowers (R/c) f; the difference grows with the
    cavitated share of the film.  Both conventions share the load (same pressure solve)."""
    full = plain_bearing_characteristics(1.0, [0.3, 0.8], n_theta=24, n_z=8)
    pres = plain_bearing_characteristics(1.0, [0.3, 0.8], n_theta=24, n_z=8, friction_convention="pressurized")
    assert np.allclose(full.sommerfeld, pres.sommerfeld, rtol=1e-13)
    assert np.all(pres.friction_variable < 0.8 * full.friction_variable)


# Raimondi & Boyd (1958) L/D = 1, full bearing, Reynolds condition (as reproduced in Shigley).
RB_LD1 = {  # eps: (S, phi_deg, (R/c) f, Q/(RcNL), Qs/Q, P/pmax)
    0.4: (0.264, 63.10, 5.79, 3.99, 0.497, 0.484),
    0.6: (0.121, 50.58, 3.22, 4.33, 0.680, 0.415),
    0.8: (0.0446, 36.24, 1.70, 4.62, 0.842, 0.313),
}


def test_against_raimondi_boyd_l_over_d_1():
    """Default grid (48 x 12) against the Raimondi & Boyd table at L/D = 1.  Measured: S within 1.6%,
    (R/c) f within 1.8%, P/pmax within 1.8%, attitude 0.6-2.1 deg above the table.  Tolerances:
    3% (S, friction, P/pmax): the default grid's own error (about 1%, grid study) plus the
    table's (three figures from a coarse 1958 relaxation solution).  Attitude within 3 deg: the
    complementarity (variational) Swift-Stieber solution lets the film start where the complementarity
    puts it, while Raimondi & Boyd fixed p = 0 at the maximum film thickness; that shifts the pressure
    zone and raises the attitude by 1-2 deg (more at eps < 0.4, e.g. +4 deg at 0.1), so attitude is not
    a tight check of this model against that table."""
    eps = np.array(sorted(RB_LD1))
    r = plain_bearing_characteristics(1.0, eps)
    ref = np.array([RB_LD1[e] for e in eps])
    assert np.all(np.abs(r.sommerfeld / ref[:, 0] - 1) < 0.03)
    assert np.all(np.abs(r.friction_variable / ref[:, 2] - 1) < 0.03)
    assert np.all(np.abs(r.pressure_ratio / ref[:, 5] - 1) < 0.03)
    assert np.all(np.abs(r.attitude_deg - ref[:, 1]) < 3.0)


def test_side_flow_ratio_against_raimondi_boyd_on_a_fine_grid():
    """Side-flow ratio Q_s/Q at L/D = 1, eps = 0.6 on a fine grid (96 x 33) against Raimondi & Boyd's
    0.680.  Measured 0.691 (+1.6%); on the default 48 x 12 grid 0.645 (-5%): the side leakage, a
    pressure gradient at the edge, converges slowly.  Tolerance 3% on the fine grid (its own error,
    about 1.5% by the 48x12 -> 96x33 trend, plus the table's three figures).  The flow variable Q/(RcNL)
    itself is not compared: Raimondi & Boyd fixed p = 0 at the maximum film thickness, where this
    model's Q is taken, and that inlet condition changes Q by 5-8%."""
    r = plain_bearing_characteristics(1.0, [0.6], n_theta=96, n_z=33)
    assert abs(r.side_flow_ratio[0] / RB_LD1[0.6][4] - 1) < 0.03


def test_bad_arguments_raise_value_errors():
    with pytest.raises(ValueError, match=r"eccentricity must be in \(0, 1\)"):
        plain_bearing_characteristics(1.0, 1.0)
    with pytest.raises(ValueError, match=r"eccentricity must be in \(0, 1\)"):
        plain_bearing_characteristics(1.0, [0.5, -0.1])
    with pytest.raises(ValueError, match=r"l_over_d must be in \(0, 20\]"):
        plain_bearing_characteristics(0.0, 0.5)
    with pytest.raises(ValueError, match="friction_convention must be 'full' or 'pressurized'"):
        plain_bearing_characteristics(1.0, 0.5, friction_convention="half")
    with pytest.raises(ValueError, match="cavitation must be one of"):
        plain_bearing_characteristics(1.0, 0.5, cavitation="jfo")
    with pytest.raises(ValueError, match="viscosity_pa_s must be a finite number > 0"):
        plain_bearing_characteristics(1.0, 0.5, viscosity_pa_s=-1.0)
    with pytest.raises(ValueError, match="n_theta must be an integer >= 8"):
        plain_bearing_characteristics(1.0, 0.5, n_theta=6)
