"""The tutorials: every script in ``examples/`` runs as ``python examples/NAME.py`` (in a
subprocess, its figures into a temporary ``FRBCAS_EXAMPLE_OUT``), exits 0, writes its figures, and
prints key numbers that are physically sensible.  Each example parses its own last line
``key numbers: {...}`` (JSON)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
#: the tested examples; test_every_example_is_tested keeps it complete
TESTED = {"default_transient", "runup_waterfall", "custom_bearing_toml", "parameter_study",
          "clearance_optimisation", "jfo_cavitation", "limit_cycles", "c_export"}


def run_example(name: str, tmp_path: Path) -> tuple[dict, Path, str]:
    """(key numbers, output folder, stdout) of ``examples/<name>.py`` run in a subprocess."""
    out = tmp_path / name
    env = {**os.environ, "FRBCAS_EXAMPLE_OUT": str(out), "MPLBACKEND": "Agg",
           "PYTHONPATH": os.pathsep.join([str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep)
                                                        if p])}
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, str(EXAMPLES / f"{name}.py")], capture_output=True, text=True, env=env,
                       cwd=tmp_path, timeout=600)
    seconds = time.perf_counter() - t0
    assert r.returncode == 0, f"examples/{name}.py exited {r.returncode}:\n{r.stderr[-4000:]}"
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("key numbers: ")]
    assert len(lines) == 1, f"examples/{name}.py printed no 'key numbers:' line:\n{r.stdout[-2000:]}"
    print(f"examples/{name}.py: {seconds:.1f} s")
    return json.loads(lines[0][len("key numbers: "):]), out, r.stdout


def assert_figures(out: Path, *names):
    for n in names:
        f = out / n
        assert f.is_file() and f.stat().st_size > 5000, f"figure {f} missing or empty"


# -------------------------------------------------------------------------------- the collection
def test_every_example_is_tested():
    assert {p.stem for p in EXAMPLES.glob("*.py")} == TESTED


@pytest.mark.parametrize("name", sorted(TESTED))
def test_example_is_documented(name):
    """A module docstring with a title line and text (the tutorial page), the output folder from
    FRBCAS_EXAMPLE_OUT with the documented default, the Agg backend, and an entry in the
    tutorials' toctree."""
    import ast
    src = (EXAMPLES / f"{name}.py").read_text()
    doc = ast.get_docstring(ast.parse(src))
    assert doc and len(doc.splitlines()) > 10, "the docstring is the tutorial's text"
    assert f'os.environ.get("FRBCAS_EXAMPLE_OUT", "output/examples/{name}")' in src
    assert 'matplotlib.use("Agg")' in src
    toc = (ROOT / "docs" / "tutorials.md").read_text()
    assert re.search(rf"^_generated/tutorials/{name}$", toc, flags=re.M)


# -------------------------------------------------------------------------------- the examples
@pytest.mark.slow   # the docs build of .ci/run runs it too (a failing example fails the build)
def test_default_transient(tmp_path):
    key, out, _ = run_example("default_transient", tmp_path)
    assert_figures(out, "orbits.png", "spectrum.png", "histories.png")
    assert key["revolutions"] == pytest.approx(0.08 * 110000 / 60, rel=1e-6)
    for b in ("compressor", "turbine"):
        # the ring lags the shaft (FRB rings run at ~0.15-0.3 of the shaft speed)
        assert 0.1 < key[f"{b}_ring_speed_ratio"] < 0.5
        # the dominant journal motion is the sub-synchronous outer-film whirl (about half the ring speed)
        assert 0.03 < key[f"{b}_whirl_ratio"] < 0.3
        assert key[f"{b}_whirl_ratio"] < key[f"{b}_ring_speed_ratio"]
        assert 100 < key[f"{b}_power_W"] < 2000


@pytest.mark.slow   # the docs build of .ci/run runs it too (a failing example fails the build)
def test_runup_waterfall(tmp_path):
    key, out, _ = run_example("runup_waterfall", tmp_path)
    assert_figures(out, "waterfall_compressor.png", "waterfall_turbine.png", "spectrogram_compressor.png",
                   "spectrogram_turbine.png", "ring_speed_ratio_vs_speed.png")
    for b in ("compressor", "turbine"):
        assert 0.05 < key[f"{b}_ring_speed_ratio_top"] < 0.5
        # a forward sub-synchronous whirl dominates the top of the run-up, born within it
        assert 0.0 < key[f"{b}_sub_order_top"] < 0.5
        assert key[f"{b}_sub_over_sync_top"] > 1.0
        assert 20000 < key[f"{b}_onset_rpm"] < 110000


