"""Asperity contact (Greenwood-Tripp, frbcas.contact): the F_{5/2} fit against the Gaussian
integral, the angular quadrature's convergence, a rotor at rest carried by contact alone against
the line-contact integral solved by brentq, the identities of the contact torques and power, the
heat the thermal model receives, exact AD Jacobians, the configuration's checks, and "contact off
is the present model".

Tolerances are stated where they are used.
"""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from frbcas import contact as C
from frbcas.config import ConfigError, load_preset
from frbcas.reynolds import IDX, N_INPUTS, OUT
from frbcas.solvers import IDASSolver


def f52_quad(H):
    """F_{5/2}(H) = (2 pi)^-1/2 int_H^inf (s - H)^{5/2} exp(-s^2/2) ds by adaptive quadrature."""
    val, _ = quad(lambda s: (s - H) ** 2.5 * math.exp(-0.5 * s * s), H, np.inf, epsabs=0.0, epsrel=1e-12, limit=200)
    return val / math.sqrt(2.0 * math.pi)


# ---------------------------------------------------------------------------------------- the law

def test_f52_fit_against_quadrature():
    H = np.linspace(0.0, 6.0, 121)
    exact = np.array([f52_quad(h) for h in H])
    rel = np.abs(C.f52(H) / exact - 1.0)
    # the fit's stated accuracy (module docstring): 0.45 % on [0, 4], 0.7 % on [0, 6] (measured 0.44 %
    # and 0.63 % on a finer grid; the bounds leave that margin)
    assert rel[H <= 4.0].max() < 4.5e-3
    assert rel.max() < 7e-3


def test_the_common_fit_is_poor_where_lift_off_happens():
    # the reason for the own fit (module docstring): 4.4086e-5 (4 - H)^6.804 against the integral
    common = lambda H: 4.4086e-5 * max(4.0 - H, 0.0) ** 6.804
    assert abs(common(1.0) / f52_quad(1.0) - 1) < 0.04           # good at H = 1 (3.5 %)
    assert common(2.5) / f52_quad(2.5) - 1 < -0.3                 # 35 % low at H = 2.5
    assert common(3.0) / f52_quad(3.0) - 1 < -0.7                 # 74 % low at H = 3
    assert common(4.0) == 0.0 and f52_quad(4.0) > 2e-6


def test_f52_continuation_below_zero_is_smooth_positive_and_decreasing():
    H = ca.SX.sym("H")
    f = C.f52(H)
    fn = ca.Function("d", [H], [f, ca.jacobian(f, H)])
    left, right = (np.array([float(v) for v in fn(s)]) for s in (-1e-9, 1e-9))
    # C^1 at H = 0 (the continuation F(0) exp(H F'(0)/F(0)); 1e-9 offsets times the curvature)
    np.testing.assert_allclose(left, right, rtol=1e-8)
    Hs = np.linspace(-3.0, 8.0, 4001)
    vals = C.f52(Hs)
    assert np.all(vals > 0) and np.all(np.diff(vals) < 0)
    # the numeric and the symbolic fit are the same function (round-off)
    g = ca.Function("g", [H], [f])
    np.testing.assert_allclose([float(g(h)) for h in Hs[::100]], vals[::100], rtol=1e-13)
    # the continuation stays near the integral just below 0 (5 % at H = -0.3: outside the law's
    # range, where only monotony and smoothness matter)
    assert abs(C.f52(-0.3) / f52_quad(-0.3) - 1) < 0.05


def test_composite_values():
    # steel 206 GPa / nu 0.3 on bronze 115 GPa / nu 0.34: by hand 1/E' = 0.91/206e9 + 0.8844/115e9
    assert C.composite_modulus(206e9, 0.3, 115e9, 0.34) == pytest.approx(1 / (0.91 / 206e9 + 0.8844 / 115e9), rel=1e-12)
    assert C.composite_roughness(0.3e-6, 0.4e-6) == pytest.approx(0.5e-6, rel=1e-14)
    # K = 16 sqrt(2)/15 pi (0.04)^2 sqrt(1e-3) = 2.3977e-4 (by hand)
    assert C.gt_coefficient(0.04, 1e-3) == pytest.approx(2.3977e-4, rel=1e-4)


def _u(x, y, R=0.007, L=0.008, c=18.5e-6, om_a=0.0, om_b=0.0):
    u = np.zeros(N_INPUTS)
    u[IDX["x"]], u[IDX["y"]] = x, y
    u[IDX["radius"]], u[IDX["length"]], u[IDX["clearance"]] = R, L, c
    u[IDX["omega_a"]], u[IDX["omega_b"]] = om_a, om_b
    u[IDX["mu"]] = 0.01
    return u


LAW = C.ContactLaw(sigma=0.45e-6, KE=2.4e-4 * 82.6e9, friction=0.12, v0=0.01, land=0.9)


