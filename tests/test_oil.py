"""Walther (ASTM D341) viscosity relation and the oil configuration.

What these tests check, honestly: the fit is exact at its two data points; the relation is a
straight line in ASTM D341 coordinates (a fit through any two of its own points gives the same
line); viscosity falls monotonically with temperature; the values of the default 15W-40 at 70 and
120 degC lie in the range of data sheets of such oils, and its low-shear viscosity at 150 degC
exceeds the SAE J300 HTHS minimum of an xW-40 grade (3.7 mPa s) as it must.  No published
ASTM D341 worked example is reproduced (none is known to us reliably enough to cite).
"""

import math

import numpy as np
import pytest

from frbcas.config import load_preset
from frbcas.oil import WaltherFit, walther_fit


@pytest.fixture(scope="module")
def oil():
    return load_preset("table1").oil


def test_fit_exact_at_data_points():
    fit = walther_fit(105.0, 40.0, 14.5, 100.0)
    # exact up to floating-point round-off of the double exponential
    assert fit.nu_mm2s(40.0) == pytest.approx(105.0, rel=1e-12)
    assert fit.nu_mm2s(100.0) == pytest.approx(14.5, rel=1e-12)


def test_fit_is_a_straight_line_in_astm_d341_coordinates():
    fit = walther_fit(105.0, 40.0, 14.5, 100.0)
    T = np.array([-10.0, 20.0, 70.0, 120.0, 150.0])
    x = np.log10(T + 273.15)
    y = np.log10(np.log10(fit.nu_mm2s(T) + 0.7))
    # residual of a straight line through the points: round-off only
    slope, icpt = np.polyfit(x, y, 1)
    assert np.max(np.abs(y - (slope * x + icpt))) < 1e-12
    assert slope == pytest.approx(-fit.B, rel=1e-10)
    # a fit through two of its own points reproduces the line
    refit = walther_fit(float(fit.nu_mm2s(0.0)), 0.0, float(fit.nu_mm2s(130.0)), 130.0)
    assert refit.A == pytest.approx(fit.A, rel=1e-10) and refit.B == pytest.approx(fit.B, rel=1e-10)


def test_monotone_decreasing_and_inverse():
    fit = walther_fit(105.0, 40.0, 14.5, 100.0)
    T = np.linspace(-20.0, 200.0, 221)
    nu = fit.nu_mm2s(T)
    assert np.all(np.diff(nu) < 0)
    for t in (-20.0, 55.0, 180.0):
        assert fit.temperature_C(float(fit.nu_mm2s(t))) == pytest.approx(t, abs=1e-9)


def test_15w40_values_in_expected_range(oil):
    # data sheets of 15W-40 heavy-duty oils (nu40 ~ 100-115, nu100 ~ 13.5-15.5 mm2/s) put the
    # kinematic viscosity at 70 degC near 30-37 mm2/s and at 120 degC near 8.5-10.5 mm2/s
    assert 30.0 < oil.kinematic_viscosity_mm2s(70.0) < 37.0
    assert 8.5 < oil.kinematic_viscosity_mm2s(120.0) < 10.5
    # low-shear viscosity >= SAE J300 HTHS(150 degC) minimum of 3.7 mPa s for 15W-40
    assert oil.viscosity_Pas(150.0) > 3.7e-3


def test_density_and_dynamic_viscosity(oil):
    assert oil.density_kgm3(15.0) == pytest.approx(880.0, rel=1e-15)
    assert oil.density_kgm3(115.0) == pytest.approx(880.0 / (1 + 6.5e-4 * 100.0), rel=1e-15)
    T = 90.0
    assert oil.viscosity_Pas(T) == pytest.approx(
        oil.kinematic_viscosity_mm2s(T) * 1e-6 * oil.density_kgm3(T), rel=1e-15)
    # array input
    assert np.allclose(oil.viscosity_Pas(np.array([40.0, 100.0])),
                       [oil.viscosity_Pas(40.0), oil.viscosity_Pas(100.0)], rtol=1e-15)


@pytest.mark.parametrize("args, key", [
    ((1.0, 40.0, 14.5, 100.0), "nu1_mm2s"),
    ((105.0, 40.0, float("nan"), 100.0), "nu2_mm2s"),
    ((105.0, -300.0, 14.5, 100.0), "T1_C"),
    ((105.0, 40.0, 14.5, 40.0), "T1_C"),
    ((14.5, 40.0, 105.0, 100.0), "decrease"),
])
def test_walther_fit_rejects_bad_input(args, key):
    with pytest.raises(ValueError, match=key):
        walther_fit(*args)


def test_refuses_below_astm_simple_form():
    fit = walther_fit(105.0, 40.0, 14.5, 100.0)
    with pytest.raises(ValueError, match="nu < 2"):
        fit.nu_mm2s(400.0)
    assert isinstance(fit, WaltherFit) and math.isfinite(fit.nu_mm2s(200.0))
