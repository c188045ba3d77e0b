"""Grid convergence of the plain bearing with the Raimondi & Boyd inlet, and the table comparison.

``plain_bearing_characteristics(..., inlet="max_film")`` (film starting at the maximum film thickness,
Swift-Stieber cavitation elsewhere) for L/D = 1, 1/2, 1/4 and eps = 0.1, 0.2, 0.4, 0.6, 0.8, 0.9 on
grids refined by 2 in both directions (48 x 13, 96 x 25, 192 x 49, 384 x 97 nodes: 12 to 96 axial
intervals) and on the grid of the table test (:data:`TEST_GRID`).  From the three finest grids: the
observed order p = log2((f1 - f2) / (f2 - f3)) and the Richardson estimate f* = f3 + (f3 - f2) / 3
(formal order 2; the free rupture boundary makes the observed order noisy, see the CSV).  Every
grid's error is given against f* and every value against the table of Raimondi & Boyd (1958),
read from ``tests/test_plain.py`` (the one copy of the table, with its citation).

Writes <out>/raimondi_boyd.csv (default output/raimondi_boyd, git-ignored; --results: the
repository's results/; one row per L/D, eps, quantity and grid) and prints, per table
point, the test grid's and the Richardson estimate's differences from the table.  Runtime about
two minutes (the 384 x 97 grid takes most of it).
"""

from __future__ import annotations

import csv
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # the checkout's frbcas, also without an install

import numpy as np  # noqa: E402

from frbcas import cli  # noqa: E402
from frbcas.plain import max_film_grid, plain_bearing_characteristics  # noqa: E402
from frbcas.reference import raimondi_boyd  # noqa: E402

RESULTS = "results"
SERIES = [(48, 13), (96, 25), (192, 49), (384, 97)]
QUANTS = ("sommerfeld", "attitude_deg", "friction_variable", "flow_variable", "side_flow_ratio", "pressure_ratio")
#: quantities compared as differences (not relative differences)
ABSOLUTE = ("attitude_deg", "side_flow_ratio")


def diff(q, v, ref):
    return v - ref if q in ABSOLUTE else v / ref - 1


def _main(argv=None):
    ap = cli.parser(__doc__)
    cli.add_out(ap, "output/raimondi_boyd", results=RESULTS)
    args = ap.parse_args(argv)
    OUT = cli.resolve_out(args, RESULTS)
    OUT.mkdir(parents=True, exist_ok=True)
    table, test_grid = raimondi_boyd(), max_film_grid(1.0)   # the shipped table; the default grid of its inlet
    grids = SERIES + ([test_grid] if test_grid not in SERIES else [])
    t0 = time.time()
    res = {}
    for ld, points in table.items():
        eps = np.array(sorted(points))
        for g in grids:
            t = time.time()
            res[(ld, g)] = plain_bearing_characteristics(ld, eps, n_theta=g[0], n_z=g[1], inlet="max_film")
            print(f"L/D={ld:g} {g[0]}x{g[1]}: {time.time() - t:.1f} s")
    rows = []
    worst = {}
    for ld, points in table.items():
        eps = sorted(points)
        for k, e in enumerate(eps):
            ref = dict(zip(QUANTS, points[e]))
            for q in QUANTS:
                f = np.array([getattr(res[(ld, g)], q)[k] for g in SERIES[-3:]])
                d1, d2 = f[0] - f[1], f[1] - f[2]
                p_obs = np.log2(d1 / d2) if d1 * d2 > 0 else np.nan
                rich = f[2] + (f[2] - f[1]) / 3.0
                for g in grids:
                    v = getattr(res[(ld, g)], q)[k]
                    rows.append(dict(l_over_d=ld, eccentricity=e, quantity=q, n_theta=g[0], n_z=g[1],
                                     is_test_grid=g == test_grid, value=v, richardson=rich, observed_order=p_obs,
                                     grid_error=diff(q, v, rich), table=ref[q], table_diff=diff(q, v, ref[q])))
                    if g == test_grid:
                        w = worst.setdefault(q, [0.0, 0.0])
                        w[0] = max(w[0], abs(diff(q, v, rich)))
                        w[1] = max(w[1], abs(diff(q, v, ref[q])))
                rows.append(dict(l_over_d=ld, eccentricity=e, quantity=q, n_theta="richardson", n_z="",
                                 is_test_grid=False, value=rich, richardson=rich, observed_order=p_obs,
                                 grid_error=0.0, table=ref[q], table_diff=diff(q, rich, ref[q])))
    with open(OUT / "raimondi_boyd.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, (float, np.floating)) else v) for k, v in r.items()})
    print(f"wrote {OUT / 'raimondi_boyd.csv'} ({time.time() - t0:.0f} s)")
    tg = f"{test_grid[0]}x{test_grid[1]}"
    for ld, points in table.items():
        for e in sorted(points):
            sel = {(r["quantity"], r["n_theta"]): r for r in rows if r["l_over_d"] == ld and r["eccentricity"] == e}
            parts = []
            for q, lab in zip(QUANTS, ("S", "phi", "(R/c)f", "Q", "Qs/Q", "P/pmax")):
                a, b = sel[(q, test_grid[0])]["table_diff"], sel[(q, "richardson")]["table_diff"]
                if q == "attitude_deg":
                    parts.append(f"{lab} {a:+.2f}/{b:+.2f} deg")
                elif q == "side_flow_ratio":
                    parts.append(f"{lab} {a:+.3f}/{b:+.3f}")
                else:
                    parts.append(f"{lab} {100 * a:+.1f}/{100 * b:+.1f}%")
            print(f"L/D={ld:<4g} eps={e:.1f} ({tg}/Richardson - table): " + ", ".join(parts))
    print(f"{tg} worst |grid error| (vs Richardson) / |difference from the table|:")
    for q, (ge, td) in worst.items():
        print(f"  {q:18s} {ge:.4g} / {td:.4g}" + (" (absolute)" if q in ABSOLUTE else " (relative)"))
    return cli.EXIT_OK


def main(argv=None) -> int:
    return cli.run(_main, argv)


if __name__ == "__main__":
    sys.exit(main())
