"""Rotor mechanics of the coupled model against independent derivations: the unbalance force from
finite differences of the unbalance mass position, the spin-acceleration (K_st) term from finite
differences of a rigid rotor's angular momentum, Craig-Bampton against the full FE rotor, run-up
forcing, and the reporting of the transient's starting point and solver statistics."""

import json
import math

import numpy as np
import pytest

from frbcas.solvers import IDASSolver
from frbcas.config import load_preset
from frbcas.integrate import simulate
from frbcas.steady import EquilibriumError, equilibrium, linearise
from frbcas.layout import PIDX, speed_schedule
from frbcas.system import TurbochargerModel

GRID = (16, 5)  # small FD films: these tests check the rotor mechanics, not the films


@pytest.fixture(scope="module")
def tc():
    # the mechanics at fixed film temperatures (the thermal model has its own tests, test_thermal.py)
    return load_preset("table1").updated({"thermal": "isothermal"})


@pytest.fixture(scope="module")
def model(tc):
    return TurbochargerModel(tc, grid=GRID)


# ------------------------------------------------------------------------------------------------
# unbalance force


def unbalance_force_fd(rotor, psi_of_t, t, h):
    """Force on the rotor of every unbalance mass m at e (cos, sin)(psi(t) + phi): -m r'' by the
    central second difference of the position, per FE DOF (U = m e)."""
    F = np.zeros(rotor.n_dof)
    for _, ix, iy, U, phi in rotor.unbalances:
        r = [np.array([math.cos(psi_of_t(s) + phi), math.sin(psi_of_t(s) + phi)]) for s in (t - h, t, t + h)]
        acc = (r[0] - 2.0 * r[1] + r[2]) / h**2
        F[ix] -= U * acc[0]
        F[iy] -= U * acc[1]
    return F


def old_sign_force(rotor, psi, w, a):
    """The force with the opposite sign of the alpha terms: what the test must tell apart."""
    F = np.zeros(rotor.n_dof)
    for _, ix, iy, U, phi in rotor.unbalances:
        F[ix] += U * (w**2 * math.cos(psi + phi) - a * math.sin(psi + phi))
        F[iy] += U * (w**2 * math.sin(psi + phi) + a * math.cos(psi + phi))
    return F


def model_rotor_force(model, x, t, p, y_films=None):
    """M_R times the model's rotor acceleration (SI) at scaled state x, time t (s): the sum of the
    generalised forces of eq. (1) at that state."""
    sc = model.scales
    y = np.zeros(model.f_rhs_given_films.size1_in(3)) if y_films is None else y_films
    rhs = np.asarray(model.f_rhs_given_films(x, t * sc.omega, p, y)).ravel()
    acc = rhs[model.n_q:2 * model.n_q] * sc.velocity * sc.omega
    return model.Mr @ acc


# run-ups: one whose angular acceleration is comparable with Omega^2 at the start (the alpha terms
# dominate), and the README's 20,000 -> 110,000 rpm in 0.2 s (alpha / Omega^2 = 1.1 % at the start)
RUNUPS = [(1000.0, 20000.0, 0.01), (20000.0, 110000.0, 0.2)]


@pytest.mark.parametrize("runup", RUNUPS)
def test_unbalance_force_equals_minus_mass_times_acceleration(model, runup):
    rotor = model.rotor
    p = model.default_parameters(runup=runup, gravity=0.0)
    T = runup[2]
    psi_of_t = lambda s: float(speed_schedule(s, p)[1])  # noqa: E731
    x0 = np.zeros(model.n_x)  # rotor at rest and centred, no gravity, film outputs zero
    for t in (0.05 * T, 0.3 * T, 0.77 * T):
        w, psi, a = speed_schedule(t, p)
        # |F| = U sqrt(Omega^4 + alpha^2); FD step with h^2 |F| / U = 1e-6: truncation ~1e-7 |F|
        scale = max(abs(U) for _, _, _, U, _ in rotor.unbalances) * math.hypot(w**2, a)
        h = 1e-3 / math.hypot(w**2, a) ** 0.5
        F_fd = unbalance_force_fd(rotor, psi_of_t, t, h)
        # tolerance 1e-6 of U |(Omega^2, alpha)|: 10x the FD truncation, 1e-4..1e-2 of the alpha terms
        F_rotor = rotor.unbalance_force(psi, w, a)
        assert np.max(np.abs(F_rotor - F_fd)) < 1e-6 * scale
        F_model = model_rotor_force(model, x0, t, p)
        assert np.max(np.abs(F_model - model.T.T @ F_fd)) < 1e-6 * scale
        # the test can tell the sign of the alpha terms: the opposite sign is far outside it
        assert np.max(np.abs(old_sign_force(rotor, psi, w, a) - F_fd)) > 100 * 1e-6 * scale