def test_custom_bearing_toml(tmp_path):
    key, out, stdout = run_example("custom_bearing_toml", tmp_path)
    assert_figures(out, "characteristics.png")
    assert "refused as expected" in stdout          # the inconsistent first file is refused
    from frbcas.config import Turbocharger
    tc = Turbocharger.from_toml(out / "custom_bearing.toml")
    for b in tc.bearings:
        assert b.inner_film.clearance_m == 15e-6 and b.outer_film.clearance_m == 30e-6
    for b in ("compressor", "turbine"):
        for d, (ci, co) in (("table1", (18.5e-6, 40.5e-6)), ("custom", (15e-6, 30e-6))):
            assert 0 < key[f"{d}_{b}_hmin_inner_m"] <= ci * (1 + 1e-9)
            assert 0 < key[f"{d}_{b}_hmin_outer_m"] <= co * (1 + 1e-9)
            assert 0 < key[f"{d}_{b}_ring_speed_ratio"] < 1
        # tighter films: more shear, less oil through the inner film
        assert key[f"custom_{b}_power_inner_W"] > key[f"table1_{b}_power_inner_W"]
        assert key[f"custom_{b}_flow_supply_inner_m3s"] < key[f"table1_{b}_flow_supply_inner_m3s"]


def test_parameter_study(tmp_path):
    import numpy as np
    key, out, _ = run_example("parameter_study", tmp_path)
    assert_figures(out, "clearance_ratio.png")
    assert (out / "clearance_ratio.csv").is_file()
    r = np.array(key["ratios"])
    for b in ("compressor", "turbine"):
        flow, hmin = np.array(key[f"{b}_flow_m3s"]), np.array(key[f"{b}_hmin_outer_m"])
        assert np.all(np.diff(flow) > 0), "the oil flow grows with the outer clearance"
        assert np.all(np.diff(hmin) > 0)
        assert np.all(hmin < r * 18.5e-6), "a film is thinner than its clearance"
        assert np.all((np.array(key[f"{b}_ring_speed_ratio"]) > 0) & (np.array(key[f"{b}_ring_speed_ratio"]) < 1))
        assert np.all(np.array(key[f"{b}_power_W"]) > 0)


def test_clearance_optimisation(tmp_path):
    key, out, _ = run_example("clearance_optimisation", tmp_path)
    assert_figures(out, "optimum.png")
    assert key["status"] == "Solve_Succeeded"
    assert key["lower"] <= key["clearance_ratio"] <= key["upper"]
    assert key["active"], "the optimum is bounded by a limit"
    assert all(p >= 0 for p in key["prices_W_per_unit"])
    # the brute-force sweep (step 0.2) agrees: its best feasible value is the last grid value below
    assert key["sweep_best"] <= key["clearance_ratio"] + 1e-9 < key["sweep_best"] + 0.2
    assert 100 < key["objective_W"] < 3000


@pytest.mark.slow   # the docs build of .ci/run runs it too (a failing example fails the build)
def test_jfo_cavitation(tmp_path):
    key, out, _ = run_example("jfo_cavitation", tmp_path)
    assert_figures(out, "films.png")
    for b in ("compressor", "turbine"):
        for f in ("inner", "outer"):
            for m in ("gumbel", "jfo"):
                assert 0.0 <= key[f"{m}_{b}_cavitation_fraction_{f}"] < 1.0
            g, j = key[f"gumbel_{b}_power_{f}_W"], key[f"jfo_{b}_power_{f}_W"]
            assert j == pytest.approx(g, rel=0.02)
        for m in ("gumbel", "jfo"):
            assert 0 < key[f"{m}_{b}_transient_ring_speed_ratio"] < 1
        g = key[f"gumbel_{b}_transient_ring_speed_ratio"]
        assert key[f"jfo_{b}_transient_ring_speed_ratio"] == pytest.approx(g, rel=0.05)
    # the loaded turbine inner film cavitates in both models; the lightly loaded compressor one does not
    assert key["gumbel_turbine_inner_cavitated"] > 0 and key["jfo_turbine_inner_cavitated"] > 0
    assert key["jfo_compressor_inner_cavitated"] == 0.0


@pytest.mark.slow   # the docs build of .ci/run runs it too (a failing example fails the build)
def test_limit_cycles(tmp_path):
    key, out, _ = run_example("limit_cycles", tmp_path)
    assert_figures(out, "bifurcation.png", "orbits.png")
    # the regression value of scripts/bifurcation.py's job test: the outer-film whirl starts at 17,042 rpm
    assert key["hopf_outer_rpm"] == pytest.approx(17042, rel=1e-3)
    assert 0.0 < key["hopf_outer_whirl_ratio"] < 0.5
    assert key["first_orbit_stable"], "a supercritical Hopf point: the small orbits are stable"
    assert key["n_orbits"] >= 5
    assert 0.0 < key["max_eps_branch"] < 1.0
    assert all(0 < w < 0.5 for w in key["whirl_ratios"])