def _line_contact(law, e, R, L, c, psi=0.0):
    """(F_x, F_y) on the inner surface of a journal at eccentricity e in direction psi, by adaptive
    quadrature of the GT pressure with the exact F_{5/2} (the contact arc only)."""
    def p(th):
        return law.KE * f52_quad((c - e * math.cos(th - psi)) / law.sigma)
    Fc, _ = quad(lambda t: p(t) * math.cos(t), -math.pi, math.pi, points=[psi - 0.5, psi, psi + 0.5], epsrel=1e-10,
                 limit=400)
    Fs, _ = quad(lambda t: p(t) * math.sin(t), -math.pi, math.pi, points=[psi - 0.5, psi, psi + 0.5], epsrel=1e-10,
                 limit=400)
    return -R * L * law.land * Fc, -R * L * law.land * Fs


@pytest.mark.parametrize("film", ["inner", "outer"])
@pytest.mark.parametrize("h_over_sigma", [0.5, 1.0, 2.0, 3.0])
def test_contact_quadrature_converged(h_over_sigma, film):
    # the convergence study behind the default n_theta, on the Table 1 films' geometry (radius,
    # clearance, composite roughness of the defaults): the midpoint rule against 1024 angles is
    # within 1e-5 at the default (measured <= 2.4e-6, the outer film at 0.5 sigma: c / sigma = 72
    # gives the narrowest contact arc), while 64 angles are not (> 2e-5 somewhere: measured up to
    # 2.4e-4); and the rule against adaptive quadrature with the exact F_{5/2} differs by the
    # fit's error only (< 0.45 %)
    c, R, L, sigma = {"inner": (18.5e-6, 0.00723, 0.0085, 0.447e-6), "outer": (40.5e-6, 0.01105, 0.0102, 0.566e-6)}[film]
    law = C.ContactLaw(sigma, LAW.KE, LAW.friction, LAW.v0, LAW.land)
    assert law.n_theta == C.CONTACT_N_THETA == 96
    e = c - h_over_sigma * sigma
    psi = 1.1
    u = _u(e * math.cos(psi), e * math.sin(psi), R, L, c)
    ref = C.ContactLaw(sigma, LAW.KE, LAW.friction, LAW.v0, LAW.land, n_theta=1024).terms(u)[1]["force"]
    d0, x0 = law.terms(u)
    assert abs(x0["force"] / ref - 1) < 1e-5
    Fx, Fy = _line_contact(law, e, R, L, c, psi)
    assert math.hypot(Fx, Fy) == pytest.approx(x0["force"], rel=4.5e-3)
    # the force points from the contact towards the centre of the outer surface
    assert (d0[OUT["force_x"]] * math.cos(psi) + d0[OUT["force_y"]] * math.sin(psi)) < 0
    if film == "outer" and h_over_sigma in (0.5, 2.0):
        coarse = C.ContactLaw(sigma, LAW.KE, LAW.friction, LAW.v0, LAW.land, n_theta=64)
        assert abs(coarse.terms(u)[1]["force"] / ref - 1) > 2e-5


def test_friction_torques_power_and_moment_identities():
    c = 18.5e-6
    e = c - 1.2 * LAW.sigma
    u = _u(0.3 * e, -math.sqrt(1 - 0.09) * e, c=c, om_a=3000.0, om_b=900.0)
    dy, ex = LAW.terms(u)
    Ta, Tb, P = dy[OUT["torque_a"]], dy[OUT["torque_b"]], dy[OUT["power"]]
    Fx, Fy = dy[OUT["force_x"]], dy[OUT["force_y"]]
    x, y = u[IDX["x"]], u[IDX["y"]]
    R = u[IDX["radius"]]
    vs = R * (3000.0 - 900.0)
    # friction mu W R opposing the sliding (tanh(vs / v0) = 1 to 1e-300 at 14.7 m/s)
    assert Tb == pytest.approx(LAW.friction * ex["load"] * R, rel=1e-12)
    # the moment identity of the FD films holds for the contact too (round-off)
    assert abs(Ta + Tb + x * Fy - y * Fx) < 1e-12 * abs(Tb)
    # the power is the friction's dissipation mu W v_s >= 0 (round-off)
    assert P == pytest.approx(LAW.friction * ex["load"] * vs, rel=1e-12)
    # resultant <= the normal load (the pressures on the contact arc are not all parallel)
    assert ex["force"] <= ex["load"] and ex["force"] > 0.95 * ex["load"]
    # no sliding: no friction, no power (tanh(0) = 0 exactly)
    dy0, ex0 = LAW.terms(_u(x, y, c=c, om_a=500.0, om_b=500.0))
    assert dy0[OUT["power"]] == 0.0 and dy0[OUT["torque_b"]] == 0.0


# ---------------------------------------------------------------------------------------- the model

@pytest.fixture(scope="module")
def jeffcott_contact():
    from frbcas.system import TurbochargerModel
    tc = load_preset("jeffcott").updated({"contact.enabled": True})
    return TurbochargerModel(tc, film="short")