# ------------------------------------------------------------------------------------------------
# the spin-acceleration term alpha K_st q against the angular momentum of the rigid rotor


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(b):
    c, s = math.cos(b), math.sin(b)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(g):
    c, s = math.cos(g), math.sin(g)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rigid_inertia(cfg, z0):
    """Transverse inertia about the point z0 of the axis and polar inertia of the rotor of ``cfg``
    as a rigid body, from the closed forms of hollow cylinders and the discs' data."""
    rho = cfg.material.density_kgm3
    It, Ip = 0.0, 0.0
    for s in cfg.sections:
        L, Do, Di = s.end_m - s.start_m, s.outer_diameter_m, s.inner_diameter_m
        m = rho * math.pi / 4 * (Do**2 - Di**2) * L
        zc = 0.5 * (s.start_m + s.end_m)
        It += m * ((Do**2 + Di**2) / 16 + L**2 / 12) + m * (zc - z0) ** 2
        Ip += m * (Do**2 + Di**2) / 8
    for d in cfg.discs:
        It += d.transverse_inertia_kgm2 + d.mass_kg * (d.position_m - z0) ** 2
        Ip += d.polar_inertia_kgm2
    return It, Ip


def rigid_body_tilt_forces(It, Ip, tilt, omega_psi, t, h):
    """Generalised forces on the tilt angles (a, b) of a rigid axisymmetric rotor turning about a
    fixed point with orientation R = Rx(a) Ry(b) Rz(psi): the moment dH/dt (H = R J R^T w, w the
    angular velocity; dH/dt by central differences in time, step h) projected on the axes of the
    two angles, e_x and Rx(a) e_y.  ``tilt(s)`` gives (a, b, a', b', a'', b''), ``omega_psi(s)``
    the spin speed and angle."""
    J = np.diag([It, It, Ip])

    def H(s):
        a, b, da, db = tilt(s)[:4]
        omega, psi = omega_psi(s)
        R = _rx(a) @ _ry(b) @ _rz(psi)
        w = da * np.array([1.0, 0.0, 0.0]) + db * _rx(a)[:, 1] + omega * R[:, 2]
        return R @ J @ R.T @ w

    dH = (H(t + h) - H(t - h)) / (2 * h)
    a = tilt(t)[0]
    return np.array([dH[0], dH @ _rx(a)[:, 1]]), dH


@pytest.fixture(scope="module")
def rigid_model(tc):
    # no rotor damping: the rigid motions then meet only inertia and gyroscopics (Rayleigh alpha 0,
    # beta K annihilates rigid motions anyway)
    return TurbochargerModel(tc.updated({"rotor.damping.beta_s": 0.0}), grid=GRID, reduction="none")


