"""Plain-bearing design charts (Raimondi & Boyd variables) from the FD film model.

Charts: Sommerfeld number S vs eccentricity, attitude angle vs eccentricity, friction variable
(R/c) f vs S, for L/D = 1/4, 1/2, 1 (FD, Reynolds/Swift-Stieber cavitation, default grid 48 x 12,
full-film Couette shear as in the classic charts) and the long-bearing limit:

* closed form: Sommerfeld long bearing with the Guembel (half-Sommerfeld) condition
  (:func:`frbcas.plain.long_bearing_gumbel`);
* FD beside it: the mid-plane row of an L/D = 8 film (72 x 33 nodes), where end effects are below
  1e-3 -- with the Guembel condition (must lie on the closed form) and with Swift-Stieber (the
  Reynolds-condition long bearing, for which no closed form is used);
* FD whole-bearing values at L/D = 4 (Reynolds), to show the approach to the limit.

Note on the Swift-Stieber long bearing: with no feed, the exact complementarity solution lets the
film reform where complementarity puts it (zero pressure and zero gradient at both ends of the
pressure zone); in the 1-D limit the zone then starts where h equals h at its end, upstream of
h_min, and the attitude is near 90 deg.  Raimondi & Boyd instead fix p = 0 at h_max (an oil
supply there).  At L/D <= 1 side leakage makes the difference small (S within 2.5% of their
table), but the no-feed mid-plane Reynolds curve is NOT their L/D = infinity curve.

The mid-plane friction is not computed (the film's torque is a whole-film integral); the
long-bearing friction curve is the closed form.  Raimondi & Boyd (1958) values are included in the
CSV for L/D = 1 only (the table as reproduced in Shigley's Mechanical Engineering Design), with
the FD relative differences.

Writes <out>/design_chart.csv and design_chart.png (default output/design_chart, git-ignored;
--results: the repository's results/).
"""

from __future__ import annotations

import csv
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # the checkout's frbcas, also without an install

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from frbcas import cli  # noqa: E402
from frbcas.film import FilmGeometry, FilmModel  # noqa: E402
from frbcas.plain import long_bearing_gumbel, plain_bearing_characteristics  # noqa: E402

RESULTS = "results"
EPS = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
LDS = (0.25, 0.5, 1.0)
# Raimondi & Boyd, L/D = 1, full journal bearing: eps -> (S, phi, (R/c)f, Q/(RcNL), Qs/Q, P/pmax)
RB_LD1 = {
    0.1: (1.33, 79.5, 26.4, 3.37, 0.150, 0.540),
    0.2: (0.631, 74.02, 12.8, 3.59, 0.280, 0.529),
    0.4: (0.264, 63.10, 5.79, 3.99, 0.497, 0.484),
    0.6: (0.121, 50.58, 3.22, 4.33, 0.680, 0.415),
    0.8: (0.0446, 36.24, 1.70, 4.62, 0.842, 0.313),
    0.9: (0.0188, 26.45, 1.05, 4.74, 0.919, 0.247),
}
KEYS = ("sommerfeld", "attitude_deg", "friction_variable", "flow_variable", "side_flow_ratio", "pressure_ratio")


