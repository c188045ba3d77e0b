"""FE (Timoshenko) and Jeffcott rotor models against closed-form results."""

import math

import numpy as np
import pytest

from frbcas.config import (DiscConfig, FERotorConfig, MaterialConfig, DampingConfig, SectionConfig,
                           Turbocharger, load_preset)
from frbcas.linear import FORWARD, BACKWARD, modes
from frbcas.rotor import (RotorModel, build_fe_rotor, build_rotor, jeffcott_equivalent, mesh_nodes,
                          shear_coefficient)

E, RHO, NU = 2.1e11, 7800.0, 0.3
EB_ROOTS = [4.730040745, 7.853204624, 10.995607838]  # free-free Euler-Bernoulli beta L


def beam(L, D, n, Di=0.0, rho=RHO, discs=(), damping=None):
    return FERotorConfig(length_m=L, sections=(SectionConfig(0.0, L, D, Di),), discs=tuple(discs),
                         max_element_length_m=L / n, material=MaterialConfig(rho, E, NU),
                         damping=damping or DampingConfig())


def pinned_frequencies(cfg, n_modes=6):
    """Natural frequencies (rad/s) with X, Y fixed at both ends, rotations free."""
    r = build_fe_rotor(cfg, {"a": 0.0, "b": cfg.length_m})
    fixed = [d for pair in r.bearing_dofs.values() for d in pair]
    m = modes(r, fixed_dofs=fixed, damped=False, n_modes=n_modes)
    return 2 * np.pi * m.frequency_Hz


def timoshenko_pinned_exact(L, D, Di, n):
    """Lower root of the simply supported Timoshenko frequency equation for mode n (rad/s):
    EI k^4 - rho A w^2 - rho I (1 + E/(kappa G)) k^2 w^2 + rho^2 I/(kappa G) w^4 = 0, k = n pi/L."""
    A = math.pi / 4 * (D**2 - Di**2)
    I = math.pi / 64 * (D**4 - Di**4)
    kG = shear_coefficient(NU, D, Di) * E / (2 * (1 + NU))
    k = n * math.pi / L
    a, b, c = RHO**2 * I / kG, -(RHO * A + RHO * I * k**2 * (1 + E / kG)), E * I * k**4
    return math.sqrt((-b - math.sqrt(b * b - 4 * a * c)) / (2 * a))


def test_matrix_properties():
    for r in (build_rotor(load_preset("table1")), build_fe_rotor(beam(0.2, 0.02, 7, Di=0.01))):
        assert np.allclose(r.M, r.M.T, rtol=0, atol=1e-14 * np.abs(r.M).max())
        assert np.allclose(r.K, r.K.T, rtol=0, atol=1e-14 * np.abs(r.K).max())
        assert np.allclose(r.G, -r.G.T, rtol=0, atol=1e-14 * np.abs(r.G).max())
        assert np.all(np.linalg.eigvalsh(r.M) > 0)
        assert np.any(r.G)
        # DOF names and order per node: X, Y, thetaX, thetaY
        assert r.dof_names[4:8] == ["node1_X", "node1_Y", "node1_thetaX", "node1_thetaY"]


def test_shear_coefficient_cowper():
    # Cowper (1966): solid 6(1+nu)/(7+6nu); thin-walled tube (m -> 1) 2(1+nu)/(4+3nu)
    assert shear_coefficient(0.3, 1.0) == pytest.approx(6 * 1.3 / 8.8, rel=1e-15)
    assert shear_coefficient(0.3, 1.0, 1.0 - 1e-9) == pytest.approx(2 * 1.3 / 4.9, rel=1e-8)


def test_free_free_slender_euler_bernoulli():
    L, D = 1.0, 0.005  # L/D = 200
    r = build_fe_rotor(beam(L, D, 40))
    f = modes(r, damped=False, n_modes=10).frequency_Hz * 2 * np.pi
    A, I = math.pi * D**2 / 4, math.pi * D**4 / 64
    exact = np.array(EB_ROOTS) ** 2 * math.sqrt(E * I / (RHO * A * L**4))
    # planar pairs: X and Y bending have equal frequencies
    assert np.allclose(f[4::2], f[5::2], rtol=1e-9)
    # tolerance 5e-4: the Timoshenko beam differs from Euler-Bernoulli by about
    # (1 + E/(kappa G)) (beta r_g)^2 / 2 <= 4e-4 for mode 3 at L/D = 200 (r_g = D/4)
    assert np.allclose(f[4:10:2], exact, rtol=5e-4), f[4:10:2] / exact - 1


