"""Linear analysis: supports, rigid rotor on springs with gyroscopics, whirl sense, Campbell."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from frbcas.config import FERotorConfig, MaterialConfig, SectionConfig, load_preset
from frbcas.linear import BACKWARD, FORWARD, PLANAR, campbell, modes, supported_matrices, _whirl
from frbcas.rotor import build_fe_rotor, build_rotor

ROOT = Path(__file__).resolve().parents[1]


def rigid_cylinder(L=0.2, D=0.04, a=0.07):
    """A uniform shaft, made rigid by a huge Young's modulus, with supports at L/2 -+ a."""
    cfg = FERotorConfig(length_m=L, sections=(SectionConfig(0.0, L, D),), max_element_length_m=L / 10,
                        material=MaterialConfig(7800.0, 2.1e15, 0.3))
    return build_fe_rotor(cfg, {"left": L / 2 - a, "right": L / 2 + a})


def test_supported_matrices_only_touch_bearing_dofs():
    r = build_rotor(load_preset("table1"))
    C, K = supported_matrices(r, 1e6, 50.0)
    dK, dC = K - r.K, C - r.C
    idx = [i for pair in r.bearing_dofs.values() for i in pair]
    assert np.all(np.diag(dK)[idx] == 1e6) and np.all(np.diag(dC)[idx] == 50.0)
    dK[idx, idx] = 0.0
    dC[idx, idx] = 0.0
    assert not np.any(dK) and not np.any(dC)
    with pytest.raises(ValueError, match="stiffness_Npm"):
        supported_matrices(r, -1.0)


def test_rigid_rotor_on_springs_closed_form():
    L, D, a, k = 0.2, 0.04, 0.07, 1e6
    r = rigid_cylinder(L, D, a)
    m = 7800.0 * math.pi * D**2 / 4 * L
    It = m * (L**2 / 12 + D**2 / 16)  # transverse inertia of a solid cylinder about its centre
    Ip = m * D**2 / 8
    assert r.total_mass == pytest.approx(m, rel=1e-12)
    for Omega in (0.0, 2000.0, 8000.0):
        md = modes(r, Omega, k, damped=False, n_modes=4)
        w = 2 * np.pi * md.frequency_Hz
        w_cyl = math.sqrt(2 * k / m)
        kr = 2 * k * a**2
        s = math.sqrt((Ip * Omega) ** 2 + 4 * It * kr)
        wf, wb = (Ip * Omega + s) / (2 * It), (-Ip * Omega + s) / (2 * It)
        # tolerance 1e-6: with E = 2.1e15 Pa the first bending mode is ~3e3 times the rigid-body
        # frequencies (elastic correction ~1e-7); a stiffer shaft would lose accuracy to round-off
        assert np.allclose(w, np.sort([w_cyl, w_cyl, wf, wb]), rtol=1e-6)
        if Omega > 0:
            i_f, i_b = np.argmin(abs(w - wf)), np.argmin(abs(w - wb))
            assert md.whirl[i_f] == FORWARD and md.whirl[i_b] == BACKWARD


def test_support_damping_ratio_of_cylindrical_mode():
    L, D, a, k, c = 0.2, 0.04, 0.07, 1e6, 20.0
    r = rigid_cylinder(L, D, a)
    m = r.total_mass
    md = modes(r, 0.0, k, c, n_modes=2)
    # single DOF m x'' + 2c x' + 2k x = 0 (rotor damping is zero here)
    zeta = 2 * c / (2 * math.sqrt(2 * k * m))
    # tolerance 1e-4: eigenvalue round-off eps |A| with the stiff shaft's |A| ~ 1e13 s^-2
    assert np.allclose(md.damping_ratio, zeta, rtol=1e-4)
    assert np.allclose(md.frequency_Hz, math.sqrt(2 * k / m) * math.sqrt(1 - zeta**2) / (2 * math.pi), rtol=1e-6)


def test_whirl_sense_of_synthetic_orbits():
    r = rigid_cylinder()
    n = r.n_dof
    fwd = np.zeros(n, complex)
    fwd[0::4], fwd[1::4] = 1.0, -1j  # X = cos wt, Y = sin wt: from +X toward +Y
    assert _whirl(r, fwd, None)[0] == FORWARD
    assert _whirl(r, np.conj(fwd), None)[0] == BACKWARD
    planar = np.zeros(n, complex)
    planar[0::4] = 1.0
    assert _whirl(r, planar, None)[0] == PLANAR
    tilt = np.zeros(n, complex)  # pure forward tilt: axis direction (thetaY, -thetaX) = (cos, sin)
    tilt[3::4], tilt[2::4] = 1.0, 1j
    assert _whirl(r, tilt, None)[0] == FORWARD


def test_campbell_table1():
    tc = load_preset("table1")
    r = build_rotor(tc)
    speeds = np.linspace(0.02, 1.0, 5) * tc.operation.speed_rad_s
    res = campbell(r, speeds, 1e6, n_modes=8)
    assert res.frequency_Hz.shape == (5, 8) and np.all(np.isfinite(res.frequency_Hz))
    assert set(np.unique(res.whirl)) <= {FORWARD, BACKWARD}
    # the four lowest modes (cylindrical and conical pairs) split into 2 forward + 2 backward
    assert np.all((res.whirl[:, :4] == FORWARD).sum(axis=1) == 2)
    assert res.speed_rpm[-1] == pytest.approx(tc.operation.speed_rpm)
    # gyroscopic stiffening: the lowest forward mode above 500 Hz (first bending) rises with speed,
    # the lowest backward one falls
    fw = [row[(w == FORWARD) & (row > 500)].min() for row, w in zip(res.frequency_Hz, res.whirl)]
    assert np.all(np.diff(fw) > 0)
    # the backward partner, followed from ~670 Hz by nearest frequency, falls
    bw = [row[(w == BACKWARD) & (row > 500)].min() for row, w in zip(res.frequency_Hz[:1], res.whirl[:1])]
    for row, w in zip(res.frequency_Hz[1:], res.whirl[1:]):
        cand = row[w == BACKWARD]
        bw.append(cand[np.argmin(abs(cand - bw[-1]))])
    assert np.all(np.diff(bw) < 0)


def test_campbell_script(tmp_path):
    out = tmp_path / "res"
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "campbell.py"), "--stiffness", "2e6",
                           "--speeds", "7", "--out", str(out)], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    for name in ("campbell.png", "campbell.csv", "modes.png"):
        assert (out / name).is_file() and (out / name).stat().st_size < 300_000
    lines = (out / "campbell.csv").read_text().splitlines()
    assert lines[0] == "speed_rpm,branch,frequency_Hz,damping_ratio,whirl,mac_to_previous_speed" \
        and len(lines) == 1 + 7 * 8
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "campbell.py"), "--stiffness", "-1",
                          "--out", str(out)], capture_output=True, text=True, cwd=ROOT)
    assert bad.returncode != 0 and "--stiffness" in bad.stderr
