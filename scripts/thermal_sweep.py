#!/usr/bin/env python
"""Ring speed ratio and film temperatures of the default turbocharger against speed: the thermal
model (frbcas.thermal) beside the isothermal films.

For each speed the static equilibrium under gravity (no unbalance) of the configured turbocharger
(its [thermal] model, by default the lumped energy balance of the Table 1 preset) and of the same
turbocharger with ``thermal = "isothermal"`` (the fixed film temperatures of [oil]); each speed
starts from the previous one's equilibrium.  Writes <out>/thermal_sweep.csv, thermal_sweep.png and
thermal_sweep.md (default output/thermal_sweep, git-ignored; --results: results/thermal/).
About 1 minute at the default grids.
"""

from __future__ import annotations

import csv
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # the checkout's frbcas, also without an install

import numpy as np  # noqa: E402

from frbcas import cli  # noqa: E402
from frbcas.steady import EquilibriumError, equilibrium  # noqa: E402
from frbcas.system import TurbochargerModel  # noqa: E402

RESULTS = "results/thermal"
SPEEDS = [float(s) for s in range(20000, 160001, 10000)]
PER_BEARING = ("ring_speed_ratio", "T_inner_C", "T_outer_C", "T_ring_C", "power_inner_W", "power_outer_W",
               "Q_oil_inner_W", "Q_oil_outer_W", "Q_shaft_W", "Q_housing_W", "Q_ring_in_W", "flow_supply_inner_m3s",
               "flow_supply_outer_m3s", "eps_outer")


def sweep(model, speeds, label):
    """Equilibrium rows against speed (continuation from the previous speed)."""
    rows, x0 = [], None
    for rpm in speeds:
        p = model.default_parameters(rpm, unbalance_scale=0.0)
        row = {"model": label, "speed_rpm": rpm, "status": "ok"}
        try:
            eq = equilibrium(model, p, x0=x0) if x0 is not None else equilibrium(model, p)
        except EquilibriumError:
            try:
                eq = equilibrium(model, p)     # from the default starts
            except EquilibriumError as err:
                row["status"] = f"no equilibrium: {err}"
                rows.append(row)
                x0 = None
                continue
        x0 = eq.x
        o = dict(eq)
        for b in model.bearing_names:
            for q in PER_BEARING:
                key = f"{b}_{q}"
                row[key] = o.get(key, float("nan"))
        rows.append(row)
        print(f"{label:10s} {rpm:8.0f} rpm: " + ", ".join(
            f"{b} ratio {row[f'{b}_ring_speed_ratio']:.4f}"
            + (f" T_i {row[f'{b}_T_inner_C']:.1f} C" if np.isfinite(row[f"{b}_T_inner_C"]) else "")
            for b in model.bearing_names), flush=True)
    return rows


