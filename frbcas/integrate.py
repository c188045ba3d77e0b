"""Time integration of the coupled model: IDAS (SUNDIALS, through ``casadi.integrator``) and the
paper's Newmark-beta scheme (eqs. (19)-(30)) on the same model functions.

IDAS integrates the model in chunks of ``chunk_revs`` shaft revolutions with one integrator
object built once (the chunk's start time is a parameter), so that between chunks the run can
report progress, check for film breakdown (minimum film thickness below ``breakdown_fraction`` of
the clearance in any film) and keep what it has computed.  A failure stops the run with
:class:`TransientError` naming the time and the reason; the solution computed up to there is on
the exception (``err.solution``) and, with ``out_dir``, already written to disk.
"""

from __future__ import annotations

import math
import time as _time
import warnings

import casadi as ca
import numpy as np

from .film import OUTPUTS
from .solution import TransientSolution
from .system import PIDX


class TransientError(RuntimeError):
    """A transient stopped early (film breakdown or solver failure); ``solution`` holds the part done."""

    def __init__(self, message, solution=None, reason="solver"):
        super().__init__(message)
        self.solution = solution
        self.reason = reason


class FilmBreakdownError(TransientError):
    pass


def _progress(total, enabled):
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        warnings.warn("progress=True needs tqdm (pip install tqdm): running without a progress bar",
                      RuntimeWarning, stacklevel=3)
        return None
    return tqdm(total=total, unit="ms", desc="simulated", bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} ms "
                "[{elapsed}<{remaining}]")


#: C compiler flags of the compiled model: -O1 compiles the straight-line model code in seconds
#: and runs within ~10% of -O2.
MODEL_CFLAGS = ("-O1", "-fPIC", "-shared")


def use_compiled(compiled, model):
    """Resolve ``compiled="auto"|True|False|"full"``: auto compiles the right-hand side when a C
    compiler is available and the model has no algebraic states; "full" also compiles the exact
    Jacobian (tens of seconds of compilation once, worth it for short-bearing films and long runs).

    The compilation happens here (once per model, cached on disk), so that a run's wall time
    excludes it.  With "auto" a missing or failing compiler gives one
    :class:`frbcas.compile.CompilerFallbackWarning` and the CasADi virtual machine (about 3.5x
    slower); with True or "full" it raises :class:`frbcas.compile.CompileError`."""
    from .compile import CompileError, CompilerFallbackWarning
    if compiled == "full":
        if model.n_z:
            raise ValueError("compiled='full' needs formulation='eliminated' (no algebraic states)")
        compiled_functions(model, full=True)
        return "full"
    if compiled == "auto":
        if model.n_z or model.__dict__.get("_compile_failed"):
            return False
        try:
            compiled_functions(model)
        except CompileError as err:
            import warnings
            model.__dict__["_compile_failed"] = str(err)   # warn once per model
            warnings.warn(f"{str(err).splitlines()[0]}; running in CasADi's virtual machine instead, about "
                          "3.5x slower (install gcc or set $CC)", CompilerFallbackWarning, stacklevel=3)
            return False
        return True
    if compiled and model.n_z:
        raise ValueError("compiled=True needs formulation='eliminated' (no algebraic states)")
    if compiled:
        compiled_functions(model)
    return bool(compiled)


