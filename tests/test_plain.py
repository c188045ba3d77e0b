"""Plain bearing characteristics: scale independence, short-bearing limit, Petroff, Raimondi & Boyd."""

import numpy as np
import pytest

from frbcas.reference import raimondi_boyd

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


# Raimondi & Boyd (1958), the full journal bearing's dimensionless table, shipped with its
# citation and column definitions in frbcas/data/raimondi_boyd_1958.csv (frbcas.reference):
# {L/D: {eps: (S, phi (deg), (R/c) f, Q/(RcNL), Qs/Q, P/pmax)}}
RAIMONDI_BOYD = raimondi_boyd()
#: Grid of the table test (n_theta x n_z over the full length), chosen by scripts/raimondi_boyd.py;
#: the default grid of inlet="max_film" (frbcas.plain.max_film_grid) for L/D <= 1.
TEST_GRID = (96, 25)


def test_raimondi_boyd_table_is_self_consistent():
    """Checks of the transcribed table against physics, not against this model: Petroff's law
    (R/c) f -> 2 pi^2 S at small eps (within 2% at eps = 0.1, where the pressure-gradient shear
    adds O(eps^2)); S grows towards the short-bearing (D/L)^2 scaling (S(1/4)/S(1/2) between 2 and
    4.1, larger at small eps); the attitude, Q/(RcNL) and Qs/Q grow monotonically with eps; Q/(RcNL)
    lies between the Couette flow of the mean film, pi, and that of h_max, pi (1 + eps)."""
    for ld, pts in RAIMONDI_BOYD.items():
        eps = np.array(sorted(pts))
        t = np.array([pts[e] for e in eps])
        assert t[0, 2] / petroff_friction_variable(t[0, 0]) == pytest.approx(1.0, rel=0.02), ld
        assert np.all(np.diff(t[:, 0]) < 0) and np.all(np.diff(t[:, 1]) < 0) and np.all(np.diff(t[:, 2]) < 0)
        assert np.all(np.diff(t[:, 3]) > 0) and np.all(np.diff(t[:, 4]) > 0) and np.all(np.diff(t[:, 5]) < 0)
        assert np.all((t[:, 3] > np.pi) & (t[:, 3] < np.pi * (1 + eps)))
    r = np.array([RAIMONDI_BOYD[0.25][e][0] / RAIMONDI_BOYD[0.5][e][0] for e in sorted(RAIMONDI_BOYD[0.5])])
    assert np.all((r > 2) & (r < 4.1)) and np.all(np.diff(r) < 0)


@pytest.mark.parametrize("ld", [1.0, 0.5, 0.25])
def test_max_film_inlet_reproduces_raimondi_boyd(ld):
    """inlet="max_film" on its default grid (96 x 25) against the whole table (six eccentricities per L/D).

    Tolerances as specified for this comparison: S and (R/c) f within 2%, attitude within 1.5 deg,
    Q/(RcNL) within 3%, Qs/Q within 0.02; P/pmax within 3% (it agrees as well: 2.5% is the largest
    difference of the converged values).  Measured worst differences over the 18 points
    (scripts/raimondi_boyd.py, results/raimondi_boyd.csv): S 1.1% (L/D = 1, eps = 0.4, where the
    converged value is 1.4% below the table and the attitude 0.53 deg below, the largest attitude
    difference), (R/c) f 0.9%, Q 0.1%, Qs/Q 0.002, P/pmax 2.2% (L/D = 1/2, eps = 0.8; converged
    2.5% above the table, 2.1% at L/D = 1: a difference of the 1958 solution, not a grid error).
    The test grid's own error against the Richardson estimate from 96 x 25, 192 x 49 and 384 x 97
    is at most 0.33% in S, 0.27% in (R/c) f, 0.03 deg, 0.03% in Q, 0.0026 in Qs/Q and 0.36% in
    P/pmax, so the test compares the model with the table, not the grid."""
    pts = RAIMONDI_BOYD[ld]
    eps = np.array(sorted(pts))
    ref = np.array([pts[e] for e in eps])
    r = plain_bearing_characteristics(ld, eps, inlet="max_film")  # default grid of this inlet: TEST_GRID
    assert r.inlet == "max_film" and r.grid == TEST_GRID
    np.testing.assert_array_less(np.abs(r.sommerfeld / ref[:, 0] - 1), 0.02)
    np.testing.assert_array_less(np.abs(r.attitude_deg - ref[:, 1]), 1.5)
    np.testing.assert_array_less(np.abs(r.friction_variable / ref[:, 2] - 1), 0.02)
    np.testing.assert_array_less(np.abs(r.flow_variable / ref[:, 3] - 1), 0.03)
    np.testing.assert_array_less(np.abs(r.side_flow_ratio - ref[:, 4]), 0.02)
    np.testing.assert_array_less(np.abs(r.pressure_ratio / ref[:, 5] - 1), 0.03)