@pytest.mark.parametrize("Di_over_D", [0.0, 0.6])
def test_pinned_pinned_stubby_timoshenko_exact(Di_over_D):
    L, D = 0.03, 0.01  # L/D = 3: shear and rotary inertia matter
    Di = Di_over_D * D
    f = pinned_frequencies(beam(L, D, 64, Di), 6)[::2]
    exact = np.array([timoshenko_pinned_exact(L, D, Di, n) for n in (1, 2, 3)])
    # tolerance 1e-3 on 64 elements (measured 1.5e-5, 1.6e-4, 5.2e-4 for the solid beam)
    assert np.allclose(f, exact, rtol=1e-3), f / exact - 1
    # and the test is not trivial: Euler-Bernoulli would be > 10 % off for mode 1
    A, I = math.pi / 4 * (D**2 - Di**2), math.pi / 64 * (D**4 - Di**4)
    eb = (math.pi / L) ** 2 * math.sqrt(E * I / (RHO * A))
    assert eb / exact[0] - 1 > 0.10


def _order(errors, ns):
    return np.polyfit(np.log(1.0 / np.array(ns)), np.log(errors), 1)[0]


def test_mesh_convergence_observed_order():
    ns = [4, 8, 16, 32]
    # stubby: shear strain is constant per element -> O(h^2) frequency error (measured 2.0)
    L, D = 0.03, 0.01
    err = [abs(pinned_frequencies(beam(L, D, n), 1)[0] / timoshenko_pinned_exact(L, D, 0.0, 1) - 1) for n in ns]
    assert np.all(np.diff(err) < 0)
    assert 1.8 < _order(err, ns) < 2.3
    # slender: bending dominates, cubic Hermite-like interpolation -> O(h^4) (measured 3.8-3.9)
    L, D = 1.0, 0.01
    ns = [2, 4, 8]
    err = [abs(pinned_frequencies(beam(L, D, n), 3)[2] / timoshenko_pinned_exact(L, D, 0.0, 2) - 1) for n in ns]
    assert np.all(np.diff(err) < 0)
    assert 3.5 < _order(err, ns) < 4.5


def test_gyroscopic_splitting_disc_on_massless_shaft():
    L, D = 0.4, 0.02
    m, It, Ip = 2.0, 0.01, 0.018
    disc = DiscConfig("d", L / 2, m, It, Ip)
    cfg = beam(L, D, 8, rho=1e-3, discs=[disc])  # shaft mass 1.3e-7 kg: "massless"
    full = build_fe_rotor(cfg, {"a": 0.0, "b": L})
    # pinned ends; the (nearly) massless shaft DOFs are condensed statically onto the disc node
    # (Guyan), which is exact for a massless shaft and avoids the ill-conditioned mass matrix
    fixed = [d for pair in full.bearing_dofs.values() for d in pair]
    ix = full.disc_dofs["d"][0]
    keep = np.arange(ix, ix + 4)
    other = np.setdiff1d(np.setdiff1d(np.arange(full.n_dof), fixed), keep)
    T = np.zeros((full.n_dof, 4))
    T[keep, :] = np.eye(4)
    T[other, :] = -np.linalg.solve(full.K[np.ix_(other, other)], full.K[np.ix_(other, keep)])
    r = RotorModel("fe", T.T @ full.M @ T, np.zeros((4, 4)), T.T @ full.G @ T, T.T @ full.K @ T,
                   full.dof_names[ix:ix + 4], np.array([L / 2]), {}, {"d": (0, 1)}, [], 4)
    A, I = math.pi * D**2 / 4, math.pi * D**4 / 64
    kG = shear_coefficient(NU, D) * E / (2 * (1 + NU))
    k_t = 1 / (L**3 / (48 * E * I) + L / (4 * kG * A))  # central force, bending + shear
    k_r = 1 / (L / (12 * E * I) + 1 / (kG * A * L))  # central moment, bending + shear
    for Omega in (0.0, 500.0, 3000.0):
        md = modes(r, Omega, damped=False, n_modes=4)
        w = 2 * np.pi * md.frequency_Hz
        wt = math.sqrt(k_t / m)
        s = math.sqrt((Ip * Omega) ** 2 + 4 * It * k_r)
        wf, wb = (Ip * Omega + s) / (2 * It), (-Ip * Omega + s) / (2 * It)
        expected = np.sort([wt, wt, wf, wb])
        # tolerance 1e-6: the only approximation is the shaft's 1e-7 mass ratio
        assert np.allclose(w, expected, rtol=1e-6), (Omega, w / expected - 1)
        if Omega > 0:
            # forward whirl (from +X toward +Y) is the branch that stiffens with speed
            sense = dict(zip(np.round(w, 3), md.whirl))
            assert sense[round(wf, 3)] == FORWARD and sense[round(wb, 3)] == BACKWARD