def compiled_functions(model, full=False):
    """The model's right-hand side and outputs compiled to C (cached on disk by
    :mod:`frbcas.compile`), each a CasADi Function.

    The right-hand side carries the exact Jacobian with respect to the state as its
    ``custom_jacobian``: by default the chain rule through the films with each film's
    implicit-function Jacobian (:func:`_implicit_jacobian`, uncompiled; IDAS evaluates it only at
    its linear-solver setups, a few per hundred steps); with ``full`` the AD Jacobian compiled to C.  Derivatives with respect to time and
    parameters are not provided by the compiled function (the integrator needs none).
    """
    key = "_compiled_full" if full else "_compiled"
    if key in model.__dict__:
        return model.__dict__[key]
    from .compile import compile_function
    off = ca.SX.sym("tau0")
    pe = ca.vertcat(model.p_sym, off)
    tau = ca.SX.sym("tau_rel")
    rhs = ca.substitute(model.rhs, model.t_sym, tau + off)
    f_ode = ca.Function("frb_ode", [tau, model.x_sym, pe], [rhs])
    fe = compile_function(f_ode, flags=MODEL_CFLAGS).casadi
    n_pe = pe.numel()
    tM, xM, pM, oM = ca.MX.sym("t"), ca.MX.sym("x", model.n_x), ca.MX.sym("p", n_pe), ca.MX.sym("o", model.n_x)
    if full:
        Jx = ca.jacobian(rhs, model.x_sym)
        f_jnz = ca.Function("frb_ode_jac_x_nz", [tau, model.x_sym, pe], [ca.vertcat(*Jx.nonzeros())])
        f_jnz = compile_function(f_jnz, flags=MODEL_CFLAGS).casadi
        Jm = ca.MX(Jx.sparsity(), f_jnz(tM, xM, pM))
    else:
        Jm = _implicit_jacobian(model)(tM, xM, pM)
    jac = ca.Function("jac_frb_ode_c", [tM, xM, pM, oM], [ca.MX(model.n_x, 1), Jm, ca.MX(model.n_x, n_pe)])
    ode = ca.Function("frb_ode_c", [tM, xM, pM], [fe(tM, xM, pM)],
                      {"custom_jacobian": jac, "jac_penalty": 0, "never_inline": True})
    series = compiled_outputs(model, "series")
    model.__dict__[key] = {"ode": ode, "outputs": series, "n_pe": n_pe}
    return model.__dict__[key]


def compiled_outputs(model, which: str = "series") -> ca.Function:
    """The model's outputs (x, t, p) -> y compiled to C: ``"series"`` (the time-series columns,
    :attr:`TurbochargerModel.series_names`) or ``"all"`` (:attr:`TurbochargerModel.output_names`)."""
    key = f"_compiled_outputs_{which}"
    if key not in model.__dict__:
        from .compile import compile_function
        f = model.f_series if which == "series" else model.f_out
        name = "frb_series" if which == "series" else "frb_outputs"
        model.__dict__[key] = compile_function(
            ca.Function(name, [model.x_sym, model.t_sym, model.p_sym],
                        [ca.densify(f(model.x_sym, ca.SX(0, 1), model.t_sym, model.p_sym))]),
            flags=MODEL_CFLAGS).casadi
    return model.__dict__[key]


def _implicit_jacobian(model) -> ca.Function:
    """MX Function (tau_rel, x, [p, tau0]) -> d rhs / d x by the chain rule through the films:

        J = dG/dx + dG/dY blockdiag(dY_k/du_k) dU/dx,

    G the mechanics given the film outputs Y (``model.f_rhs_given_films``), U the film inputs
    (``model.f_film_inputs``), and each film's Jacobian by the implicit-function theorem on its
    Reynolds factorisation (``film.f_value_and_jacobian``).  Exact (equal to AD through the
    elimination to round-off) and much cheaper on fine grids.
    """
    xs, ts, ps = model.x_sym, model.t_sym, model.p_sym
    nf = len(model.films)
    U = model.f_film_inputs(xs, ts, ps)
    dU = ca.Function("frb_dU_dx", [xs, ts, ps], [ca.jacobian(ca.vec(U), xs)])
    Ys = ca.SX.sym("Y", len(OUTPUTS) * nf)
    G = model.f_rhs_given_films(xs, ts, ps, Ys)
    dG = ca.Function("frb_dG", [xs, ts, ps, Ys], [ca.jacobian(G, xs), ca.jacobian(G, Ys)])
    tM, xM = ca.MX.sym("tau_rel"), ca.MX.sym("x", model.n_x)
    pM = ca.MX.sym("p", model.n_p + 1)
    t, p = tM + pM[-1], pM[:-1]
    Um = model.f_film_inputs(xM, t, p)
    dUm = dU(xM, t, p)
    n_u = Um.size1()
    ys, blocks = [], []
    for k, film in enumerate(model.films):
        y, Jk = film.f_value_and_jacobian(Um[:, k])
        ys.append(y)
        blocks.append(Jk @ dUm[k * n_u:(k + 1) * n_u, :])
    Gx, GY = dG(xM, t, p, ca.vertcat(*ys))
    J = Gx + GY @ ca.vertcat(*blocks)
    return ca.Function("frb_ode_jac_x_implicit", [tM, xM, pM], [J])