def tilt_vectors(model, z0):
    """FE DOF vectors of the rigid tilts thetaX = 1 and thetaY = 1 about z0 (Y = -(z - z0) thetaX,
    X = (z - z0) thetaY), in the model's (reduced) coordinates by least squares on T."""
    rot = model.rotor
    z = np.repeat(rot.node_z, 4)
    names = rot.dof_names
    ra = np.array([1.0 if n.endswith("thetaX") else -(zi - z0) if n.endswith("_Y") else 0.0
                   for n, zi in zip(names, z)])
    rb = np.array([1.0 if n.endswith("thetaY") else (zi - z0) if n.endswith("_X") else 0.0
                   for n, zi in zip(names, z)])
    red = [np.linalg.lstsq(model.T, r, rcond=None)[0] for r in (ra, rb)]
    for r, rr in zip((ra, rb), red):  # rigid tilts are in the span of T (CB keeps rigid motions)
        assert np.max(np.abs(model.T @ rr - r)) < 1e-12 * np.max(np.abs(r))
    return red


def model_tilt_forces(model, tilt, t, p, z0):
    """Generalised forces the model needs on the rigid tilts to follow tilt(t): r^T (M q'' - M acc)."""
    ra, rb = tilt_vectors(model, z0)
    sc = model.scales
    a, b, da, db, dda, ddb = tilt(t)
    x = np.zeros(model.n_x)
    x[:model.n_q] = (a * ra + b * rb) / sc.length
    x[model.n_q:2 * model.n_q] = (da * ra + db * rb) / sc.velocity
    F_needed = model.Mr @ (dda * ra + ddb * rb) - model_rotor_force(model, x, t, p)
    return np.array([ra @ F_needed, rb @ F_needed])


@pytest.mark.parametrize("reduction", ["none", "craig-bampton"])
def test_spin_acceleration_term_from_rigid_rotor_angular_momentum(tc, rigid_model, reduction):
    m = rigid_model if reduction == "none" else TurbochargerModel(
        tc.updated({"rotor.damping.beta_s": 0.0}), grid=GRID)
    runup = (20000.0, 110000.0, 0.2)
    p = m.default_parameters(runup=runup, gravity=0.0, unbalance_scale=0.0)
    omega_psi = lambda s: tuple(map(float, speed_schedule(s, p)[:2]))  # noqa: E731
    z0 = 0.12  # any fixed point of the axis
    It, Ip = rigid_inertia(tc.rotor, z0)
    t = 0.07
    w, _, alpha = speed_schedule(t, p)
    h = 1e-5  # FD step of dH/dt: truncation (h * 35 rad/s)^2 / 6 ~ 2e-8, round-off ~1e-9 relative
    # (i) constant tilt while spinning up: the space-fixed moment is dH/dt = Ip alpha (b, -a, 1);
    # its projection on the tilt axes is (Ip alpha b, 0) -- the K_st = [[0, Ip], [0, 0]] term
    a0, b0 = 2e-6, -3e-6
    const = lambda s: (a0, b0, 0.0, 0.0, 0.0, 0.0)  # noqa: E731
    Q_ref, dH = rigid_body_tilt_forces(It, Ip, const, omega_psi, t, h)
    assert dH[:2] == pytest.approx(Ip * alpha * np.array([b0, -a0]), rel=1e-6)
    Q = model_tilt_forces(m, const, t, p, z0)
    scale = Ip * alpha * max(abs(a0), abs(b0))
    # tolerance 1e-6 of Ip alpha tilt (measured 4e-10): the rigid-body reference has relative terms
    # O(tilt^2) and FD errors ~1e-8; the FE mass and gyroscopic matrices of rigid motions are exact
    assert np.max(np.abs(Q - Q_ref)) < 1e-6 * scale, (Q, Q_ref)
    assert abs(Q_ref[0]) > 0.99 * scale  # the term checked is there
    # (ii) tilting while spinning up: inertia, gyroscopics and K_st together; slow tilts (20 and
    # 35 rad/s) so that alpha Ip b is a quarter of the largest term
    w1, w2 = 20.0, 35.0
    tilt = lambda s: (a0 * math.sin(w1 * s + 0.3), b0 * math.cos(w2 * s),  # noqa: E731
                      a0 * w1 * math.cos(w1 * s + 0.3), -b0 * w2 * math.sin(w2 * s),
                      -a0 * w1**2 * math.sin(w1 * s + 0.3), -b0 * w2**2 * math.cos(w2 * s))
    Q_ref, _ = rigid_body_tilt_forces(It, Ip, tilt, omega_psi, t, h)
    Q = model_tilt_forces(m, tilt, t, p, z0)
    scale = np.max(np.abs(Q_ref))
    b = tilt(t)[1]
    # tolerance 1e-6 of the largest term (measured 3e-8): FD truncation of dH/dt ~2e-8
    assert np.max(np.abs(Q - Q_ref)) < 1e-6 * scale, (Q, Q_ref)
    assert abs(Ip * alpha * b) > 0.1 * scale  # dropping the term would fail the test


