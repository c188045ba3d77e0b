"""Grid convergence of the coupled model: equilibrium and transient quantities against the film grid.

For a sequence of FD film grids refined by 2 in both directions, the coupled turbocharger model is
built and

* its static equilibrium at the configured speed (gravity, no unbalance): per bearing the ring speed
  ratio, both film eccentricities, both friction powers and both supply flows;
* optionally a transient from that equilibrium with the configured unbalance (``duration`` s, stopped
  by a film breakdown), and over the fixed time window ``window`` = (t0, t1): per bearing the
  largest eccentricities of both films, the mean ring speed ratio and the frequency of the largest
  spectral peak of the ring's X motion (the whirl; Hann window, 8x zero padding, parabolic
  interpolation of the peak); and the time of a film breakdown (``breakdown_ms``, NaN when the run
  reached its end).

Each quantity gets a Richardson estimate from the three finest grids of its sequence,
f* = f3 + (f3 - f2) / (2^p - 1) with the observed order p = log2((f1 - f2) / (f2 - f3)) when it lies
in [0.5, 4] (else the formal order 2), or from the two finest with p = 2 when only two grids have
the quantity, and every grid's error against f*.  ``scripts/grid_study.py --coupled`` writes the
table and a figure.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

EQ_QUANTITIES = ("ring_speed_ratio", "eps_inner", "eps_outer", "power_inner_W", "power_outer_W",
                 "flow_supply_inner_m3s", "flow_supply_outer_m3s")
TR_QUANTITIES = ("max_eps_inner", "max_eps_outer", "mean_ring_speed_ratio", "whirl_hz")


def peak_frequency(t, x) -> float:
    """Frequency (Hz) of the largest spectral peak of x(t) (uniform t): Hann window, mean removed,
    8x zero padding, parabolic interpolation of the log amplitude."""
    x = np.asarray(x, float) - np.mean(x)
    n = x.size
    dt = float(t[1] - t[0])
    X = np.abs(np.fft.rfft(x * np.hanning(n), 8 * n))
    f = np.fft.rfftfreq(8 * n, dt)
    i = int(np.argmax(X[1:]) + 1)
    if i + 1 >= X.size:
        return float(f[i])
    a, b, c = np.log(X[i - 1:i + 2] + 1e-300)
    d = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
    return float(f[i] + d * (f[1] - f[0]))


@dataclass
class GridStudy:
    """Values per (quantity, grid) and the Richardson estimates."""

    values: dict = field(default_factory=dict)         # (quantity, grid) -> value
    grids: dict = field(default_factory=dict)          # quantity -> [grids in refinement order]
    seconds: dict = field(default_factory=dict)        # (part, grid) -> wall seconds
    notes: list = field(default_factory=list)

    def estimate(self, q: str) -> tuple[float, float | None]:
        """(Richardson estimate, observed order or None) of quantity ``q``."""
        gs = self.grids[q]
        f = [self.values[(q, g)] for g in gs]
        if len(f) >= 3:
            f1, f2, f3 = f[-3:]
            d1, d2 = f1 - f2, f2 - f3
            p = math.log2(d1 / d2) if d1 * d2 > 0 else float("nan")
            p_used = p if 0.5 <= p <= 4 else 2.0
            return f3 + (f3 - f2) / (2 ** p_used - 1), (p if math.isfinite(p) else None)
        if len(f) == 2:
            return f[1] + (f[1] - f[0]) / 3.0, None
        return f[0], None

    def rows(self) -> list[dict]:
        """One row per quantity and grid (the sequence, then the extra grids), with the error
        against the quantity's Richardson estimate."""
        out = []
        for q, gs in self.grids.items():
            est, p = self.estimate(q)
            pts = [(f"{g[0]}x{g[1]}", self.values[(q, g)], False) for g in gs]
            pts += [(tag, v, True) for (qq, tag), v in getattr(self, "extra", {}).items() if qq == q]
            for tag, v, is_extra in pts:
                rel = (v - est) / est if est != 0 and math.isfinite(est) else float("nan")
                out.append(dict(quantity=q, grid=tag, extra=is_extra, value=v, richardson=est,
                                observed_order=p if p is not None else float("nan"), rel_error=rel))
        return out


def whirl_frequency(t, x, y, centre) -> float:
    """Mean whirl frequency (Hz; > 0 forward, in the sense of rotation) of the orbit (x, y)(t)
    about ``centre``: the unwrapped angle of the position vector, its change over the window / 2 pi
    T.  Exact for a circular whirl of any amplitude history, and meaningful over less than one
    whirl period, where a spectral peak is not."""
    ang = np.unwrap(np.angle((np.asarray(x) - centre[0]) + 1j * (np.asarray(y) - centre[1])))
    return float((ang[-1] - ang[0]) / (2 * np.pi * (t[-1] - t[0])))


