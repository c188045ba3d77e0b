"""The coupled grid-convergence study (reduced: two grids; the full study is
``scripts/grid_study.py --coupled``) and its spectral peak estimate."""

import numpy as np
import pytest

from frbcas.config import load_preset
from frbcas.convergence import GridStudy, coupled_grid_study, peak_frequency, whirl_frequency


def test_frequency_estimates_of_known_signals():
    """A growing forward whirl at 87.3 Hz over 10 ms (less than one period) about a displaced
    centre: the angle-rate estimate is exact to round-off (and -87.3 Hz for the backward whirl).
    Over 40 ms, a 187.3 Hz sinusoid plus a weaker 1833 Hz one: the spectral peak within 1 Hz."""
    t = np.arange(0, 0.010, 1e-5)
    z = (1e-7 + 2e-6 * (np.exp(300 * t) - 1)) * np.exp(2j * np.pi * 87.3 * t)
    c = (3e-6, -5e-6)
    assert whirl_frequency(t, z.real + c[0], z.imag + c[1], c) == pytest.approx(87.3, rel=1e-9)
    assert whirl_frequency(t, z.real + c[0], -z.imag + c[1], c) == pytest.approx(-87.3, rel=1e-9)
    t = np.arange(0, 0.040, 1e-5)
    x = 3e-6 * np.sin(2 * np.pi * 187.3 * t + 0.4) + 1e-6 * np.cos(2 * np.pi * 1833.3 * t) + 5e-7
    assert peak_frequency(t, x) == pytest.approx(187.3, abs=1.0)


def test_richardson_estimate_of_a_second_order_sequence():
    """f(h) = 2 + 0.3 h^2 on h = 1, 1/2, 1/4: estimate 2 and observed order 2 exactly."""
    st = GridStudy()
    for k, h in enumerate((1.0, 0.5, 0.25)):
        st.values[("q", (8 * 2 ** k, 2 ** k + 1))] = 2 + 0.3 * h * h
        st.grids.setdefault("q", []).append((8 * 2 ** k, 2 ** k + 1))
    est, p = st.estimate("q")
    assert est == pytest.approx(2.0, rel=1e-12) and p == pytest.approx(2.0, rel=1e-9)


def test_coupled_study_reduced():
    """Two grids (16x5, 32x9), equilibrium and a 6 ms transient at 110,000 rpm: the ring speed
    ratios, outer eccentricities, powers and outer supply flows at 32x9 lie within 2 % of the
    two-grid estimate (they converge fast: groove edges on grid lines), while the hole-fed inner
    film's eccentricity does not (the reason its default grid is finer, 80x21)."""
    tc = load_preset("table1")
    st = coupled_grid_study(tc, [(16, 5), (32, 9)], transient_grids=[(16, 5), (32, 9)], duration=0.006,
                            window=(0.002, 0.006), progress=None)
    rows = {(r["quantity"], r["grid"]): r for r in st.rows()}
    for b in ("compressor", "turbine"):
        for q in ("ring_speed_ratio", "eps_outer", "power_inner_W", "power_outer_W", "flow_supply_outer_m3s",
                  "max_eps_outer", "mean_ring_speed_ratio"):
            assert abs(rows[(f"{b}_{q}", "32x9")]["rel_error"]) < 0.02, (b, q)
    assert abs(rows[("turbine_eps_inner", "32x9")]["rel_error"]) > 0.02
    assert np.isnan(rows[("breakdown_ms", "32x9")]["value"])          # no breakdown within 6 ms