def test_fe_spin_acceleration_matrix_is_the_gyroscopic_energy(tc):
    # G = K_st - K_st^T from the one kinetic energy term (module docstring of frbcas.rotor), and
    # for a rigid tilt K_st carries the rotor's total polar inertia (closed form above): the shaft
    # elements' distributed part and the discs' lumped part together
    rot = TurbochargerModel(tc, grid=GRID, reduction="none").rotor
    assert np.allclose(rot.G, rot.Kst - rot.Kst.T, rtol=0, atol=1e-14 * np.abs(rot.G).max())
    z = np.repeat(rot.node_z, 4)
    ra = np.array([1.0 if n.endswith("thetaX") else -zi if n.endswith("_Y") else 0.0
                   for n, zi in zip(rot.dof_names, z)])
    rb = np.array([1.0 if n.endswith("thetaY") else zi if n.endswith("_X") else 0.0
                   for n, zi in zip(rot.dof_names, z)])
    _, Ip = rigid_inertia(tc.rotor, 0.0)
    assert ra @ rot.Kst @ rb == pytest.approx(Ip, rel=1e-12)
    assert rb @ rot.Kst @ ra == pytest.approx(0.0, abs=1e-12 * Ip)


# ------------------------------------------------------------------------------------------------
# Craig-Bampton against the full FE rotor


def _least_stable(model, n=4):
    eq = equilibrium(model)
    # the full model's residual stalls at its round-off floor (~1e-8 g, the stiff rotations of
    # the free ends) and the iteration ends on the Newton step: 1e-7 g is far below any load
    assert eq.residual < 1e-7
    t = np.array(linearise(model, eq).table()[:n])
    return t[:, 2] + 1j * t[:, 3]


def test_craig_bampton_eigenvalues_match_the_full_rotor(tc, model):
    full = _least_stable(TurbochargerModel(tc, grid=GRID, reduction="none"))
    cb = _least_stable(model)
    err = np.abs(cb - full) / np.abs(full)
    # the four least stable whirl modes at 110,000 rpm (two unstable, 123 and 187 Hz; two stable,
    # 188 and 997 Hz).  Measured |dlambda| / |lambda| = 5e-5, 6e-5, 5.6e-4, 1.1e-4 with the default
    # 8 fixed-interface modes (up to 2844 Hz; the truncated ones start at 5909 Hz).  Tolerance
    # 2e-3: 3.5x the largest, which is truncation error (it falls to 9e-6 with 16 modes, checked
    # below), and far below what would move a stability verdict (|Re| >= 27 1/s = 0.02 |lambda|)
    assert np.all(err < 2e-3), err
    # the stability verdict of every mode is the same (real parts measured within 9e-5 |lambda|)
    assert np.all(np.sign(cb.real) == np.sign(full.real))
    assert np.all(np.abs(cb.real - full.real) < 1e-3 * np.abs(full))
    # the difference is truncation: more fixed-interface modes bring it down
    more = _least_stable(TurbochargerModel(tc, grid=GRID, n_modes=16))
    assert np.max(np.abs(more - full) / np.abs(full)) < 0.1 * np.max(err)
    # regression (the Table 1 rotor on FRBs is linearly unstable at 110,000 rpm; three modes at 16x5)
    assert np.sum(full.real > 0) == 3


# ------------------------------------------------------------------------------------------------
# run-up forcing