def state_jacobian(model) -> ca.Function:
    """Exact d rhs / d x as a Function (x, t, p) of the model's own variables (built once per
    model): :func:`_implicit_jacobian` for eliminated models, CasADi AD otherwise.  IDAS, the
    linearisation and Newmark all use it."""
    if "_state_jac" not in model.__dict__:
        xM, tM, pM = ca.MX.sym("x", model.n_x), ca.MX.sym("t"), ca.MX.sym("p", model.n_p)
        if model.n_z == 0:
            J = _implicit_jacobian(model)(0.0, xM, ca.vertcat(pM, tM))
            model._state_jac = ca.Function("frb_state_jacobian", [xM, tM, pM], [J])
        else:
            model._state_jac = ca.Function("frb_state_jacobian", [model.x_sym, model.t_sym, model.p_sym],
                                           [ca.jacobian(model.rhs, model.x_sym)])
    return model._state_jac


def _idas_function(model, n_out, dtau, rtol, atol, max_steps, compiled=False):
    key = ("idas", n_out, dtau, rtol, atol, max_steps, compiled)
    cache = model.__dict__.setdefault("_integrators", {})
    if key in cache:
        return cache[key]
    if compiled:
        c = compiled_functions(model, full=compiled == "full")
        tM, xM, pM = ca.MX.sym("tau_rel"), ca.MX.sym("x", model.n_x), ca.MX.sym("p", c["n_pe"])
        dae = {"x": xM, "p": pM, "t": tM, "ode": c["ode"](tM, xM, pM)}
    else:
        off = ca.SX.sym("tau0")
        pe = ca.vertcat(model.p_sym, off)
        tau = ca.SX.sym("tau_rel")
        rhs = ca.substitute(model.rhs, model.t_sym, tau + off)
        alg = ca.substitute(model.alg, model.t_sym, tau + off)
        dae = {"x": model.x_sym, "p": pe, "t": tau, "ode": rhs}
        if model.n_z:
            dae["z"] = model.z_sym
            dae["alg"] = alg
    grid = [dtau * k for k in range(1, n_out + 1)]
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": max_steps, "calc_ic": bool(model.n_z),
            "print_stats": False, "max_order": 5,
            # dense LU: the iteration matrix has 36 rows; faster than sparse factorisations here
            "linear_solver": "lapacklu" if model.n_z == 0 else "csparse"}
    F = ca.integrator("frb_idas", "idas", dae, 0.0, grid, opts)
    cache[key] = F
    return F