@pytest.mark.slow   # the docs build of .ci/run runs it too (a failing example fails the build)
def test_c_export(tmp_path):
    key, out, stdout = run_example("c_export", tmp_path)
    assert_figures(out, "sparsity.png")
    folder = out / "export"
    assert (folder / "manifest.json").is_file() and (folder / "frb_dae_residual.casadi").is_file()
    assert (folder / "frbcas_model.c").is_file()
    assert key["residual_inf"] < 1e-8, "the exported point is the equilibrium"
    assert key["n_x"] > 0 and key["n_z"] > 0 and key["jacobian_nnz"] > 0
    has_cc = any(shutil.which(c) for c in ("cc", "gcc", "clang")) or bool(os.environ.get("CC"))
    assert key["compiled"] == has_cc
    if key["compiled"]:
        assert (folder / "libfrbcas_model.so").is_file()
        assert key["library_difference"] < 1e-12
        assert key["checksum_rel_difference"] < 1e-9
    else:
        assert "no C compiler" in stdout


# -------------------------------------------------------------------------------- the docs hook
def _docs_ext(monkeypatch, tmp_path):
    """docs/_ext/frbcas_docs.py with its examples, tutorials index and output folder in tmp_path."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("frbcas_docs_under_test", ROOT / "docs" / "_ext" / "frbcas_docs.py")
    ext = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ext)
    (tmp_path / "examples").mkdir()
    (tmp_path / "tutorials.md").write_text("```{toctree}\n_generated/tutorials/tiny\n```\n")
    monkeypatch.setattr(ext, "EXAMPLES", tmp_path / "examples")
    monkeypatch.setattr(ext, "TUTORIALS_INDEX", tmp_path / "tutorials.md")
    monkeypatch.setattr(ext, "OUT", tmp_path / "_generated")
    monkeypatch.delenv("FRBCAS_DOCS_RERUN_EXAMPLES", raising=False)
    return ext


TINY = '''"""A tiny example.

It writes one figure and prints a number.
"""
import os
from pathlib import Path
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
OUT = Path(os.environ.get("FRBCAS_EXAMPLE_OUT", "output/examples/tiny"))
OUT.mkdir(parents=True, exist_ok=True)
fig, ax = plt.subplots()
ax.plot([0, 1], [0, VALUE])
fig.savefig(OUT / "line.png")
print("value", VALUE)
'''


def test_docs_run_examples_once_per_source(monkeypatch, tmp_path):
    """The docs build runs an example only when its source changed (hash stored with the outputs),
    writes its page with the docstring, figure, output and source, and fails on a failing example."""
    ext = _docs_ext(monkeypatch, tmp_path)
    src = tmp_path / "examples" / "tiny.py"
    src.write_text(TINY.replace("VALUE", "1"))
    assert ext.tutorial_names() == ["tiny"]
    first = ext.run_example("tiny")
    assert first["ran"] and (tmp_path / "_generated" / "examples" / "tiny" / "line.png").is_file()
    assert ext.run_example("tiny")["ran"] is False, "an unchanged source is not run again"
    page = ext.tutorial_page("tiny", first)
    assert page.startswith("# A tiny example\n") and "It writes one figure" in page
    assert "../examples/tiny/line.png" in page and "../../../examples/tiny.py" in page and "output.txt" in page
    assert (tmp_path / "_generated" / "examples" / "tiny" / "output.txt").read_text() == "value 1\n"
    src.write_text(TINY.replace("VALUE", "2"))
    assert ext.run_example("tiny")["ran"], "a changed source runs again"
    assert (tmp_path / "_generated" / "examples" / "tiny" / "output.txt").read_text() == "value 2\n"
    src.write_text(TINY.replace("VALUE", "undefined_name"))
    with pytest.raises(RuntimeError, match="tiny.py failed"):
        ext.run_example("tiny")
    # the failed run left no stamp: the next build tries again rather than keeping stale figures
    assert not (tmp_path / "_generated" / "examples" / "tiny" / ".source-sha256").exists()
    (tmp_path / "examples" / "other.py").write_text(TINY.replace("VALUE", "1"))
    with pytest.raises(RuntimeError, match="not in its toctree"):
        ext.tutorial_names()