@pytest.mark.parametrize("eps", [0.3, 0.8])
def test_max_film_flows_in_the_short_bearing_limit(eps):
    """Short-bearing limit of the flows with the film starting at h_max (independent of the table):
    with no circumferential pressure flow the flow entering at h_max is the Couette flow there,
    Q/(RcNL) = pi (1 + eps), the pressure zone is the converging half 0 < theta < pi, and its side
    leakage is the Couette flow it loses, Qs = U L (h_max - h_min) / 2, so Qs/Q = 2 eps / (1 + eps).
    The neglected circumferential pressure flow is O((L/D)^2): measured at L/D = 1/16 on 192 x 17
    nodes, Q -0.03% / -0.06% and Qs/Q -0.0004 / -0.0004 at eps = 0.3 / 0.8, both about 4 times
    smaller than at L/D = 1/8.  Tolerances 0.5% and 0.005 (about ten times the measured error);
    the errors must fall by more than 3 from L/D = 1/8 to 1/16 (the limit is approached at the
    order of the neglected term, not matched by chance)."""
    errs = []
    for ld in (1 / 8, 1 / 16):
        r = plain_bearing_characteristics(ld, eps, n_theta=192, n_z=17, inlet="max_film")
        errs.append((r.flow_variable[0] / (np.pi * (1 + eps)) - 1, r.side_flow_ratio[0] - 2 * eps / (1 + eps)))
    (q8, s8), (q16, s16) = errs
    assert abs(q16) < 0.005 and abs(s16) < 0.005
    assert abs(q16) < abs(q8) / 3 and abs(s16) < abs(s8) / 3


def test_side_leakage_converges_at_second_order():
    """Qs/Q (second-order wall gradient, frbcas.plain.side_leakage) at L/D = 1, eps = 0.6 on grids
    refined by 2: the differences between successive grids must fall by about 4 (observed ratio
    measured 3.6; the film's cell-face side flux would fall by 2, first order).  Ratio > 3 asked."""
    v = [plain_bearing_characteristics(1.0, 0.6, n_theta=g[0], n_z=g[1], inlet="max_film").side_flow_ratio[0]
         for g in ((24, 7), (48, 13), (96, 25))]
    assert (v[1] - v[0]) / (v[2] - v[1]) > 3.0


def test_inlets_differ_as_expected():
    """The complementarity film (default) reforms upstream of h_max, so at h_max it already carries a
    pressure zone fed by more Couette flow than the max_film film: its attitude is higher, most at
    small eps (measured +4.5 deg at eps = 0.1 and +0.6 deg at 0.8, L/D = 1, 48 x 12), and its
    flow variable at h_max is higher (by 0.8% at eps = 0.1 and 8% at 0.8)."""
    eps = [0.1, 0.8]
    a = plain_bearing_characteristics(1.0, eps)
    b = plain_bearing_characteristics(1.0, eps, inlet="max_film")
    assert a.inlet == "complementarity"
    assert np.all(a.attitude_deg > b.attitude_deg) and a.attitude_deg[0] - b.attitude_deg[0] > 3.0
    assert np.all(a.flow_variable > b.flow_variable)


def test_complementarity_inlet_near_raimondi_boyd_l_over_d_1():
    """Default (complementarity) inlet on the default grid (48 x 12) against the Raimondi & Boyd
    table at L/D = 1, eps = 0.4-0.8.  Measured: S within 1.6%, (R/c) f within 1.8%, P/pmax within
    1.8%, attitude 0.6-2.1 deg above the table.  Tolerances: 3% (S, friction, P/pmax): the default
    grid's own error (about 1%, grid study) plus the table's.  Attitude within 3 deg: without an
    inlet the complementarity lets the film start where it puts it, upstream of h_max, which raises
    the attitude (see test_inlets_differ_as_expected); the flows are not compared (their definition
    assumes the inlet at h_max: inlet="max_film" reproduces them)."""
    pts = RAIMONDI_BOYD[1.0]
    eps = np.array([0.4, 0.6, 0.8])
    r = plain_bearing_characteristics(1.0, eps)
    ref = np.array([pts[e] for e in eps])
    assert np.all(np.abs(r.sommerfeld / ref[:, 0] - 1) < 0.03)
    assert np.all(np.abs(r.friction_variable / ref[:, 2] - 1) < 0.03)
    assert np.all(np.abs(r.pressure_ratio / ref[:, 5] - 1) < 0.03)
    assert np.all(np.abs(r.attitude_deg - ref[:, 1]) < 3.0)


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
        plain_bearing_characteristics(1.0, 0.5, cavitation="nope")
    with pytest.raises(ValueError, match="cavitation='jfo' needs inlet='max_film'"):
        plain_bearing_characteristics(1.0, 0.5, cavitation="jfo")
    with pytest.raises(ValueError, match="viscosity_pa_s must be a finite number > 0"):
        plain_bearing_characteristics(1.0, 0.5, viscosity_pa_s=-1.0)
    with pytest.raises(ValueError, match="n_theta must be an integer >= 8"):
        plain_bearing_characteristics(1.0, 0.5, n_theta=6)
    with pytest.raises(ValueError, match="inlet must be one of 'complementarity', 'max_film'"):
        plain_bearing_characteristics(1.0, 0.5, inlet="groove")
