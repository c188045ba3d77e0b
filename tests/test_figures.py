"""The figures show what matters: every figure of the default job, a run-up, a parameter study
and the Campbell diagram is rendered from small inputs and checked where a program can check it.

* every axis label with a text carries its unit in parentheses (``(µm)``, ``(Hz, log scale)``,
  ``(-)`` for a ratio), never ``um`` or ``degC``;
* no legend covers a data point, no label covers a spectrum's curve, no two labels overlap, and
  every text lies inside the saved figure (nothing cut off);
* a spectrum's frequency axis is set by the frequencies of interest (the running frequency and
  the labelled sub-synchronous whirls), not by the Nyquist frequency;
* the orbits show the whole run, the breakdown circle of each film and the run's thinnest film
  where it happened;
* a run-up's waterfall has an amplitude scale; Figure 5 shows both bearings and is not drawn
  without a speed curve; the Campbell diagram, its CSV, its stdout and ``modes.png`` number the
  branches alike;
* rendering raises no matplotlib warning.

Inputs: the Table 1 turbocharger on short-bearing films (with its thermal model) for 30 ms at
110,000 rpm, the Jeffcott preset run up 30,000 -> 90,000 rpm in 0.1 s (the run-up tests' model),
the tracked study CSVs in ``results/study`` and the Campbell script on a 9-speed grid.  Geometric
checks are in display pixels of the drawn figure: exact for the figure as saved.
"""

from __future__ import annotations

import csv
import importlib.util
import re
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.text import Annotation  # noqa: E402

from frbcas import plots, study  # noqa: E402
from frbcas.config import load_preset  # noqa: E402
from frbcas.integrate import simulate  # noqa: E402
from frbcas.solvers import IDASSolver  # noqa: E402
from frbcas.system import TurbochargerModel  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

#: units an axis label may carry, first inside its parentheses: "(µm)", "(Hz, log scale)", "(-)"
UNITS = ("µm", "mm", "ms", "s", "Hz", "W", "°C", "rpm", "krpm", "L/min", "kPa", "1/s", "-", "N/m")
_UNIT_RE = re.compile(r"\(\s*(" + "|".join(re.escape(u) for u in sorted(UNITS, key=len, reverse=True))
                      + r")\s*(?:[,;)]|$)")
#: a bounding box may touch another by this many pixels (anti-aliasing, text extents are rounded)
TOUCH_PX = 1.0


# ------------------------------------------------------------------ capture what is saved
@pytest.fixture
def saved(monkeypatch):
    """The figures saved while the test runs, as {file name: (Figure, savefig kwargs)}; each is
    still saved (to the test's folder) and can be inspected after the plotting function closed it."""
    out = {}
    orig = Figure.savefig

    def savefig(self, fname, *a, **kw):
        out[Path(str(fname)).name] = (self, kw)
        return orig(self, fname, *a, **kw)

    monkeypatch.setattr(Figure, "savefig", savefig)
    return out


def _no_warnings():
    """Every warning an error while drawing (unclosed-file ResourceWarnings of the HDF5 store are
    no matter of the figures, and are raised in finalizers, not in the drawing code)."""
    ctx = warnings.catch_warnings()
    ctx.__enter__()
    warnings.simplefilter("error")
    warnings.simplefilter("ignore", ResourceWarning)
    return ctx


# ------------------------------------------------------------------ the checks
def _renderer(fig):
    """The figure's Agg renderer (a closed figure is given a new Agg canvas: ``plt.close`` leaves
    it a base canvas that cannot draw)."""
    if not hasattr(fig.canvas, "get_renderer"):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        FigureCanvasAgg(fig)
    return fig.canvas.get_renderer()


