"""The one place where SI quantities are scaled to dimensionless form for the solvers.

Film (Reynolds) scales, for a film of radius R, clearance c, viscosity mu and a fixed reference
speed omega_ref (rad/s, a build-time constant so that the scaling never changes with the state):

* film thickness      H = h / c
* axial coordinate    zeta = z / R      (so that the operator is isotropic in (theta, zeta))
* pressure            P = p / p_ref,    p_ref = 6 mu omega_ref (R / c)^2
* flow                Q = q_ref * (dimensionless balance),  q_ref = c omega_ref R^2 / 2
* shear stress        tau_ref = mu omega_ref R / c
* torque              T_ref = mu omega_ref R^4 / c   (per unit dimensionless area)

With these, paper eq. (6)/(7) becomes::

    d/dtheta(H^3 dP/dtheta) + d/dzeta(H^3 dP/dzeta) = (2 / omega_ref) (Omega_m dH/dtheta + dH/dt)

with Omega_m the mean surface speed relative to the grid frame.

Mechanical scales for the DAE (displacements by a clearance, time by 1/omega_ref with omega_ref =
:data:`DEFAULT_OMEGA_REF`, not by the operating speed, which is a runtime parameter) are
:class:`frbcas.system.MechanicalScales`.
"""

from __future__ import annotations

import math

#: Default reference speed of the film scaling: 100,000 rpm.  Any value works; it only needs to be
#: of the order of the surface speeds so that the dimensionless pressures are O(1).
DEFAULT_OMEGA_REF = 100_000.0 * 2.0 * math.pi / 60.0


def pressure_scale(mu, omega_ref, radius, clearance):
    """p_ref = 6 mu omega_ref (R/c)^2 (works on floats and CasADi symbols)."""
    return 6.0 * mu * omega_ref * (radius / clearance) ** 2


def flow_scale(omega_ref, radius, clearance):
    """q_ref = c omega_ref R^2 / 2: converts the dimensionless nodal balance to m^3/s."""
    return 0.5 * clearance * omega_ref * radius**2


def torque_scale(mu, omega_ref, radius, clearance):
    """T_ref = mu omega_ref R^4 / c: converts dimensionless shear integrals to N m."""
    return mu * omega_ref * radius**4 / clearance


def rpm_to_rad_s(rpm):
    return rpm * 2.0 * math.pi / 60.0


def rad_s_to_rpm(omega):
    return omega * 60.0 / (2.0 * math.pi)