def test_free_free_rigid_body_modes_table1():
    r = build_rotor(load_preset("table1"))
    f = modes(r, damped=False, n_modes=8).frequency_Hz
    # four rigid-body modes (X, Y translation and tilt): zero up to round-off.  The eigenvalues of
    # the pencil (K, M) carry a backward error of order n eps |K|_2 |M^-1|_2, so a zero w^2 comes
    # out anywhere in +-n eps |K| |M^-1|: the rigid-body frequencies must lie below the square root
    # of that (24 Hz for this rotor, whose small rotational inertias make |M^-1| large; measured
    # 0 to 0.003 Hz on two CPUs), and the first elastic one far above it
    eps = np.finfo(float).eps
    zero_hz = np.sqrt(r.n_dof * eps * np.linalg.norm(r.K, 2) / np.linalg.eigvalsh(r.M).min()) / (2 * np.pi)
    assert np.all(f[:4] <= zero_hz) and f[4] > 10 * zero_hz and f[4] > 100.0
    # the first elastic pair is planar (equal X and Y frequencies)
    assert f[4] == pytest.approx(f[5], rel=1e-9)


def test_mesh_and_mass_and_gravity_table1():
    tc = load_preset("table1")
    r = build_rotor(tc)
    z = r.node_z
    cfg = tc.rotor
    for p in [s.start_m for s in cfg.sections] + [cfg.length_m] + [d.position_m for d in cfg.discs] + [b.position_m for b in tc.bearings]:
        assert np.min(np.abs(z - p)) < 1e-12
    assert np.max(np.diff(z)) <= cfg.max_element_length_m * (1 + 1e-12)
    assert np.array_equal(z, mesh_nodes(cfg, [b.position_m for b in tc.bearings]))
    shaft = sum(RHO_T * math.pi / 4 * (s.outer_diameter_m**2 - s.inner_diameter_m**2) * (s.end_m - s.start_m)
                for s in cfg.sections for RHO_T in [cfg.material.density_kgm3])
    m_tot = shaft + sum(d.mass_kg for d in cfg.discs)
    assert r.total_mass == pytest.approx(m_tot, rel=1e-12)
    F = r.gravity_force(9.81)
    assert F[0::4].sum() == 0.0 and F[1::4].sum() == pytest.approx(-9.81 * m_tot, rel=1e-12)
    # bearing and disc lookups point at X, Y of the right nodes
    for b in tc.bearings:
        ix, iy = r.bearing_dofs[b.name]
        assert z[ix // 4] == pytest.approx(b.position_m, abs=1e-12) and iy == ix + 1
        assert r.dof_names[ix].endswith("_X") and r.dof_names[iy].endswith("_Y")
    ix, _ = r.disc_dofs["turbine"]
    assert z[ix // 4] == pytest.approx(0.206, abs=1e-12)


def test_unbalance_force():
    tc = load_preset("table1")
    r = build_rotor(tc)
    assert [(u[0], u[3], u[4]) for u in r.unbalances] == [("compressor", 0.035e-6, math.pi), ("turbine", 0.12e-6, 0.0)]
    # spin-up psi(t) = w t + a t^2 / 2: the force is -m times the acceleration of each unbalance
    # mass at e (cos, sin)(psi + phi), here by the exact second derivative of the position written
    # with complex numbers, d^2/dt^2 exp(i psi) = (i a - w^2) exp(i psi)
    psi, w, a = 0.3, 11519.0, 2.0e4
    F = r.unbalance_force(psi, w, a)
    for name, ix, iy, U, phi in r.unbalances:
        f = -U * (1j * a - w**2) * np.exp(1j * (psi + phi))
        # 1e-14 relative: round-off of two ways of writing the same products
        assert F[ix] == pytest.approx(f.real, rel=1e-14) and F[iy] == pytest.approx(f.imag, rel=1e-14)
    mask = np.ones(r.n_dof, bool)
    mask[[i for u in r.unbalances for i in u[1:3]]] = False
    assert np.all(F[mask] == 0.0)
    # spin-up: the tangential part lags the mass (opposes the rotation, -(-sin, cos) direction)
    ix, iy = r.disc_dofs["turbine"]
    tangential = -F[ix] * math.sin(psi) + F[iy] * math.cos(psi)
    assert tangential == pytest.approx(-0.12e-6 * a, rel=1e-12)
    # steady spin: the force on a disc has magnitude U w^2 and points along psi + phi
    F0 = r.unbalance_force(psi, w)
    assert math.hypot(F0[ix], F0[iy]) == pytest.approx(0.12e-6 * w**2, rel=1e-14)
    assert math.atan2(F0[iy], F0[ix]) == pytest.approx(psi, abs=1e-14)


def test_damping_models():
    cfg = beam(0.2, 0.02, 10, damping=DampingConfig("rayleigh", 3.0, 2e-6))
    r = build_fe_rotor(cfg)
    assert np.allclose(r.C, 3.0 * r.M + 2e-6 * r.K, rtol=0, atol=1e-14 * np.abs(r.C).max())
    r = build_fe_rotor(beam(0.2, 0.02, 10, damping=DampingConfig("modal", damping_ratio=0.02)))
    md = modes(r, n_modes=12)
    # every elastic free-free mode has exactly the requested damping ratio (1e-8: eigen round-off)
    assert np.allclose(md.damping_ratio, 0.02, rtol=1e-8)
    assert len(md.damping_ratio) == 12  # rigid modes (undamped, real roots 0) are not among them


def jeffcott_cfg(md, mj, k, c=0.0):
    d = load_preset("jeffcott").to_dict()
    d["rotor"].update(disc_mass_kg=md, journal_mass_kg=mj, shaft_stiffness_Npm=k, shaft_damping_Nspm=c)
    return Turbocharger.from_dict(d)


def test_jeffcott_frequencies_closed_form():
    md, mj, k, kb = 0.8, 0.05, 2e6, 1e6
    r = build_rotor(jeffcott_cfg(md, mj, k))
    assert r.n_dof == 6 and not np.any(r.G) and r.total_mass == pytest.approx(md + 2 * mj, rel=1e-15)
    w = 2 * np.pi * modes(r, 1000.0, kb, damped=False).frequency_Hz
    # symmetric modes: disc (m_d) and the journals together (2 m_j), shaft 2k, supports 2 kb:
    # 2-DOF closed form per direction
    M2, K2 = np.diag([md, 2 * mj]), np.array([[2 * k, -2 * k], [-2 * k, 2 * k + 2 * kb]])
    tr, det = np.trace(np.linalg.solve(M2, K2)), np.linalg.det(K2) / np.linalg.det(M2)
    sym = [math.sqrt((tr - math.sqrt(tr**2 - 4 * det)) / 2), math.sqrt((tr + math.sqrt(tr**2 - 4 * det)) / 2)]
    anti = math.sqrt((k + kb) / mj)  # journals in opposition, disc at rest
    expected = np.sort(np.repeat([sym[0], sym[1], anti], 2))
    assert np.allclose(w, expected, rtol=1e-10)
    # free-free: two rigid translations
    f0 = modes(r, damped=False).frequency_Hz
    assert np.all(f0[:2] < 1e-6 * f0[2])
    assert np.allclose(r.gravity_force(9.81), -9.81 * np.array([0, md, 0, mj, 0, mj]), rtol=1e-15)


def test_jeffcott_preset_is_the_equivalent_of_table1():
    tc = load_preset("table1")
    eq = jeffcott_equivalent(tc)
    j = load_preset("jeffcott").rotor
    # the preset rounds to 4 significant digits: relative difference < 1e-3
    for key in ("disc_mass_kg", "disc_position_m", "unbalance_gmm"):
        assert getattr(j, key) == pytest.approx(eq[key], rel=1e-3)
    for key in ("journal_mass_kg", "shaft_stiffness_Npm", "shaft_damping_Nspm"):
        assert np.allclose(getattr(j, key), eq[key], rtol=1e-3)
    fe = build_rotor(tc)
    jr = build_rotor(jeffcott_cfg(eq["disc_mass_kg"], eq["journal_mass_kg"], eq["shaft_stiffness_Npm"]))
    assert jr.total_mass == pytest.approx(fe.total_mass, rel=1e-12)
    # same first frequency on pinned bearings
    def pinned(r):
        fixed = [d for pair in r.bearing_dofs.values() for d in pair]
        return modes(r, fixed_dofs=fixed, damped=False, n_modes=1).frequency_Hz[0]
    assert pinned(jr) == pytest.approx(pinned(fe), rel=1e-10)
    # same static bearing loads: reactions of the FE rotor pinned at the bearings under gravity
    def reactions(r):
        fixed = np.array([r.bearing_dofs[b.name][1] for b in tc.bearings])
        xs = [d for pair in r.bearing_dofs.values() for d in pair]
        free = np.setdiff1d(np.arange(r.n_dof), xs)
        F = r.gravity_force(9.81)
        u = np.zeros(r.n_dof)
        u[free] = np.linalg.solve(r.K[np.ix_(free, free)], F[free])
        return (r.K @ u - F)[fixed]
    assert np.allclose(reactions(jr), reactions(fe), rtol=1e-8)