def _texts(fig):
    """The non-empty visible Text artists of a figure: texts and annotations of every axes, the
    axes' titles, the figure's texts (suptitle)."""
    out = []
    for ax in fig.axes:
        out += [t for t in ax.texts if t.get_visible() and t.get_text().strip()]
        out += [t for t in (ax.title, ax._left_title, ax._right_title) if t.get_visible() and t.get_text().strip()]
    out += [t for t in fig.texts if t.get_visible() and t.get_text().strip()]
    return out


def _text_box(t, r):
    """The box of a text only (an Annotation's get_window_extent holds its arrow too)."""
    if isinstance(t, Annotation):
        return plt.Text.get_window_extent(t, r)
    return t.get_window_extent(r)


def _overlap(a, b, touch=TOUCH_PX):
    return a.x0 < b.x1 - touch and b.x0 < a.x1 - touch and a.y0 < b.y1 - touch and b.y0 < a.y1 - touch


def check_units(fig, name):
    """Every axis label with text carries a unit; no 'um' or 'degC' anywhere."""
    for ax in fig.axes:
        for lab in (ax.get_xlabel(), ax.get_ylabel()):
            if lab.strip():
                assert _UNIT_RE.search(lab), f"{name}: axis label without a unit in parentheses: {lab!r}"
    for t in _texts(fig) + [lab for ax in fig.axes for lab in (ax.xaxis.label, ax.yaxis.label)]:
        s = t.get_text()
        assert "degC" not in s and not re.search(r"\bum\b", s), f"{name}: ASCII unit in {s!r}"


def _data_points(ax, min_points=2):
    """Display coordinates of the drawn vertices of every line of ``ax`` with at least
    ``min_points`` points (inside the axes: what is clipped is not drawn)."""
    box = ax.get_window_extent()
    pts = []
    for ln in ax.lines:
        xy = np.asarray(ln.get_xydata(), float)
        if len(xy) < min_points or not ln.get_visible():
            continue
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if not len(xy):
            continue
        d = ln.get_transform().transform(xy)
        inside = ((d[:, 0] >= box.x0) & (d[:, 0] <= box.x1) & (d[:, 1] >= box.y0) & (d[:, 1] <= box.y1))
        pts.append(d[inside] if ln.get_clip_on() else d)
    return np.concatenate(pts) if pts else np.zeros((0, 2))


def _inside(box, pts, touch=TOUCH_PX):
    return ((pts[:, 0] > box.x0 + touch) & (pts[:, 0] < box.x1 - touch)
            & (pts[:, 1] > box.y0 + touch) & (pts[:, 1] < box.y1 - touch))


def check_legends(fig, name):
    """No legend (of an axes or of the figure) covers a data point of any axes."""
    r = _renderer(fig)
    fig.canvas.draw()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    for leg in legends:
        box = leg.get_window_extent(r)
        for ax in fig.axes:
            pts = _data_points(ax)
            n = int(_inside(box, pts).sum())
            assert n == 0, f"{name}: a legend covers {n} data points of the axes {ax.get_title()!r}"


def check_text_layout(fig, name, kw, curves_free=False):
    """No two texts overlap; every text (and legend) inside the saved figure unless it is saved
    cropped to what is drawn (bbox_inches='tight'); ``curves_free``: no text of an axes covers a
    vertex of that axes' curves (lines of more than 2 points: not the reference lines)."""
    r = _renderer(fig)
    fig.canvas.draw()
    texts = _texts(fig)
    boxes = [_text_box(t, r) for t in texts]
    for i in range(len(texts)):
        for j in range(i + 1, len(texts)):
            assert not _overlap(boxes[i], boxes[j]), \
                f"{name}: labels overlap: {texts[i].get_text()!r} and {texts[j].get_text()!r}"
    if kw.get("bbox_inches") != "tight":
        fb = fig.bbox
        legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
        for t, b in list(zip(texts, boxes)) + [(leg, leg.get_window_extent(r)) for leg in legends]:
            what = t.get_text() if hasattr(t, "get_text") else "a legend"
            assert b.x0 >= fb.x0 - TOUCH_PX and b.x1 <= fb.x1 + TOUCH_PX and b.y0 >= fb.y0 - TOUCH_PX \
                and b.y1 <= fb.y1 + TOUCH_PX, f"{name}: cut off at the figure's edge: {what!r}"
    if curves_free:
        for ax in fig.axes:
            pts = _data_points(ax, min_points=3)
            for t in ax.texts:
                if t.get_text().strip():
                    n = int(_inside(_text_box(t, r), pts).sum())
                    assert n == 0, f"{name}: the label {t.get_text()!r} covers {n} points of a curve"


