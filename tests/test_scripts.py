"""The scripts' command-line conventions (frbcas.cli): every bad input exits 2 with one line naming
the option, no traceback and no file written; every --help shows the defaults; a study interrupted
by SIGINT resumes to the same CSV, byte for byte, as an uninterrupted run (serial and with
workers)."""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from frbcas import cli

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(p.stem for p in (ROOT / "scripts").glob("*.py"))


def _load(name):
    spec = importlib.util.spec_from_file_location(f"script_{name}", ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _run(name, argv, capsys, mod=None):
    """(exit status, captured output) of ``scripts/<name>.py argv`` run in this process (``mod``:
    the script's module, loaded already)."""
    mod = _load(name) if mod is None else mod
    try:
        rc = mod.main(argv)
    except SystemExit as e:   # argparse: --help (0) or a bad option (2)
        rc = e.code
    return rc, capsys.readouterr()


# (script, arguments, text the one-line message must contain); "{file}" is a regular file,
# "{ro}" a folder that cannot be written
BAD = [
    ("run_transient", ["--rtol", "-1"], "--rtol"),
    ("run_transient", ["--rtol", "0"], "--rtol"),
    ("run_transient", ["--speed", "1e7"], "--speed"),
    ("run_transient", ["--speed-rpm", "-5"], "--speed"),
    ("run_transient", ["--grid", "200x60"], "--grid"),
    ("run_transient", ["--grid", "4x3"], "--grid"),
    ("run_transient", ["--duration", "0"], "--duration"),
    ("run_transient", ["--runup", "1000:2000"], "--runup"),
    ("run_transient", ["--config", "no_such_preset"], "--config"),
    ("run_transient", ["--out", "{file}"], "--out"),
    ("run_transient", ["--out", "{file}/sub"], "--out"),
    ("run_transient", ["--figures", "{file}"], "--figures"),
    ("run_transient", ["--compiled", "maybe"], "--compiled"),
    ("run_transient", ["--breakdown", "1.5"], "--breakdown"),
    ("run_transient", ["--csv", "sometimes"], "--csv"),
    ("parameter_study", ["--points", "1"], "--points"),
    ("parameter_study", ["--speed", "0"], "--speed"),
    ("parameter_study", ["--speeds", "2e6"], "--speed"),
    ("parameter_study", ["--curve-speeds", "5:1:1"], "--curve-speeds"),
    ("parameter_study", ["--workers", "0"], "--workers"),
    ("parameter_study", ["--average-fraction", "1.5"], "--average-fraction"),
    ("parameter_study", ["--scheduler", "tcp://127.0.0.1:9"], "--scheduler"),
    ("parameter_study", ["--out", "{file}"], "--out"),
    ("parameter_study", ["--preset", "nope"], "--config"),
    ("parameter_study", ["--grid", "32", "x"], "--grid"),
    ("optimise_clearance", ["--flow-min", "50"], "--flow-min"),
    ("optimise_clearance", ["--start", "-2"], "--start"),
    ("optimise_clearance", ["--speed", "4e5"], "--speed"),
    ("optimise_clearance", ["--weights", "1"], "--weights"),
    ("optimise_clearance", ["--bounds", "clearance_ratio", "3", "2"], "--bounds"),
    ("optimise_clearance", ["--hmin-abs", "-1"], "--hmin-abs"),
    ("optimise_clearance", ["--outdir", "{file}"], "--out"),
    ("export_jacobian", ["--speed-rpm", "-1"], "--speed"),
    ("export_jacobian", ["--cc", "/no/such/cc"], "--cc"),
    ("export_jacobian", ["--out", "{file}"], "--out"),
    ("export_jacobian", ["--grid", "8by5"], "--grid"),
    ("campbell", ["--stiffness", "0"], "--stiffness"),
    ("campbell", ["--speeds", "1"], "--speeds"),
    ("campbell", ["--out", "{file}"], "--out"),
    ("design_chart", ["--out", "{file}"], "--out"),
    ("grid_study", ["--out", "{file}"], "--out"),
    ("bench_transient", ["--rtol", "1"], "--rtol"),
    ("bench_film_form", ["--revs", "0"], "--revs"),
    ("bench_optimise", ["--grid", "2x2"], "--grid"),
    ("bench_study", ["--grid", "9999x99"], "--grid"),
    ("thermal_sweep", ["--out", "{file}"], "--out"),
    ("thermal_sweep", ["--speed", "-5"], "--speed"),
    ("thermal_sweep", ["--config", "jeffcott"], "--config"),      # an isothermal configuration
    ("bench_thermal", ["--repeats", "0"], "--repeats"),
]
if os.geteuid() != 0:   # root may write anywhere: a read-only folder is no error for it
    BAD.append(("run_transient", ["--out", "{ro}/new"], "--out"))


@pytest.mark.parametrize("name,args,needle", BAD, ids=[f"{n}:{' '.join(a)}" for n, a, _ in BAD])
def test_bad_input_exits_2_naming_the_option(name, args, needle, tmp_path, monkeypatch, capsys):
    work = tmp_path / "work"
    work.mkdir()
    (tmp_path / "file").write_text("a file, not a folder")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    monkeypatch.chdir(work)     # default output folders are relative: they must not appear
    argv = [a.format(file=tmp_path / "file", ro=ro) for a in args]
    try:
        rc, cap = _run(name, argv, capsys)
    finally:
        ro.chmod(0o755)
    lines = [ln for ln in cap.err.splitlines() if ln.strip() and not ln.startswith("note: ")]
    assert rc == cli.EXIT_BAD_INPUT, cap.err
    assert "Traceback" not in cap.err
    assert len(lines) == 1 and needle in lines[0] and "error" in lines[0], cap.err
    assert list(work.iterdir()) == [], "nothing may be written on bad input"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "ro", "work"]
    assert list(ro.iterdir()) == []