def _rest(model, p=None, x_start=None):
    """The rotor at rest under gravity carried by the contact alone: the positions where the
    accelerations vanish (velocities and spins 0); with ``p`` at a speed and ``x_start``, the
    force balance there with the rings held at the spins of ``x_start``.  A Newton iteration of
    its own on the model's right-hand side (independent of frbcas.steady)."""
    lay = model.layout
    # no supply pressure: an eccentric film under supply pressure carries a hydrostatic force
    p = model.default_parameters(0.0, supply_pressure=0.0) if p is None else p
    x = lay.initial()
    pos = list(lay.q) if isinstance(lay.q, range) else list(np.arange(model.n_x)[lay.q])
    acc = list(np.arange(model.n_x)[lay.v])
    for k in range(model.n_bearings):
        pos += lay.ring_indices(k, "x", "y")
        acc += lay.ring_indices(k, "vx", "vy")

    # start: every ring and journal near its contact (scaled units of the smallest clearance)
    sc = model.scales.length
    for k, b in enumerate(model.bearings):
        co, ci = b.outer.geometry.clearance_m, b.inner.geometry.clearance_m
        x[lay.ring_indices(k, "y")[0]] = -(co - 1.5 * model.contact.laws[(b.name, "outer")].sigma) / sc
    x0 = x.copy()
    # the journals: every rotor coordinate at its bearing's ring plus the inner film's drop
    yr = np.mean([x[lay.ring_indices(k, "y")[0]] for k in range(model.n_bearings)])
    ci = model.bearings[0].inner.geometry.clearance_m
    for j, name in enumerate(model.rotor.dof_names):
        if name.endswith("_Y"):
            x0[np.arange(model.n_x)[lay.q][j]] = yr - (ci - 1.5 * model.contact.laws[(model.bearings[0].name, "inner")].sigma) / sc

    if x_start is not None:
        x0 = np.asarray(x_start, float).copy()
    # Newton with the exact Jacobian (CasADi AD of the model's right-hand side), damped
    xs = ca.SX.sym("x", model.n_x)
    w = ca.SX.sym("w", len(pos))
    xx = ca.SX(ca.DM(x0))
    for j, i in enumerate(pos):
        xx[i] = w[j]
    r = model.f_rhs(xx, ca.DM(0, 1), 0.0, p)[0][acc]
    F = ca.Function("F", [w], [r, ca.jacobian(r, w)])
    wk = x0[pos].copy()
    for it in range(100):
        rk, Jk = (np.asarray(v) for v in F(wk))
        rk = rk.ravel()
        step = -np.linalg.solve(Jk, rk)
        lam = 1.0
        while lam > 1e-8:
            n_try = np.linalg.norm(np.asarray(F(wk + lam * step)[0]).ravel())
            if np.isfinite(n_try) and n_try < np.linalg.norm(rk):
                break
            lam *= 0.5
        wk = wk + lam * step
        if np.max(np.abs(step)) < 1e-13:
            break
    # converged: accelerations below 1e-9 scaled units (2.5e-6 m/s^2 at the Jeffcott's scales) or
    # 1e-9 of the start's
    assert np.max(np.abs(np.asarray(F(wk)[0]))) < 1e-9 * max(1.0, np.max(np.abs(np.asarray(F(x0[pos])[0])))), \
        "no rest state"
    out = x0.copy()
    out[pos] = wk
    return out, p


def test_rotor_at_rest_carried_by_contact(jeffcott_contact):
    m = jeffcott_contact
    x, p = _rest(m)
    y = dict(zip(m.output_names, np.asarray(m.f_out(x, [], 0.0, p)).ravel()))
    g = m.tc.operation.gravity_mps2
    weight = -float(np.sum(m.rotor.gravity_force(g)[[i for i, n in enumerate(m.rotor.dof_names) if n.endswith("_Y")]]))
    names = m.bearing_names
    # force balance (Newton to 1e-9 of the start's accelerations): the inner films carry the rotor's
    # weight, each outer film its journal's load plus its ring's weight
    inner = [y[f"{b}_inner_contact_force_N"] for b in names]
    assert sum(inner) == pytest.approx(weight, rel=1e-8)
    for k, b in enumerate(names):
        m_r = p[m.parameters.bearing_index(b, "ring_mass")]
        assert y[f"{b}_outer_contact_force_N"] == pytest.approx(inner[k] + m_r * g, rel=1e-8)
        # no hydrodynamic force at rest without supply pressure: the film forces are the contact's
        for tag in ("inner", "outer"):
            assert math.hypot(y[f"{b}_force_x_{tag}_N"], y[f"{b}_force_y_{tag}_N"]) == pytest.approx(
                y[f"{b}_{tag}_contact_force_N"], rel=1e-9)
        # the deflection: brentq on the line-contact integral with the exact F_{5/2} (adaptive
        # quadrature) for the same load; the fit's 0.45 % error in force moves h by < 0.01 sigma
        for tag, W in (("inner", inner[k]), ("outer", y[f"{b}_outer_contact_force_N"])):
            law = m.contact.laws[(b, tag)]
            geo = getattr(m.bearings[k], tag).geometry
            R, L, c = geo.radius_m, geo.length_m, geo.clearance_m
            e = brentq(lambda e: _line_contact(law, e, R, L, c, -math.pi / 2)[1] - W,
                       c - 4.0 * law.sigma, c - 0.05 * law.sigma, xtol=1e-15)
            assert y[f"{b}_{tag}_h_over_sigma"] == pytest.approx((c - e) / law.sigma, abs=0.01)
            assert 0.5 < y[f"{b}_{tag}_h_over_sigma"] < 4.0   # inside the law's range