def plot(rows, names, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.6))
    colours = {"compressor": "C0", "turbine": "C3"}
    for label, ls in (("thermal", "-"), ("isothermal", "--")):
        rr = [r for r in rows if r["model"] == label and r["status"] == "ok"]
        n = np.array([r["speed_rpm"] for r in rr]) / 1e3
        for b in names:
            c = colours.get(b, "k")
            ax[0].plot(n, [r[f"{b}_ring_speed_ratio"] for r in rr], ls, marker="o", ms=3, color=c, label=f"{b}, {label}")
            if label == "thermal":
                ax[1].plot(n, [r[f"{b}_T_inner_C"] for r in rr], "-", marker="^", ms=3, color=c, label=f"{b} inner film")
                ax[1].plot(n, [r[f"{b}_T_outer_C"] for r in rr], "--", marker="s", ms=3, color=c, label=f"{b} outer film")
                ax[1].plot(n, [r[f"{b}_T_ring_C"] for r in rr], ":", marker="d", ms=3, color=c, label=f"{b} ring")
            ax[2].plot(n, [r[f"{b}_power_inner_W"] + r[f"{b}_power_outer_W"] for r in rr], ls, marker="o", ms=3,
                       color=c, label=f"{b}, {label}")
    ax[0].set_ylabel("ring speed ratio")
    ax[0].set_title("ring speed ratio (equilibrium)")
    ax[1].set_ylabel("temperature (degC)")
    ax[1].set_title("thermal model: film and ring temperatures")
    ax[2].set_ylabel("friction loss, both films (W)")
    ax[2].set_title("friction loss per bearing")
    for a in ax:
        a.set_xlabel("shaft speed (krpm)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _main(argv=None):
    ap = cli.parser(__doc__)
    cli.add_config(ap)
    cli.add_grid(ap)
    cli.add_speed(ap, default=SPEEDS, several=True, positive=True, help="speeds (rpm)")
    cli.add_out(ap, "output/thermal_sweep", results=RESULTS)
    args = ap.parse_args(argv)
    out = cli.resolve_out(args, RESULTS)
    tc = cli.load_config(args.config, thermal=args.thermal)
    if not tc.thermal.active:
        raise cli.UsageError("--config", f"{args.config!r} has thermal.model = 'isothermal'; allowed a configuration "
                             "with the thermal model ('lumped' or 'adiabatic'), compared here with isothermal films")
    out.mkdir(parents=True, exist_ok=True)
    speeds = list(args.speed)
    t0 = time.time()
    mt = TurbochargerModel(tc, grid=args.grid)
    mi = TurbochargerModel(tc.updated({"thermal": "isothermal"}), grid=args.grid)
    names = mt.bearing_names
    rows = sweep(mt, speeds, "thermal") + sweep(mi, speeds, "isothermal")
    keys = ["model", "speed_rpm", "status"] + [f"{b}_{q}" for b in names for q in PER_BEARING]
    with open(out / "thermal_sweep.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r.get(k), float) else r.get(k, "")) for k in keys})
    plot(rows, names, out / "thermal_sweep.png")
    th = {r["speed_rpm"]: r for r in rows if r["model"] == "thermal"}
    iso = {r["speed_rpm"]: r for r in rows if r["model"] == "isothermal"}
    lines = [f"# Ring speed ratio and film temperatures against speed: thermal model ({tc.thermal.model}) and "
             "isothermal films", "",
             f"Generated by `python scripts/thermal_sweep.py --results` (configuration `{args.config}`, grid "
             f"{mt.grid_tag}).  Static equilibrium under gravity, no unbalance.  Thermal: the lumped energy balance "
             "of `frbcas.thermal` (journal, housing and supply temperatures of the configuration); isothermal: the "
             "fixed film temperatures of `[oil]`.", ""]
    for b in names:
        lines += [f"## {b} bearing", "",
                  "| speed (rpm) | ring speed ratio, thermal | isothermal | T inner film (C) | T outer film (C) | "
                  "T ring (C) | friction inner + outer (W), thermal | isothermal | heat to shaft (W) | to outer oil (W) |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for s in speeds:
            a, i = th[s], iso[s]
            if a["status"] != "ok" or i["status"] != "ok":
                lines.append(f"| {s:.0f} | {a['status']} | {i['status']} | | | | | | | |")
                continue
            lines.append(f"| {s:.0f} | {a[f'{b}_ring_speed_ratio']:.4f} | {i[f'{b}_ring_speed_ratio']:.4f} | "
                         f"{a[f'{b}_T_inner_C']:.1f} | {a[f'{b}_T_outer_C']:.1f} | {a[f'{b}_T_ring_C']:.1f} | "
                         f"{a[f'{b}_power_inner_W']:.0f} + {a[f'{b}_power_outer_W']:.0f} | "
                         f"{i[f'{b}_power_inner_W']:.0f} + {i[f'{b}_power_outer_W']:.0f} | "
                         f"{a[f'{b}_Q_shaft_W']:.0f} | {a[f'{b}_Q_oil_outer_W']:.0f} |")
        lines.append("")
    (out / "thermal_sweep.md").write_text("\n".join(lines))
    print(f"wrote {out / 'thermal_sweep.csv'}, .png, .md ({time.time() - t0:.0f} s)")
    return cli.EXIT_OK


def main(argv=None) -> int:
    return cli.run(_main, argv)


if __name__ == "__main__":
    sys.exit(main())