@pytest.mark.parametrize("name", SCRIPTS)
def test_help_shows_every_default(name, capsys):
    import re
    rc, cap = _run(name, ["--help"], capsys)
    assert rc == 0
    text = cap.out.split("\noptions:\n", 1)[1].split("\nexit status:")[0]
    assert "exit status: 0 success" in " ".join(cap.out.split()) and "130 interrupted" in cap.out
    # one block per option: its first line starts with "  -"
    blocks = re.split(r"\n(?=  -)", "\n" + text)
    flags = ("--help", "--no-progress", "--results", "--factorial", "--retry-failed", "--per-bearing", "--coupled",
             "--verbose", "--skip-fd",
             "--no-compile", "--skip-scaling")
    for block in (b.strip() for b in blocks if b.strip()):
        opt = block.split()[0].rstrip(",")
        if opt in flags or opt == "-h":
            continue
        assert "default" in block.lower(), f"{name} {opt}: no default in --help: {block!r}"


def test_deprecated_spellings_give_one_note(capsys):
    cli._NOTED.clear()
    mod = _load("parameter_study")
    a = mod.parse_args(["--speeds", "60000,70000", "--preset", "table1", "--grid", "24", "7", "--outdir", "x"])
    assert a.speed == (60000.0, 70000.0) and a.config == "table1" and a.grid == (24, 7) and a.out == "x"
    err = capsys.readouterr().err.splitlines()
    assert sorted(err) == sorted(["note: --speeds is deprecated; use --speed", "note: --preset is deprecated; use --config",
                                  "note: --grid 24 7 is deprecated; use --grid 24x7",
                                  "note: --outdir is deprecated; use --out"])


def test_config_error_names_the_toml_key(tmp_path, monkeypatch, capsys):
    bad = tmp_path / "bad.toml"
    text = (ROOT / "frbcas" / "presets" / "table1.toml").read_text()
    assert "speed_rpm = 110000.0" in text
    bad.write_text(text.replace("speed_rpm = 110000.0", "speed_rpm = 2e6"))
    monkeypatch.chdir(tmp_path)
    rc, cap = _run("run_transient", ["--config", str(bad)], capsys)
    assert rc == 2 and "operation.speed_rpm" in cap.err and "Traceback" not in cap.err


def test_missing_compiler_falls_back_with_one_warning(monkeypatch):
    """auto: one warning, CasADi's virtual machine; explicit yes: CompilerMissing (exit 5)."""
    import warnings

    from frbcas.compile import CompilerFallbackWarning
    from frbcas.config import load_preset
    from frbcas.system import TurbochargerModel
    monkeypatch.setenv("CC", "/no/such/compiler")
    model = TurbochargerModel(load_preset("jeffcott"), film="short")
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        value, _ = cli.resolve_compiled(model, "auto")
        cli.resolve_compiled(model, "auto")   # once per model
    assert value is False
    msgs = [str(x.message) for x in w if issubclass(x.category, CompilerFallbackWarning)]
    assert len(msgs) == 1 and "3.5x slower" in msgs[0] and "/no/such/compiler" in msgs[0]
    with pytest.raises(cli.CompilerMissing, match="--compiled yes"):
        cli.resolve_compiled(TurbochargerModel(load_preset("jeffcott"), film="short"), "yes")


def test_check_out_dir_creates_nothing(tmp_path):
    target = tmp_path / "a" / "b"
    assert cli.check_out_dir(target) == target
    assert not (tmp_path / "a").exists() and list(tmp_path.iterdir()) == []