def test_runup_follows_the_ramp_and_applies_the_unbalance_force(model):
    r0, r1, T = 30000.0, 60000.0, 0.004   # alpha / Omega^2 = 8 % at the start
    sol = simulate(model, solver=IDASSolver(compiled=False), runup=(r0, r1, T), duration=T)
    assert sol.status == "ok"
    rpm_ramp = r0 + (r1 - r0) * sol.t / T
    assert np.allclose(sol["speed_rpm"], rpm_ramp, rtol=1e-12, atol=0)
    # the shaft angle of the linear ramp, in closed form (psi(0) = 0)
    w0, a = r0 * math.pi / 30, (r1 - r0) * math.pi / 30 / T
    psi_of_t = lambda s: w0 * s + 0.5 * a * s * s  # noqa: E731
    p0 = sol.p.copy()
    p0[PIDX["unbalance_scale"]] = 0.0
    n = len(sol.t)
    for k in (n // 5, n // 2, (9 * n) // 10):
        t, x = float(sol.t[k]), sol.x[k]
        # the unbalance force at the run's state: the model's force with minus without unbalance
        # (films, gravity and rotor terms cancel; eq. (1) is linear in the unbalance)
        y = np.asarray(model.f_rhs(x, [], t * model.scales.omega, sol.p)[0]).ravel()
        y0 = np.asarray(model.f_rhs(x, [], t * model.scales.omega, p0)[0]).ravel()
        sc = model.scales
        F = model.Mr @ ((y - y0)[model.n_q:2 * model.n_q] * sc.velocity * sc.omega)
        w = w0 + a * t
        F_fd = model.T.T @ unbalance_force_fd(model.rotor, psi_of_t, t, 1e-3 / w)
        scale = max(U for _, _, _, U, _ in model.rotor.unbalances) * w**2
        # 1e-6 of U Omega^2 (FD truncation ~1e-7, as alpha < Omega^2 here; the film forces cancel)
        assert np.max(np.abs(F - F_fd)) < 1e-6 * scale


# ------------------------------------------------------------------------------------------------
# starting point and solver statistics are reported


def test_start_from_equilibrium_is_recorded(model, tmp_path):
    sol = simulate(model, solver=IDASSolver(compiled=False), revolutions=1, out_dir=str(tmp_path))
    assert sol.settings["start"] == "equilibrium"
    assert json.loads((tmp_path / "summary.json").read_text())["settings"]["start"] == "equilibrium"
    # the IDAS statistics are collected (not swallowed): steps and right-hand side evaluations
    assert sol.solver_steps > 0 and sol.rhs_evals >= sol.solver_steps
    sol = simulate(model, solver=IDASSolver(compiled=False), revolutions=1, x0=sol.x[-1])
    assert sol.settings["start"] == "x0 given"


def test_failed_equilibrium_falls_back_visibly(model, tmp_path, monkeypatch):
    import frbcas.steady

    def no_equilibrium(*args, **kwargs):
        raise EquilibriumError("equilibrium: line search failed (test)")

    monkeypatch.setattr(frbcas.steady, "equilibrium", no_equilibrium)
    with pytest.warns(RuntimeWarning, match="initial_guess"):
        sol = simulate(model, solver=IDASSolver(compiled=False), revolutions=1, out_dir=str(tmp_path))
    assert sol.settings["start"].startswith("fallback: initial_guess")
    assert "line search failed (test)" in sol.settings["start"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["settings"]["start"] == sol.settings["start"]


def test_broken_solver_statistics_raise(model, monkeypatch):
    import frbcas.integrate as integ

    real = integ._idas_function

    class NoStats:
        def __init__(self, F):
            self.F = F

        def __call__(self, *args, **kwargs):
            return self.F(*args, **kwargs)

        def stats(self):
            return {}

    monkeypatch.setattr(integ, "_idas_function", lambda *a, **k: NoStats(real(*a, **k)))
    with pytest.raises(RuntimeError, match="IDAS statistics lack 'nsteps'"):
        simulate(model, solver=IDASSolver(compiled=False), revolutions=1)
