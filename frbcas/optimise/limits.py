"""The limits of the optimisation and the inequality constraints they make at one operating point.

Every constraint is g = sign (value - limit) / scale >= 0 with the value and limit in SI; the
scales (1 um of film thickness, 1 L/min of flow, 0.01 of ring speed ratio) make the rows O(1) for
Ipopt and are the units the prices are reported in (see :mod:`frbcas.optimise`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass


L_PER_MIN = 1e-3 / 60.0  # m^3/s per L/min

#: Largest film eccentricity ratio any NLP iterate may reach at a solution (a hard model-validity
#: constraint, not a design limit: it is never relaxed, so the feasibility phase stays in the
#: domain of the thin-film model).
EPS_VALID = 0.97



@dataclass(frozen=True)
class Limits:
    """Constraint limits (SI).  ``None`` switches a constraint off.

    Defaults (the problem they make meaningful is explained in ``docs/theory/optimise.md``):

    * ``hmin_abs_m = 5 um`` for every inner and outer film: the film must stay clear of the
      surface roughness and particles of a filtered oil (a typical automotive design value for
      bearings of this size; the Table 1 films run at 17-18 um inner and 20-50 um outer);
    * ``hmin_outer_frac = 0.6``: the outer film's minimum thickness at least 0.6 of its clearance,
      i.e. outer-film eccentricity ratio <= 0.4.  A larger outer clearance lets the ring float
      further out: the outer film loses stiffness (the paper's "loss of stiffness coefficient")
      and the ring's excursion grows.  This is the limit that becomes active;
    * ``hmin_inner_frac = None``;
    * ``flow_max_m3s = 3 L/min``: the total oil supply (all films of both bearings) the oil
      circuit can deliver at the supply pressure;
    * ``flow_min_m3s = 0.2 L/min``: the total flow needed to carry the friction heat away; both
      flow limits are inactive at the default optimum;
    * ring speed ratio bounds: off.
    """

    hmin_abs_m: float | None = 5e-6
    hmin_inner_frac: float | None = None
    hmin_outer_frac: float | None = 0.6
    flow_max_m3s: float | None = 3.0 * L_PER_MIN
    flow_min_m3s: float | None = 0.2 * L_PER_MIN
    ring_speed_ratio_min: float | None = None
    ring_speed_ratio_max: float | None = None

    def __post_init__(self):
        def chk(name, lo, hi):
            v = getattr(self, name)
            if v is None:
                return
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v < hi):
                raise ValueError(f"limit {name} must be None or a number in [{lo}, {hi}), got {v!r}")
        chk("hmin_abs_m", 0.0, 1e-3)
        chk("hmin_inner_frac", 0.0, 1.0)
        chk("hmin_outer_frac", 0.0, 1.0)
        chk("flow_max_m3s", 0.0, 1.0)
        chk("flow_min_m3s", 0.0, 1.0)
        chk("ring_speed_ratio_min", 0.0, 1.0)
        chk("ring_speed_ratio_max", 0.0, 1.0)
        if self.flow_max_m3s is not None and self.flow_min_m3s is not None and self.flow_min_m3s >= self.flow_max_m3s:
            raise ValueError(f"flow_min_m3s={self.flow_min_m3s!r} must be < flow_max_m3s={self.flow_max_m3s!r}")
        if (self.ring_speed_ratio_min is not None and self.ring_speed_ratio_max is not None
                and self.ring_speed_ratio_min >= self.ring_speed_ratio_max):
            raise ValueError(f"ring_speed_ratio_min={self.ring_speed_ratio_min!r} must be < "
                             f"ring_speed_ratio_max={self.ring_speed_ratio_max!r}")


@dataclass
class Constraint:
    """One inequality constraint g = sign (value - limit) / scale >= 0 (SI value and limit)."""

    name: str
    speed_rpm: float
    kind: str            # "lower" (value >= limit) or "upper" (value <= limit)
    quantity: str        # output name, or "flow_total_m3s"
    unit: str            # SI unit of value and limit
    scale: float         # SI units per scaled unit
    price_unit: str      # unit of the tightening the price refers to
    price_per: float     # SI size of that unit
    limit_abs: float | None = None     # limit = limit_abs, or
    limit_frac: float | None = None    # limit = limit_frac x clearance of the film `film`
    film: str | None = None            # "<bearing>_<inner|outer>" for film-thickness constraints

    @property
    def relaxable(self) -> bool:
        """False for the model-validity constraints (never relaxed by the feasibility phase)."""
        return "_film_valid" not in self.name

    def to_dict(self):
        return asdict(self)


def point_constraints(model, limits: Limits, y, p, flow):
    """The inequality rows of one operating point: ``(templates, rows)``.

    ``y``: the model outputs (SX, in the order of ``model.output_names``), ``p``: the model
    parameters of the design (SX), ``flow``: the total supply flow (SX, m^3/s).  ``templates`` are
    the :class:`Constraint` fields after ``name`` and ``speed_rpm`` (the name without the speed);
    ``rows`` the matching ``(g, value, limit)``: the scaled constraint (>= 0 when met), its SI
    value and SI limit.  Every film's minimum thickness, the ring speed ratios and the total flow
    as the limits ask; last, the model-validity rows (every film's eccentricity ratio <=
    :data:`EPS_VALID`, never relaxed)."""
    L = limits
    oi = {n: k for k, n in enumerate(model.output_names)}
    templ, rows = [], []

    def film(b, f):
        return y[oi[f"{b}_hmin_{f}_m"]], p[model.parameters.bearing_index(b, f"{f}_clearance")]

    def thickness(name, b, f, h, lim, limit_abs, limit_frac):
        templ.append((name, "lower", f"{b}_hmin_{f}_m", "m", 1e-6, "um", 1e-6, limit_abs, limit_frac, f"{b}_{f}"))
        rows.append(((h - lim) / 1e-6, h, lim))

    for b in model.bearing_names:
        for f in ("inner", "outer"):
            h, c = film(b, f)
            if L.hmin_abs_m is not None:
                thickness(f"{b}_hmin_{f}>={L.hmin_abs_m * 1e6:g}um", b, f, h, L.hmin_abs_m, L.hmin_abs_m, None)
            frac = L.hmin_inner_frac if f == "inner" else L.hmin_outer_frac
            if frac is not None:
                thickness(f"{b}_hmin_{f}>={frac:g}C", b, f, h, frac * c, None, frac)
        for lim, kind in ((L.ring_speed_ratio_min, "lower"), (L.ring_speed_ratio_max, "upper")):
            if lim is None:
                continue
            r = y[oi[f"{b}_ring_speed_ratio"]]
            sign = 1 if kind == "lower" else -1
            templ.append((f"{b}_ring_speed_ratio{'>=' if sign > 0 else '<='}{lim:g}", kind,
                          f"{b}_ring_speed_ratio", "-", 0.01, "0.01", 0.01, lim))
            rows.append((sign * (r - lim) / 0.01, r, lim))
    for lim, kind in ((L.flow_min_m3s, "lower"), (L.flow_max_m3s, "upper")):
        if lim is None:
            continue
        sign = 1 if kind == "lower" else -1
        templ.append((f"flow_total{'>=' if sign > 0 else '<='}{lim / L_PER_MIN:g}L/min", kind,
                      "flow_total_m3s", "m3/s", L_PER_MIN, "L/min", L_PER_MIN, lim))
        rows.append((sign * (flow - lim) / L_PER_MIN, flow, lim))
    # model validity (never relaxed, also in the feasibility phase): every film's eccentricity
    # ratio <= EPS_VALID, so that no iterate leaves the thin-film model's domain
    for b in model.bearing_names:
        for f in ("inner", "outer"):
            h, c = film(b, f)
            thickness(f"{b}_{f}_film_valid(eps<={EPS_VALID:g})", b, f, h, (1 - EPS_VALID) * c, None, 1 - EPS_VALID)
    return templ, rows
