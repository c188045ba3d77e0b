"""Figures of transients: orbits (the paper's Figure 4), time histories, spectra, waterfalls."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def orbits(sol, path, fraction=0.3):
    """Journal and ring orbits at every bearing over the final ``fraction`` of the run (um)."""
    names = sol.model.bearing_names
    fig, axes = plt.subplots(2, len(names), figsize=(4.2 * len(names), 8), squeeze=False)
    m = sol.final(fraction)
    for j, (b, brg) in enumerate(zip(names, sol.model.bearings)):
        ci, co = brg.inner.geometry.clearance_m * 1e6, brg.outer.geometry.clearance_m * 1e6
        for i, part in enumerate(("journal", "ring")):
            ax = axes[i, j]
            x, y = sol[f"{b}_{part}_x_m"][m] * 1e6, sol[f"{b}_{part}_y_m"][m] * 1e6
            ax.plot(x, y, lw=0.7)
            th = np.linspace(0, 2 * np.pi, 200)
            r = co + ci if part == "journal" else co
            ax.plot(r * np.cos(th), r * np.sin(th), "k--", lw=0.6,
                    label="outer + inner clearance" if part == "journal" else "outer clearance")
            ax.set_aspect("equal")
            ax.set_title(f"{b} {part}")
            ax.set_xlabel("X (um)")
            ax.set_ylabel("Y (um)")
            ax.legend(fontsize=7, loc="upper right")
    fig.suptitle(f"Orbits, final {fraction:.0%} of the run ({sol.revolutions:.0f} revolutions)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def histories(sol, path):
    names = sol.model.bearing_names
    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    t = sol.t * 1e3
    for b in names:
        axes[0].plot(t, sol[f"{b}_eps_inner"], lw=0.7, label=f"{b} inner")
        axes[0].plot(t, sol[f"{b}_eps_outer"], lw=0.7, label=f"{b} outer")
        axes[1].plot(t, sol[f"{b}_ring_speed_ratio"], lw=0.8, label=b)
        axes[2].plot(t, sol[f"{b}_hmin_inner_m"] * 1e6, lw=0.7, label=f"{b} inner")
        axes[2].plot(t, sol[f"{b}_hmin_outer_m"] * 1e6, lw=0.7, label=f"{b} outer")
        axes[3].plot(t, sol[f"{b}_power_inner_W"], lw=0.7, label=f"{b} inner")
        axes[3].plot(t, sol[f"{b}_power_outer_W"], lw=0.7, label=f"{b} outer")
    for ax, lab in zip(axes, ("eccentricity ratio", "ring speed ratio", "min. film thickness (um)",
                              "friction power (W)")):
        ax.set_ylabel(lab)
        ax.legend(fontsize=7, ncol=2)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (ms)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def spectrum(sol, path, fraction=0.5):
    """Amplitude spectra of the journal X motion (log scale) with the synchronous (1x) peak and the
    largest sub-synchronous peaks labelled."""
    names = sol.model.bearing_names
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 3.4 * len(names)), squeeze=False)
    shaft_hz = np.mean(sol["speed_rpm"][sol.final(fraction)]) / 60.0
    for ax, b in zip(axes[:, 0], names):
        f, A = sol.spectrum(f"{b}_journal_x_m", fraction)
        if f.size == 0:
            continue
        ax.semilogy(f, np.maximum(A * 1e6, 1e-6), lw=0.8)
        labels = []
        k1 = int(np.argmin(np.abs(f - shaft_hz)))
        lo, hi = max(k1 - 2, 0), min(k1 + 3, len(A))
        k1 = lo + int(np.argmax(A[lo:hi]))
        labels.append((f[k1], A[k1], f"{f[k1]:.0f} Hz = 1x (synchronous, unbalance)"))
        for fi, ratio, a in sol.dominant_frequencies(f"{b}_journal_x_m", n=6, fraction=fraction):
            if ratio < 0.97 and len(labels) < 4:
                labels.append((fi, a, f"{fi:.0f} Hz = {ratio:.3f}x (sub-synchronous)"))
        for n, (fi, a, text) in enumerate(labels):
            ax.annotate(text, (fi, a * 1e6), fontsize=7, xytext=(30, -12 * n + 10), textcoords="offset points",
                        arrowprops=dict(arrowstyle="-", lw=0.5))
        ax.axvline(shaft_hz, color="k", ls=":", lw=0.7)
        ax.set_xlim(0, 2.2 * shaft_hz if shaft_hz > 0 else None)
        ax.set_ylim(bottom=max(1e-5, 1e-4 * A.max() * 1e6))
        ax.set_title(f"{b} journal X spectrum (final {fraction:.0%} of the run)")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("amplitude (um)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def waterfall(sol, path, name=None, window_revs=16):
    """Spectra of the journal motion in windows along a run-up (frequency vs speed)."""
    name = name or f"{sol.model.bearing_names[0]}_journal_x_m"
    t, s, rpm = sol.t, sol[name], sol["speed_rpm"]
    dt = np.mean(np.diff(t))
    omega = sol.model.scales.omega
    n = max(16, int(window_revs * 2 * np.pi / omega / dt))
    rows, speeds = [], []
    for k in range(0, len(t) - n, n // 2):
        seg = s[k:k + n] - s[k:k + n].mean()
        w = np.hanning(n)
        rows.append(np.abs(np.fft.rfft(seg * w)) * 2 / w.sum())
        speeds.append(rpm[k:k + n].mean())
    if not rows:
        return
    f = np.fft.rfftfreq(n, dt)
    fig, ax = plt.subplots(figsize=(8, 5))
    R = np.array(rows) * 1e6
    R = np.log10(np.maximum(R, 1e-4 * R.max()))
    mesh = ax.pcolormesh(f, np.array(speeds), R, shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="log10 amplitude (um)")
    sp = np.array(speeds)
    ax.plot(sp / 60, sp, "w--", lw=0.8, label="1x")
    ax.plot(0.5 * sp / 60, sp, "w:", lw=0.8, label="0.5x")
    ax.set_xlim(0, 1.3 * sp.max() / 60)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("speed (rpm)")
    ax.set_title(f"waterfall of {name}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def transient_figures(sol, out_dir, runup=False):
    os.makedirs(out_dir, exist_ok=True)
    orbits(sol, os.path.join(out_dir, "orbits.png"))
    histories(sol, os.path.join(out_dir, "histories.png"))
    spectrum(sol, os.path.join(out_dir, "spectrum.png"))
    if runup:
        runup_figures(sol, out_dir)


# ---------------------------------------------------------------------------------------- run-ups
def runup_windows(sol):
    """Row ranges [start, stop) of the spectral windows of a run-up: the IDAS chunks (equal
    spacing in time within a chunk, ``chunk_revs`` revolutions each, :func:`frbcas.integrate.output_chunks`),
    or for runs without that record equal blocks of 16 x outputs_per_rev rows."""
    n = sol.n_rows if hasattr(sol, "n_rows") else len(sol.t)
    per = sol.settings.get("outputs_per_chunk") or 16 * int(sol.settings.get("outputs_per_rev", 16))
    return [(a, a + per) for a in range(0, n - per + 1, per)]


def directional_spectra(t, x, y, rpm, windows):
    """Full (two-sided) spectra of the whirl z = x + i y in each window: positive frequencies are
    forward whirl (in the sense of rotation, +X towards +Y), negative backward.

    Returns (speeds rpm per window, list of frequency arrays Hz, list of amplitude arrays in the
    unit of x); Hann window, amplitude of a pure whirl r e^{i w t} is r at w."""
    speeds, freqs, amps = [], [], []
    for a, b in windows:
        z = (x[a:b] - x[a:b].mean()) + 1j * (y[a:b] - y[a:b].mean())
        n = b - a
        dt = (t[b - 1] - t[a]) / (n - 1)
        w = np.hanning(n)
        Z = np.fft.fftshift(np.fft.fft(z * w)) / w.sum()
        freqs.append(np.fft.fftshift(np.fft.fftfreq(n, dt)))
        amps.append(np.abs(Z))
        speeds.append(float(np.mean(rpm[a:b])))
    return np.array(speeds), freqs, amps


def order_peaks(speeds, freqs, amps, min_rel=0.05, max_order=1.5, min_global=0.02):
    """Per window: the synchronous component (the peak nearest +1x) and the largest
    sub-synchronous peaks (|order| < 0.95, either direction, above ``min_rel`` of the window's
    largest and ``min_global`` of the run's largest), as rows (speed rpm, frequency Hz, order
    f / shaft frequency, amplitude)."""
    sync, sub = [], []
    gmax = max((A.max() for A in amps), default=0.0)
    for sp, f, A in zip(speeds, freqs, amps):
        fs = sp / 60.0
        if fs <= 0:
            continue
        orders = f / fs
        k1 = int(np.argmin(np.abs(orders - 1.0)))
        lo, hi = max(k1 - 1, 0), min(k1 + 2, len(A))
        k1 = lo + int(np.argmax(A[lo:hi]))
        sync.append((sp, f[k1], orders[k1], A[k1]))
        amax = A[np.abs(orders) <= max_order].max()
        for i in range(1, len(A) - 1):
            if (A[i] >= A[i - 1] and A[i] >= A[i + 1] and 0.05 < abs(orders[i]) < 0.95
                    and A[i] >= min_rel * amax and A[i] >= min_global * gmax and A[i] > 0):
                sub.append((sp, f[i], orders[i], A[i]))
    return np.array(sync).reshape(-1, 4), np.array(sub).reshape(-1, 4)


def _bearing_spectra(sol, bearing):
    t = sol.t
    return directional_spectra(t, sol[f"{bearing}_journal_x_m"] * 1e6, sol[f"{bearing}_journal_y_m"] * 1e6,
                               sol["speed_rpm"], runup_windows(sol))


def _label_orders(ax, sub, x_is_order=False, n_labels=6, n_rows=80):
    """Mark sub-synchronous peaks (at most ``n_rows`` speed steps) and label the ``n_labels``
    strongest order tracks (peaks grouped by order to 0.05, summed amplitude) once each, at the
    track's 80th-percentile speed, with the track's mean order and its whirl direction."""
    if not sub.size:
        return
    speeds = np.unique(sub[:, 0])
    keep = set(speeds[np.unique(np.linspace(0, len(speeds) - 1, min(n_rows, len(speeds))).astype(int))])
    rows = np.array([r for r in sub if r[0] in keep])
    ax.plot(rows[:, 2] if x_is_order else rows[:, 1], rows[:, 0], "o", ms=2.5, mfc="none", mec="r", mew=0.6)
    keys = np.round(sub[:, 2] / 0.05).astype(int)
    score = {k: sub[keys == k, 3].sum() for k in np.unique(keys)}
    for k in sorted(score, key=lambda k: -score[k])[:n_labels]:
        g = sub[keys == k]
        r = g[np.argsort(g[:, 0])[int(0.8 * (len(g) - 1))]]   # inside the plot, high on the track
        o = float(np.mean(g[:, 2]))
        direction = "forward" if o > 0 else "backward"
        ax.annotate(f"{o:+.2f}x {direction}", (r[2] if x_is_order else r[1], r[0]), fontsize=7, color="r",
                    xytext=(4, 4), textcoords="offset points",
                    bbox=dict(boxstyle="round,pad=0.15", fc="w", ec="none", alpha=0.7))


def runup_spectrogram(sol, path, bearing=None):
    """Spectrogram of a run-up: directional spectrum of the journal whirl (frequency Hz, negative =
    backward whirl) against shaft speed, log colour scale, with the +1x / -1x / +0.5x order lines
    and the sub-synchronous peaks labelled by order and direction."""
    bearing = bearing or sol.model.bearing_names[-1]
    speeds, freqs, amps = _bearing_spectra(sol, bearing)
    if not len(speeds):
        return None
    f = freqs[-1]
    # windows differ in spacing: put all on the last window's frequency axis (orders are kept)
    M = np.array([np.interp(f, fi, A, left=0, right=0) for fi, A in zip(freqs, amps)])
    fig, ax = plt.subplots(figsize=(9, 6))
    top = M.max() if M.max() > 0 else 1.0
    mesh = ax.pcolormesh(f, speeds, np.log10(np.maximum(M, 1e-4 * top)), shading="nearest", cmap="magma")
    fig.colorbar(mesh, ax=ax, label="log10 whirl amplitude (um)")
    sp = np.linspace(0, speeds.max(), 50)
    for order, style, lab in ((1.0, "c-", "+1x (synchronous, forward)"), (-1.0, "c--", "-1x (backward)"),
                              (0.5, "w:", "+0.5x")):
        ax.plot(order * sp / 60, sp, style, lw=0.8, label=lab)
    sync, sub = order_peaks(speeds, freqs, amps)
    _label_orders(ax, sub)
    fmax = 1.3 * speeds.max() / 60
    ax.set_xlim(-fmax, fmax)
    ax.set_ylim(speeds.min(), speeds.max())
    ax.set_xlabel("whirl frequency (Hz; > 0 forward, < 0 backward)")
    ax.set_ylabel("shaft speed (rpm)")
    ax.set_title(f"{bearing} journal: spectrogram of the run-up")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return sync, sub


def runup_waterfall(sol, path, bearing=None, n_lines=40):
    """Waterfall of a run-up: directional amplitude spectra (against order = frequency / shaft
    frequency, negative = backward whirl) as lines offset by shaft speed, with the 1x and the
    sub-synchronous orders labelled."""
    bearing = bearing or sol.model.bearing_names[-1]
    speeds, freqs, amps = _bearing_spectra(sol, bearing)
    if not len(speeds):
        return None
    sel = np.unique(np.linspace(0, len(speeds) - 1, min(n_lines, len(speeds))).astype(int))
    top = max(A.max() for A in amps) or 1.0
    dsp = (speeds.max() - speeds.min()) / max(len(sel), 1)
    fig, ax = plt.subplots(figsize=(9, 7))
    for i in sel:
        o = freqs[i] / (speeds[i] / 60.0) if speeds[i] > 0 else freqs[i] * np.nan
        m = np.abs(o) <= 1.6
        ax.plot(o[m], speeds[i] + 3.0 * dsp * amps[i][m] / top, "k-", lw=0.5)
    for order, lab in ((1.0, "1x"), (-1.0, "-1x"), (0.5, "0.5x")):
        ax.axvline(order, color="b", ls=":", lw=0.7)
        ax.text(order, speeds.max(), lab, color="b", fontsize=7, ha="center", va="bottom")
    sync, sub = order_peaks(speeds, freqs, amps)
    _label_orders(ax, sub, x_is_order=True)
    ax.set_xlim(-1.6, 1.6)
    ax.set_xlabel("order (whirl frequency / shaft frequency; < 0 backward)")
    ax.set_ylabel("shaft speed (rpm); line height: whirl amplitude")
    ax.set_title(f"{bearing} journal: waterfall of the run-up (largest amplitude {top:.3g} um)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return sync, sub


def ring_speed_ratio_vs_speed(sol, path):
    """Ring speed ratio (ring / shaft speed) against shaft speed, the mean over each window."""
    wins = runup_windows(sol)
    rpm = sol["speed_rpm"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    out = {}
    for b in sol.model.bearing_names:
        r = sol[f"{b}_ring_speed_ratio"]
        sp = np.array([rpm[a:c].mean() for a, c in wins])
        rr = np.array([r[a:c].mean() for a, c in wins])
        ax.plot(sp, rr, "-", lw=1.0, label=b)
        out[b] = (sp, rr)
    ax.set_xlabel("shaft speed (rpm)")
    ax.set_ylabel("ring speed ratio")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("ring speed ratio through the run-up")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return out


def runup_figures(sol, out_dir):
    """The run-up figures: spectrogram, waterfall (per bearing) and ring speed ratio vs speed."""
    os.makedirs(out_dir, exist_ok=True)
    for b in sol.model.bearing_names:
        runup_spectrogram(sol, os.path.join(out_dir, f"spectrogram_{b}.png"), b)
        runup_waterfall(sol, os.path.join(out_dir, f"waterfall_{b}.png"), b)
    ring_speed_ratio_vs_speed(sol, os.path.join(out_dir, "ring_speed_ratio_vs_speed.png"))
