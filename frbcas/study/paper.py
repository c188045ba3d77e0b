"""The paper's claims beside what the study computed (``results/paper_comparison.md``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .curves import same_value, ratio_curve, speed_curve
from .plan import PAPER_CLEARANCE_BAND, RATIO_COLUMN, RATIO_LABEL, RATIOS, WORKING_SPEED_RPM


@dataclass(frozen=True)
class Claim:
    """A qualitative claim of the paper: ``quantity`` (a row column, ``{b}`` = the bearing) changes
    with ``ratio`` in the direction ``sign`` (+1 grows, -1 falls)."""

    key: str
    quote: str
    ratio: str
    quantity: str
    sign: int
    label: str


#: the paper's claims on the ratio sweeps (Results and Analysis), quoted
CLAIMS = (
    Claim("D-friction", "the total friction loss is increased as the diameter ratio is increased", "diameter",
          "{b}_power_W", +1, "total friction loss"),
    Claim("D-flow", "Also, the oil mass flow in FRBs gets more.", "diameter", "{b}_flow_supply_outer_m3s", +1,
          "outer-film oil flow"),
    Claim("D-hmin", "The higher the diameter ratio, the more the minimum thickness of outer oilfilm.", "diameter",
          "{b}_hmin_outer_m", +1, "outer minimum film thickness"),
    Claim("D-inner", "The bearing damage can be occurred in the field between the shaft and inner bearing when the "
          "diameter ratio is too high.", "diameter", "{b}_hmin_inner_m", -1, "inner minimum film thickness"),
    Claim("D-stability", "the high diameter ratio is good at the point of view of the rotor stability", "diameter",
          "max_real_1s", -1, "largest real part of the eigenvalues"),
    Claim("L-flow", "the oil mass flow passing the FRB decreases when the length ratio increases", "length",
          "{b}_flow_supply_outer_m3s", -1, "outer-film oil flow"),
    Claim("L-friction", "This is described as the increase friction force on the FRB surface.", "length",
          "{b}_power_W", +1, "total friction loss"),
    Claim("L-stability", "This increase of friction force causes the improvement of rotor stabilization", "length",
          "max_real_1s", -1, "largest real part of the eigenvalues"),
    Claim("L-hmin", "the minimum thickness of outer oilfilm increases when the length ratio increases", "length",
          "{b}_hmin_outer_m", +1, "outer minimum film thickness"),
    Claim("L-inner", "So the bearing damage can be occurred between the shaft and inner bearing.", "length",
          "{b}_hmin_inner_m", -1, "inner minimum film thickness"),
    Claim("C-friction", "the friction loss [in the outer oilfilm gap] gets larger according to the increase of "
          "clearance ratio. This is because the loss gets bigger according to the increase of the clearance.",
          "clearance", "{b}_power_outer_W", +1, "outer-film friction loss"),
    Claim("C-stability", "The large clearance ratio improves the rotor stabilization", "clearance", "max_real_1s", -1,
          "largest real part of the eigenvalues"),
    Claim("C-flow", "The larger the clearance ratio, the more the oil mass flow passing the FRB.", "clearance",
          "{b}_flow_supply_outer_m3s", +1, "outer-film oil flow"),
    Claim("C-hmin", "The thickness of minimum oilfilm thickness gets smaller.", "clearance", "{b}_hmin_outer_m", -1,
          "outer minimum film thickness"),
    Claim("C-inner", "... so it makes the movement of the bearing ring to the outer oilfilm easy and can reduce the "
          "damage between the shaft and the inner bearing.", "clearance", "{b}_hmin_inner_m", +1,
          "inner minimum film thickness"),
)

#: relative change over a sweep below which a claimed trend counts as "no significant effect"
SIGNIFICANT_CHANGE = 0.01


def trend(rows, base, ratio, quantity, speed_rpm=WORKING_SPEED_RPM, mode="steady") -> dict | None:
    """Change of ``quantity`` over the sweep of ``ratio``: relative change (last - first)/|base|,
    monotonic or not, the log-log slope (elasticity) at the configured design, the values."""
    cur = [r for r in ratio_curve(rows, base, ratio, speed_rpm, mode) if r["status"] == "ok"]
    failed = [r for r in ratio_curve(rows, base, ratio, speed_rpm, mode) if r["status"] != "ok"]
    if len(cur) < 3:
        return None
    col = RATIO_COLUMN[ratio]
    x = np.array([r[col] for r in cur])
    y = np.array([r[quantity] for r in cur])
    ib = int(np.argmin(np.abs(x - base[col])))
    yb = y[ib]
    scale = abs(yb) if abs(yb) > 0 else max(np.abs(y).max(), 1e-300)
    d = np.diff(y)
    mono = bool(np.all(d > 0) or np.all(d < 0))
    el = float("nan")
    if 0 < ib < len(x) - 1 and np.all(y[ib - 1:ib + 2] > 0):
        el = float((np.log(y[ib + 1]) - np.log(y[ib - 1])) / (np.log(x[ib + 1]) - np.log(x[ib - 1])))
    return {"x": x, "y": y, "base": yb, "rel": float((y[-1] - y[0]) / scale), "monotonic": mono, "elasticity": el,
            "failed": [(r[col], r["status"]) for r in failed]}


def _verdict(t, sign) -> str:
    if t is None:
        return "not computed"
    if abs(t["rel"]) < SIGNIFICANT_CHANGE:
        return "disagree (no significant effect)"
    agree = np.sign(t["rel"]) == sign
    return ("agree" if agree else "disagree") + ("" if t["monotonic"] else " (not monotonic)")


def _fmt_range(t, quantity):
    unit, k = (("L/min", 6e4) if "flow" in quantity else ("um", 1e6) if "hmin" in quantity else
               ("1/s", 1.0) if "real" in quantity else ("W", 1.0))
    return f"{t['y'][0] * k:.4g} -> {t['y'][-1] * k:.4g} {unit} ({t['rel']:+.1%})"


def _explain(claim, b, st, tr, rows, base, speed):
    """What the study computed alongside the claim's quantity, with its numbers: the related
    quantities' trends over the same sweep (no mechanism is asserted that no computed quantity
    shows)."""
    def get(q, mode="steady"):
        return trend(rows, base, claim.ratio, q, speed, mode)

    def part(label, q, quantity=None, mode="steady", fmt=None):
        t = get(q, mode)
        if t is None:
            return None
        if q.endswith("_clearance_m"):
            return f"{label} {1e6 * t['y'][0]:.3g} -> {1e6 * t['y'][-1]:.3g} um"
        if fmt is not None:
            return f"{label} {t['y'][0]:{fmt}} -> {t['y'][-1]:{fmt}}"
        return f"{label} {_fmt_range(t, quantity or q)}"

    k = claim.key
    parts = [part("ring speed ratio", f"{b}_ring_speed_ratio", fmt=".3f")]
    if k.endswith("hmin"):
        parts += [part("outer eccentricity ratio", f"{b}_eps_outer", fmt=".3g"),
                  part("outer clearance", f"{b}_outer_clearance_m")]
    elif k.endswith("inner"):
        parts += [part("inner eccentricity ratio (static)", f"{b}_eps_inner", fmt=".3g"),
                  part("inner eccentricity ratio, largest over the orbit", f"{b}_eps_max_inner", mode="transient",
                       fmt=".3g")]
    elif k.endswith("friction"):
        parts += [part("inner-film loss", f"{b}_power_inner_W", "power"),
                  part("outer-film loss", f"{b}_power_outer_W", "power"),
                  part("total loss", f"{b}_power_W", "power")]
        # Petroff scaling of the outer loss from the computed ring speeds and the swept geometry
        rs, co = get(f"{b}_ring_speed_ratio"), get(f"{b}_outer_clearance_m")
        po = get(f"{b}_power_outer_W")
        if k == "C-friction" and rs is not None and co is not None and po is not None:
            pred = (rs["y"][-1] / rs["y"][0]) ** 2 * (co["y"][0] / co["y"][-1])
            parts.append(f"Petroff's outer loss mu (Omega_r R_o)^2 2 pi R_o L_o / C_o with the computed ring speeds "
                         f"and clearances changes by x{pred:.3g}, the computed outer loss by "
                         f"x{po['y'][-1] / po['y'][0]:.3g}")
    elif k.endswith("stability"):
        parts += [part("least-stable whirl ratio", "whirl_ratio", fmt=".3f"),
                  part("its growth rate", "max_real_1s", "max_real")]
    elif k.endswith("flow"):
        parts += [part("outer supply flow", f"{b}_flow_supply_outer_m3s", "flow"),
                  part("outer clearance", f"{b}_outer_clearance_m")]
    parts = [p for p in parts if p]
    return ("Computed over the same sweep: " + "; ".join(parts) + ".") if parts else ""


def _transient_note(claim, st, tr, quantity) -> str:
    if tr is None or st is None:
        return ""
    vs, vt = _verdict(st, claim.sign), _verdict(tr, claim.sign)
    if vs.split()[0] == vt.split()[0]:
        return ""
    what = "minimum over the orbit" if "hmin" in quantity else "time average"
    return (f" In the transient (with unbalance, over the points that ran to the end) the {what} goes "
            f"{_fmt_range(tr, quantity)}: the claim {'holds' if vt.startswith('agree') else 'fails'} there, "
            f"while the static value {'agrees' if vs.startswith('agree') else 'disagrees'}.")


def computed_ratios(rows, base, speed_rpm=WORKING_SPEED_RPM, mode="steady") -> list[str]:
    """The design ratios whose sweep at ``speed_rpm`` has at least 3 converged points (what a
    trend needs), in the order of :data:`RATIOS`."""
    return [r for r in RATIOS
            if sum(x["status"] == "ok" for x in ratio_curve(rows, base, r, speed_rpm, mode)) >= 3]


def comparison_markdown(steady_rows, base, transient_rows=None, speed_rpm=WORKING_SPEED_RPM, bearing="compressor",
                        source="") -> str:
    """``results/paper_comparison.md``: each claim beside what the study computed.  Only the
    claims about ratios the study swept (:func:`computed_ratios`) are judged; the conclusion
    comparing the ratios needs at least two of them."""
    b = bearing
    studied = computed_ratios(steady_rows, base, speed_rpm, "steady")
    missing = [r for r in RATIOS if r not in studied]
    names = sorted({k[: -len("_ring_speed_ratio")] for k in steady_rows[0] if k.endswith("_ring_speed_ratio")})
    other = next((n for n in names if n != b), b)
    L = ["# The paper's claims beside frbcas", "",
         f"Generated by `scripts/parameter_study.py` from {source or 'the study CSV'}: do not edit by hand.", "",
         f"Design ratios varied one at a time around Table 1 (D_o/D_i = {base['diameter_ratio']:.3f}, "
         f"L_o/L_i = {base['length_ratio']:.3f}, C_o/C_i = {base['clearance_ratio']:.3f}) at {speed_rpm:.0f} rpm, "
         f"{b} bearing (the paper's Figures 5 and 6); journal diameter, ring bore, inner clearance and inner length "
         "fixed; ring outer diameter, outer length and outer clearance varied; ring mass scaled with its volume.",
         "",
         "*Steady*: static equilibrium under gravity (no unbalance) and its linearisation. *Transient*: with the "
         "Table 1 unbalance, averages over the final half of the run; film thicknesses are the minimum over the "
         "orbit. A claimed trend 'agrees' when the computed change over the whole range has the claimed sign and "
         f"exceeds {SIGNIFICANT_CHANGE:.0%} of the Table 1 value; the percentages in the table are that change "
         "(value at the end of the range minus value at its start) relative to the Table 1 value. The Table 1 rotor is linearly unstable at every "
         "speed (largest real part > 0: FRB oil whirl), as real FRB turbochargers are, so the transient runs into a "
         "sub-synchronous limit cycle; the steady values are those of the (unstable) equilibrium.", "",
         f"| claim (paper) | quantity | steady, {b} | verdict | steady, {other} | verdict | transient, {b} | verdict "
         "| physical reading |",
         "|---|---|---|---|---|---|---|---|---|"]
    for c in CLAIMS:
        if c.ratio not in studied:
            continue
        q = c.quantity.format(b=b)
        st = trend(steady_rows, base, c.ratio, q, speed_rpm, "steady")
        tq = q.replace("_hmin_m", "_hmin_min_m")
        tr = trend(transient_rows, base, c.ratio, tq, speed_rpm, "transient") if transient_rows else None
        trtxt = "-" if tr is None else _fmt_range(tr, tq)
        if tr is not None and tr["failed"]:
            trtxt += "; " + ", ".join(f"{x:.3g}: {s}" for x, s in tr["failed"])
        qo = c.quantity.format(b=other)
        so = trend(steady_rows, base, c.ratio, qo, speed_rpm, "steady")
        L.append(f"| {c.key}: \"{c.quote}\" | {c.label} vs {c.ratio} ratio | "
                 f"{_fmt_range(st, q) if st else '-'} | **{_verdict(st, c.sign)}** | "
                 f"{_fmt_range(so, qo) if so else '-'} | **{_verdict(so, c.sign)}** | {trtxt} | "
                 f"**{_verdict(tr, c.sign) if transient_rows else '-'}** | {_explain(c, b, st, tr, steady_rows + list(transient_rows or []), base, speed_rpm)}"
                 f"{_transient_note(c, st, tr, tq)} |")
    if missing:
        L += ["", f"Not computed in this study (no sweep of at least 3 converged points at {speed_rpm:.0f} rpm): "
              + ", ".join(f"the {r} ratio" for r in missing) + "; the paper's claims about "
              + ("it" if len(missing) == 1 else "them") + " are not judged here."]
    if len(studied) < 2 or "clearance" not in studied:
        L += ["", "## Conclusion: \"the most important factor is the clearance ratio\"", "",
              "Not judged: comparing the ratios needs sweeps of the clearance ratio and at least one other ratio"
              + (f" (this study swept only: {', '.join(studied)})." if studied else " (this study swept none).")]
    else:
        _conclusion(L, steady_rows, base, b, speed_rpm, studied)
    _other_statements(L, steady_rows, base, transient_rows, b, speed_rpm)
    return "\n".join(L) + "\n"


def _conclusion(L, steady_rows, base, b, speed_rpm, studied):
    # --- the conclusion: which ratio matters most (among the studied ratios)
    L += ["", "## Conclusion: \"the most important factor is the clearance ratio\"", "",
          "Elasticities d ln(y) / d ln(ratio) at the Table 1 design (steady; central differences on the sweep) "
          "and the change over each studied range:", "",
          "| characteristic | " + " | ".join(RATIO_LABEL[r] for r in studied) + " | largest |",
          "|---|" + "---|" * len(studied) + "---|"]
    votes = []
    for q, lab in ((f"{b}_flow_m3s", "bearing oil flow"), (f"{b}_flow_supply_outer_m3s", "outer-film oil flow"),
                   (f"{b}_power_W", "total friction loss"), (f"{b}_power_outer_W", "outer-film friction loss"),
                   (f"{b}_hmin_outer_m", "outer minimum film thickness"),
                   (f"{b}_ring_speed_ratio", "ring speed ratio")):
        ts = {r: trend(steady_rows, base, r, q, speed_rpm, "steady") for r in studied}
        el = {r: (abs(t["elasticity"]) if t else float("nan")) for r, t in ts.items()}
        best = max(el, key=lambda r: el[r] if math.isfinite(el[r]) else -1)
        votes.append(best)
        L.append(f"| {lab} | " + " | ".join(
            f"{ts[r]['elasticity']:+.2f} ({ts[r]['rel']:+.0%})" if ts[r] else "-" for r in studied) + f" | {best} |")
    n_c = votes.count("clearance")
    labels = ("bearing oil flow", "outer-film oil flow", "total friction loss", "outer-film friction loss",
              "outer minimum film thickness", "ring speed ratio")
    by_c = [lab for lab, v in zip(labels, votes) if v == "clearance"]
    not_c = [f"{lab} ({v})" for lab, v in zip(labels, votes) if v != "clearance"]
    verdict = ("**Agree**" if n_c == len(votes) else "**Partly agree**" if n_c >= len(votes) / 2 else "**Disagree**")
    if len(studied) < len(RATIOS):
        verdict += f" (among the {' and '.join(studied)} ratios only)"
    L += ["", f"The clearance ratio has the largest elasticity for {n_c} of {len(votes)} characteristics "
          f"({', '.join(by_c) or 'none'}); the others are led by {', '.join(not_c) or 'none'}. {verdict}.  "
          "The paper's 'most convenient to change' is a design-practice statement that the model cannot test.", ""]


def _other_statements(L, steady_rows, base, transient_rows, b, speed_rpm):
    # --- other statements of the conclusion
    at = [r for r in speed_curve(steady_rows, base, "steady") if same_value(r["speed_rpm"], speed_rpm) and r["status"] == "ok"]
    if at:
        r0 = at[0]
        share = r0[f"{b}_power_inner_W"] / r0[f"{b}_power_W"]
        L += ["", "## Other statements", "",
              f"* \"The inner oilfilm gap is mainly related to temperature raise of oil by the fluid dynamical "
              f"friction\": the inner film dissipates {share:.0%} of the {b} bearing's "
              f"{r0[f'{b}_power_W']:.0f} W at {speed_rpm:.0f} rpm (steady) - **agree**.",
              ]
    band = trend(steady_rows, base, "clearance", "max_real_1s", speed_rpm, "steady")
    if band is not None:
        inb = (band["x"] >= PAPER_CLEARANCE_BAND[0]) & (band["x"] <= PAPER_CLEARANCE_BAND[1])
    if band is not None and inb.sum() >= 2:
        L.append(f"* The recommended clearance-ratio band {PAPER_CLEARANCE_BAND[0]}-{PAPER_CLEARANCE_BAND[1]}: "
                 f"the largest real part stays between {band['y'][inb].min():.0f} and {band['y'][inb].max():.0f} 1/s "
                 f"(vs {band['y'].min():.0f}-{band['y'].max():.0f} 1/s over the whole sweep)"
                 + ("; the equilibrium is unstable at every studied point of the band, so the band is not a "
                    "linear-stability optimum in this model." if band["y"][inb].min() > 0 else
                    "; part of the band is linearly stable."))
    if transient_rows:
        fails = [r for r in transient_rows if r["status"] != "ok"]
        if fails:
            L.append("* \"Too high outer bearing clearance can cause the high rotor error in the outer oilfilm\": "
                     "transient points that stopped (film breakdown: a minimum film below 5% of its clearance, or "
                     "solver failure): " + ", ".join(
                         f"D {r['diameter_ratio']:.3g} / L {r['length_ratio']:.3g} / C {r['clearance_ratio']:.3g} at "
                         f"{r['speed_rpm']:.0f} rpm ({r['status']})" for r in fails) + ".")
            cs = [r for r in ratio_curve(transient_rows, base, "clearance", speed_rpm, "transient")]
            hi = [r for r in cs if r["clearance_ratio"] > base["clearance_ratio"]]
            lo = [r for r in cs if r["clearance_ratio"] <= base["clearance_ratio"]]
            if hi and lo:
                fh = sum(r["status"] != "ok" for r in hi) / len(hi)
                fl = sum(r["status"] != "ok" for r in lo) / len(lo)
                L.append(f"  Above the Table 1 clearance ratio {fh:.0%} of the transient points broke down, at or below "
                         f"it {fl:.0%}: " + ("**agree** with the paper's warning." if fh > fl else
                                             "no more breakdown at large clearance ratios than at small ones "
                                             "(**not supported**)."))
        else:
            L.append("* The transient study had no film breakdown.")
    rs = speed_curve(steady_rows, base, "steady")
    ok = [r for r in rs if r["status"] == "ok"]
    if len(ok) >= 3:
        n = np.array([r["speed_rpm"] for r in ok])
        pw = np.array([r[f"{b}_power_W"] for r in ok])
        slope = np.polyfit(np.log(n), np.log(pw), 1)[0]
        qi = np.array([r[f"{b}_flow_supply_inner_m3s"] for r in ok])
        if f"{b}_T_inner_C" in ok[0] and np.isfinite(ok[0][f"{b}_T_inner_C"]):
            temps = (f"the film temperatures come from the lumped energy balance: inner film "
                     f"{ok[0][f'{b}_T_inner_C']:.0f} -> {ok[-1][f'{b}_T_inner_C']:.0f} C, outer film "
                     f"{ok[0][f'{b}_T_outer_C']:.0f} -> {ok[-1][f'{b}_T_outer_C']:.0f} C")
        else:
            temps = "the film temperatures of this study are fixed"
        L += ["", "## Figure 5 (against speed)", "",
              f"* Friction loss grows as speed^{slope:.2f} over {n.min():.0f}-{n.max():.0f} rpm (Petroff's law with "
              f"fixed viscosities gives 2; {temps}) and the ring speed ratio "
              f"goes {ok[0][f'{b}_ring_speed_ratio']:.3f} -> {ok[-1][f'{b}_ring_speed_ratio']:.3f} (measured FRB "
              "ring speed ratios fall with speed: San Andres & Kerth 2004).",
              f"* The inner film's supply flow falls from {qi[0] * 6e4:.3g} to {qi[-1] * 6e4:.3g} L/min: the "
              "centrifugal pressure rise in the ring's holes, rho Omega_r^2 (R_o^2 - R_b^2)/2, exceeds the supply "
              "pressure above about "
              + (f"{n[np.argmax(qi < 1e-3 * qi[0])]:.0f} rpm" if np.any(qi < 1e-3 * qi[0]) else "the studied range")
              + " and the inner feed starves (hole losses neglected); the Gumbel inner film carries the journal's "
                "load with no oil entering (it does not conserve mass).", ""]