def test_campbell_branches_followed_by_shape():
    """Tracking by MAC keeps each branch's whirl sense at every speed and gives the gyroscopic
    trends the sorted frequencies hide where branches cross: every forward branch above 500 Hz
    (bending) rises with speed, every backward one falls (the top forward branch does not turn
    back near 92 krpm as the sorted Campbell suggested).  Critical speeds lie on 1x and on a
    forward branch."""
    import numpy as np

    from frbcas.config import load_preset
    from frbcas.linear import BACKWARD, FORWARD
    from frbcas.rotor import build_rotor
    camp = _load("campbell")
    rpm = np.linspace(1320, 132000, 31)
    F, Z, W, M = camp.tracked_campbell(build_rotor(load_preset("table1")), rpm, 1e6, 0.0, 8)
    assert M.min() > 0.9, "consecutive speeds must have a clear shape match"
    for k in range(8):
        assert np.all(W[:, k] == W[0, k]), f"branch {k} changes its whirl sense"
        if F[0, k] > 500:
            d = np.diff(F[:, k])
            assert np.all(d > 0) if W[0, k] == FORWARD else np.all(d < 0) if W[0, k] == BACKWARD else True
    crit = camp.critical_speeds(rpm, F, W)
    assert crit and all(abs(f - n / 60) < 1e-9 * n for n, f, _ in crit)
    for n, f, k in crit:   # on the branch: between its values at the neighbouring speeds
        i = np.searchsorted(rpm, n) - 1
        assert min(F[i, k], F[i + 1, k]) - 1e-9 <= f <= max(F[i, k], F[i + 1, k]) + 1e-9


# ------------------------------------------------------------------------------------------------
# interrupt and resume

#: a study long enough (15 points of 120 revolutions, about 5 s) that a SIGINT sent once its first
#: row is written lands while it runs (8 points of 40 revolutions took 1.2 s and could finish first)
STUDY = ["--ratio", "none", "--curve-speeds", "40000:110000:5000", "--mode", "transient", "--revolutions", "120",
         "--grid", "16x5", "--no-progress"]


def _study_cmd(out, workers):
    return [sys.executable, str(ROOT / "scripts" / "parameter_study.py"), *STUDY, "--workers", str(workers),
            "--out", str(out)]