def check_all(saved, curves_free=()):
    for name, (fig, kw) in saved.items():
        check_units(fig, name)
        check_legends(fig, name)
        check_text_layout(fig, name, kw, curves_free=name in curves_free)


# ------------------------------------------------------------------ the runs
@pytest.fixture(scope="module")
def table1_run():
    """The default job's model (Table 1, its thermal model) on short-bearing films, 30 ms at
    110,000 rpm from the static equilibrium: the turbine outer film comes down to a few µm."""
    model = TurbochargerModel(load_preset("table1"), film="short")
    return simulate(model, speed_rpm=110000.0, duration=0.03, solver=IDASSolver(compiled=True), out_dir=None, progress=False)


@pytest.fixture(scope="module")
def runup_run():
    """The run-up tests' Jeffcott rotor on short films, 30,000 -> 90,000 rpm in 0.1 s."""
    model = TurbochargerModel(load_preset("jeffcott"), film="short")
    return simulate(model, runup=(30000.0, 90000.0, 0.1), duration=0.1, solver=IDASSolver(compiled=True), chunk_revs=8,
                    breakdown_fraction=0.01, out_dir=None, progress=False)


def _draw_transient(sol, tmp_path, saved, runup):
    ctx = _no_warnings()
    try:
        plots.transient_figures(sol, str(tmp_path), runup=runup, jobs=1)
    finally:
        ctx.__exit__(None, None, None)
    expected = {"orbits.png", "histories.png", "spectrum.png"}
    if getattr(sol.model, "thermal", None) is not None:
        expected.add("temperatures.png")
    if runup:
        expected |= {f"{k}_{b}.png" for k in ("spectrogram", "waterfall") for b in sol.model.bearing_names}
        expected.add("ring_speed_ratio_vs_speed.png")
    assert set(saved) == expected
    return saved


# ------------------------------------------------------------------ the default job
def test_default_job_figures(table1_run, tmp_path, saved):
    sol = table1_run
    _draw_transient(sol, tmp_path, saved, runup=False)
    check_all(saved, curves_free=("spectrum.png",))


