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
        waterfall(sol, os.path.join(out_dir, "waterfall.png"))
