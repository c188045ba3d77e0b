"""Campbell diagram and free–free mode shapes of a turbocharger rotor.

Writes ``<out>/campbell.png``, ``<out>/campbell.csv`` and ``<out>/modes.png``.  The bearings are
replaced by linear isotropic supports (``--stiffness`` N/m, ``--damping`` N s/m) at the bearing
stations; 1e6 N/m is representative of the series stiffness of an FRB's two films.

    python scripts/campbell.py [--config PRESET_OR_TOML] [--stiffness 1e6] [--out results]
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from frbcas.config import Turbocharger, load_preset, preset_names  # noqa: E402
from frbcas.linear import BACKWARD, FORWARD, campbell, free_free_modes  # noqa: E402
from frbcas.rotor import build_rotor  # noqa: E402


def load_config(spec: str) -> Turbocharger:
    if spec in preset_names():
        return load_preset(spec)
    path = Path(spec)
    if not path.is_file():
        raise SystemExit(f"--config {spec!r}: neither a preset {preset_names()} nor a TOML file")
    return Turbocharger.from_toml(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default="table1", help="preset name or TOML file (default: table1)")
    ap.add_argument("--stiffness", type=float, default=1e6, help="support stiffness, N/m (default 1e6)")
    ap.add_argument("--damping", type=float, default=0.0, help="support damping, N s/m (default 0)")
    ap.add_argument("--max-rpm", type=float, default=None, help="top speed, rpm (default 1.2 x operation.speed_rpm)")
    ap.add_argument("--speeds", type=int, default=61, help="number of speeds (default 61)")
    ap.add_argument("--modes", type=int, default=8, help="number of modes per speed (default 8)")
    ap.add_argument("--out", default="results", help="output folder (default results)")
    args = ap.parse_args(argv)
    if not args.stiffness > 0:
        ap.error(f"--stiffness {args.stiffness!r}: must be > 0 N/m")

    tc = load_config(args.config)
    rotor = build_rotor(tc)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    max_rpm = args.max_rpm or 1.2 * tc.operation.speed_rpm
    # start above zero: at rest the whirl pairs are degenerate and have no defined sense
    rpm = np.linspace(0.01 * max_rpm, max_rpm, args.speeds)
    res = campbell(rotor, rpm * np.pi / 30.0, args.stiffness, args.damping, n_modes=args.modes)

    with open(out / "campbell.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["speed_rpm", "mode", "frequency_Hz", "damping_ratio", "whirl"])
        names = {FORWARD: "forward", BACKWARD: "backward", 0: "planar"}
        for i, s in enumerate(res.speed_rpm):
            for k in range(res.frequency_Hz.shape[1]):
                w.writerow([f"{s:.1f}", k, f"{res.frequency_Hz[i, k]:.3f}",
                            f"{res.damping_ratio[i, k]:.5f}", names[int(res.whirl[i, k])]])

    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=110)
    S = np.repeat(res.speed_rpm[:, None], res.frequency_Hz.shape[1], axis=1)
    for sense, colour, label in ((FORWARD, "tab:red", "forward whirl"), (BACKWARD, "tab:blue", "backward whirl")):
        sel = res.whirl == sense
        ax.plot(S[sel] / 1e3, res.frequency_Hz[sel], ".", ms=3, color=colour, label=label)
    ax.plot(res.speed_rpm / 1e3, res.speed_rpm / 60.0, "k--", lw=1, label="1X (synchronous)")
    ax.axvline(tc.operation.speed_rpm / 1e3, color="0.5", lw=0.8, ls=":", label="working speed")
    ax.set_xlabel("rotor speed (krpm)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_title(f"{tc.name}: supports {args.stiffness:.3g} N/m at the bearings", fontsize=10)
    ax.set_ylim(0, np.nanmax(res.frequency_Hz) * 1.05)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "campbell.png")
    plt.close(fig)

    ff = free_free_modes(rotor, n_modes=rotor.n_rigid_body_modes + 8)
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=110)
    z = rotor.node_z * 1e3
    dpn = rotor.dofs_per_node
    # planar pairs: plot one mode of each pair, its X translation normalised to unit maximum
    elastic = range(rotor.n_rigid_body_modes, len(ff.frequency_Hz), 2)
    for k in list(elastic)[:4]:
        shape = ff.shapes[:, k]
        t = np.real(shape[0::dpn]) if np.max(np.abs(shape[0::dpn])) > np.max(np.abs(shape[1::dpn])) else np.real(shape[1::dpn])
        t = t / t[np.argmax(np.abs(t))]
        ax.plot(z, t, "-o", ms=2, label=f"{ff.frequency_Hz[k]:.0f} Hz")
    if rotor.kind == "fe":
        for za, zb, do, _ in rotor.elements:  # shaft outline, scaled
            ax.fill_between([za * 1e3, zb * 1e3], -do * 30, do * 30, color="0.85", lw=0)
        for name, (ix, _) in rotor.disc_dofs.items():
            ax.axvline(z[ix // dpn], color="0.3", lw=0.8)
            ax.text(z[ix // dpn], 1.05, name, ha="center", fontsize=8)
        for name, (ix, _) in rotor.bearing_dofs.items():
            ax.plot(z[ix // dpn], -1.1, "k^", ms=6)
    ax.set_xlabel("axial position z (mm)")
    ax.set_ylabel("lateral displacement (normalised)")
    ax.set_title(f"{tc.name}: free–free bending modes (bearings ▲, shaft outline grey)", fontsize=10)
    ax.set_ylim(-1.25, 1.2)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "modes.png")
    plt.close(fig)
    print(f"wrote {out / 'campbell.png'}, {out / 'campbell.csv'}, {out / 'modes.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