def breakdown_time(sol, bearings, fraction=0.05) -> float:
    """First time (s) at which any film's eccentricity ratio reaches 1 - ``fraction`` (the
    breakdown test of the transient), interpolated linearly between output points."""
    t = sol.t
    first = np.inf
    for b in bearings:
        for f in ("inner", "outer"):
            e = sol[f"{b}_eps_{f}"]
            k = np.nonzero(e >= 1 - fraction)[0]
            if k.size and k[0] > 0:
                i = k[0]
                s = (1 - fraction - e[i - 1]) / (e[i] - e[i - 1])
                first = min(first, t[i - 1] + s * (t[i] - t[i - 1]))
            elif k.size:
                first = min(first, t[0])
    return float(first) if np.isfinite(first) else float(t[-1])


def _transient_stats(sol, bearings, window):
    t = sol.t
    sel = (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
    if t[-1] < window[1] - 1e-9:
        raise ValueError(f"coupled grid study: the transient ended at {1e3 * t[-1]:.2f} ms, before the end of "
                         f"the statistics window {1e3 * window[1]:.2f} ms; choose an earlier window")
    out = {}
    for b in bearings:
        out[f"{b}_max_eps_inner"] = float(np.max(sol[f"{b}_eps_inner"][sel]))
        out[f"{b}_max_eps_outer"] = float(np.max(sol[f"{b}_eps_outer"][sel]))
        out[f"{b}_mean_ring_speed_ratio"] = float(np.mean(sol[f"{b}_ring_speed_ratio"][sel]))
        x, y = sol[f"{b}_ring_x_m"], sol[f"{b}_ring_y_m"]
        out[f"{b}_whirl_hz"] = whirl_frequency(t[sel], x[sel], y[sel], (x[0], y[0]))
    return out


def coupled_grid_study(tc, grids, *, transient_grids=(), extra=(), duration=0.08, window=(0.002, 0.012),
                       rtol=1e-6, progress=print) -> GridStudy:
    """Run the study on ``grids`` (equilibria) and ``transient_grids`` (transients), each a list of
    (n_theta, n_z) of every film refined by 2 from one to the next, coarse first.  ``extra``: further
    grid specs (e.g. an (inner, outer) pair such as the default) evaluated for both parts and
    compared with the estimates (``GridStudy.extra``), not used in them."""
    from .integrate import TransientError, simulate
    from .solvers import IDASSolver
    from .steady import equilibrium
    from .system import TurbochargerModel

    from .system import grid_tag, normalise_grid

    st = GridStudy()
    grids = [tuple(g) for g in grids]
    transient_grids = [tuple(g) for g in transient_grids]
    extra = [normalise_grid(g) for g in extra]
    st.extra = {}

    def size(g):
        gi, go = normalise_grid(g)
        return gi[0] * gi[1] + go[0] * go[1]

    for g in sorted(set(grids) | set(transient_grids), key=size) + extra:
        is_extra = g in extra and g not in grids
        t0 = time.time()
        model = TurbochargerModel(tc, grid=g)
        names = model.bearing_names
        eq = equilibrium(model)
        st.seconds[("build+equilibrium", g)] = time.time() - t0
        if is_extra:
            o = dict(eq)
            for b in names:
                for q in EQ_QUANTITIES:
                    st.extra[(f"{b}_{q}", grid_tag(g))] = float(o[f"{b}_{q}"])
        elif g in grids:
            o = dict(eq)
            for b in names:
                for q in EQ_QUANTITIES:
                    key = f"{b}_{q}"
                    st.values[(key, g)] = float(o[key])
                    st.grids.setdefault(key, []).append(g)
        if is_extra or g in transient_grids:
            t1 = time.time()
            try:
                sol = simulate(model, solver=IDASSolver(rtol=rtol), duration=duration, x0=eq.x, progress=False)
                t_break = float("nan")
            except TransientError as err:
                if err.reason != "film_breakdown" or err.solution is None:
                    raise
                sol = err.solution
                t_break = 1e3 * breakdown_time(sol, names)
                st.notes.append(f"{grid_tag(g)}: {err}")
            st.seconds[("transient", g)] = time.time() - t1
            stats = {"breakdown_ms": t_break, **_transient_stats(sol, names, window)}
            for key, v in stats.items():
                if is_extra:
                    st.extra[(key, grid_tag(g))] = v
                else:
                    st.values[(key, g)] = v
                    st.grids.setdefault(key, []).append(g)
        if progress:
            progress(f"grid {grid_tag(g)}: " + ", ".join(f"{k} {v:.1f} s" for (k, gg), v in st.seconds.items()
                                                       if gg == g))
    return st
