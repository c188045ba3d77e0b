"""Plain journal bearing characteristics (Raimondi & Boyd variables) from the finite-difference film.

A full 360 degree plain bearing with no feed and ambient sides is one :class:`~frbcas.film.FilmModel`
with the journal turning at speed omega (N = omega / 2 pi rev/s) and the bush fixed.  The journal
sits at eccentricity ratio eps along +X; the film force then fixes the load W = |F| and the
classic dimensionless design variables of Raimondi & Boyd (1958)

* Sommerfeld number      S = (R/c)^2 mu N / P,  P = W / (2 R L)
* attitude angle         phi, from the load line to the line of centres (degrees)
* friction variable      (R/c) f,  f = F_friction / W,  F_friction = -T_journal / R
* flow variable          Q / (R c N L), Q the circumferential flow entering the film at the
  position of maximum film thickness
* side-flow ratio        Q_s / Q, Q_s the leakage through both sides (:func:`side_leakage`)
* pressure ratio         P / p_max

Two inlet conventions (``inlet=``):

* ``"max_film"``: the film starts at the maximum film thickness (p = 0 along the axial line
  there, Swift-Stieber cavitation elsewhere), as Raimondi & Boyd assumed (their oil inlet).  This
  reproduces their tables for L/D = 1, 1/2, 1/4 and eps = 0.1-0.9: S and (R/c) f within 1.4%,
  attitude within 0.53 deg, Q within 0.1%, Q_s/Q within 0.003, P/p_max within 2.5% (converged
  values; ``scripts/raimondi_boyd.py``, ``tests/test_plain.py``).
* ``"complementarity"`` (default): no inlet; the exact Swift-Stieber complementarity on the whole
  film puts both ends of the pressure zone, and the film reforms upstream of h_max.  Against the
  table on 96 x 25 nodes, S, (R/c) f and P/p_max stay within 2.1% at L/D <= 1, but at L/D = 1 the
  attitude is 0.3-4.3 deg higher (most at small eps), Q at h_max 1-9% higher and Q_s/Q 0.01-0.04
  higher; at L/D = 1/2 and 1/4 the side leakage drains the film before it reforms far upstream and
  the conventions differ less (attitude within 1.5 deg, Q within 1.8%).  For long films (L/D > 2)
  the difference grows (see ``scripts/design_chart.py``).  This is the film that a plain film
  with no feed gives in the rest of the package.

Every one of them is independent of the (arbitrary) R, c, mu and N used to evaluate it; the
keyword arguments ``radius_m``, ``clearance_m``, ``viscosity_pa_s`` and ``speed_rev_s`` exist only
so that this can be checked.

Closed forms used to validate the film model live here too: the long (Sommerfeld/Guembel) bearing,
the short (Ocvirk/Guembel) bearing and Petroff's friction law.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .film import FilmGeometry, FilmModel, default_grid
from .grid import FilmGrid, NoFeed
from .reynolds import IDX

__all__ = [
    "PlainBearingCharacteristics",
    "plain_bearing_characteristics",
    "max_film_grid",
    "side_leakage",
    "long_bearing_gumbel",
    "short_bearing_ocvirk",
    "sommerfeld_pressure",
    "petroff_friction_variable",
]


@dataclass(frozen=True)
class PlainBearingCharacteristics:
    """Raimondi & Boyd variables of a plain bearing (arrays over the eccentricities asked for)."""

    l_over_d: float
    eccentricity: np.ndarray
    sommerfeld: np.ndarray
    attitude_deg: np.ndarray
    friction_variable: np.ndarray
    flow_variable: np.ndarray
    side_flow_ratio: np.ndarray
    pressure_ratio: np.ndarray
    grid: tuple[int, int]
    cavitation: str
    friction_convention: str
    inlet: str = "complementarity"

    @property
    def min_film_variable(self) -> np.ndarray:
        """h_min / c = 1 - eps."""
        return 1.0 - self.eccentricity

    def as_rows(self) -> list[dict]:
        """One dict per eccentricity (for CSV output)."""
        keys = ("eccentricity", "sommerfeld", "attitude_deg", "friction_variable", "flow_variable",
                "side_flow_ratio", "pressure_ratio")
        arrs = [np.atleast_1d(getattr(self, k)) for k in keys]
        return [{k: float(a[i]) for k, a in zip(keys, arrs)} for i in range(arrs[0].size)]


INLETS = ("complementarity", "max_film")


def max_film_grid(l_over_d: float) -> tuple[int, int]:
    """Default (n_theta, n_z) of ``plain_bearing_characteristics(..., inlet="max_film")``.

    96 x 25 nodes for L/D <= 1, from the convergence study of ``scripts/raimondi_boyd.py``
    (``results/raimondi_boyd.csv``; grids 48 x 13 ... 384 x 97, observed order 2): against the
    Richardson estimate its error is at most 0.33% in S, 0.27% in (R/c) f, 0.03 deg in attitude,
    0.03% in Q/(RcNL), 0.0026 in Q_s/Q and 0.36% in P/p_max for L/D = 1, 1/2, 1/4 and
    eps = 0.1-0.9 (48 x 13: 1.8%, 1.6%, 0.21 deg, 0.1%, 0.010, 1.7%).  One L/D with six
    eccentricities takes about a second.  Longer films get proportionally more axial nodes (same
    axial spacing; not covered by the study).
    """
    n_z = 25 if l_over_d <= 1.0 else 1 + int(np.ceil(24 * l_over_d))
    return 96, n_z


def plain_bearing_characteristics(l_over_d, eccentricity, *, n_theta: int | None = None, n_z: int | None = None,
                                  cavitation: str = "reynolds", friction_convention: str = "full",
                                  inlet: str = "complementarity",
                                  radius_m: float = 0.025, clearance_m: float = 25e-6,
                                  viscosity_pa_s: float = 0.02, speed_rev_s: float = 50.0,
                                  ) -> PlainBearingCharacteristics:
    """Raimondi & Boyd design variables of a full plain bearing from the FD film model.

    Parameters
    ----------
    l_over_d:
        Length over diameter, > 0 (at most 20).
    eccentricity:
        Eccentricity ratio(s) in (0, 1); scalar or array (one film model serves all of them).
        eps = 0 carries no load (S infinite) and is rejected.
    n_theta, n_z:
        Grid (circumferential nodes, axial nodes over the full length).  Default
        :func:`frbcas.film.default_grid`: 48 x 12 for L/D <= 1, chosen by ``scripts/grid_study.py``.
        With Reynolds cavitation and the complementarity inlet its error against the
        Richardson-extrapolated values is at most 1.4% in S (S systematically high), 0.25 degree in
        attitude and 1.2% in (R/c) f for 1/4 <= L/D <= 1 and eps <= 0.8
        (``results/grid_study.csv``); at eps = 0.9 up to 2.1% in S.  With ``inlet="max_film"``
        the default is :func:`max_film_grid` (96 x 25 for L/D <= 1), chosen for the flows as well
        (see there).
    cavitation:
        ``"reynolds"`` (Swift-Stieber, as Raimondi & Boyd), ``"gumbel"`` (half-Sommerfeld) or
        ``"jfo"`` (mass-conserving; with ``inlet="max_film"``, a flooded inlet line).
    friction_convention:
        ``"full"``: Couette shear of the whole 360 degree film (the classic charts);
        ``"pressurized"``: shear only where the film is not cavitated.
    inlet:
        Where the film starts.

        * ``"complementarity"`` (default): no inlet; the Swift-Stieber complementarity on the
          whole film (ambient sides only) puts both ends of the pressure zone.  The film then
          reforms upstream of the maximum film thickness.  Q is the circumferential flow through
          the film at the angle of the maximum film thickness.
        * ``"max_film"``: the film starts at the maximum film thickness, as in Raimondi & Boyd's
          tables: the pressure is held at ambient along the axial line at the angle of h_max (the
          grid frame is rotated so that its column 0 lies there, and that column is a
          :class:`~frbcas.grid.FilmGrid` ``ambient_columns`` line), Swift-Stieber cavitation
          elsewhere.  Q is the flow that enters the film at that line: the circumferential flow
          through the cell faces just downstream of it (midway between columns 0 and 1).  The
          line's own nodes are at ambient pressure and lose nothing through the sides, so this
          differs from the flow at the line by the side leakage of half a cell, O(dtheta^2).
    radius_m, clearance_m, viscosity_pa_s, speed_rev_s:
        Dimensional values used for the evaluation; the results do not depend on them.

    Returns
    -------
    PlainBearingCharacteristics
        Arrays of the same shape as ``np.atleast_1d(eccentricity)``.
    """
    ld = float(l_over_d)
    if not (np.isfinite(ld) and 0 < ld <= 20):
        raise ValueError(f"l_over_d must be in (0, 20], got {l_over_d!r}")
    eps = np.atleast_1d(np.asarray(eccentricity, float))
    if eps.ndim != 1 or not np.all(np.isfinite(eps)) or np.any(eps <= 0) or np.any(eps >= 1):
        raise ValueError(f"eccentricity must be in (0, 1) (eps = 0 carries no load), got {eccentricity!r}")
    if friction_convention not in ("full", "pressurized"):
        raise ValueError(f"friction_convention must be 'full' or 'pressurized', got {friction_convention!r}")
    if inlet not in INLETS:
        raise ValueError(f"inlet must be one of {', '.join(repr(i) for i in INLETS)}, got {inlet!r}")
    for name, v in (("radius_m", radius_m), ("clearance_m", clearance_m), ("viscosity_pa_s", viscosity_pa_s),
                    ("speed_rev_s", speed_rev_s)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    nt_d, nz_d = max_film_grid(ld) if inlet == "max_film" else default_grid(ld)
    nt = nt_d if n_theta is None else n_theta
    nz = nz_d if n_z is None else n_z
    R, c = float(radius_m), float(clearance_m)
    L = 2 * R * ld
    geom = FilmGeometry(R, L, c)
    max_film = inlet == "max_film"
    from .cavitation import get_model
    if get_model(cavitation).mass_conserving and not max_film:
        raise ValueError("cavitation='jfo' needs inlet='max_film': a mass-conserving plain film with ambient "
                         "sides and no inlet has no oil supply (it carries no load)")
    grid = FilmGrid(nt, nz, NoFeed(), R, L, ambient_columns=(0,) if max_film else ())
    fm = FilmModel(geom, grid, cavitation=cavitation, shear=friction_convention)
    omega = 2 * np.pi * speed_rev_s
    N = float(speed_rev_s)
    mu = float(viscosity_pa_s)
    # journal displaced along +X: the film is thickest at theta = pi (h = c - x cos theta)
    theta_hmax = np.pi
    out = {k: np.empty(eps.size) for k in ("S", "phi", "f", "q", "qs", "pr")}
    for k, e in enumerate(eps):
        if max_film:
            s = fm.solve(x=e * c, y=0.0, omega_a=omega, mu=mu, phi=theta_hmax)
            # flow through the theta faces between grid columns 0 (the inlet line) and 1
            Q = float(np.sum(np.asarray(fm.f_theta_flux(s.P, s.u)).ravel().reshape(grid.n_theta, grid.n_rows)[0]))
        else:
            s = fm.solve(x=e * c, y=0.0, omega_a=omega, mu=mu)
            Q = s.circumferential_flow(theta_hmax)
        W = s.load_capacity_N
        P = W / (2 * R * L)
        out["S"][k] = (R / c) ** 2 * mu * N / P
        out["phi"][k] = s.attitude_deg
        out["f"][k] = (R / c) * (-s["torque_a_Nm"] / R) / W
        out["q"][k] = Q / (R * c * N * L)
        out["qs"][k] = side_leakage(s) / Q
        out["pr"][k] = P / s["pmax_Pa"]
    return PlainBearingCharacteristics(
        l_over_d=ld, eccentricity=eps, sommerfeld=out["S"], attitude_deg=out["phi"],
        friction_variable=out["f"], flow_variable=out["q"], side_flow_ratio=out["qs"],
        pressure_ratio=out["pr"], grid=(int(nt), int(nz)), cavitation=fm.cavitation.name,
        friction_convention=friction_convention, inlet=inlet)


def side_leakage(solution) -> float:
    """Side leakage Q_s (m^3/s, both sides) of a film solution with ambient sides, second order.

    Q_s = sum over both sides of  int h^3 / (12 mu) |dp/dz| R dtheta,  with the wall gradient from
    the one-sided three-point formula dp/dz(0) = (-3 p_0 + 4 p_1 - p_2) / (2 dz) (likewise at
    z = L) and the periodic nodal sum in theta.

    The film's own ``flow_side0``/``flow_side1`` are the fluxes through the cell faces half a
    spacing inside the sides: they balance the discrete equations exactly, but they miss the
    Couette flow that the half cells along the sides turn out through the sides in the pressure
    zone, an O(dz) error (Q_s/Q low by 0.07 at L/D = 1, eps = 0.6 on 48 x 13 nodes, halving with
    the spacing).  The three-point wall gradient converges at second order (0.674, 0.679, 0.681 on
    48 x 13, 96 x 25, 192 x 49 nodes there, ``scripts/raimondi_boyd.py``).
    """
    g = solution.model.grid
    p = solution.pressure                           # (n_theta, n_z), Pa, acting (>= p_cav), full film
    _, _, h = solution.model.f_field(solution.P, solution.u)
    h = np.asarray(h).ravel()                       # m, at the grid columns
    dz = solution.u[IDX["length"]] / (g.n_z - 1)
    grad0 = (-3 * p[:, 0] + 4 * p[:, 1] - p[:, 2]) / (2 * dz)        # outward flow at z = 0
    grad1 = (-3 * p[:, -1] + 4 * p[:, -2] - p[:, -3]) / (2 * dz)     # at z = L
    mu = solution.u[IDX["mu"]]
    return float(np.sum(h**3 / (12 * mu) * (grad0 + grad1)) * solution.u[IDX["radius"]] * g.dtheta)


# ---------------------------------------------------------------------------------- closed forms
def _check_eps(eps):
    e = np.asarray(eps, float)
    if not np.all(np.isfinite(e)) or np.any(e <= 0) or np.any(e >= 1):
        raise ValueError(f"eccentricity must be in (0, 1), got {eps!r}")
    return e


def sommerfeld_pressure(theta, eps):
    """Full-Sommerfeld long-bearing pressure p / (6 mu omega (R/c)^2).

    ``theta`` is measured from the position of maximum film thickness in the direction of rotation
    (h = c (1 + eps cos theta)); the journal turns at omega, the bush is fixed.
    """
    e = _check_eps(eps)
    th = np.asarray(theta, float)
    return e * np.sin(th) * (2 + e * np.cos(th)) / ((2 + e**2) * (1 + e * np.cos(th)) ** 2)


def long_bearing_gumbel(eps):
    """Long (infinitely long) bearing with the Guembel (half-Sommerfeld) condition.

    Returns a dict of arrays: ``w_radial`` and ``w_tangential`` (load per unit length along and
    perpendicular to the line of centres, in units of 6 mu omega R^3 / c^2, i.e. the integrals of
    :func:`sommerfeld_pressure` times -cos / sin over its positive half 0 < theta < pi),
    ``attitude_deg``, ``sommerfeld`` (S = (R/c)^2 mu N / P, P = w / 2R) and
    ``friction_variable`` (R/c) f = 2 pi^2 S / sqrt(1 - eps^2) + (eps / 2) sin(phi) (journal
    friction with the Couette shear of the full 360 degree film, as ``friction_convention="full"``):

        w_r = 2 eps^2 / ((2 + eps^2)(1 - eps^2)),   w_t = pi eps / ((2 + eps^2) sqrt(1 - eps^2)),
        tan(phi) = pi sqrt(1 - eps^2) / (2 eps),
        S = (2 + eps^2)(1 - eps^2) / (6 pi^2 eps sqrt(1 - eps^2 + 4 eps^2 / pi^2)).
    """
    e = _check_eps(eps)
    wr = 2 * e**2 / ((2 + e**2) * (1 - e**2))
    wt = np.pi * e / ((2 + e**2) * np.sqrt(1 - e**2))
    w = np.hypot(wr, wt)
    # S = (R/c)^2 mu (omega / 2 pi) 2 R / (6 mu omega R^3 / c^2 * w) = 1 / (6 pi w)
    S = 1.0 / (6 * np.pi * w)
    phi = np.arctan2(wt, wr)
    return {"w_radial": wr, "w_tangential": wt, "attitude_deg": np.degrees(phi), "sommerfeld": S,
            "friction_variable": 2 * np.pi**2 * S / np.sqrt(1 - e**2) + 0.5 * e * np.sin(phi)}


def short_bearing_ocvirk(eps, l_over_d):
    """Short bearing (Ocvirk) with the Guembel condition.

    Load components along / perpendicular to the line of centres in units of mu omega R L^3 / c^2:

        w_r = eps^2 / (1 - eps^2)^2,   w_t = pi eps / (4 (1 - eps^2)^1.5),

    attitude tan(phi) = pi sqrt(1 - eps^2) / (4 eps) and
    S (L/D)^2 = (1 - eps^2)^2 / (pi eps sqrt(16 eps^2 + pi^2 (1 - eps^2))).
    """
    e = _check_eps(eps)
    ld = float(l_over_d)
    if not ld > 0:
        raise ValueError(f"l_over_d must be > 0, got {l_over_d!r}")
    wr = e**2 / (1 - e**2) ** 2
    wt = np.pi * e / (4 * (1 - e**2) ** 1.5)
    S = (1 - e**2) ** 2 / (np.pi * e * np.sqrt(16 * e**2 + np.pi**2 * (1 - e**2))) / ld**2
    return {"w_radial": wr, "w_tangential": wt, "attitude_deg": np.degrees(np.arctan2(wt, wr)), "sommerfeld": S}


def petroff_friction_variable(sommerfeld):
    """Petroff's law for a concentric journal: (R/c) f = 2 pi^2 S."""
    return 2 * np.pi**2 * np.asarray(sommerfeld, float)
