"""Regression test of the model layer: the layout, functions and events reproduce the numbers
recorded by ``tests/data/make_layer_reference.py`` (``tests/data/layer_reference.npz``) to
tolerances that hold on any machine.

These are regression values (the code against an earlier version of itself), not a validation of
the physics: a short IDAS and a short Newmark transient (32x9 films, Gumbel, SX form, virtual
machine), the equilibrium and its eigenvalues, one study row (24x7) and one clearance optimum
(12x5).  Every option is pinned in the script, so that physics added later with its own defaults
must be switched off to compare.

The reference was recorded on one CPU with one BLAS and one set of library versions; another
machine's round-off differs in the last bits, and the tolerances below are set from what each
computation does with such differences:

* **steady quantities** (equilibrium state and outputs, eigenvalues, the study row, the optimum):
  Newton, eigen and Ipopt solutions move by round-off times their conditioning.  Measured between
  two CPUs (AMD EPYC with AVX2 against the recording machine): 4e-13 of each output group's
  largest value, eigenvalues 2e-14 of the largest; the tolerance 1e-9 of the group's scale leaves
  three orders of margin and is still far below any modelling change (the smallest deliberate
  change of the films moved these by 1e-6 or more);
* **IDAS transient**: another machine can take other steps (the error test's accept or reject
  flips on round-off), so the run lands anywhere within its own integration error.  The reference
  also holds the same run at rtol 1e-8; the tolerance is 3x the difference between the two (the
  run's integration error at rtol 1e-5) plus 1e-9 of the column's scale, per column;
* **Newmark transient**: fixed steps and a fixed-point iteration that stops at a relative change
  of 1e-8 (:data:`frbcas.newmark.EPS_Q`, ``EPS_FORCE``): round-off alone moved it by 3e-11 of a
  column's scale between the two CPUs; an iteration more or less moves a step by up to the
  iteration's tolerance, which half a revolution can amplify, so 1e-6 of the scale is allowed;
* **counts** (Newton and Ipopt iterations, IDAS steps): a round-off flip can add or remove an
  iteration or a step: Newton and Ipopt iterations within 2, IDAS steps and residual evaluations
  within 10 %.

The Craig-Bampton basis is fixed by the model (:func:`frbcas.system.fixed_interface_modes`), not
by LAPACK, so the states (modal coordinates) compare too.  Bitwise comparisons belong to one
run on one machine (tests/test_transient.py, tests/test_study.py).
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"

#: relative tolerance of steady quantities to their group's scale (see the module docstring)
STEADY_RTOL = 1e-9
#: the IDAS tolerance: this many times the recorded run's own integration error, plus ...
IDAS_ERROR_FACTOR = 3.0
#: ... this much of each column's scale (round-off of the outputs themselves)
SERIES_FLOOR = 1e-9
#: Newmark's tolerance of each column's scale
NEWMARK_RTOL = 1e-6


@pytest.fixture(scope="module")
def state_scale():
    """SI value of one scaled unit of every state of the reference model: the states (recorded in
    SI) are compared in these units (clearances, reference speeds), each on its own scale."""
    from frbcas.config import load_preset
    from frbcas.system import TurbochargerModel
    spec = importlib.util.spec_from_file_location("mk", DATA / "make_layer_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return TurbochargerModel(load_preset("table1").updated({"thermal": "isothermal"}), **mod.MODEL_OPTIONS).state_scale


@pytest.fixture(scope="module")
def computed():
    spec = importlib.util.spec_from_file_location("make_layer_reference", DATA / "make_layer_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.compute()


@pytest.fixture(scope="module")
def reference():
    with np.load(DATA / "layer_reference.npz") as f:
        return {k: f[k] for k in f.files}


def _unit(name: str) -> str:
    """The unit group of an output name (its suffix): outputs of one unit share one scale."""
    for suffix in ("_m3s", "_Nm", "_m", "_N", "_W", "_Pa", "_rpm", "_K", "_C"):
        if name.endswith(suffix):
            return suffix
    return "-"


def _close_by_group(a, b, groups, rtol=STEADY_RTOL):
    """|a - b| <= rtol * (largest |b| of the entry's group), entry by entry; returns the worst ratio."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    worst = 0.0
    for g in set(groups):
        sel = np.array([x == g for x in groups])
        scale = np.max(np.abs(b[sel])) or 1.0
        worst = max(worst, float(np.max(np.abs(a[sel] - b[sel])) / (rtol * scale)))
    return worst


def _matched_eigenvalues(a, b):
    """``a`` reordered to ``b``: each of b's eigenvalues with its nearest of a (greedy)."""
    a = list(np.asarray(a, complex))
    out = []
    for z in np.asarray(b, complex):
        k = int(np.argmin([abs(w - z) for w in a]))
        out.append(a.pop(k))
    return np.array(out)


def test_equilibrium(computed, reference, state_scale):
    from frbcas.config import load_preset
    from frbcas.system import TurbochargerModel
    spec = importlib.util.spec_from_file_location("mk", DATA / "make_layer_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    tc = load_preset("table1").updated({"thermal": "isothermal"})
    names = TurbochargerModel(tc, **mod.MODEL_OPTIONS).output_names
    assert len(names) == reference["eq_outputs"].size
    assert _close_by_group(computed["eq_outputs"], reference["eq_outputs"], [_unit(n) for n in names]) <= 1
    # states in scaled units: positions in clearances, velocities, spins in the reference speed
    a, b = computed["eq_x"] / state_scale, reference["eq_x"] / state_scale
    assert np.max(np.abs(a - b)) <= STEADY_RTOL * np.max(np.abs(b))
    assert abs(computed["eq_iterations"] - reference["eq_iterations"]) <= 2
    assert computed["eq_residual"] < 1e-10 and reference["eq_residual"] < 1e-10
    ev_ref = reference["lin_eig_real"] + 1j * reference["lin_eig_imag"]
    ev = _matched_eigenvalues(computed["lin_eig_real"] + 1j * computed["lin_eig_imag"], ev_ref)
    assert np.max(np.abs(ev - ev_ref)) <= STEADY_RTOL * np.max(np.abs(ev_ref))


def _series_tolerance(reference, key, fine_key):
    coarse, fine = reference[key], reference[fine_key]
    scale = np.max(np.abs(coarse), axis=0)
    return IDAS_ERROR_FACTOR * np.max(np.abs(coarse - fine), axis=0) + SERIES_FLOOR * np.maximum(scale, 1e-300)


def test_idas_transient(computed, reference, state_scale):
    # the output times are set (in SI, converted through the time scale: equal to round-off)
    assert np.allclose(computed["idas_t"], reference["idas_t"], rtol=1e-12, atol=0)
    for key, fine in (("idas_series", "idas_fine_series"), ("idas_x", "idas_fine_x")):
        tol = _series_tolerance(reference, key, fine)     # per column: the states' own SI units
        err = np.max(np.abs(computed[key] - reference[key]), axis=0)
        assert np.all(err <= tol), f"{key}: worst column at {np.max(err / tol):.3g} of its tolerance"
    steps, ref_steps = computed["idas_steps"], reference["idas_steps"]
    assert np.all(np.abs(steps - ref_steps) <= 0.1 * ref_steps), (steps, ref_steps)


def test_the_idas_tolerance_is_the_runs_own_error_not_a_blanket():
    # the recorded integration error is small against the orbit (so the tolerance still catches a
    # change of the physics) and not zero (so the recording holds what the docstring says)
    with np.load(DATA / "layer_reference.npz") as ref:
        err = np.max(np.abs(ref["idas_series"] - ref["idas_fine_series"]), axis=0)
        scale = np.max(np.abs(ref["idas_series"]), axis=0)
    moving = scale > 0
    assert np.all(err[moving] < 1e-2 * scale[moving]) and np.any(err > 0)


def test_newmark_transient(computed, reference):
    assert np.allclose(computed["newmark_t"], reference["newmark_t"], rtol=1e-12, atol=0)
    for key in ("newmark_series", "newmark_x"):
        scale = np.max(np.abs(reference[key]), axis=0)
        err = np.max(np.abs(computed[key] - reference[key]), axis=0)
        assert np.all(err <= NEWMARK_RTOL * np.maximum(scale, 1e-300)), key


def test_study_row(computed, reference):
    # the reference was recorded with the study's earlier film column names ({b}_{film}_{quantity});
    # they map one to one onto the one name per quantity ({b}_{quantity}_{film}, frbcas.result.canonical_name)
    from frbcas.result import canonical_name
    ref_keys = [canonical_name(str(k), warn=False)[0] for k in reference["study_keys"]]
    got = dict(zip(map(str, computed["study_keys"]), computed["study_values"]))
    assert sorted(got) == sorted(ref_keys)
    groups = [_unit(k) for k in ref_keys]
    assert _close_by_group([got[k] for k in ref_keys], reference["study_values"], groups) <= 1


def test_clearance_optimum(computed, reference):
    assert np.allclose(computed["opt_design"], reference["opt_design"], rtol=STEADY_RTOL, atol=0)
    assert computed["opt_objective"] == pytest.approx(float(reference["opt_objective"]), rel=STEADY_RTOL)
    c, r = computed["opt_constraints"], reference["opt_constraints"]
    assert np.max(np.abs(c - r)) <= STEADY_RTOL * np.max(np.abs(r))
    assert abs(computed["opt_iterations"] - reference["opt_iterations"]) <= 2


def test_reference_covers_every_recorded_array(computed, reference):
    assert sorted(reference) == sorted(set(computed) | {"idas_fine_x", "idas_fine_series"})
