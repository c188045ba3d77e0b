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
        out = []
        for q, gs in self.grids.items():
            est, p = self.estimate(q)
            for g in gs:
                v = self.values[(q, g)]
                rel = (v - est) / est if est != 0 else float("nan")
                out.append(dict(quantity=q, n_theta=g[0], n_z=g[1], value=v, richardson=est,
                                observed_order=p if p is not None else float("nan"), rel_error=rel))
        return out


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
        out[f"{b}_whirl_hz"] = peak_frequency(t[sel], sol[f"{b}_ring_x_m"][sel])
    return out


def coupled_grid_study(tc, grids, *, transient_grids=(), duration=0.08, window=(0.002, 0.012), rtol=1e-6,
                       progress=print) -> GridStudy:
    """Run the study on ``grids`` (equilibria) and ``transient_grids`` (transients), each a list of
    (n_theta, n_z) refined by 2 from one to the next, coarse first."""
    from .integrate import TransientError, simulate
    from .steady import equilibrium
    from .system import TurbochargerModel

    st = GridStudy()
    for g in sorted(set(map(tuple, grids)) | set(map(tuple, transient_grids)), key=lambda g: g[0] * g[1]):
        t0 = time.time()
        model = TurbochargerModel(tc, grid=g)
        names = model.bearing_names
        eq = equilibrium(model)
        st.seconds[("build+equilibrium", g)] = time.time() - t0
        if tuple(g) in map(tuple, grids):
            o = eq.outputs
            for b in names:
                for q in EQ_QUANTITIES:
                    key = f"{b}_{q}"
                    st.values[(key, g)] = float(o[key])
                    st.grids.setdefault(key, []).append(g)
        if tuple(g) in map(tuple, transient_grids):
            t1 = time.time()
            try:
                sol = simulate(model, duration=duration, x0=eq.x, rtol=rtol, progress=False)
                t_break = float("nan")
            except TransientError as err:
                if err.reason != "film_breakdown" or err.solution is None:
                    raise
                sol = err.solution
                t_break = 1e3 * float(sol.t[-1])
                st.notes.append(f"{g[0]}x{g[1]}: {err}")
            st.seconds[("transient", g)] = time.time() - t1
            st.values[("breakdown_ms", g)] = t_break
            st.grids.setdefault("breakdown_ms", []).append(g)
            for key, v in _transient_stats(sol, names, window).items():
                st.values[(key, g)] = v
                st.grids.setdefault(key, []).append(g)
        if progress:
            progress(f"grid {g[0]}x{g[1]}: " + ", ".join(f"{k} {v:.1f} s" for (k, gg), v in st.seconds.items()
                                                         if gg == g))
    return st