def test_orbits_show_the_whole_run_breakdown_circles_and_the_thinnest_film(table1_run, tmp_path, saved):
    """Three rows of views per bearing; in the film views (ring in the housing = outer film,
    journal relative to the ring = inner film) the breakdown circle has the radius C (1 - f) and
    the marked thinnest film sits where the run's h_min series is smallest, at C - e = min h_min
    (the short film's h_min is C - e exactly: 1e-9 µm is round-off); the grey line starts at the
    run's first point (the whole run is drawn) and the closest approach lies inside the view."""
    sol = table1_run
    plots.orbits(sol, str(tmp_path / "orbits.png"))
    fig, _ = saved["orbits.png"]
    names = sol.model.bearing_names
    axes = np.array(fig.axes).reshape(3, len(names))
    f = sol.settings["breakdown_fraction"]
    for j, (b, brg) in enumerate(zip(names, sol.model.bearings)):
        for i, (film, dx, dy) in enumerate((("outer", sol[f"{b}_ring_x_m"], sol[f"{b}_ring_y_m"]),
                                            ("inner", sol[f"{b}_journal_x_m"] - sol[f"{b}_ring_x_m"],
                                             sol[f"{b}_journal_y_m"] - sol[f"{b}_ring_y_m"])), start=1):
            ax = axes[i, j]
            C = getattr(brg, film).geometry.clearance_m * 1e6
            lines = {ln.get_label(): ln for ln in ax.lines}
            circ = lines["breakdown circle: h_min = f C"]
            rad = np.hypot(*np.asarray(circ.get_xydata()).T)
            assert np.allclose(rad, C * (1 - f), rtol=1e-12)
            x, y = np.asarray(lines["thinnest film of the run"].get_xydata())[0]
            h = sol[f"{b}_hmin_{film}_m"] * 1e6
            assert C - np.hypot(x, y) == pytest.approx(h.min(), abs=1e-9)
            k = int(np.argmin(h))
            assert (x, y) == pytest.approx((dx[k] * 1e6, dy[k] * 1e6), abs=1e-12)
            x0, x1 = ax.get_xlim()
            y0, y1 = ax.get_ylim()
            assert x0 <= x <= x1 and y0 <= y <= y1
            if "zoomed" not in ax.get_title():   # the breakdown circle is in view
                assert x0 <= -C * (1 - f) and C * (1 - f) <= x1
            grey = np.asarray(lines["before the window"].get_xydata())
            assert grey[0] == pytest.approx((dx[0] * 1e6, dy[0] * 1e6), abs=1e-12)
            assert f"{h.min():.2f}" in ax.get_title()


def test_spectrum_range_is_set_by_the_frequencies_of_interest(table1_run, tmp_path, saved):
    """The frequency axis ends at SPECTRUM_FMAX_FACTOR x the highest frequency of interest (1x
    or a labelled whirl), far below the Nyquist frequency of 16 points per revolution (8x), and
    the band up to twice the highest labelled sub-synchronous whirl takes at least 40% of the
    width (it took 5% on a linear axis to 3x)."""
    sol = table1_run
    plots.spectrum(sol, str(tmp_path / "spectrum.png"))
    fig, _ = saved["spectrum.png"]
    shaft_hz = 110000.0 / 60.0
    for ax, b in zip(fig.axes, sol.model.bearing_names):
        x0, x1 = ax.get_xlim()
        subs = [float(m.group(1)) for t in ax.texts for m in [re.match(r"(\d+) Hz = 0\.\d+x", t.get_text())] if m]
        assert subs, f"{b}: no sub-synchronous whirl labelled"
        top = max([shaft_hz] + subs)
        assert x1 == pytest.approx(plots.SPECTRUM_FMAX_FACTOR * top, rel=1e-9)
        f, _ = sol.spectrum(f"{b}_journal_x_m")
        assert x1 < 0.5 * f[-1]                      # well below Nyquist
        assert any(t.get_text().startswith("1x = 1833 Hz") for t in ax.texts)
        # the share of the (log) axis width up to twice the highest whirl
        share = np.log(min(2 * max(subs), x1) / x0) / np.log(x1 / x0)
        assert share >= 0.4, f"{b}: the whirl band gets {share:.0%} of the width"


# ------------------------------------------------------------------ a run-up
def test_runup_figures(runup_run, tmp_path, saved):
    sol = runup_run
    _draw_transient(sol, tmp_path, saved, runup=True)
    check_all(saved, curves_free=("spectrum.png",))
    # the waterfall has an amplitude scale bar (a line right of the axes, labelled in µm) whose
    # height in rpm is its amplitude times the traces' gain
    for b in sol.model.bearing_names:
        fig, _ = saved[f"waterfall_{b}.png"]
        ax = fig.axes[0]
        scale = [t for t in ax.texts if re.fullmatch(r"[\d.]+ µm", t.get_text())]
        assert len(scale) == 1
        bar = [ln for ln in ax.lines if not ln.get_clip_on()]
        assert len(bar) == 1 and np.ptp(bar[0].get_ydata()) > 0
        # the amplitude scale is a round 1-2-5 number of at most the largest amplitude
        a_s = float(scale[0].get_text().split()[0])
        assert a_s / 10 ** np.floor(np.log10(a_s)) in (1.0, 2.0, 5.0)
    # a run-up's spectrum says that the running frequency moves over its window
    fig, _ = saved["spectrum.png"]
    assert all(any("mean;" in t.get_text() for t in ax.texts) for ax in fig.axes)
    # the ring speed ratio against speed starts within a few revolutions of the run's start
    fig, _ = saved["ring_speed_ratio_vs_speed.png"]
    for ln in fig.axes[0].lines:
        sp = ln.get_xdata()
        assert len(sp) >= 50 and sp[0] < 30000.0 * 1.02 and np.all(np.diff(sp) > 0)