def _env():
    return {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _rows(csv_path):
    return csv_path.read_text().count("\n") - 1 if csv_path.exists() else 0


@pytest.fixture(scope="module")
def reference_csv(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    r = subprocess.run(_study_cmd(out, 1), capture_output=True, text=True, env=_env(), timeout=600)
    assert r.returncode == 0, r.stderr
    return (out / "study_transient.csv").read_bytes()


@pytest.mark.parametrize("workers", [1, 2])
def test_interrupted_study_resumes_to_the_same_csv(workers, reference_csv, tmp_path):
    """SIGINT once the first point is in the CSV: exit 130, 'interrupted' said, no failure row,
    then the same command completes it; the CSV equals the uninterrupted run's byte for byte."""
    out = tmp_path / "s"
    csv_path = out / "study_transient.csv"
    n_total = reference_csv.decode().count("\n") - 1
    proc = subprocess.Popen(_study_cmd(out, workers), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=_env())
    t0 = time.time()
    while _rows(csv_path) < 1 and proc.poll() is None and time.time() - t0 < 300:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == cli.EXIT_INTERRUPTED, err
    assert "Traceback" not in err and "interrupted" in err
    text = csv_path.read_text()
    assert 1 <= text.count("\n") - 1 < n_total, "the signal must arrive while the study runs"
    assert "solver_failure" not in text and ",error," not in text
    r = subprocess.run(_study_cmd(out, workers), capture_output=True, text=True, env=_env(), timeout=600)
    assert r.returncode == 0, r.stderr
    assert csv_path.read_bytes() == reference_csv


# ------------------------------------------------------------------------------------------------
# every script runs its smallest real job
#
# In this process (the scripts' main(argv)), into tmp_path, with the smallest inputs the options
# allow; where a script has no option for its size (its grid series, eccentricities, durations are
# module constants) the test sets those constants smaller, so the script's own code runs on a
# reduced job.  The unreduced runs are marked slow (--runslow).  Every job checks that its output
# file exists and that a number in it is right against something independent where one exists.

import csv  # noqa: E402
import functools  # noqa: E402
import json  # noqa: E402

import numpy as np  # noqa: E402

#: the scripts whose real job is tested here (test_every_script_has_a_job_test checks the list)
JOB_TESTED = {"bench_compile", "bench_film", "bench_film_floor", "bench_film_form", "bench_optimise", "bench_runup", "bench_study",
              "bench_transient", "breakdown_sensitivity",
              "campbell", "design_chart", "export_jacobian", "grid_study", "optimise_clearance", "parameter_study",
              "raimondi_boyd", "run_transient", "thermal_sweep", "bench_thermal", "bench_cavitation", "jfo_turbocharger",
              "bifurcation", "optimise_limit_cycle", "bench_design"}


def test_every_script_has_a_job_test():
    assert set(SCRIPTS) == JOB_TESTED, "a script without a test of its real job (or a test of a removed script)"


def _job(name, argv, capsys, mod=None):
    rc, cap = _run(name, argv, capsys, mod)
    assert (rc or 0) == cli.EXIT_OK, cap.err[-3000:]   # the benchmarks' main returns None: exit 0
    return cap.out


def _last_json(out):
    return json.loads(out.strip().splitlines()[-1])


def _csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_run_transient_short_film_job(tmp_path, capsys):
    _job("run_transient", ["--film", "short", "--duration", "0.002", "--compiled", "no", "--no-progress",
                           "--out", str(tmp_path)], capsys)
    rows = _csv(tmp_path / "timeseries.csv")
    t = np.array([float(r["t_s"]) for r in rows])
    # the run covers its duration (the last output at 2 ms, to the output spacing)
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.002, rel=1e-9)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["settings"]["duration_s"] == 0.002
    # the shaft speed is the configuration's 110,000 rpm throughout (constant-speed run), the ring
    # turns slower than the shaft
    assert np.allclose([float(r["speed_rpm"]) for r in rows], 110_000.0, rtol=1e-12)
    assert all(0 < float(r["compressor_ring_speed_ratio"]) < 1 for r in rows[1:])
    # --compiled no: nothing compiled, and the run says so; the end of the run is timed
    assert summary["compilation_log"] == [] and summary["timeseries_csv"] == "written"
    assert summary["postprocess_s"] >= summary["save_s"] > 0


def test_export_jacobian_short_film_job(tmp_path, capsys):
    _job("export_jacobian", ["--film", "short", "--no-compile", "--out", str(tmp_path)], capsys)
    man = json.loads((tmp_path / "manifest.json").read_text())
    counts = (tmp_path / "point.txt").read_text().splitlines()[2].split()
    n_x, n_z = int(counts[0]), int(counts[1])
    # table1 on short films: 12 Craig-Bampton coordinates and velocities + 6 states per ring + 3
    # temperatures per bearing (the preset's thermal model), no algebraic pressures
    assert (n_x, n_z) == (2 * 12 + 6 * 2 + 3 * 2, 0)
    assert man["configuration"]["name"] == "table1"
    assert (tmp_path / "frbcas_model.c").stat().st_size > 0


def test_campbell_job(tmp_path, capsys):
    _job("campbell", ["--n-speeds", "3", "--modes", "2", "--out", str(tmp_path)], capsys)
    rows = _csv(tmp_path / "campbell.csv")
    f = np.array([float(r["frequency_Hz"]) for r in rows])
    assert len(rows) == 3 * 2 and np.all(np.isfinite(f)) and np.all(f > 0)
    # without bearing damping (default 0) the modes are undamped to round-off
    assert max(abs(float(r["damping_ratio"])) for r in rows) < 1e-3


def test_optimise_clearance_job(tmp_path, capsys):
    _job("optimise_clearance", ["--grid", "12x5", "--speed", "60000", "110000", "--sweep-points", "5",
                                "--out", str(tmp_path)], capsys)
    rec = json.loads((tmp_path / "clearance_ratio.json").read_text())
    c = rec["design"]["clearance_ratio"]
    assert 1.2 <= c <= 4.0 and rec["objective_W"] > 0
    # the plain-solver sweep (an independent solver) finds its best feasible value within one
    # sweep spacing of the NLP optimum
    sw = rec["sweep"]
    spacing = (4.0 - 1.2) / 4
    assert sw["best"] is not None and abs(sw["best"] - c) <= spacing
    assert (tmp_path / "clearance_ratio.png").stat().st_size > 0


def test_parameter_study_job(tmp_path, capsys):
    _job("parameter_study", ["--ratio", "clearance", "--points", "2", "--curve-speeds", "none", "--grid", "12x5",
                             "--workers", "1", "--no-progress", "--out", str(tmp_path)], capsys)
    rows = _csv(tmp_path / "study_steady.csv")
    assert len(rows) == 3 and all(r["status"] == "ok" for r in rows)   # 2 values + the configured ratio
    for r in rows:
        # friction positive; a floating ring turns slower than the shaft
        assert float(r["compressor_power_W"]) > 0 and 0 < float(r["compressor_ring_speed_ratio"]) < 1


def test_bench_optimise_job(capsys):
    out = _job("bench_optimise", ["--grid", "12x5", "--spacing", "0.5", "--lower", "2", "--upper", "3"], capsys)
    res = _last_json(out)
    assert 2.0 <= res["optimum_clearance_ratio"] <= 3.0
    assert abs(res["sweep_best"] - res["optimum_clearance_ratio"]) <= 0.5


def test_bench_runup_job(capsys):
    out = _job("bench_runup", ["--short-seconds", "0.05", "--baseline-seconds", "0.05", "--skip-fd", "--skip-cold"],
               capsys)
    res = _last_json(out)
    assert res["short_revs_per_s"] > 0 and res["fd_revs_per_s"] is None
    assert res["short_idas_floor_revs_per_s"] > res["short_revs_per_s"]   # the floor excludes the model
    # the closed-form and quadrature short films take a similar number of steps (same physics)
    assert 0.5 < res["closed_over_quadrature"] < 2.0
    # end to end = integration + post-processing + compile + build + the interpreter's start, each > 0
    for case in ("short", "short_1s"):
        r = res[case]
        assert r["status"] == "ok" and r["revolutions"] > 0
        assert 0 < r["integration_s"] < r["end_to_end_s"] and r["postprocess_s"] > 0 and r["compile_s"] >= 0
        assert r["integration_s"] + r["postprocess_s"] + r["compile_s"] + r["build_s"] < r["end_to_end_s"]
    assert res["postprocess_10x_over_1x"] > 0 and "fd" not in res
    # the new path against the old one over the same 0.05 s: the same physics, the differences of
    # round-off in the Jacobian (compiled against the virtual machine) grown by the integration
    assert res["old_path_seconds"] == 0.05 and res["old_path_integration_s"] > 0
    assert max(abs(v) for v in res["results_change"].values()) < 1e-3


def test_bench_compile_job(capsys):
    """The compile-cost measurement on the Jeffcott model's two smallest functions at -O1 (fresh
    folders, no cache): gcc times measured and a power law fitted through them."""
    out = _job("bench_compile", ["--models", "short", "--max-instructions", "6000", "--levels=-O1"], capsys)
    res = _last_json(out)
    assert res["n_points"] == 2
    fit = res["fit"]["-O1"]
    assert fit["points"] == 2 and fit["c_s"] > 0 and np.isfinite(fit["k"])


def test_bench_study_job(capsys):
    out = _job("bench_study", ["--points", "2", "--workers", "1", "--grid", "12x5"], capsys)
    res = _last_json(out)
    assert res["rows_identical"] is True and res["points"] == 2 and res["points_per_s_serial"] > 0


def _bench_transient(capsys, argv):
    out = _job("bench_transient", argv, capsys)
    res = _last_json(out)
    # IDAS at rtol 1e-5 follows the tight-tolerance orbit to far better than a clearance
    assert 0 < res["orbit_error"] < 1e-2 and res["revs_per_s"] > 0
    return res


def test_bench_transient_reduced_job(monkeypatch, capsys):
    # the benchmark's model on 12x5 films instead of the default grids, 0.3 revolutions
    import frbcas.system
    monkeypatch.setattr(frbcas.system, "TurbochargerModel", functools.partial(frbcas.system.TurbochargerModel,
                                                                              grid=(12, 5)))
    _bench_transient(capsys, ["--revs", "0.3", "--skip-scaling", "--newmark-steps", "16"])


@pytest.mark.slow
def test_bench_transient_job(monkeypatch, capsys):
    _bench_transient(capsys, ["--revs", "2", "--grids", "24x6,48x10"])


def _bench_film_form(capsys, argv):
    res = _last_json(_job("bench_film_form", argv, capsys))
    # the two forms of the same films: the same right-hand side to round-off, the same IDAS steps,
    # states within round-off (1e-10 in scaled units, clearances)
    assert res["rhs_relative_difference"] < 1e-12 and res["state_difference"] < 1e-10
    assert len(set(res["steps"].values())) == 1 and res["revs_per_s_loop_compiled"] > 0
    return res


def test_bench_film_form_reduced_job(monkeypatch, capsys):
    # the benchmark's models on 16x5 films instead of the default grids, 0.3 revolutions
    import frbcas.system
    monkeypatch.setattr(frbcas.system, "TurbochargerModel", functools.partial(frbcas.system.TurbochargerModel,
                                                                              grid=(16, 5)))
    _bench_film_form(capsys, ["--revs", "0.3", "--build-grid", "16x5"])


@pytest.mark.slow
def test_bench_film_form_job(capsys):
    # at the default grids the loop form is faster than the SX form in the virtual machine
    assert _bench_film_form(capsys, [])["speedup"] > 1


@pytest.mark.slow
def test_bench_film_job(capsys):
    # the script asserts that the scipy reference pressures equal frbcas's (1e-10 relative)
    out = _job("bench_film", [], capsys)
    assert _last_json(out)["speedup"] > 0


def test_bench_film_floor_job(capsys):
    # the LAPACK band solve is checked against a dense solve inside the script (1e-10 relative)
    out = _job("bench_film_floor", ["--grid", "12x5", "--revs", "0.5", "--repeat", "1"], capsys)
    res = _last_json(out)
    assert res["grid"] == "12x5/12x5" and res["rhs_per_rev"] > 1 and res["floor_revs_per_s"] > 0
    assert set(res["lapack_solve_us"]) == {f"{b}_{t}" for b in ("compressor", "turbine") for t in ("inner", "outer")}


def _breakdown(tmp_path, capsys, mod=None):
    _job("breakdown_sensitivity", ["--out", str(tmp_path)], capsys, mod)
    rows = _csv(tmp_path / "breakdown_sensitivity.csv")
    assert len(rows) == 10 and (tmp_path / "breakdown_sensitivity.md").exists()
    base = rows[0]
    assert not base["note"], base["note"]
    # the inner films run near their clearance (18.5 um at Table 1); the weight is shared
    assert 0 < float(base["hmin_um"]) < 18.5 and 0 < float(base["turbine_share"]) < 1.5
    return rows


def test_breakdown_sensitivity_reduced_job(tmp_path, capsys, monkeypatch):
    # every case on 12x5 films for 3 ms (the whirl window starts at 2 ms)
    mod = _load("breakdown_sensitivity")
    monkeypatch.setattr(mod, "TurbochargerModel", functools.partial(mod.TurbochargerModel, grid=(12, 5)))
    monkeypatch.setattr(mod, "DURATION", 0.003)
    _breakdown(tmp_path, capsys, mod)


@pytest.mark.slow
def test_breakdown_sensitivity_job(tmp_path, capsys):
    _breakdown(tmp_path, capsys)


def _design_chart(tmp_path, capsys, mod=None):
    _job("design_chart", ["--out", str(tmp_path)], capsys, mod)
    rows = _csv(tmp_path / "design_chart.csv")
    # the FD film against Raimondi & Boyd's table (independent): the Sommerfeld number within 5 %
    # at every tabulated point of the finite bearings (inlet at the maximum film thickness)
    d = [abs(float(r["diff_sommerfeld"])) for r in rows if r.get("diff_sommerfeld") and "max_film" in r["source"]]
    assert d and max(d) < 0.05
    assert (tmp_path / "design_chart.png").stat().st_size > 0


def test_design_chart_reduced_job(tmp_path, capsys, monkeypatch):
    # one eccentricity and one L/D instead of nine and three; the long-bearing mid-plane rows on
    # 36x17 instead of 72x33
    mod = _load("design_chart")
    monkeypatch.setattr(mod, "EPS", np.array([0.6]))
    monkeypatch.setattr(mod, "LDS", (1.0,))
    monkeypatch.setattr(mod, "midplane_long_bearing", functools.partial(mod.midplane_long_bearing, grid=(36, 17)))
    _design_chart(tmp_path, capsys, mod)


@pytest.mark.slow
def test_design_chart_job(tmp_path, capsys):
    _design_chart(tmp_path, capsys)


def _grid_study(tmp_path, capsys, finest, mod=None):
    _job("grid_study", ["--out", str(tmp_path), "--no-progress"], capsys, mod)
    rows = _csv(tmp_path / "grid_study.csv")
    # the finest grid is within 2 % of the Richardson estimate of its series (Sommerfeld number)
    fine = [r for r in rows if r["quantity"] == "sommerfeld" and (int(r["n_theta"]), int(r["n_z"])) == finest]
    assert fine and max(abs(float(r["rel_error"])) for r in fine) < 0.02


def test_grid_study_reduced_job(tmp_path, capsys, monkeypatch):
    mod = _load("grid_study")
    monkeypatch.setattr(mod, "EPS", np.array([0.6]))
    monkeypatch.setattr(mod, "LDS", (0.5,))
    monkeypatch.setattr(mod, "SERIES", [(16, 5), (24, 7), (32, 9)])
    _grid_study(tmp_path, capsys, (32, 9), mod)


@pytest.mark.slow
def test_grid_study_job(tmp_path, capsys):
    _grid_study(tmp_path, capsys, (192, 49))


@pytest.mark.slow
def test_grid_study_coupled_job(tmp_path, capsys):
    _job("grid_study", ["--coupled", "--grids", "12x5,24x9,48x17", "--transient-grids", "12x5,24x9", "--no-progress",
                        "--out", str(tmp_path)], capsys)
    rows = _csv(tmp_path / "coupled_grid_study.csv")
    assert rows and (tmp_path / "coupled_grid_study.png").exists()


def _raimondi_boyd(tmp_path, capsys, mod=None):
    _job("raimondi_boyd", ["--out", str(tmp_path)], capsys, mod)
    rows = _csv(tmp_path / "raimondi_boyd.csv")
    # the Richardson estimate of the FD film against the table (independent): Sommerfeld within 3 %
    rich = [abs(float(r["table_diff"])) for r in rows if r["n_theta"] == "richardson" and r["quantity"] == "sommerfeld"]
    assert rich and max(rich) < 0.03


def test_raimondi_boyd_reduced_job(tmp_path, capsys, monkeypatch):
    # L/D = 1 at its two smallest tabulated eccentricities, grids up to 96x25 (the test grid)
    table, test_grid = cli.reference_data("test_plain", "RAIMONDI_BOYD", "TEST_GRID")
    small = {1.0: {e: table[1.0][e] for e in sorted(table[1.0])[:2]}}
    mod = _load("raimondi_boyd")
    monkeypatch.setattr(mod, "SERIES", [(24, 7), (48, 13), (96, 25)])
    monkeypatch.setattr(mod.cli, "reference_data", lambda *names: (small, test_grid))
    _raimondi_boyd(tmp_path, capsys, mod)


@pytest.mark.slow
def test_raimondi_boyd_job(tmp_path, capsys):
    _raimondi_boyd(tmp_path, capsys)


def test_shared_parsers():
    # the parsers the scripts share (frbcas.cli): grids, run-ups, reference data
    assert cli.grid_list("16x5,32x9 64x17") == [(16, 5), (32, 9), (64, 17)]
    assert cli.grid_list("4x2") == [(4, 2)]                       # a study may go below the scripts' minimum
    with pytest.raises(Exception, match="NTHETAxNZ"):
        cli.grid_list("16by5")
    with pytest.raises(Exception, match="n_theta >= 8"):
        cli.grid_list("4x2", limit=True)
    assert cli.runup_value("1000:2000:0.5") == (1000.0, 2000.0, 0.5)
    with pytest.raises(Exception, match="START:END:SECONDS"):
        cli.runup_value("1000:2000")
    with pytest.raises(Exception, match="SECONDS 0"):
        cli.runup_value("1000:2000:0")
    table, grid = cli.reference_data("test_plain", "RAIMONDI_BOYD", "TEST_GRID")
    assert grid == (96, 25) and 1.0 in table


def test_thermal_option_overrides_the_configuration():
    # --thermal replaces the configuration's thermal model and nothing else; a bad name is refused
    import argparse
    base = cli.load_config("table1")
    iso = cli.load_config("table1", thermal="isothermal")
    assert base.thermal.model == "lumped" and iso.thermal.model == "isothermal"
    assert iso.bearings == base.bearings and iso.oil == base.oil and iso.rotor == base.rotor
    ap = argparse.ArgumentParser()
    cli.add_config(ap)
    assert ap.parse_args([]).thermal is None
    assert ap.parse_args(["--thermal", "adiabatic"]).thermal == "adiabatic"
    with pytest.raises(SystemExit):
        ap.parse_args(["--thermal", "warm"])


def test_thermal_sweep_job(tmp_path, capsys):
    _job("thermal_sweep", ["--grid", "16x5", "--speed", "40000,120000", "--out", str(tmp_path)], capsys)
    rows = {(r["model"], float(r["speed_rpm"])): r for r in _csv(tmp_path / "thermal_sweep.csv")}
    assert (tmp_path / "thermal_sweep.png").stat().st_size > 0 and (tmp_path / "thermal_sweep.md").exists()
    th, iso = rows[("thermal", 120000.0)], rows[("isothermal", 120000.0)]
    # the inner film runs hotter than the outer film, and the ring speed ratio is below the
    # fixed-temperature one (the inner film's viscosity falls more; see tests/test_thermal.py for
    # the torque-balance check) and falls with speed
    assert float(th["compressor_T_inner_C"]) > float(th["compressor_T_outer_C"])
    assert float(th["compressor_ring_speed_ratio"]) < float(iso["compressor_ring_speed_ratio"])
    assert float(th["compressor_ring_speed_ratio"]) < float(rows[("thermal", 40000.0)]["compressor_ring_speed_ratio"])


def test_bench_thermal_job(capsys):
    out = _job("bench_thermal", ["--grid", "16x5", "--revs", "1", "--repeats", "1"], capsys)
    res = _last_json(out)
    assert set(res) >= {"thermal_revs_per_s", "isothermal_revs_per_s", "ratio", "energy_balance_error"}
    # the energy balance integrated over the run closes (trapezoidal rule on the outputs)
    assert 0 < res["ratio"] and res["energy_balance_error"] < 1e-4


def test_bench_cavitation_job(capsys):
    out = _job("bench_cavitation", ["--grid", "16x5", "--revs", "0.5", "--outputs-per-rev", "8"], capsys)
    res = _last_json(out)
    assert set(res) >= {"jfo_revs_per_s", "gumbel_revs_per_s", "ratio", "max_mass_balance_error"}
    # the content rate equals supply minus side leakage at every output (discrete conservation), and
    # over the run the content change equals the integrated volumes (round-off: a linear invariant)
    assert res["max_rate_identity_error"] < 1e-12 and res["ratio"] > 0
    assert res["max_mass_balance_error"] < 1e-9
    # the cost anatomy: IDAS's counters per revolution, and the lower bound (iterations with free
    # Jacobians and LUs) below the measured JFO time per revolution
    a = res["anatomy"]
    assert a["jfo"]["nsteps"] > 0 and a["gumbel"]["nsteps"] > 0 and a["jfo"]["nniters"] >= a["jfo"]["nsteps"]
    assert min(a["rhs_ms"], a["solve_ms"], a["jacobian_ms"], a["lu_ms"]) > 0
    assert 0 < a["free_setup_s_per_rev"] < 1.0 / res["jfo_revs_per_s"]


def test_jfo_turbocharger_job(tmp_path, capsys):
    _job("jfo_turbocharger", ["--grid", "16x5", "--speeds", "60000", "--duration", "0.0005", "--out", str(tmp_path)],
         capsys)
    rows = {r["cavitation"]: r for r in _csv(tmp_path / "speed_curve.csv")}
    assert rows["jfo"]["status"] == rows["gumbel"]["status"] == "ok"
    # while the ring holes feed the inner films the two cavitation models agree on the ring speed
    # (README: within 0.001 up to 80,000 rpm at 32x9); 0.01 on this coarse grid
    for b in ("compressor", "turbine"):
        assert float(rows["jfo"][f"{b}_ring_speed_ratio"]) == pytest.approx(
            float(rows["gumbel"][f"{b}_ring_speed_ratio"]), abs=0.01)
    tr = json.loads((tmp_path / "transient.json").read_text())
    assert "gumbel" in json.dumps(tr) and "jfo" in json.dumps(tr)


def test_bifurcation_job(tmp_path, capsys):
    _job("bifurcation", ["--speed", "15000:19000:1000", "--max-points", "3", "--intervals", "10", "--no-transients",
                         "--no-progress", "--out", str(tmp_path)], capsys)
    hopf = _csv(tmp_path / "hopf.csv")
    outer = [h for h in hopf if h["film"] == "outer"]
    # every Hopf point is an eigenvalue crossing of frbcas.steady.linearise on the full model
    assert outer and all(abs(float(h["real_over_imag"])) < 1e-6 for h in hopf)
    # regression value of the Jeffcott preset (short films): the outer-film whirl starts at 17,042 rpm
    assert float(outer[0]["speed_rpm"]) == pytest.approx(17042, rel=1e-3)
    assert (tmp_path / "bifurcation.csv").exists() and (tmp_path / "bifurcation.png").stat().st_size > 0


def test_optimise_limit_cycle_job(tmp_path, capsys):
    _job("optimise_limit_cycle", ["--no-progress", "--no-price-checks", "--out", str(tmp_path)], capsys)
    r = json.loads((tmp_path / "result.json").read_text())
    # the thinnest film over the orbits meets the limit (active: equal to it within the solver
    # tolerance), the oil flows and film temperatures (the thermal model, the script's default)
    # keep theirs, and the optimum lies within the bounds
    assert r["thermal"] == "lumped"
    assert min(np.ravel(r["evaluation"]["hmin_m"])) == pytest.approx(r["limits"]["hmin_um"] * 1e-6, rel=1e-3)
    q_lo, q_hi = r["limits"]["flow_m3s"]
    assert all(q_lo * (1 - 1e-6) <= q <= q_hi for q in np.ravel(r["evaluation"]["flows"]))
    assert r["evaluation"]["T_max_C"] <= r["limits"]["temperature_max_C"] + 1e-6
    lo, hi = r["bounds_rel"]
    assert all(lo - 1e-9 <= v <= hi + 1e-9 for v in r["optimum_rel"])


def test_bench_design_job(capsys):
    out = _job("bench_design", ["--n-grid", "3"], capsys)
    res = _last_json(out)
    assert set(res) >= {"nlp_s", "sweep_s", "speedup", "n_design_variables", "optimum"}
    assert res["n_design_variables"] == 3 and res["sweep_points"] == 27
    # the NLP optimum is no worse than any feasible point of the sweep of the same design space
    if res["sweep_feasible"]:
        assert res["optimum_W"] <= res["sweep_best_W"] + 1e-6


def test_per_call_timer_counts_the_calls_it_times():
    """frbcas.timing.per_call: one untimed call, then ``repeat`` blocks of ``number`` calls (or
    enough calls for ``min_time``); bad counts are refused."""
    from frbcas.timing import per_call
    calls = []
    t = per_call(calls.append, 1, number=4, repeat=3)
    assert len(calls) == 1 + 4 * 3 and t >= 0
    calls.clear()
    per_call(calls.append, 1, min_time=0.0)
    assert len(calls) == 1 + 1 + 3          # warm-up, the timed estimate, at least 3 calls
    with pytest.raises(ValueError, match="number must be >= 1"):
        per_call(calls.append, 1, number=0)
