"""Limit cycles on film maps (frbcas.limitcycle with TurbochargerModel films that are
frbcas.filmmap.MapFilm): the reduced model takes the chain rule through the maps' exact first
derivatives (the machinery needs no second derivatives: Newton on the equilibrium, the
collocation and the Hopf bisection use Jacobians, the Hopf test eigenvalues of the Jacobian),
equal to CasADi's AD through the model's SX graph with the tables' external calls; the Hopf point
on maps against the same on FD films on the maps' source grids.

The coarse maps of tests/test_filmmap.py (a third of the default resolution, from 40x11 inner /
32x9 outer films) keep the default run short; the default maps (built in about a minute when the
cache is empty) are a slow test.
"""

import casadi as ca
import numpy as np
import pytest

from frbcas import filmmap as fm
from frbcas import limitcycle as lc
from frbcas.config import load_preset
from frbcas.filmmap import MapFilm
from frbcas.system import TurbochargerModel

TC = load_preset("table1")
SRC_IN, RES_IN = (40, 11), (16, 24, 12, 6)
SRC_OUT, RES_OUT = (32, 9), (20, 24, 16)
SPEEDS = np.array([45000.0, 50000.0, 55000.0])   # brackets the inner-film Hopf point of the averaged model


def coarse_maps(bearing, oil, which, geometry):
    inner = which == "inner"
    return MapFilm(geometry, source_grid=SRC_IN if inner else SRC_OUT, resolution=RES_IN if inner else RES_OUT,
                   progress=False)


@pytest.fixture(scope="module")
def coarse():
    m = TurbochargerModel(TC, holes="averaged", film_factory=coarse_maps)
    return m, lc.AutonomousModel(m), lc.AutonomousModel(m, jacobian="ad"), m.default_parameters(unbalance_scale=0.0)


def test_map_reduced_model_chain_rule_equals_ad(coarse):
    """On maps the reduced model takes the chain rule through the films' exact Jacobians
    (``implicit``: the maps declare jacobian_by_ad False) and sees the hole phase (the inner map is
    frame dependent); its right-hand side and Jacobians (state and parameters) and the collocation
    Jacobian equal AD through the SX graph (the tables' external calls and their first-derivative
    kernels) to round-off: 1e-12 of the largest entry (both evaluate the same spline coefficients)."""
    m, A, B, p = coarse
    assert A.implicit and not B.implicit and A.has_holes
    p9 = lc.with_speed(m, p, 90000.0)
    y = B.equilibrium(p9) + 0.05 * np.random.default_rng(0).standard_normal(B.n_y)
    fb = np.asarray(B.f(y, p9))
    assert np.max(np.abs(np.asarray(A.f(y, p9)) - fb)) < 1e-12 * np.max(np.abs(fb))
    for JA, JB in zip(A.jac_yp(y, p9), B.jac_yp(y, p9)):
        JA, JB = np.asarray(JA), np.asarray(JB)
        assert np.max(np.abs(JA - JB)) < 1e-12 * np.max(np.abs(JB))
    yeq = B.equilibrium(p9)
    ev, V = B.eigen(yeq, p9)
    k = int(np.argmax(ev.real))
    Js = []
    for auto in (A, B):
        c = lc.Collocation(auto, 5, 3)
        w0, ph = c.guess_from_eigenvector(yeq, V[:, k], abs(ev[k].imag), 0.1)
        Js.append(c.functions(ph)[1](w0, p9).sparse())
    assert abs(Js[0] - Js[1]).max() < 1e-12 * abs(Js[1]).max()


def _hopf(auto, p):
    h = lc.hopf_points(auto, p, SPEEDS, tol_rpm=0.5)
    assert len(h) == 1 and h[0].film == "inner"
    return h[0]


def test_coarse_map_hopf_against_fd_on_the_source_grids(coarse):
    """The inner-film Hopf point on the coarse maps against FD films on their source grids
    (40x11 inner, 32x9 outer).  Measured: 48,379 against 49,108 rpm (1.5 %), whirl 2,559 against
    2,593 rad/s (1.3 %).  The Hopf speed is where the net damping of the whirl mode crosses zero,
    a small difference of the films' stiffness and damping, so it amplifies their error: the coarse
    maps' force derivatives at the FD Hopf equilibrium differ from the source films' by 0.2-2.7 %
    (the second bearing's inner film the most).  Tolerance 3 %: twice the measured difference; the
    default maps are checked to 0.3 % below."""
    m, A, _, p = coarse
    mf = TurbochargerModel(TC, holes="averaged", inner_grid=SRC_IN, outer_grid=SRC_OUT)
    hm, hf = _hopf(A, p), _hopf(lc.AutonomousModel(mf), p)
    assert hm.direction == hf.direction
    assert abs(hm.speed_rpm / hf.speed_rpm - 1) < 0.03
    assert abs(hm.omega_whirl / hf.omega_whirl - 1) < 0.03


@pytest.mark.slow
def test_default_map_hopf_against_fd_on_the_source_grids():
    """The inner-film Hopf point of the hole-averaged Table 1 model on the default maps
    (``film="map"``) against FD films on the maps' source grids (80x21 inner, 128x17 outer).
    Measured: 48,560 against 48,618 rpm (0.12 %), whirl 2,574.4 against 2,576.6 rad/s (0.09 %).
    Tolerance 0.3 % in both: 2.5x the measured speed difference, the amplification of the maps'
    force error (0.13 % max on the default run's states) into the zero crossing of the whirl
    mode's damping being about what the coarse maps show (above)."""
    p = None
    out = []
    for kw in (dict(film="map"), dict(grid=(fm.INNER_SOURCE_GRID, fm.OUTER_SOURCE_GRID))):
        m = TurbochargerModel(TC, holes="averaged", **kw)
        p = m.default_parameters(unbalance_scale=0.0)
        out.append(_hopf(lc.AutonomousModel(m), p))
    hm, hf = out
    assert hm.direction == hf.direction
    assert abs(hm.speed_rpm / hf.speed_rpm - 1) < 3e-3
    assert abs(hm.omega_whirl / hf.omega_whirl - 1) < 3e-3
