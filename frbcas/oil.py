"""Lubricant viscosity–temperature relation (Walther, as standardised in ASTM D341).

The Walther relation for the kinematic viscosity ``nu`` (mm^2/s) of a petroleum oil at absolute
temperature ``T_K`` is

    log10(log10(nu + 0.7)) = A - B log10(T_K)

i.e. the oil is a straight line in the (log10 T, log log Z) chart of ASTM D341.  Two data points
(the data-sheet viscosities at 40 and 100 degC) fix A and B exactly.  The simple ``Z = nu + 0.7``
form is the one of ASTM D341 for ``nu >= 2 mm^2/s``; below that the standard adds correction
terms.  :meth:`WaltherFit.nu_mm2s` therefore refuses to return values below 2 mm^2/s instead of
extrapolating silently.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["WaltherFit", "walther_fit", "KELVIN_OFFSET", "NU_MIN_MM2S"]

KELVIN_OFFSET = 273.15
#: lowest kinematic viscosity (mm^2/s) for which the simple ASTM D341 form Z = nu + 0.7 holds
NU_MIN_MM2S = 2.0


@dataclass(frozen=True)
class WaltherFit:
    """Walther line ``log10 log10(nu + 0.7) = A - B log10(T_K)`` (nu in mm^2/s, T in kelvin)."""

    A: float
    B: float

    def nu_mm2s(self, T_C):
        """Kinematic viscosity (mm^2/s) at temperature ``T_C`` (degC); scalar or array."""
        T = np.asarray(T_C, dtype=float)
        if np.any(T <= -KELVIN_OFFSET):
            raise ValueError(f"T_C = {T_C!r}: temperature must be above -273.15 degC")
        loglog = self.A - self.B * np.log10(T + KELVIN_OFFSET)
        nu = 10.0 ** (10.0**loglog) - 0.7
        if np.any(nu < NU_MIN_MM2S):
            raise ValueError(
                f"T_C = {T_C!r}: the Walther relation gives nu < {NU_MIN_MM2S} mm^2/s, outside the "
                "range of the simple ASTM D341 form Z = nu + 0.7; lower the temperature"
            )
        return float(nu) if nu.ndim == 0 else nu

    def temperature_C(self, nu_mm2s: float) -> float:
        """Inverse of :meth:`nu_mm2s`: the temperature (degC) at which the oil has ``nu_mm2s``."""
        if not nu_mm2s >= NU_MIN_MM2S:
            raise ValueError(f"nu_mm2s = {nu_mm2s!r}: must be >= {NU_MIN_MM2S} mm^2/s")
        loglog = math.log10(math.log10(nu_mm2s + 0.7))
        return 10.0 ** ((self.A - loglog) / self.B) - KELVIN_OFFSET


def walther_fit(nu1_mm2s: float, T1_C: float, nu2_mm2s: float, T2_C: float) -> WaltherFit:
    """The Walther line through two (kinematic viscosity, temperature) points.

    Requires ``T1_C != T2_C``, both viscosities >= 2 mm^2/s and the viscosity falling with
    temperature (B > 0), as for every real lubricating oil.
    """
    for key, nu in (("nu1_mm2s", nu1_mm2s), ("nu2_mm2s", nu2_mm2s)):
        if not (isinstance(nu, (int, float)) and math.isfinite(nu) and nu >= NU_MIN_MM2S):
            raise ValueError(f"{key} = {nu!r}: must be a finite number >= {NU_MIN_MM2S} mm^2/s")
    for key, T in (("T1_C", T1_C), ("T2_C", T2_C)):
        if not (isinstance(T, (int, float)) and math.isfinite(T) and T > -KELVIN_OFFSET):
            raise ValueError(f"{key} = {T!r}: must be a finite temperature above -273.15 degC")
    if T1_C == T2_C:
        raise ValueError(f"T1_C = T2_C = {T1_C!r}: the two points need different temperatures")
    x1, x2 = math.log10(T1_C + KELVIN_OFFSET), math.log10(T2_C + KELVIN_OFFSET)
    y1, y2 = math.log10(math.log10(nu1_mm2s + 0.7)), math.log10(math.log10(nu2_mm2s + 0.7))
    B = -(y2 - y1) / (x2 - x1)
    if not B > 0:
        raise ValueError(
            f"nu1_mm2s = {nu1_mm2s!r} at {T1_C!r} degC and nu2_mm2s = {nu2_mm2s!r} at {T2_C!r} degC: "
            "the viscosity must decrease with temperature"
        )
    return WaltherFit(A=y1 + B * x1, B=B)
