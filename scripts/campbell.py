"""Campbell diagram and mode shapes of a turbocharger rotor on linear supports.

Writes ``<out>/campbell.png``, ``<out>/campbell.csv`` and ``<out>/modes.png`` (default
output/campbell, git-ignored; --results: the repository's results/).  The bearings are replaced
by linear isotropic supports (``--stiffness`` N/m, ``--damping`` N s/m) at the bearing stations;
1e6 N/m is representative of the series stiffness of an FRB's two films.

Modes are followed from speed to speed by their shapes (the modal assurance criterion, MAC,
between consecutive speeds, with an optimal one-to-one assignment), not by sorting frequencies,
so a branch keeps its identity where two branches cross; the critical speeds are the
intersections of the forward-whirl branches with the synchronous line 1x.

    python scripts/campbell.py [--config PRESET_OR_TOML] [--stiffness 1e6] [--out DIR]
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the checkout's frbcas, also without an install

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import linear_sum_assignment  # noqa: E402

from frbcas import cli  # noqa: E402
from frbcas.config import SPEED_RPM_RANGE  # noqa: E402
from frbcas.linear import BACKWARD, FORWARD, modes  # noqa: E402
from frbcas.rotor import build_rotor  # noqa: E402

RESULTS = "results"


def mac(a, b):
    """Modal assurance criterion |a^H b|^2 / (|a|^2 |b|^2) between the columns of a and b."""
    num = np.abs(a.conj().T @ b) ** 2
    return num / np.outer(np.sum(np.abs(a) ** 2, 0), np.sum(np.abs(b) ** 2, 0))


def tracked_campbell(rotor, rpm, stiffness, damping, n_modes, spare=4):
    """Frequencies, damping ratios, whirl senses and MAC of ``n_modes`` branches followed by shape.

    At each speed ``n_modes + spare`` modes are computed; the branches of the previous speed are
    assigned to them by maximising the total MAC (Hungarian algorithm).  Returns arrays
    (n_speeds, n_modes) and the smallest MAC of each step (a low value flags an ambiguous step)."""
    n_all = n_modes + spare
    F = np.full((len(rpm), n_modes), np.nan)
    Z, W, M = np.full_like(F, np.nan), np.zeros(F.shape, int), np.ones(F.shape)
    prev = None
    for i, n in enumerate(rpm):
        m = modes(rotor, n * np.pi / 30.0, stiffness, damping, n_modes=n_all)
        sh = m.shapes
        if prev is None:
            idx = np.arange(min(n_modes, sh.shape[1]))
        else:
            C = mac(prev, sh)
            rows, cols = linear_sum_assignment(-C)
            idx = cols[np.argsort(rows)]
            M[i, :len(idx)] = C[np.arange(len(idx)), idx]
        F[i, :len(idx)] = m.frequency_Hz[idx]
        Z[i, :len(idx)] = m.damping_ratio[idx]
        W[i, :len(idx)] = m.whirl[idx]
        prev = sh[:, idx]
    return F, Z, W, M


def critical_speeds(rpm, F, W):
    """(rpm, Hz, branch) where a forward-whirl branch crosses 1x (linear interpolation)."""
    out = []
    sync = rpm / 60.0
    for k in range(F.shape[1]):
        d = F[:, k] - sync
        for i in range(len(rpm) - 1):
            if np.isfinite(d[i]) and np.isfinite(d[i + 1]) and d[i] * d[i + 1] <= 0 and d[i] != d[i + 1] \
                    and W[i, k] == FORWARD and W[i + 1, k] == FORWARD:
                t = d[i] / (d[i] - d[i + 1])
                n = rpm[i] + t * (rpm[i + 1] - rpm[i])
                out.append((float(n), float(n / 60.0), k))
    return out


def branch_label(k, W):
    """The label of branch ``k`` (0-based column): its number from 1, as in campbell.csv, and F
    (forward) or B (backward) by its prevailing whirl sense."""
    sense = np.sign(np.nansum(W[:, k]))
    return f"{k + 1}{'F' if sense > 0 else 'B' if sense < 0 else ''}"


def _spread(y, gap):
    """``y`` (sorted ascending) moved apart to at least ``gap`` between neighbours, as little as
    possible (pushed up from the lowest, then the whole set centred back on its mean)."""
    out = np.array(y, float)
    for i in range(1, len(out)):
        out[i] = max(out[i], out[i - 1] + gap)
    return out - (out.mean() - np.mean(y)) if len(out) else out


def plot_campbell(path, tc, rpm, F, W, M, crit, stiffness):
    """campbell.png: the branches (red forward, blue backward), 1x, the critical speeds and the
    working speed; each branch labelled right of the axes with its CSV number and whirl sense,
    the labels spread apart (with leaders) where branches end close together."""
    fig, ax = plt.subplots(figsize=(7.6, 5.4), dpi=110)
    krpm = rpm / 1e3
    ends = []
    for k in range(F.shape[1]):
        sense = np.sign(np.nansum(W[:, k]))
        colour = "tab:red" if sense > 0 else "tab:blue" if sense < 0 else "0.4"
        ax.plot(krpm, F[:, k], "-", color=colour, lw=1.3)
        if np.isfinite(F[-1, k]):
            ends.append((F[-1, k], k, colour))
    ax.plot(krpm, rpm / 60.0, "k--", lw=1)
    ax.axvline(tc.operation.speed_rpm / 1e3, color="0.5", lw=0.8, ls=":")
    for n, f, k in crit:
        ax.plot(n / 1e3, f, "o", mfc="none", mec="k", ms=9, mew=1.5)
        ax.annotate(f"{n / 1e3:.1f} krpm", (n / 1e3, f), xytext=(6, -12), textcoords="offset points", fontsize=8)
    from matplotlib.lines import Line2D
    h = [Line2D([], [], color="tab:red", label="forward whirl (F)"), Line2D([], [], color="tab:blue", label="backward whirl (B)"),
         Line2D([], [], color="k", ls="--", label="1x (synchronous)"),
         Line2D([], [], color="k", marker="o", mfc="none", ls="none", label="critical speed (forward x 1x)"),
         Line2D([], [], color="0.5", ls=":", label=f"working speed {tc.operation.speed_rpm / 1e3:.0f} krpm")]
    ax.legend(handles=h, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, frameon=False)
    ax.set_xlabel("rotor speed (krpm)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_title(f"{tc.name}: Campbell diagram, isotropic supports {stiffness:.3g} N/m at the bearings\n"
                 f"branches followed by mode shape (smallest MAC between speed steps {np.nanmin(M):.3f}); "
                 "numbers as in campbell.csv", fontsize=9)
    ax.set_xlim(0, krpm[-1] * 1.02)
    fmax = np.nanmax(F) * 1.05
    ax.set_ylim(0, fmax)
    ax.grid(alpha=0.3)
    # the branch labels right of the axes, at least one label height apart (in Hz of the axis)
    fig.canvas.draw()
    h_px = ax.get_window_extent().height
    gap = 11.0 / h_px * fmax
    ends.sort()
    ys = _spread([e[0] for e in ends], gap)
    for (f_end, k, colour), y in zip(ends, ys):
        ax.annotate(branch_label(k, W), (krpm[-1], f_end), xytext=(krpm[-1] * 1.07, y), textcoords="data",
                    fontsize=7, va="center", color=colour, annotation_clip=False,
                    arrowprops=dict(arrowstyle="-", lw=0.4, color=colour, shrinkA=0, shrinkB=0))
    ax.text(krpm[-1], rpm[-1] / 60.0, "1x ", ha="right", va="bottom", fontsize=8)
    # the legend sits below the axes and the branch labels right of them: crop to everything drawn
    fig.savefig(path, bbox_inches="tight", pad_inches=0.1)
    plt.close(fig)


def plot_mode_shapes(path, tc, rotor, speed_rpm, F, W, stiffness, damping):
    """modes.png: the mode shapes of the Campbell branches at the diagram's lowest speed
    ``speed_rpm`` (the supported rotor, the same supports; branch k there is mode k of
    :func:`frbcas.linear.modes`, as :func:`tracked_campbell` starts), forward branches above and
    backward below, each labelled with its number, whirl sense and frequency as in campbell.csv.
    Drawn: the lateral deflection along the rotor at the instant of the largest translation
    (the complex shape turned so that its largest translation is real), normalised to 1."""
    m = modes(rotor, speed_rpm * np.pi / 30.0, stiffness, damping, n_modes=F.shape[1])
    z = rotor.node_z * 1e3
    dpn = rotor.dofs_per_node
    groups = (("forward", FORWARD), ("backward", BACKWARD))
    fig, axes = plt.subplots(2, 1, figsize=(7.6, 6.8), dpi=110, sharex=True)
    for ax, (name, sense) in zip(axes, groups):
        for k in range(F.shape[1]):
            if np.sign(np.nansum(W[:, k])) != sense:
                continue
            shape = m.shapes[:, k]
            x, y = shape[0::dpn], shape[1::dpn]
            t = x if np.max(np.abs(x)) >= np.max(np.abs(y)) else y
            t = np.real(t / t[np.argmax(np.abs(t))])
            ax.plot(z, t, "-o", ms=2, label=f"{branch_label(k, W)}: {F[0, k]:.1f} Hz")
        if rotor.kind == "fe":
            for za, zb, do, _ in rotor.elements:  # shaft outline, scaled
                ax.fill_between([za * 1e3, zb * 1e3], -do * 30, do * 30, color="0.88", lw=0, zorder=0)
            for dname, (ix, _) in rotor.disc_dofs.items():
                ax.axvline(z[ix // dpn], color="0.3", lw=0.8)
                if ax is axes[0]:
                    ax.text(z[ix // dpn], 1.22, dname, ha="center", fontsize=8)
        for bname, (ix, _) in rotor.bearing_dofs.items():
            ax.plot(z[ix // dpn], -1.12, "k^", ms=6)
        ax.set_ylabel("lateral deflection (-)\nnormalised")
        ax.set_ylim(-1.25, 1.2)
        ax.set_title(f"{name} whirl branches", fontsize=9)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("axial position z (mm)")
    fig.suptitle(f"{tc.name}: mode shapes of the Campbell branches at {speed_rpm:.0f} rpm, supports "
                 f"{stiffness:.3g} N/m\n(bearings \u25b2, shaft outline grey; numbers as in campbell.csv)", fontsize=9)
    fig.subplots_adjust(left=0.11, right=0.76, top=0.87, bottom=0.09, hspace=0.25)
    fig.savefig(path)
    plt.close(fig)


def _main(argv=None) -> int:
    ap = cli.parser(__doc__)
    cli.add_config(ap)
    ap.add_argument("--stiffness", type=cli.number(0.0, 1e12, False, True, "N/m"), default=1e6,
                    help="support stiffness, N/m, (0, 1e12]")
    ap.add_argument("--damping", type=cli.number(0.0, 1e6, True, True, "N s/m"), default=0.0,
                    help="support damping, N s/m, [0, 1e6]")
    cli.add_speed(ap, name="--max-rpm", aliases=(), positive=True,
                  help="top speed, rpm (default 1.2 x operation.speed_rpm)")
    n_speeds = ap.add_argument("--n-speeds", type=cli.number(3, 2000, integer=True), default=61,
                               help="number of speeds, [3, 2000]")
    cli.add_alias(ap, "--speeds", n_speeds)
    ap.add_argument("--modes", type=cli.number(1, 40, integer=True), default=8, help="number of mode branches, [1, 40]")
    cli.add_out(ap, "output/campbell", results=RESULTS)
    args = ap.parse_args(argv)

    tc = cli.load_config(args.config, thermal=args.thermal)
    out = cli.resolve_out(args, RESULTS)
    max_rpm = args.max_rpm or 1.2 * tc.operation.speed_rpm
    if not 0 < max_rpm <= SPEED_RPM_RANGE[1]:
        raise cli.UsageError("--max-rpm", f"the top speed {max_rpm:g} rpm must be in (0, {SPEED_RPM_RANGE[1]:g}] "
                                          "(operation.speed_rpm is 0: give --max-rpm)")
    rotor = build_rotor(tc)
    out.mkdir(parents=True, exist_ok=True)
    # start above zero: at rest the whirl pairs are degenerate and have no defined sense
    rpm = np.linspace(0.01 * max_rpm, max_rpm, args.n_speeds)
    F, Z, W, M = tracked_campbell(rotor, rpm, args.stiffness, args.damping, args.modes)
    crit = critical_speeds(rpm, F, W)

    names = {FORWARD: "forward", BACKWARD: "backward", 0: "planar"}
    # one numbering everywhere (CSV, stdout, the labels of both figures): branches count from 1,
    # in the order of frequency at the lowest speed
    with open(out / "campbell.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["speed_rpm", "branch", "frequency_Hz", "damping_ratio", "whirl", "mac_to_previous_speed"])
        for i, s in enumerate(rpm):
            for k in range(F.shape[1]):
                w.writerow([f"{s:.1f}", k + 1, f"{F[i, k]:.3f}", f"{Z[i, k]:.5f}", names[int(W[i, k])], f"{M[i, k]:.4f}"])
    plot_campbell(out / "campbell.png", tc, rpm, F, W, M, crit, args.stiffness)
    for n, f, k in crit:
        print(f"critical speed: {n:.0f} rpm ({f:.0f} Hz), branch {branch_label(k, W)} (forward whirl)")
    plot_mode_shapes(out / "modes.png", tc, rotor, rpm[0], F, W, args.stiffness, args.damping)
    print(f"wrote {out / 'campbell.png'}, {out / 'campbell.csv'}, {out / 'modes.png'}")
    return cli.EXIT_OK


def main(argv=None) -> int:
    return cli.run(_main, argv)


if __name__ == "__main__":
    sys.exit(main())
