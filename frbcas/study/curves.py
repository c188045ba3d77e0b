"""The study's characteristics as curves: the paper's Figure 5 (against speed) and Figure 6
(against each design ratio), and the summary table of the sweeps."""

from __future__ import annotations

import csv

import numpy as np

from .plan import PAPER_CLEARANCE_BAND, PAPER_LENGTH_BAND, RATIO_COLUMN, RATIO_LABEL, RATIOS, WORKING_SPEED_RPM


def same_value(a, b) -> bool:
    """``a`` equals ``b`` to 1e-12 relative (the inputs of study rows, read back from the CSV)."""
    return abs(float(a) - float(b)) <= 1e-12 * max(1.0, abs(float(b)))


def speed_curve(rows: list[dict], base: dict, mode: str = "steady") -> list[dict]:
    """Rows of the configured design (ratios ``base``) in ``mode``, sorted by speed."""
    out = [r for r in rows if r["mode"] == mode and all(same_value(r[c], base[c]) for c in base)]
    return sorted(out, key=lambda r: r["speed_rpm"])


def ratio_curve(rows: list[dict], base: dict, ratio: str, speed_rpm: float, mode: str = "steady") -> list[dict]:
    """Rows of the one-at-a-time sweep of ``ratio`` (others at ``base``) at ``speed_rpm``, sorted."""
    col = RATIO_COLUMN[ratio]
    others = [c for c in base if c != col]
    out = [r for r in rows if r["mode"] == mode and same_value(r["speed_rpm"], speed_rpm)
           and all(same_value(r[c], base[c]) for c in others)]
    return sorted(out, key=lambda r: r[col])


def _col(rows, name, scale=1.0):
    return np.array([r[name] * scale if r["status"] == "ok" else np.nan for r in rows], float)


_UM = "\u00b5m"
_BEARING_COLOURS = {"compressor": "tab:blue", "turbine": "tab:red"}
#: line style and marker of each quantity in Figures 5 and 6 (colour: the bearing)
_QSTYLE = {"outer": dict(ls="--", marker="s"), "inner": dict(ls="-", marker="^"),
           "total": dict(ls="-", marker="o", lw=2.0)}


def _bcolour(b, k=0):
    return _BEARING_COLOURS.get(b, f"C{k}")


def _flat_axis(a, y, unit, rel=1e-3):
    """A curve whose variation is below ``rel`` of its mean is drawn on an axis of +-5% around the
    mean and labelled constant (instead of stretching round-off into a trend)."""
    y = np.asarray(y, float)
    y = y[np.isfinite(y)]
    if y.size < 2:
        return
    mean = float(np.mean(y))
    span = float(y.max() - y.min())
    if mean != 0 and span <= rel * abs(mean):
        a.set_ylim(mean - 0.05 * abs(mean), mean + 0.05 * abs(mean))
        a.text(0.5, 0.55, f"constant: {mean:.4g} {unit}\n(varies by {span / abs(mean):.1e} of its value)",
               transform=a.transAxes, ha="center", fontsize=8, color="0.3")


def _failed_bearing(row, bearings):
    """The bearing a failed row's reason names (e.g. 'turbine outer film minimum thickness ...'),
    or None."""
    reason = str(row.get("reason", ""))
    named = [b for b in bearings if f"{b} inner film" in reason or f"{b} outer film" in reason]
    return named[0] if len(named) == 1 else None


def _mark_failed(a, x, rows, label=True, bearings=()):
    """Failed points (no value) as crosses on the bottom of the axis, by status; in the colour of
    the bearing the failure names (e.g. the film that broke down), else crimson."""
    bad = [(xi, r["status"], _failed_bearing(r, bearings)) for xi, r in zip(x, rows) if r["status"] != "ok"]
    if not bad:
        return
    import matplotlib.transforms as mtransforms
    tr = mtransforms.blended_transform_factory(a.transData, a.transAxes)
    for st, b in sorted({(s_, b_ or "") for _, s_, b_ in bad}):
        xs = [xi for xi, s_, b_ in bad if s_ == st and (b_ or "") == b]
        what = st.replace("_", " ") + (f" ({b} bearing)" if b else "")
        a.plot(xs, [0.04] * len(xs), "x", color=_bcolour(b) if b else "crimson", ms=8, mew=2, transform=tr,
               clip_on=False, label=f"no result: {what}" if label else None)