def test_contact_off_is_the_present_model():
    # enabled = false (the default) builds the model of before: the same outputs, the same
    # right-hand side bit for bit (one process), no contact outputs
    from frbcas.system import TurbochargerModel
    tc = load_preset("jeffcott")
    off = TurbochargerModel(tc, film="short")
    off2 = TurbochargerModel(tc.updated({"contact.enabled": False, "contact.inner.friction_coefficient": 0.15}),
                             film="short")
    assert off.contact is None and off2.contact is None
    assert off.output_names == off2.output_names and not any("contact" in n for n in off.output_names)
    p = off.default_parameters(50000.0)
    x = np.random.default_rng(1).uniform(-0.3, 0.3, off.n_x)
    np.testing.assert_array_equal(np.asarray(off.f_rhs(x, [], 0.0, p)[0]), np.asarray(off2.f_rhs(x, [], 0.0, p)[0]))
    # with contact on, far from contact (h > 20 sigma everywhere) the rates differ by < 1e-12
    # relative (F_{5/2}(20) ~ 1e-90: the asperity pressure vanishes to round-off)
    on = TurbochargerModel(tc.updated({"contact.enabled": True}), film="short")
    x_small = 0.2 * x
    a, b = (np.asarray(m.f_rhs(x_small, [], 0.0, p)[0]).ravel() for m in (off, on))
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))


