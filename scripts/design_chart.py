"""Plain-bearing design charts (Raimondi & Boyd variables) from the FD film model.

Charts: Sommerfeld number S vs eccentricity, attitude angle vs eccentricity, friction variable
(R/c) f vs S, for L/D = 1/4, 1/2, 1, Reynolds (Swift-Stieber) cavitation, full-film Couette shear
as in the classic charts, with both inlet conventions of
:func:`frbcas.plain.plain_bearing_characteristics`:

* ``inlet="max_film"`` (solid): the film starts at the maximum film thickness, as Raimondi & Boyd
  assumed; default grid 96 x 25 (:func:`frbcas.plain.max_film_grid`).  Their table values for the
  three L/D (open squares; the copy in ``tests/test_plain.py`` with its citation) lie on these
  curves (``scripts/raimondi_boyd.py`` gives the differences per point).
* ``inlet="complementarity"`` (dashed): no inlet, the default of the package; grid 48 x 12.
  With no feed the exact complementarity solution lets the film reform where complementarity puts
  it, upstream of h_max: the attitude is higher, most at L/D = 1 and small eps.

and the long-bearing limit:

* closed form: Sommerfeld long bearing with the Guembel (half-Sommerfeld) condition
  (:func:`frbcas.plain.long_bearing_gumbel`);
* FD beside it: the mid-plane row of an L/D = 8 film (72 x 33 nodes), where end effects are below
  1e-3 -- with the Guembel condition (must lie on the closed form), with Swift-Stieber and the inlet
  at h_max (the Reynolds-condition long bearing of Raimondi & Boyd's L/D = infinity curve) and with
  Swift-Stieber without an inlet;
* FD whole-bearing values at L/D = 4 (Reynolds, complementarity inlet), to show the approach to
  the limit.

Note on the Swift-Stieber long bearing without an inlet: the complementarity solution then has
zero pressure and zero gradient at both ends of the pressure zone; in the 1-D limit the zone starts
where h equals h at its end, upstream of h_min, and the attitude is near 90 deg.  So the no-feed
mid-plane Reynolds curve is NOT the L/D = infinity curve of the charts; with the inlet at h_max it
is.

The mid-plane friction is not computed (the film's torque is a whole-film integral); the
long-bearing friction curve is the closed form.  The CSV has every FD value with the table value and
the difference (relative; attitude and Q_s/Q absolute) where the table has the point.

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
from frbcas.grid import FilmGrid, NoFeed  # noqa: E402
from frbcas.plain import long_bearing_gumbel, plain_bearing_characteristics  # noqa: E402
from frbcas.reference import raimondi_boyd  # noqa: E402

RESULTS = "results"
EPS = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
LDS = (0.25, 0.5, 1.0)


KEYS = ("sommerfeld", "attitude_deg", "friction_variable", "flow_variable", "side_flow_ratio", "pressure_ratio")


def midplane_long_bearing(eps, cavitation, l_over_d=8.0, grid=(72, 33), inlet_at_hmax=False):
    """S and attitude of the mid-plane row of a long FD film (load per unit length); with
    ``inlet_at_hmax`` the film starts at h_max (ambient grid column 0 turned to theta = pi)."""
    R, c, mu, N = 0.025, 25e-6, 0.02, 50.0
    L = 2 * R * l_over_d
    g = FilmGrid(grid[0], grid[1], NoFeed(), R, L, ambient_columns=(0,) if inlet_at_hmax else ())
    fm = FilmModel(FilmGeometry(R, L, c), g, cavitation=cavitation)
    phi = np.pi if inlet_at_hmax else 0.0
    th, dth = fm.grid.theta + phi, fm.grid.dtheta
    S, att = [], []
    for e in eps:
        s = fm.solve(x=e * c, omega_a=2 * np.pi * N, mu=mu, phi=phi)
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
    # Raimondi & Boyd (1958) full-bearing table {L/D: {eps: (S, phi, (R/c)f, Q/(RcNL), Qs/Q, P/pmax)}},
    # shipped with its citation in frbcas/data/raimondi_boyd_1958.csv
    table = raimondi_boyd()
    rows = []
    fdm = {ld: plain_bearing_characteristics(ld, EPS, inlet="max_film") for ld in LDS}
    fd = {ld: plain_bearing_characteristics(ld, EPS) for ld in LDS}
    fd4 = plain_bearing_characteristics(4.0, EPS)
    lb = long_bearing_gumbel(EPS)
    S_mg, a_mg = midplane_long_bearing(EPS, "gumbel")
    S_mr, a_mr = midplane_long_bearing(EPS, "reynolds")
    S_mi, a_mi = midplane_long_bearing(EPS, "reynolds", inlet_at_hmax=True)
    for inlet, res in (("max_film", fdm), ("complementarity", {**fd, 4.0: fd4})):
        for ld, r in res.items():
            for k, e in enumerate(EPS):
                row = dict(l_over_d=ld, source=f"fd_reynolds_{inlet}_{r.grid[0]}x{r.grid[1]}", eccentricity=e,
                           **{q: getattr(r, q)[k] for q in KEYS})
                ref = table.get(ld, {}).get(round(float(e), 2))
                if ref is not None:
                    for q, v in zip(KEYS, ref):
                        row[f"rb_{q}"] = v
                        row[f"diff_{q}"] = (row[q] - v) if q in ("attitude_deg", "side_flow_ratio") else row[q] / v - 1
                rows.append(row)
    for k, e in enumerate(EPS):
        rows.append(dict(l_over_d="inf", source="closed_form_gumbel_long", eccentricity=e,
                         sommerfeld=lb["sommerfeld"][k], attitude_deg=lb["attitude_deg"][k],
                         friction_variable=lb["friction_variable"][k]))
        rows.append(dict(l_over_d="inf", source="fd_midplane_gumbel_LD8_72x33", eccentricity=e,
                         sommerfeld=S_mg[k], attitude_deg=a_mg[k]))
        rows.append(dict(l_over_d="inf", source="fd_midplane_reynolds_max_film_LD8_72x33", eccentricity=e,
                         sommerfeld=S_mi[k], attitude_deg=a_mi[k]))
        rows.append(dict(l_over_d="inf", source="fd_midplane_reynolds_complementarity_LD8_72x33", eccentricity=e,
                         sommerfeld=S_mr[k], attitude_deg=a_mr[k]))
    for ld, pts in table.items():
        for e, v in sorted(pts.items()):
            rows.append(dict(l_over_d=ld, source="raimondi_boyd_1958", eccentricity=e, **dict(zip(KEYS, v))))
    fields = ["l_over_d", "source", "eccentricity", *KEYS] + [f"rb_{q}" for q in KEYS] + [f"diff_{q}" for q in KEYS]
    with open(OUT / "design_chart.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, (float, np.floating)) else v) for k, v in r.items()})

    fig, axs = plt.subplots(1, 3, figsize=(15, 6.2))
    colors = {0.25: "C0", 0.5: "C1", 1.0: "C2", 4.0: "0.5"}
    for ld in LDS:
        r, rc = fdm[ld], fd[ld]
        lab = f"FD L/D={ld:g}, inlet at h_max"
        axs[0].semilogy(EPS, r.sommerfeld, "-", color=colors[ld], marker="o", ms=3, label=lab)
        axs[1].plot(EPS, r.attitude_deg, "-", color=colors[ld], marker="o", ms=3, label=lab)
        axs[2].loglog(r.sommerfeld, r.friction_variable, "-", color=colors[ld], marker="o", ms=3, label=lab)
        labc = f"FD L/D={ld:g}, no inlet (complementarity)"
        axs[0].semilogy(EPS, rc.sommerfeld, "--", color=colors[ld], lw=0.8, label=labc)
        axs[1].plot(EPS, rc.attitude_deg, "--", color=colors[ld], lw=0.8, label=labc)
        axs[2].loglog(rc.sommerfeld, rc.friction_variable, "--", color=colors[ld], lw=0.8, label=labc)
        rb = np.array([[e, *v] for e, v in sorted(table[ld].items())])
        lab_rb = f"Raimondi & Boyd L/D={ld:g}"
        axs[0].plot(rb[:, 0], rb[:, 1], "s", mfc="none", color=colors[ld], label=lab_rb)
        axs[1].plot(rb[:, 0], rb[:, 2], "s", mfc="none", color=colors[ld], label=lab_rb)
        axs[2].loglog(rb[:, 1], rb[:, 3], "s", mfc="none", color=colors[ld], label=lab_rb)
    for ax, y in ((axs[0], fd4.sommerfeld), (axs[1], fd4.attitude_deg)):
        ax.plot(EPS, y, "--", color=colors[4.0], marker="o", ms=3, label="FD L/D=4, no inlet")
    axs[2].loglog(fd4.sommerfeld, fd4.friction_variable, "--", color=colors[4.0], marker="o", ms=3,
                  label="FD L/D=4, no inlet")
    e_f = np.linspace(0.05, 0.95, 91)
    lbf = long_bearing_gumbel(e_f)
    for ax, y in ((axs[0], lbf["sommerfeld"]), (axs[1], lbf["attitude_deg"])):
        ax.plot(e_f, y, "k-", lw=1.5, label="long bearing, Guembel (closed form)")
    axs[2].loglog(lbf["sommerfeld"], lbf["friction_variable"], "k-", lw=1.5, label="long bearing, Guembel (closed form)")
    axs[0].plot(EPS, S_mg, "kx", label="FD mid-plane L/D=8, Guembel")
    axs[1].plot(EPS, a_mg, "kx", label="FD mid-plane L/D=8, Guembel")
    axs[0].plot(EPS, S_mi, "k^", mfc="none", ms=5, label="FD mid-plane L/D=8, Reynolds, inlet at h_max")
    axs[1].plot(EPS, a_mi, "k^", mfc="none", ms=5, label="FD mid-plane L/D=8, Reynolds, inlet at h_max")
    axs[0].plot(EPS, S_mr, "k+", ms=9, label="FD mid-plane L/D=8, Reynolds, no inlet")
    axs[1].plot(EPS, a_mr, "k+", ms=9, label="FD mid-plane L/D=8, Reynolds, no inlet")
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
    fig.legend(list(seen.values()), list(seen), loc="lower center", ncol=4, fontsize=7, frameon=False)
    fig.suptitle("Full plain journal bearing, FD film (Reynolds cavitation; inlet at h_max 96x25, no inlet 48x12) "
                 "and long-bearing limit")
    fig.tight_layout(rect=(0, 0.26, 1, 1))
    fig.savefig(OUT / "design_chart.png", dpi=80)
    print(f"wrote {OUT / 'design_chart.csv'} and {OUT / 'design_chart.png'}")
    for r in rows:
        if "rb_sommerfeld" not in r or not r["source"].startswith("fd_reynolds_max_film"):
            continue
        print(f"max_film L/D={r['l_over_d']:g} eps={r['eccentricity']:.1f}: S {100 * r['diff_sommerfeld']:+.1f}%, "
              f"phi {r['diff_attitude_deg']:+.2f} deg, (R/c)f {100 * r['diff_friction_variable']:+.1f}%, "
              f"Q {100 * r['diff_flow_variable']:+.1f}%, Qs/Q {r['diff_side_flow_ratio']:+.3f}, "
              f"P/pmax {100 * r['diff_pressure_ratio']:+.1f}%")
    print("mid-plane Guembel vs closed form: S", np.round(S_mg / lb["sommerfeld"] - 1, 4),
          "attitude", np.round(a_mg - lb["attitude_deg"], 3))
    return cli.EXIT_OK


def main(argv=None) -> int:
    return cli.run(_main, argv)


if __name__ == "__main__":
    sys.exit(main())