def simulate(model, *, speed_rpm=None, runup=None, duration=None, revolutions=None, integrator="idas",
             rtol=1e-5, atol=1e-5, outputs_per_rev=16, chunk_revs=16, breakdown_fraction=0.05,
             x0=None, progress=False, out_dir=None, max_steps=20000, newmark_steps_per_rev=64,
             newmark_iteration="fixed-point", gravity=None, unbalance_scale=1.0,
             supply_pressure=None, tc=None, compiled="auto") -> TransientSolution:
    """Simulate the turbocharger.

    Parameters
    ----------
    speed_rpm / runup:
        Constant speed (default: the configured one) or ``(rpm_start, rpm_end, seconds)``.
    duration / revolutions:
        Simulated time (s), or shaft revolutions at the run's constant speed.
    outputs_per_rev:
        Output points per shaft revolution (at the run's speed; at the top speed of a run-up).
    integrator:
        ``"idas"`` or ``"newmark"``.
    rtol, atol:
        IDAS tolerances on the scaled states (displacements in units of the smallest clearance).
    breakdown_fraction:
        Stop when any film's minimum thickness falls below this fraction of its clearance.
    compiled:
        ``"auto"`` (default: when a C compiler is available), ``True`` or ``False``: compile the
        model's right-hand side and outputs to C (:func:`compiled_functions`; a few seconds once,
        cached on disk), 2-3x faster; ``"full"`` also compiles the exact Jacobian (about 40 s once
        for short-bearing films, minutes for FD films).  The compiled right-hand side equals the uncompiled one to
        round-off; trajectories agree within the integration tolerance (floating-point differences
        change IDAS's step choices).
    gravity, unbalance_scale, supply_pressure:
        Override the configured gravity (m/s^2) and supply pressure (Pa); scale the unbalances.
    tc:
        A variant of the built configuration (same bearings) whose bearing design parameters
        (:data:`frbcas.ring.BEARING_PARAMS`) are used; default: the built configuration.
    x0:
        Scaled initial state; default: the static equilibrium at the start speed (consistent
        initial conditions), or, at zero speed, centred rings.  Where the equilibrium fails the
        run starts from :func:`frbcas.steady.initial_guess` with a ``RuntimeWarning``; the start
        used is recorded in ``settings["start"]`` (and so in ``summary.json``).
    """
    from .steady import EquilibriumError, equilibrium, initial_guess

    if not 0 < breakdown_fraction < 1:
        raise ValueError(f"breakdown_fraction must be in (0, 1), got {breakdown_fraction!r}")
    p = model.default_parameters(speed_rpm, runup=runup, gravity=gravity, unbalance_scale=unbalance_scale,
                                 supply_pressure=supply_pressure, tc=tc)
    omega_ref = model.scales.omega
    # revolutions and output spacing refer to the shaft speed of the run (its larger end for a
    # run-up or run-down; the reference speed when that is 0)
    omega_run = max(p[PIDX["speed_start"]], p[PIDX["speed_end"]])
    omega_run = omega_run if omega_run > 0 else omega_ref
    if duration is None:
        if revolutions is None:
            raise ValueError("give duration (s) or revolutions")
        if runup is not None:
            raise ValueError("with runup, give the duration (s), not revolutions")
        duration = revolutions * 2 * math.pi / omega_run
    if not duration > 0:
        raise ValueError(f"duration must be > 0 s, got {duration!r}")
    if outputs_per_rev < 4:
        raise ValueError(f"outputs_per_rev must be >= 4, got {outputs_per_rev!r}")
    compiled = use_compiled(compiled, model)
    settings = dict(speed_rpm=speed_rpm, runup=runup, duration_s=duration, integrator=integrator, rtol=rtol,
                    atol=atol, outputs_per_rev=outputs_per_rev, breakdown_fraction=breakdown_fraction,
                    model=model.describe(), compiled=compiled)
    # consistent initial conditions from the static equilibrium at the start speed
    if x0 is None:
        p_eq = p.copy()
        p_eq[1] = p_eq[0]
        p_eq[PIDX["unbalance_scale"]] = 0.0  # the static equilibrium carries gravity only
        if p[0] > 0:
            try:
                x0 = equilibrium(model, p_eq).x
                settings["start"] = "equilibrium"
            except EquilibriumError as err:
                x0 = initial_guess(model, p_eq)
                settings["start"] = f"fallback: initial_guess (no static equilibrium: {err})"
                warnings.warn(f"simulate: starting from initial_guess, the static equilibrium failed: {err}",
                              RuntimeWarning, stacklevel=2)
        else:
            x0 = initial_guess(model, p_eq)
            settings["start"] = "initial_guess (zero start speed: centred rings, no equilibrium)"
    else:
        settings["start"] = "x0 given"
    x0 = np.asarray(x0, float)
    z0 = consistent_pressures(model, x0, p) if model.n_z else np.zeros(0)
    dtau = 2 * math.pi / outputs_per_rev * omega_ref / omega_run
    n_total = max(1, int(math.ceil(duration * omega_ref / dtau - 1e-9)))
    dtau = duration * omega_ref / n_total  # the last output falls on the requested end time
    sol = TransientSolution(model, p, settings, compiled=compiled)
    sol.append(np.array([0.0]), x0[None, :])
    bar = _progress(duration * 1e3, progress)
    t_wall = _time.perf_counter()
    try:
        if integrator == "idas":
            _run_idas(model, sol, x0, z0, p, n_total, dtau, rtol, atol, chunk_revs * outputs_per_rev, max_steps,
                      breakdown_fraction, bar, out_dir, compiled)
        elif integrator == "newmark":
            from .newmark import run_newmark
            run_newmark(model, sol, x0, p, n_total, dtau, newmark_steps_per_rev, breakdown_fraction, bar,
                        newmark_iteration, out_dir, outputs_per_rev=outputs_per_rev)
        else:
            raise ValueError(f"integrator must be 'idas' or 'newmark', got {integrator!r}")
    except TransientError as err:
        sol.wall_time = _time.perf_counter() - t_wall
        sol.status = err.reason
        sol.message = str(err)
        if out_dir is not None:
            sol.save(out_dir)
        err.solution = sol
        raise
    finally:
        if bar is not None:
            bar.close()
    sol.wall_time = _time.perf_counter() - t_wall
    sol.status = "ok"
    if out_dir is not None:
        sol.save(out_dir)
    return sol


