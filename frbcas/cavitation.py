"""Cavitation models, selected by name.

A cavitation model decides (a) which unknowns describe the film (pressures for the models here; a
mass-conserving JFO/Elrod model would add a fill fraction, with the same caller interface), (b) the
algebraic residual the unknowns satisfy, and (c) the pressure that enters the film integrals.

* ``"gumbel"`` (half-Sommerfeld): the linear Reynolds equation is solved everywhere; pressures below
  the cavitation pressure are taken as the cavitation pressure in the integrals (forces, torques,
  mean pressure).  Residual: W = A P - b = 0.
* ``"reynolds"`` (Swift-Stieber): P >= P_cav in complementarity with the nodal flow residual
  W = A P - b >= 0.  Exactly, min(P - P_cav, W) = 0 (a semismooth system solved by a primal-dual
  active-set Newton, finite convergence because A is an M-matrix).  Smoothly, the Fischer-Burmeister
  function phi(a, w) = a + w - sqrt(a^2 + w^2 + 2 delta^2) = 0, with delta set relative to the
  pressure level of the film (see :func:`fb_delta`).

Both a and W are dimensionless and O(1) by construction (pressures by p_ref, W per unit
dimensionless control volume) so that the pair is well balanced on every grid.
"""

from __future__ import annotations

import casadi as ca

#: Relative smoothing of the Fischer-Burmeister function and of the positive part.
DEFAULT_SMOOTHING = 1e-4


def smooth_pos(a, delta):
    """Smooth max(a, 0): (a + sqrt(a^2 + delta^2)) / 2, error <= delta / 2."""
    return 0.5 * (a + ca.sqrt(a * a + delta * delta))


def fb_delta(level, rel=DEFAULT_SMOOTHING):
    """Smoothing parameter relative to a pressure level (dimensionless, > 0)."""
    return rel * level + 1e-12


class CavitationModel:
    """Interface of a cavitation model (see the module docstring)."""

    name: str = ""
    #: True when the unknowns satisfy a linear system (pressures can be eliminated by one solve)
    linear: bool = False

    def residual(self, P, W, P_cav, level):
        """Smooth algebraic residual in the unknowns (used by DAEs and NLPs)."""
        raise NotImplementedError

    def residual_exact(self, P, W, P_cav):
        """Exact (possibly semismooth) residual used by the steady solver."""
        return self.residual(P, W, P_cav, 1.0)

    def effective_pressure(self, P, P_cav, level, smooth=True):
        """Pressure that acts in the film integrals."""
        raise NotImplementedError


class Gumbel(CavitationModel):
    name = "gumbel"
    linear = True

    def residual(self, P, W, P_cav, level):
        return W

    def effective_pressure(self, P, P_cav, level, smooth=True):
        if smooth:
            return P_cav + smooth_pos(P - P_cav, fb_delta(level, 1e-3))
        return ca.fmax(P, P_cav)


class SwiftStieber(CavitationModel):
    name = "reynolds"
    linear = False

    def __init__(self, smoothing: float = DEFAULT_SMOOTHING):
        if not 0 < smoothing < 0.1:
            raise ValueError(f"cavitation smoothing must be in (0, 0.1), got {smoothing!r}")
        self.smoothing = smoothing

    def residual(self, P, W, P_cav, level):
        a = P - P_cav
        d = fb_delta(level, self.smoothing)
        return a + W - ca.sqrt(a * a + W * W + 2 * d * d)

    def residual_exact(self, P, W, P_cav):
        return ca.fmin(P - P_cav, W)

    def effective_pressure(self, P, P_cav, level, smooth=True):
        # the complementarity already keeps P >= P_cav (up to the smoothing)
        return ca.fmax(P, P_cav) if not smooth else P


MODELS = {"gumbel": Gumbel, "reynolds": SwiftStieber, "swift-stieber": SwiftStieber, "half-sommerfeld": Gumbel}


def get_model(name: str | CavitationModel) -> CavitationModel:
    if isinstance(name, CavitationModel):
        return name
    try:
        return MODELS[str(name).lower()]()
    except KeyError:
        raise ValueError(f"cavitation must be one of {sorted(set(MODELS))}, got {name!r}") from None