def test_round_scale():
    assert [plots._round_scale(v) for v in (0.013, 1.0, 3.9, 7.0, 19.99)] == pytest.approx([0.01, 1, 2, 5, 10])


# ------------------------------------------------------------------ the parameter study
@pytest.fixture(scope="module")
def study_rows():
    base = study.design_ratios(load_preset("table1"))
    return base, {m: study.read_csv(ROOT / "results" / "study" / f"study_{m}.csv") for m in ("steady", "transient")}


@pytest.mark.parametrize("mode", ["steady", "transient"])
def test_study_figures(study_rows, mode, tmp_path, saved):
    """Figures 5 and 6 from the tracked study CSVs: units, legends, nothing cut off; Figure 5
    draws both bearings in every panel of a bearing quantity (the blue and the red of the
    bearings), and every failed point whose reason names a bearing's film is a cross in that
    bearing's colour."""
    base, rows = study_rows
    ctx = _no_warnings()
    try:
        assert study.plot_speed_curves(rows[mode], base, tmp_path / "f5.png", mode=mode) is not None
        study.plot_ratio_curves(rows[mode], base, tmp_path / "f6.png", mode=mode)
    finally:
        ctx.__exit__(None, None, None)
    check_all(saved)
    fig, _ = saved["f5.png"]
    for ax in fig.axes:
        if ax.get_title()[:3] in ("(a)", "(b)", "(c)", "(d)", "(e)", "(g)", "(h)", "(i)"):
            colours = {ln.get_color() for ln in ax.lines if len(ln.get_xdata()) > 1}
            assert {"tab:blue", "tab:red"} <= colours, ax.get_title()
    cur = study.speed_curve(rows[mode], base, mode)
    for r in cur:
        if r["status"] != "ok" and (b := study.curves._failed_bearing(r, ("compressor", "turbine"))):
            crosses = [ln for ln in fig.axes[0].lines if ln.get_marker() == "x"
                       and ln.get_color() == study.curves._bcolour(b)]
            assert any(np.isclose(r["speed_rpm"] / 1e3, ln.get_xdata()).any() for ln in crosses)


def test_figure5_needs_a_speed_curve(study_rows, tmp_path):
    """A study without a speed curve (--curve-speeds none: the configured design at the working
    speed only) draws no Figure 5 rather than one-point 'curves'."""
    base, rows = study_rows
    one = [r for r in rows["steady"] if r["speed_rpm"] == study.WORKING_SPEED_RPM]
    assert study.plot_speed_curves(one, base, tmp_path / "f5.png") is None
    assert not (tmp_path / "f5.png").exists()