def _check_breakdown(model, sol, y_rows, t_rows, fraction):
    """Raise FilmBreakdownError at the first output row (time-series outputs) where a film is too thin."""
    names = model.series_names
    for b in model.bearings:
        for tag in ("inner", "outer"):
            k = names.index(f"{b.name}_hmin_{tag}_m")
            ke = names.index(f"{b.name}_eps_{tag}")
            bad = np.nonzero(1.0 - y_rows[:, ke] < fraction)[0]   # hmin / c = 1 - eps
            if bad.size:
                i = bad[0]
                c = y_rows[i, k] / (1.0 - y_rows[i, ke])
                raise FilmBreakdownError(
                    f"film breakdown at t = {t_rows[i] * 1e3:.4f} ms: {b.name} {tag} film minimum "
                    f"thickness {y_rows[i, k] * 1e6:.3f} um < {fraction:g} x clearance "
                    f"({fraction * c * 1e6:.3f} um); results saved up to this time", reason="film_breakdown")


def consistent_pressures(model, x, p, tau=0.0):
    """Film pressures (the algebraic states) consistent with the mechanical state ``x``: each film's
    steady solve at its current kinematics (exact for Gumbel; for Swift-Stieber the smoothed
    system's solution, which IDAS's initial-condition calculation then refines)."""
    U = np.asarray(model.f_film_inputs(x, tau, p))
    parts = []
    for k, film in enumerate(model.films):
        parts.append(film.solve_pressure(U[:, k], exact=False) if not film.cavitation.linear
                     else film.solve_pressure(U[:, k]))
    return np.concatenate(parts)


def _run_idas(model, sol, x0, z0, p, n_total, dtau, rtol, atol, chunk, max_steps, fraction, bar, out_dir,
              compiled=False):
    omega_ref = model.scales.omega
    x = x0.copy()
    z = np.asarray(z0, float).copy()
    # equal chunks (one integrator, built once and cached); the last one may run past the end by
    # fewer outputs than there are chunks, and those rows are dropped
    n_chunks = max(1, math.ceil(n_total / chunk))
    chunk = math.ceil(n_total / n_chunks)
    F = _idas_function(model, chunk, dtau, rtol, atol, max_steps, compiled)
    done = 0
    while done < n_total:
        tau0 = done * dtau
        try:
            res = F(x0=x, z0=z, p=np.r_[p, tau0])
        except RuntimeError as err:
            raise TransientError(f"IDAS failed between t = {tau0 / omega_ref * 1e3:.4f} ms and "
                                 f"{(tau0 + chunk * dtau) / omega_ref * 1e3:.4f} ms: {str(err).splitlines()[-1]}; "
                                 "results saved up to the last completed chunk", reason="solver_failure") from err
        xf = np.asarray(res["xf"])
        if model.n_z:
            z = np.asarray(res["zf"])[:, -1]
        if not np.all(np.isfinite(xf)):
            raise TransientError(f"IDAS returned non-finite states after t = {tau0 / omega_ref * 1e3:.4f} ms",
                                 reason="solver_failure")
        n_keep = min(chunk, n_total - done)
        taus = tau0 + dtau * np.arange(1, n_keep + 1)
        X = xf[:, :n_keep].T
        t_rows = taus / omega_ref
        Y = sol.evaluate_outputs(X, t_rows)
        try:
            _check_breakdown(model, sol, Y, t_rows, fraction)
        except FilmBreakdownError:
            # keep the rows before the breakdown
            names = model.series_names
            good = np.ones(len(t_rows), bool)
            for b in model.bearings:
                for tag in ("inner", "outer"):
                    good &= 1.0 - Y[:, names.index(f"{b.name}_eps_{tag}")] >= fraction
            first_bad = int(np.argmin(good)) if not good.all() else len(good)
            sol.append(t_rows[:first_bad], X[:first_bad], Y[:first_bad])
            raise
        sol.append(t_rows, X, Y)
        sol.n_steps += chunk  # outputs; IDAS internal steps are in stats below
        st = F.stats()
        try:
            sol.solver_steps += int(st["nsteps"])
            sol.rhs_evals += int(st["nfevals"])
        except KeyError as err:
            raise RuntimeError(f"IDAS statistics lack {err} (keys: {sorted(st)})") from err
        x = xf[:, n_keep - 1].copy()
        done += n_keep
        if bar is not None:
            bar.update(min(n_keep * dtau / omega_ref * 1e3, bar.total - bar.n))
        if out_dir is not None and done % (chunk * 25) == 0:
            sol.save(out_dir)