#: line style and marker of the heat flows in Figure 5's panel (i) (colour: the bearing)
_HEAT = (("Q_oil_inner_W", "oil, inner film", dict(ls=":", marker="v")),
         ("Q_oil_outer_W", "oil, outer film", dict(ls="--", marker="s")),
         ("Q_shaft_W", "shaft", dict(ls="-", marker="o")),
         ("Q_housing_W", "housing", dict(ls="-.", marker="D")))


def plot_speed_curves(rows, base, path, bearings=("compressor", "turbine"), mode="steady"):
    """The paper's Figure 5 for every bearing of ``bearings`` (colour: bearing; line style and
    marker: the film or quantity): flow out of the bearing, friction loss, minimum film
    thickness, mean outer and inner film pressure against speed, plus the linear stability (the
    largest real part of the eigenvalues, > 0 = unstable) and, with the thermal model, the ring
    speed ratio, the film and ring temperatures and where the friction heat goes.  Failed points
    are crosses at the bottom of each panel, in the colour of the bearing whose film failed; a
    quantity that does not change is drawn flat and labelled constant; one legend below the
    panels.  Returns None (nothing drawn) when the study has no speed curve: fewer than two
    speeds of the configured design (``--curve-speeds none``)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    cur = speed_curve(rows, base, mode)
    if len({float(r["speed_rpm"]) for r in cur}) < 2:
        return None
    bearings = tuple(bearings) if isinstance(bearings, (tuple, list)) else (bearings,)
    n = np.array([r["speed_rpm"] for r in cur]) / 1e3
    thermal = any(f"{b}_T_inner_C" in cur[0] for b in bearings)   # thermal model: a third row
    fig, ax = plt.subplots(3 if thermal else 2, 3, figsize=(12.5, 11.2 if thermal else 7.8))
    ax = ax.ravel()
    key = "hmin_min" if mode == "transient" else "hmin"
    for k, b in enumerate(bearings):
        c = _bcolour(b, k)
        kw = dict(color=c, ms=4)
        ax[0].plot(n, _col(cur, f"{b}_flow_m3s", 6e4), **kw, **_QSTYLE["total"])
        ax[0].plot(n, _col(cur, f"{b}_flow_supply_outer_m3s", 6e4), **kw, **_QSTYLE["outer"])
        ax[0].plot(n, _col(cur, f"{b}_flow_supply_inner_m3s", 6e4), **kw, **_QSTYLE["inner"])
        ax[1].plot(n, _col(cur, f"{b}_power_W"), **kw, **_QSTYLE["total"])
        ax[1].plot(n, _col(cur, f"{b}_power_outer_W"), **kw, **_QSTYLE["outer"])
        ax[1].plot(n, _col(cur, f"{b}_power_inner_W"), **kw, **_QSTYLE["inner"])
        for f in ("outer", "inner"):
            ax[2].plot(n, _col(cur, f"{b}_{key}_{f}_m", 1e6), **kw, **_QSTYLE[f])
        ax[3].plot(n, _col(cur, f"{b}_pmean_outer_Pa", 1e-3), **kw, **_QSTYLE["outer"])
        ax[4].plot(n, _col(cur, f"{b}_pmean_inner_Pa", 1e-3), **kw, **_QSTYLE["inner"])
        if thermal:
            ax[6].plot(n, _col(cur, f"{b}_ring_speed_ratio"), "-o", **kw)
            ax[7].plot(n, _col(cur, f"{b}_T_inner_C"), **kw, **_QSTYLE["inner"])
            ax[7].plot(n, _col(cur, f"{b}_T_outer_C"), **kw, **_QSTYLE["outer"])
            ax[7].plot(n, _col(cur, f"{b}_T_ring_C"), ls=":", marker="D", **kw)
            for q, _, st in _HEAT:
                ax[8].plot(n, _col(cur, f"{b}_{q}"), color=c, ms=3, **st)
    for i, unit in ((3, "kPa"), (4, "kPa")):   # a flat quantity: labelled constant (all bearings)
        ys = np.concatenate([ln.get_ydata() for ln in ax[i].lines])
        _flat_axis(ax[i], ys, unit)
    ax[0].set_ylabel("oil flow (L/min)")
    ax[0].set_title("(a) oil flow out of the bearing")
    ax[1].set_ylabel("friction loss (W)")
    ax[1].set_title("(b) friction loss")
    ax[2].set_ylabel(f"minimum film thickness ({_UM})" + ("\nminimum over the orbit" if mode == "transient" else ""))
    ax[2].set_title("(c) minimum film thickness")
    ax[3].set_ylabel("mean pressure (kPa)")
    ax[3].set_title("(d) mean pressure, outer film")
    ax[4].set_ylabel("mean pressure (kPa)")
    ax[4].set_title("(e) mean pressure, inner film")
    ax[5].plot(n, _col(cur, "max_real_1s"), "-o", color="k", ms=4)
    ax[5].axhline(0, color="k", lw=0.6)
    ax[5].set_ylabel("largest real part of the\neigenvalues (1/s)")
    ax[5].set_title("(f) linear stability: > 0 unstable")
    if thermal:
        ax[6].set_ylabel("ring speed ratio (-)")
        ax[6].set_title("(g) ring speed ratio")
        ax[7].set_ylabel("temperature (\u00b0C)")
        ax[7].set_title("(h) film and ring temperatures")
        ax[8].axhline(0, color="k", lw=0.6)
        ax[8].set_ylabel("heat flow (W)")
        ax[8].set_title("(i) where the friction heat goes")
    for a in ax:
        a.ticklabel_format(axis="y", useOffset=False)
        a.set_xlabel("shaft speed (krpm)")
        a.grid(alpha=0.3)
        _mark_failed(a, n, cur, label=a is ax[0], bearings=bearings)
    # one legend for the figure: colours (bearings), styles (films, quantities), failures
    h = [Line2D([], [], color=_bcolour(b, k), lw=2, label=f"{b} bearing") for k, b in enumerate(bearings)]
    h += [Line2D([], [], color="0.3", ms=5, label=lab, **_QSTYLE[q]) for q, lab in
          (("total", "bearing total (both films)"), ("outer", "outer film"), ("inner", "inner film"))]
    h += [Line2D([], [], color="k", marker="o", ms=4, label="(f) the rotor (all bearings)")]
    if thermal:
        h += [Line2D([], [], color="0.3", ls=":", marker="D", ms=4, label="(h) ring")]
        h += [Line2D([], [], color="0.3", ms=4, label=f"(i) {lab}", **st) for _, lab, st in _HEAT]
    h += [hh for hh, ll in zip(*ax[0].get_legend_handles_labels()) if ll.startswith("no result")]
    fig.legend(handles=h, loc="lower center", ncol=4, fontsize=8, frameon=False)
    r = base
    fig.suptitle(f"{' and '.join(bearings)} FRBs, {mode}: D_o/D_i = {r['diameter_ratio']:.3g}, "
                 f"L_o/L_i = {r['length_ratio']:.3g}, C_o/C_i = {r['clearance_ratio']:.3g}", fontsize=10)
    fig.tight_layout(rect=(0, 0.1 if thermal else 0.09, 1, 1))
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def plot_ratio_curves(rows, base, path, speed_rpm=WORKING_SPEED_RPM, mode="steady",
                      bearings=("compressor", "turbine")):
    """The paper's Figure 6: flow, friction loss and minimum film thickness against each ratio
    (columns), one ratio at a time around ``base``; (d) the linear stability.  Colour: bearing;
    line style and marker: film (outer dashed squares, inner solid triangles, bearing total thick
    circles).  Failed points (e.g. film breakdown in a transient) are red crosses at the bottom;
    a ratio the study did not sweep says so."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(4, 3, figsize=(12.5, 11.5), sharey="row")
    key = "hmin_min" if mode == "transient" else "hmin"
    for j, ratio in enumerate(RATIOS):
        cur = ratio_curve(rows, base, ratio, speed_rpm, mode)
        col = RATIO_COLUMN[ratio]
        x = np.array([r[col] for r in cur])
        swept = len(cur) >= 2
        for k, b in enumerate(bearings):
            c = _bcolour(b, k)
            ax[0, j].plot(x, _col(cur, f"{b}_flow_supply_outer_m3s", 6e4), color=c, ms=4, **_QSTYLE["outer"])
            ax[0, j].plot(x, _col(cur, f"{b}_flow_m3s", 6e4), color=c, ms=4, **_QSTYLE["total"])
            ax[1, j].plot(x, _col(cur, f"{b}_power_outer_W"), color=c, ms=4, **_QSTYLE["outer"])
            ax[1, j].plot(x, _col(cur, f"{b}_power_inner_W"), color=c, ms=4, **_QSTYLE["inner"])
            ax[1, j].plot(x, _col(cur, f"{b}_power_W"), color=c, ms=4, **_QSTYLE["total"])
            ax[2, j].plot(x, _col(cur, f"{b}_{key}_outer_m", 1e6), color=c, ms=4, **_QSTYLE["outer"])
            ax[2, j].plot(x, _col(cur, f"{b}_{key}_inner_m", 1e6), color=c, ms=4, **_QSTYLE["inner"])
        ax[3, j].plot(x, _col(cur, "max_real_1s"), "-o", color="k", ms=4)
        ax[3, j].axhline(0, color="k", lw=0.6)
        for i in range(4):
            ax[i, j].axvline(base[col], color="g", lw=0.8, ls=":")
            ax[i, j].grid(alpha=0.3)
            if ratio == "clearance":
                ax[i, j].axvspan(*PAPER_CLEARANCE_BAND, color="0.9", zorder=0)
            if ratio == "length":
                ax[i, j].axvspan(*PAPER_LENGTH_BAND, color="0.9", zorder=0)
            _mark_failed(ax[i, j], x, cur, bearings=bearings)
            if not swept:
                ax[i, j].text(0.5, 0.5, f"{RATIO_LABEL[ratio]} not swept\nin this study", transform=ax[i, j].transAxes,
                              ha="center", va="center", fontsize=9, color="0.4")
        ax[3, j].set_xlabel(f"{RATIO_LABEL[ratio]} (-)")
    ax[0, 0].set_ylabel("(a) oil flow (L/min)")
    ax[1, 0].set_ylabel("(b) friction loss (W)")
    ax[2, 0].set_ylabel(f"(c) minimum film thickness ({_UM})" + ("\n(minimum over the orbit)" if mode == "transient" else ""))
    ax[3, 0].set_ylabel("(d) largest real part of the\neigenvalues (1/s; > 0 unstable)")
    # one legend for the figure: colours (bearings), styles (films), marks
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    h = [Line2D([], [], color=_bcolour(b, k), lw=2, label=f"{b} bearing") for k, b in enumerate(bearings)]
    h += [Line2D([], [], color="0.3", ms=5, label=lab, **_QSTYLE[q]) for q, lab in
          (("outer", "outer film"), ("inner", "inner film"), ("total", "bearing total (flow: both films)"))]
    h += [Line2D([], [], color="g", ls=":", label="Table 1 design"), Patch(color="0.9", label="paper's recommended band"),
          Line2D([], [], color="0.3", marker="x", ls="none", mew=2,
                 label="no result (status in the CSV); colour: the bearing whose film failed")]
    fig.legend(handles=h, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fails = sorted({r["status"] for r in rows if r["mode"] == mode and same_value(r["speed_rpm"], speed_rpm) and r["status"] != "ok"})
    fig.suptitle(f"{mode} working characteristics at {speed_rpm / 1e3:.0f} krpm, one ratio at a time around Table 1"
                 + (f"; failed points: {', '.join(f.replace('_', ' ') for f in fails)}" if fails else ""), fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return path


def write_summary(rows, base, path, speed_rpm=WORKING_SPEED_RPM, mode="steady", bearing="compressor"):
    """A small CSV of the ratio sweeps' key characteristics (the figure data in readable units)."""
    cols = ["ratio", "value", "status", f"{bearing}_flow_Lmin", f"{bearing}_flow_supply_outer_Lmin", f"{bearing}_power_W",
            f"{bearing}_power_outer_W", f"{bearing}_power_inner_W", f"{bearing}_hmin_outer_um",
            f"{bearing}_hmin_inner_um", f"{bearing}_ring_speed_ratio", "max_real_1s", "whirl_ratio"]
    hkey = "hmin_min" if mode == "transient" else "hmin"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for ratio in RATIOS:
            for r in ratio_curve(rows, base, ratio, speed_rpm, mode):
                b = bearing
                w.writerow([ratio, f"{r[RATIO_COLUMN[ratio]]:.4g}", r["status"]] + [
                    f"{v:.5g}" for v in (r[f"{b}_flow_m3s"] * 6e4, r[f"{b}_flow_supply_outer_m3s"] * 6e4, r[f"{b}_power_W"],
                                         r[f"{b}_power_outer_W"], r[f"{b}_power_inner_W"],
                                         r[f"{b}_{hkey}_outer_m"] * 1e6, r[f"{b}_{hkey}_inner_m"] * 1e6,
                                         r[f"{b}_ring_speed_ratio"], r["max_real_1s"], r["whirl_ratio"])])