def test_contact_terms_are_the_same_in_every_film_kind():
    # the add-on sees only the film inputs: the change of the outputs by the contact at one state
    # is the same for short-bearing films, FD films in SX and loop form and JFO films (round-off), per
    # unit land
    from frbcas.system import TurbochargerModel
    tc = load_preset("jeffcott")
    x, p = None, None
    deltas = []
    for kw in (dict(film="short"), dict(film="fd", grid=(24, 5), film_form="sx"),
               dict(film="fd", grid=(24, 5), film_form="loop"), dict(film="fd", grid=(24, 5), cavitation="jfo")):
        off = TurbochargerModel(tc, **kw)
        on = TurbochargerModel(tc.updated({"contact.enabled": True}), **kw)
        if True:     # the same mechanical state in every model's own layout (JFO: with film contents)
            p = off.default_parameters(20000.0)
            x = off.layout.initial()
            if getattr(off, "content_slices", ()):
                from frbcas.steady import initial_content
                x = initial_content(off, x, p)
            lay = off.layout
            cmin = off.scales.length
            # the compressor ring 1.5 sigma off the housing, the journal 1.5 sigma off the ring bore
            co = off.bearings[0].outer.geometry.clearance_m
            ci = off.bearings[0].inner.geometry.clearance_m
            so, si = on.contact.laws[("compressor", "outer")].sigma, on.contact.laws[("compressor", "inner")].sigma
            x[lay.ring_indices(0, "y")[0]] = -(co - 1.5 * so) / cmin
            iy = off.rotor.dof_names.index("journal_compressor_Y")
            x[np.arange(off.n_x)[lay.q][iy]] = -(co - 1.5 * so + ci - 1.5 * si) / cmin
            x[lay.ring_indices(0, "omega")[0]] = 0.3 * p[0] / off.scales.omega
        names = [n for n in off.output_names if "force_y" in n or "torque" in n or "power" in n]
        yo = dict(zip(off.output_names, np.asarray(off.functions.f_out(x, [], 0.0, p)
                                                    if hasattr(off.functions, "f_out") else off.f_out(x, [], 0.0, p)).ravel()))
        yn = dict(zip(on.output_names, np.asarray(on.functions.f_out(x, [], 0.0, p)
                                                   if hasattr(on.functions, "f_out") else on.f_out(x, [], 0.0, p)).ravel()))
        # per unit land share of the film (the land share of a hole-fed film depends on how its grid
        # resolves the hole patches: the contact acts on the lands only)
        land = [on.contact.laws[(n.split("_")[0], "inner" if "_inner" in n else "outer")].land for n in names]
        deltas.append(np.array([(yn[n] - yo[n]) / a for n, a in zip(names, land)]))
        assert yn["compressor_inner_h_over_sigma"] == pytest.approx(1.5, abs=1e-9)
    scale = np.max(np.abs(deltas[0]))
    assert scale > 0
    for d in deltas[1:]:
        np.testing.assert_allclose(d, deltas[0], rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("h_over_sigma", [0.7, 1.5, 3.0])
def test_exact_jacobian_of_the_contact_terms(h_over_sigma):
    # the AD Jacobian of the contact's outputs with respect to the film inputs against central
    # differences (steps 1e-4 sigma in position, 1e-4 v0 / R in speed: truncation ~1e-8 relative,
    # bound 1e-6 of each column's largest entry)
    c, R = 18.5e-6, 0.007
    e = c - h_over_sigma * LAW.sigma
    u0 = _u(0.6 * e, -0.8 * e, R=R, c=c, om_a=2.0, om_b=0.5)   # sliding 1.05 cm/s ~ v0: tanh's steep part
    us = ca.SX.sym("u", N_INPUTS)
    dy, ex = LAW.terms(us)
    out = ca.vertcat(dy, ex["load"], ex["power"])
    J = np.asarray(ca.Function("J", [us], [ca.jacobian(out, us)])(u0))
    f = ca.Function("f", [us], [out])
    for name, step in (("x", 1e-4 * LAW.sigma), ("y", 1e-4 * LAW.sigma), ("omega_a", 1e-4 * LAW.v0 / R),
                       ("omega_b", 1e-4 * LAW.v0 / R)):
        k = IDX[name]
        du = np.zeros(N_INPUTS)
        du[k] = step
        col = (np.asarray(f(u0 + du)) - np.asarray(f(u0 - du))).ravel() / (2 * step)
        assert np.max(np.abs(col - J[:, k])) <= 1e-6 * np.max(np.abs(J[:, k])), name


def test_breakdown_policy_reports_and_stops(jeffcott_contact, tmp_path):
    from frbcas.events import TransientError
    from frbcas.integrate import simulate
    from frbcas.system import TurbochargerModel
    m = jeffcott_contact
    x, _ = _rest(m)
    # from rest to 2,000 rpm in 20 ms, breakdown fraction 0.05: the rest state is a breakdown of
    # the films thinner than 5 % of their clearance (h ~ 1.3-2.3 sigma): reported, no stop
    # in CasADi's virtual machine: a short run, where compiling the contact model's C (about 25 s
    # of gcc from an empty cache) would cost more than it saves
    sol = simulate(m, runup=(0.0, 2000.0, 0.02), duration=0.02, x0=x, on_breakdown="contact", out_dir=str(tmp_path),
                   solver=IDASSolver(compiled=False))
    assert sol.status == "ok"
    rep = sol.settings["breakdown_reports"]
    below = {(b, f) for b in m.bearing_names for f in ("inner", "outer") if np.min(1 - sol[f"{b}_eps_{f}"]) < 0.05}
    assert len(below) >= 2 and {(r["bearing"], r["film"]) for r in rep} == below
    assert all(r["h_over_sigma"] < 4.0 and r["contact_force_N"] > 0 for r in rep)
    s = sol.summary()["bearings"]["compressor"]
    assert s["outer_time_in_contact_run_s"] > 0 and s["outer_contact_force_max_run_N"] > 0
    assert s["outer_contact_energy_run_J"] > 0 and s["outer_contact_pressure_max_run_Pa"] > 0
    # the contact energy is the integral of the contact power (trapezoid of the stored series)
    P = sol["compressor_outer_contact_power_W"]
    assert s["outer_contact_energy_run_J"] == pytest.approx(np.trapezoid(P, sol.t), rel=1e-12)
    # without contact in the model, "contact" is refused
    with pytest.raises(ValueError, match="on_breakdown='contact' needs a model with asperity contact"):
        simulate(TurbochargerModel(load_preset("jeffcott"), film="short"), revolutions=1, on_breakdown="contact")
    with pytest.raises(ValueError, match="on_breakdown must be one of"):
        simulate(m, revolutions=1, on_breakdown="rub")
    # beyond the law's range the run stops with a clear message (a limit above the rest state's h/sigma)
    tight = TurbochargerModel(m.tc.updated({"contact.min_h_over_sigma": 3.9}), film="short")
    with pytest.raises(TransientError, match=r"asperity contact beyond the model's range .* < 3.9 sigma"):
        simulate(tight, speed_rpm=0.0, duration=1e-3, x0=x, on_breakdown="contact")


def _summary_contact(sol):
    """The contact statistics of summary.json, per bearing (the keys with 'contact' or 'lift')."""
    return {b: {k: v for k, v in d.items() if "contact" in k or "lift" in k}
            for b, d in sol.summary()["bearings"].items()}


@pytest.mark.parametrize("cut", ["chunk", "inside_chunk"])
def test_a_resumed_contact_run_has_the_uninterrupted_runs_reports(jeffcott_contact, tmp_path, monkeypatch, cut):
    """A contact run from rest interrupted and resumed: its breakdown reports, their count and the
    contact statistics equal the uninterrupted run's.  ``cut="chunk"``: stopped at a committed
    chunk (the stored reports are read back); ``"inside_chunk"``: rows of an incomplete chunk in
    the store (cut on resume: the kept rows are tested again)."""
    import frbcas.integrate as integ
    from frbcas.events import TransientError
    from frbcas.store import RunStore
    m = jeffcott_contact
    x, _ = _rest(m)
    # from rest to 2,000 rpm in 20 ms (1/3 rev) in chunks of 0.05 rev (6 chunks of several output
    # rows each), one store batch per chunk
    kw = dict(runup=(0.0, 2000.0, 0.02), duration=0.02, x0=x, on_breakdown="contact", chunk_revs=0.05,
              outputs_per_rev=128, output_batch_rows=1, solver=IDASSolver(compiled=False))   # VM: short runs
    full = integ.simulate(m, out_dir=str(tmp_path / "full"), **kw)
    assert full.status == "ok" and full.settings["n_chunks"] >= 6
    rep = full.settings["breakdown_reports"]
    assert rep and full.settings["breakdown_state"]["n_reports"] == len(rep)
    # a Ctrl-C after the 3rd chunk's integration (the sigint flag is read at a chunk boundary)
    calls = [0]
    real_call = integ._call

    def interrupting(F, *a, **k):
        calls[0] += 1
        if calls[0] == 4:
            raise KeyboardInterrupt
        return real_call(F, *a, **k)
    monkeypatch.setattr(integ, "_call", interrupting)
    out = tmp_path / "cut"
    with pytest.raises(TransientError, match="interrupted"):
        integ.simulate(m, out_dir=str(out), **kw)
    monkeypatch.setattr(integ, "_call", real_call)
    st = RunStore.open(out / "run.h5")
    try:
        meta = st.read_meta()
        n_stored = st.n
        # the reports went to the store with the rows they describe: the state is that of its last row
        assert meta["settings"]["breakdown_state"]["t_last_s"] == float(st.t()[-1])
        assert meta["settings"]["breakdown_reports"] == [r for r in rep if r["t_s"] <= st.t()[-1]]
    finally:
        st.close()
    n_per = full.settings["outputs_per_chunk"]
    assert n_stored == 1 + 3 * n_per and n_per >= 3
    if cut == "inside_chunk":
        # two rows of the 4th chunk in the store, as a salvaged solver failure leaves them (they
        # were appended with the policy's reports; the resumed run cuts them and tests again)
        st = RunStore.open(out / "run.h5", "a")
        try:
            meta = st.read_meta()
            st.append(full.t[n_stored:n_stored + 2], full.store.block("x", n_stored, n_stored + 2),
                      full.store.block("series", n_stored, n_stored + 2))
            meta["settings"]["breakdown_state"]["t_last_s"] = float(full.t[n_stored + 1])
            meta["settings"]["breakdown_reports"].append(dict(rep[0], t_s=float(full.t[n_stored + 1])))
            st.write_meta(meta)
        finally:
            st.close()
    res = integ.simulate(m, out_dir=str(out), resume=str(out), **kw)
    assert res.status == "ok"
    np.testing.assert_array_equal(res.t, full.t)
    # the same reports, count and films below (floats of the same rows: exactly equal)
    assert res.settings["breakdown_reports"] == rep
    assert res.settings["breakdown_state"] == full.settings["breakdown_state"]
    assert _summary_contact(res) == _summary_contact(full)
    # the resumed run's summary.json says the same
    import json
    summ = json.loads((out / "summary.json").read_text())
    assert summ["settings"]["breakdown_reports"] == rep


def test_the_stored_reports_equal_the_rows_tested_again(jeffcott_contact, tmp_path):
    """Second way: the breakdown state stored with a run equals the state found by testing its
    stored rows again (ContactPolicy.resume on a store without the state)."""
    from frbcas.events import ContactPolicy
    from frbcas.integrate import simulate
    m = jeffcott_contact
    x, _ = _rest(m)
    sol = simulate(m, runup=(0.0, 2000.0, 0.02), duration=0.02, x0=x, on_breakdown="contact", chunk_revs=0.2,
                   out_dir=str(tmp_path), solver=IDASSolver(compiled=False))   # VM: a short run
    pol = ContactPolicy(sol.settings["breakdown_fraction"], m.tc.contact.min_h_over_sigma)
    stored = {k: v for k, v in sol.settings.items() if k != "breakdown_state"}
    assert pol.resume(m, sol.store, stored, sol.store.n) == "replayed"
    assert pol.reports == sol.settings["breakdown_reports"] and pol.state == sol.settings["breakdown_state"]
    assert pol.resume(m, sol.store, sol.settings, sol.store.n) == "stored"
    assert pol.reports == sol.settings["breakdown_reports"] and pol.state == sol.settings["breakdown_state"]


def test_lift_off_speed_against_the_short_bearing_film_alone(jeffcott_contact):
    # the speed at which the static equilibrium with contact reaches h_min = LAMBDA sigma in the
    # turbine journal's film (brentq over the speed; the force balance by the Newton iteration of
    # _rest, with the contact in the model) against the speed at which the short-bearing film alone carries the journal's
    # load at that thickness: its closed-form force is linear in the speed at zero supply
    # pressure (but the holes' small pressure floor), so brentq on the speed.  The rings are held still in both (at these speeds
    # the rubbing outer films hold them: a run-up's ring turns at < 0.2 % of the shaft speed here).
    # LAMBDA = 4: the asperities carry < 0.01 % of the load there (checked below), so the two agree
    # within that share (bound 2e-4).  A
    # run-up lifts off later than this quasi-static speed: the squeeze film at h ~ 3 sigma lets
    # the journal rise only slowly (results/contact/runup).
    m = jeffcott_contact
    LAMBDA = 4.0
    b, k = "turbine", m.bearing_names.index("turbine")
    x_rest, _ = _rest(m)
    state = {"x": x_rest}

    def eq_at(rpm):
        p = m.default_parameters(rpm, supply_pressure=0.0, unbalance_scale=0.0)
        x, _ = _rest(m, p, x_start=state["x"])
        state["x"] = x
        return dict(zip(m.output_names, np.asarray(m.f_out(x, [], 0.0, p)).ravel()))

    def gap(rpm):
        return eq_at(rpm)[f"{b}_inner_h_over_sigma"] - LAMBDA

    rpms = [20.0, 40.0, 80.0, 160.0, 320.0, 640.0]
    vals = [gap(r) for r in rpms]
    j = next(i for i, v in enumerate(vals) if v > 0)
    eq_at(rpms[j - 1])
    rpm_eq = brentq(gap, rpms[j - 1], rpms[j], xtol=1e-6, rtol=1e-10)
    out = eq_at(rpm_eq)
    ratio = out[f"{b}_ring_speed_rpm"] / rpm_eq
    film = m.bearings[k].inner
    g, law = film.geometry, m.contact.laws[(b, "inner")]
    # the journal's load there: the inner film's total force (the two journals' shares move by 2 %
    # from rest to this speed, with the film's attitude)
    W = math.hypot(out[f"{b}_force_x_inner_N"], out[f"{b}_force_y_inner_N"])
    p_eq = m.default_parameters(rpm_eq, supply_pressure=0.0, unbalance_scale=0.0)
    u_eq = np.asarray(m.f_film_inputs(state["x"], 0.0, p_eq))[:, 2 * k]     # the film's own inputs there

    def film_alone(rpm):
        # the journal at h_min = LAMBDA sigma in the equilibrium's direction, at rest, with the
        # feed (the holes' pressure floor of the ring's smooth max) and viscosity of the equilibrium
        u = u_eq.copy()
        e = g.clearance_m - LAMBDA * law.sigma
        ang = math.atan2(u_eq[IDX["y"]], u_eq[IDX["x"]])
        u[IDX["x"]], u[IDX["y"]] = e * math.cos(ang), e * math.sin(ang)
        u[IDX["xdot"]] = u[IDX["ydot"]] = 0.0
        u[IDX["omega_a"]], u[IDX["omega_b"]] = rpm * math.pi / 30.0, ratio * rpm * math.pi / 30.0
        y = np.asarray(film.f_outputs(u)).ravel()
        return math.hypot(y[OUT["force_x"]], y[OUT["force_y"]]) - W

    rpm_closed = brentq(film_alone, 1.0, 1000.0, rtol=1e-12)
    assert rpm_eq == pytest.approx(rpm_closed, rel=2e-4)
    assert out[f"{b}_inner_contact_force_N"] < 1e-4 * W


def test_contact_friction_heat_goes_into_the_thermal_network(tmp_path):
    # the contact power is a heat source of the film's node: at one state in contact, with the
    # journal sliding, C_film x (dT_film/dt with contact - without) = the film's contact power
    # (round-off: the other terms of the balance are the same functions of the same state), the
    # ring node gets nothing directly; and over a run from rest the network's energy closes with
    # the contact's heat in it (transient_energy_balance: net heat in = stored)
    from frbcas.integrate import simulate
    from frbcas.system import TurbochargerModel
    from frbcas.thermal import transient_energy_balance
    tc = load_preset("jeffcott").updated({"thermal.model": "lumped"})
    off = TurbochargerModel(tc, film="short")
    on = TurbochargerModel(tc.updated({"contact.enabled": True}), film="short")
    x, _ = _rest(on, on.default_parameters(0.0, supply_pressure=0.0))
    p = on.default_parameters(300.0)
    lay = on.layout
    for k in range(on.n_bearings):          # the rings turning at 10 % of the shaft: both films slide
        x[lay.ring_indices(k, "omega")[0]] = 0.1 * p[0] / on.scales.omega
    r_on, r_off = (np.asarray(m.f_rhs(x, [], 0.0, p)[0]).ravel() for m in (on, off))
    y = dict(zip(on.output_names, np.asarray(on.f_out(x, [], 0.0, p)).ravel()))
    from frbcas.thermal import TEMPERATURE_SCALE_C
    to_Ks = TEMPERATURE_SCALE_C * on.scales.omega         # scaled rate -> K/s
    for k, b in enumerate(on.bearing_names):
        for tag, field in (("inner", "T_inner"), ("outer", "T_outer")):
            i = lay.group_indices("thermal", k, field)[0]
            P_c = y[f"{b}_{tag}_contact_power_W"]
            assert P_c > 0
            assert y[f"{b}_C_{tag}_JK"] * (r_on[i] - r_off[i]) * to_Ks == pytest.approx(P_c, rel=1e-9)
        i = lay.group_indices("thermal", k, "T_ring")[0]
        assert r_on[i] == pytest.approx(r_off[i], rel=1e-12, abs=1e-15)
    # from rest to 1,500 rpm in 20 ms: the journals rub (contact energy 6.3 mJ, 45 % of the heat
    # dissipated); trapezoidal rule as in tests/test_thermal.py: net heat in = stored within 1e-3
    # of it and within 1 % of the contact's heat (measured 2e-5 and 6e-5 relative, 0.3 % and 0.2 %)
    sol = simulate(on, runup=(0.0, 1500.0, 0.02), duration=0.02, solver=IDASSolver(rtol=1e-8, atol=1e-9, compiled=False),
                   on_breakdown="contact", outputs_per_rev=4096)   # ~0.01 ms apart: the films' 0.5 ms time constants
    contact_J = sum(np.trapezoid(sol[f"{b}_{t}_contact_power_W"], sol.t) for b in on.bearing_names
                    for t in ("inner", "outer"))
    assert contact_J > 0
    bal = transient_energy_balance(on, sol)
    for b in on.bearing_names:
        assert bal[b]["net_in_J"] == pytest.approx(bal[b]["stored_J"], rel=1e-3), bal[b]
        assert abs(bal[b]["net_in_J"] - bal[b]["stored_J"]) < 0.01 * contact_J
    # the dissipated energy the network received includes the contact's
    assert sum(bal[b]["dissipated_J"] for b in on.bearing_names) >= contact_J


def test_rest_on_contact_with_fd_films_in_loop_form():
    # frbcas.steady.rest_on_contact on the default turbocharger (FD films 80x21/32x9, loop form,
    # fixed film temperatures): the inner films' vertical forces carry the rotor's weight (Newton
    # to 1e-9 g: 1e-9 relative), the turbine journal (98 % of the weight) rests on its asperities
    # inside the law's range; the nearly unloaded compressor journal floats on its feed holes'
    # supply pressure at rest
    from frbcas.steady import rest_on_contact
    from frbcas.system import TurbochargerModel
    m = TurbochargerModel(load_preset("table1").updated({"contact.enabled": True, "thermal": "isothermal"}))
    assert m.functions.loop_form
    eq = rest_on_contact(m, m.default_parameters(0.0))
    y = dict(eq)
    g = m.tc.operation.gravity_mps2
    weight = -float(np.sum(m.rotor.gravity_force(g)[[i for i, n in enumerate(m.rotor.dof_names) if n.endswith("_Y")]]))
    assert sum(y[f"{b}_force_y_inner_N"] for b in m.bearing_names) == pytest.approx(weight, rel=1e-8)
    assert 0.5 < y["turbine_inner_h_over_sigma"] < 3.0 and 0.5 < y["turbine_outer_h_over_sigma"] < 3.0
    assert y["turbine_inner_contact_force_N"] > 0.9 * weight
    with pytest.raises(ValueError, match="needs a model with asperity contact"):
        rest_on_contact(TurbochargerModel(load_preset("jeffcott"), film="short"), np.zeros(1))


def test_contact_on_map_films(monkeypatch):
    # film maps (coarse maps as in tests/test_filmmap.py): the change of the outputs by the contact
    # is the add-on's terms of the film inputs (frbcas.contact.ContactLaw.terms), to round-off
    import frbcas.filmmap as fm
    from frbcas.filmmap import MapResolution
    from frbcas.system import TurbochargerModel
    monkeypatch.setattr(fm, "INNER_SOURCE_GRID", (40, 11))
    monkeypatch.setattr(fm, "OUTER_SOURCE_GRID", (32, 9))
    monkeypatch.setattr(fm, "INNER_RESOLUTION", MapResolution(16, 24, 12, 6))
    monkeypatch.setattr(fm, "OUTER_RESOLUTION", MapResolution(20, 24, 16))
    tc = load_preset("table1")
    off = TurbochargerModel(tc, film="map")
    on = TurbochargerModel(tc.updated({"contact.enabled": True}), film="map")
    p = off.default_parameters()
    x = off.layout.initial()
    lay, sc = off.layout, off.scales.length
    b = off.bearings[1]                         # the turbine bearing: ring and journal 1.5 sigma off
    so, si = on.contact.laws[(b.name, "outer")].sigma, on.contact.laws[(b.name, "inner")].sigma
    y_ring = -(b.outer.geometry.clearance_m - 1.5 * so)
    x[lay.ring_indices(1, "y")[0]] = y_ring / sc
    x[lay.ring_indices(1, "omega")[0]] = 0.3 * p[0] / off.scales.omega
    iy = off.rotor.bearing_dofs[b.name][1]
    col = int(np.nonzero(np.abs(off.T[iy]) == 1.0)[0][0])
    x[col] = (y_ring - (b.inner.geometry.clearance_m - 1.5 * si)) / sc
    yo = dict(zip(off.output_names, np.asarray(off.functions.outputs("all")(x, 0.0, p)).ravel()))
    yn = dict(zip(on.output_names, np.asarray(on.functions.outputs("all")(x, 0.0, p)).ravel()))
    U = np.asarray(on.f_film_inputs(x, 0.0, p))
    assert yn[f"{b.name}_inner_h_over_sigma"] == pytest.approx(1.5, abs=1e-6)
    for j, tag in ((2, "inner"), (3, "outer")):
        dy, ex = on.contact.laws[(b.name, tag)].terms(U[:, j])
        for n in ("force_x", "force_y", "torque_a", "torque_b", "power"):
            unit = {"power": "_W", "torque_a": "_Nm", "torque_b": "_Nm"}.get(n, "_N")
            got = yn[f"{b.name}_{n}_{tag}{unit}"] - yo[f"{b.name}_{n}_{tag}{unit}"]
            assert got == pytest.approx(dy[OUT[n]], rel=1e-9, abs=1e-12 * ex["load"] * b.inner.geometry.radius_m)
        assert ex["load"] > 0.1