def midplane_long_bearing(eps, cavitation, l_over_d=8.0, grid=(72, 33)):
    """S and attitude of the mid-plane row of a long FD film (load per unit length)."""
    R, c, mu, N = 0.025, 25e-6, 0.02, 50.0
    fm = FilmModel(FilmGeometry(R, 2 * R * l_over_d, c), grid, cavitation=cavitation)
    th, dth = fm.grid.theta, fm.grid.dtheta
    S, att = [], []
    for e in eps:
        s = fm.solve(x=e * c, omega_a=2 * np.pi * N, mu=mu)
        row = np.maximum(s.pressure_raw[:, grid[1] // 2], 0.0)
        fx, fy = -np.sum(row * np.cos(th)) * dth * R, -np.sum(row * np.sin(th)) * dth * R
        w = np.hypot(fx, fy)
        S.append((R / c) ** 2 * mu * N / (w / (2 * R)))
        att.append(abs(np.degrees(np.arctan2(-fy, -fx))))  # load line (-F) to line of centres (+X)
    return np.array(S), np.array(att)


def _main(argv=None):
    ap = cli.parser(__doc__)
    cli.add_out(ap, "output/design_chart", results=RESULTS)
    args = ap.parse_args(argv)
    OUT = cli.resolve_out(args, RESULTS)
    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    fd = {ld: plain_bearing_characteristics(ld, EPS) for ld in LDS}
    fd4 = plain_bearing_characteristics(4.0, EPS)
    lb = long_bearing_gumbel(EPS)
    S_mg, a_mg = midplane_long_bearing(EPS, "gumbel")
    S_mr, a_mr = midplane_long_bearing(EPS, "reynolds")
    for ld, r in list(fd.items()) + [(4.0, fd4)]:
        for k, e in enumerate(EPS):
            row = dict(l_over_d=ld, source=f"fd_reynolds_{r.grid[0]}x{r.grid[1]}", eccentricity=e,
                       **{q: getattr(r, q)[k] for q in KEYS})
            if ld == 1.0 and float(e) in RB_LD1:
                for q, v in zip(KEYS, RB_LD1[float(e)]):
                    row[f"rb_{q}"] = v
                    row[f"diff_{q}"] = (row[q] - v) if q == "attitude_deg" else row[q] / v - 1
            rows.append(row)
    for k, e in enumerate(EPS):
        rows.append(dict(l_over_d="inf", source="closed_form_gumbel_long", eccentricity=e,
                         sommerfeld=lb["sommerfeld"][k], attitude_deg=lb["attitude_deg"][k],
                         friction_variable=lb["friction_variable"][k]))
        rows.append(dict(l_over_d="inf", source="fd_midplane_gumbel_LD8_72x33", eccentricity=e,
                         sommerfeld=S_mg[k], attitude_deg=a_mg[k]))
        rows.append(dict(l_over_d="inf", source="fd_midplane_reynolds_LD8_72x33", eccentricity=e,
                         sommerfeld=S_mr[k], attitude_deg=a_mr[k]))
    for e, v in RB_LD1.items():
        rows.append(dict(l_over_d=1.0, source="raimondi_boyd_1958", eccentricity=e, **dict(zip(KEYS, v))))
    fields = ["l_over_d", "source", "eccentricity", *KEYS] + [f"rb_{q}" for q in KEYS] + [f"diff_{q}" for q in KEYS]
    with open(OUT / "design_chart.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, (float, np.floating)) else v) for k, v in r.items()})

    fig, axs = plt.subplots(1, 3, figsize=(15, 5.8))
    colors = {0.25: "C0", 0.5: "C1", 1.0: "C2", 4.0: "0.5"}
    for ld, r in list(fd.items()) + [(4.0, fd4)]:
        ls = "--" if ld == 4.0 else "-"
        lab = f"FD, L/D = {ld:g}" + (" (Reynolds cavitation)" if ld == 4.0 else "")
        axs[0].semilogy(EPS, r.sommerfeld, ls, color=colors[ld], marker="o", ms=3, label=lab)
        axs[1].plot(EPS, r.attitude_deg, ls, color=colors[ld], marker="o", ms=3, label=lab)
        axs[2].loglog(r.sommerfeld, r.friction_variable, ls, color=colors[ld], marker="o", ms=3, label=lab)
    e_f = np.linspace(0.05, 0.95, 91)
    lbf = long_bearing_gumbel(e_f)
    for ax, y in ((axs[0], lbf["sommerfeld"]), (axs[1], lbf["attitude_deg"])):
        ax.plot(e_f, y, "k-", lw=1.5, label="long bearing, Guembel (closed form)")
    axs[2].loglog(lbf["sommerfeld"], lbf["friction_variable"], "k-", lw=1.5, label="long bearing, Guembel (closed form)")
    axs[0].plot(EPS, S_mg, "kx", label="FD mid-plane L/D=8, Guembel")
    axs[1].plot(EPS, a_mg, "kx", label="FD mid-plane L/D=8, Guembel")
    axs[0].plot(EPS, S_mr, "k+", ms=9, label="FD mid-plane L/D=8, Reynolds, no feed")
    axs[1].plot(EPS, a_mr, "k+", ms=9, label="FD mid-plane L/D=8, Reynolds, no feed")
    rb = np.array([[e, *v] for e, v in RB_LD1.items()])
    axs[0].plot(rb[:, 0], rb[:, 1], "s", mfc="none", color="C2", label="Raimondi & Boyd L/D=1")
    axs[1].plot(rb[:, 0], rb[:, 2], "s", mfc="none", color="C2", label="Raimondi & Boyd L/D=1")
    axs[2].loglog(rb[:, 1], rb[:, 3], "s", mfc="none", color="C2", label="Raimondi & Boyd L/D=1")
    axs[2].loglog(lbf["sommerfeld"], 2 * np.pi**2 * lbf["sommerfeld"], ":", color="k", lw=0.8, label="Petroff")
    axs[0].set(xlabel="eccentricity ratio \u03b5", ylabel="Sommerfeld number S", title="(a) load: S against \u03b5")
    axs[1].set(xlabel="eccentricity ratio \u03b5", ylabel="attitude angle \u03c6 (deg)",
               title="(b) attitude angle against \u03b5")
    axs[2].set(xlabel="Sommerfeld number S", ylabel="friction variable (R/c) f", title="(c) friction against S")
    for ax in axs:
        ax.grid(True, which="both", alpha=0.3)
    # one legend below the three charts (every entry once)
    seen = {}
    for ax in axs:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    fig.legend(list(seen.values()), list(seen), loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle("Full plain journal bearing, FD film (Reynolds cavitation, 48x12 nodes) and the long-bearing limit")
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    fig.savefig(OUT / "design_chart.png", dpi=80)
    print(f"wrote {OUT / 'design_chart.csv'} and {OUT / 'design_chart.png'}")
    d = [r for r in rows if r["l_over_d"] == 1.0 and "rb_sommerfeld" in r]
    for r in d:
        print(f"L/D=1 eps={r['eccentricity']:.1f}: S {100 * r['diff_sommerfeld']:+.1f}%, phi "
              f"{r['diff_attitude_deg']:+.2f} deg, (R/c)f {100 * r['diff_friction_variable']:+.1f}%, "
              f"Q {100 * r['diff_flow_variable']:+.1f}%, Qs/Q {100 * r['diff_side_flow_ratio']:+.1f}%, "
              f"P/pmax {100 * r['diff_pressure_ratio']:+.1f}%")
    print("mid-plane Guembel vs closed form: S", np.round(S_mg / lb["sommerfeld"] - 1, 4),
          "attitude", np.round(a_mg - lb["attitude_deg"], 3))


    return cli.EXIT_OK


def main(argv=None) -> int:
    return cli.run(_main, argv)


if __name__ == "__main__":
    sys.exit(main())