# ------------------------------------------------------------------ Campbell
def _load_script(name):
    spec = importlib.util.spec_from_file_location(f"script_{name}", ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_campbell_figures_and_numbering(tmp_path, saved, capsys):
    """campbell.py on 9 speeds: the branch printed for each critical speed is the CSV branch of
    that number that crosses 1x there (interpolated on the CSV's speeds: within 2% of its
    frequency, the speed grid's resolution of the crossing); the branch labels of campbell.png
    are the CSV's numbers with the CSV's whirl sense; modes.png labels each shape with the CSV's
    number and its frequency at the lowest speed (to the CSV's 3 decimals)."""
    camp = _load_script("campbell")
    ctx = _no_warnings()
    try:
        assert camp.main(["--n-speeds", "9", "--out", str(tmp_path)]) == 0
    finally:
        ctx.__exit__(None, None, None)
    out = capsys.readouterr().out
    check_all(saved)
    with open(tmp_path / "campbell.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    branches = sorted({int(r["branch"]) for r in rows})
    assert branches == list(range(1, 9))
    by = {k: [r for r in rows if int(r["branch"]) == k] for k in branches}
    crit = re.findall(r"critical speed: (\d+) rpm \((\d+) Hz\), branch (\d+)F", out)
    assert len(crit) >= 2
    for n, f_hz, k in crit:
        rs = by[int(k)]
        sp = np.array([float(r["speed_rpm"]) for r in rs])
        fr = np.array([float(r["frequency_Hz"]) for r in rs])
        assert np.interp(float(n), sp, fr) == pytest.approx(float(n) / 60.0, rel=0.02)
        assert all(r["whirl"] == "forward" for r in rs)
    fig, _ = saved["campbell.png"]
    labels = [t.get_text() for t in fig.axes[0].texts if re.fullmatch(r"\d+[FB]", t.get_text())]
    assert sorted(int(s[:-1]) for s in labels) == branches
    for s in labels:
        senses = {r["whirl"] for r in by[int(s[:-1])]}
        assert senses == {"forward" if s[-1] == "F" else "backward"}
    fig, _ = saved["modes.png"]
    shown = [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    assert len(shown) == len(branches)
    lowest = min(float(r["speed_rpm"]) for r in rows)
    for s in shown:
        m = re.fullmatch(r"(\d+)([FB]): ([\d.]+) Hz", s)
        assert m, s
        row = [r for r in by[int(m.group(1))] if float(r["speed_rpm"]) == lowest][0]
        assert float(m.group(3)) == pytest.approx(float(row["frequency_Hz"]), abs=0.051)


# ------------------------------------------------------------------ redrawing a stored run
def test_run_transient_replot_redraws_the_stored_run(tmp_path, capsys):
    """run_transient.py --replot DIR draws the stored run's figures again from run.h5 (the model
    rebuilt from its config.toml and options): the same PNG files, byte for byte, as the run drew
    (the same data, the same code: Agg is deterministic), copied to --figures; summary.json is
    left alone.  Options that would change the run, a folder that is no stored run and --resume
    with it are refused (exit 2, naming --replot)."""
    rt = _load_script("run_transient")
    run = tmp_path / "run"
    argv = ["--config", "jeffcott", "--film", "short", "--speed", "60000", "--duration", "0.01", "--compiled", "yes",
            "--no-progress", "--out", str(run)]
    assert rt.main(argv) == 0
    first = {p.name: p.read_bytes() for p in run.glob("*.png")}
    assert set(first) == {"orbits.png", "histories.png", "spectrum.png"}
    summary = (run / "summary.json").read_bytes()
    for p in run.glob("*.png"):
        p.unlink()
    capsys.readouterr()
    assert rt.main(["--replot", str(run), "--figures", str(tmp_path / "figs")]) == 0
    assert "redrew 3 figures" in capsys.readouterr().out
    for name, data in first.items():
        assert (run / name).read_bytes() == data, name
        assert (tmp_path / "figs" / name).read_bytes() == data, name
    assert (run / "summary.json").read_bytes() == summary and not (tmp_path / "figs" / "summary.json").exists()
    for bad in (["--replot", str(run), "--speed", "50000"], ["--replot", str(tmp_path / "figs")],
                ["--replot", str(run), "--resume", str(run)]):
        assert rt.main(bad) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--replot" in err[0], err
