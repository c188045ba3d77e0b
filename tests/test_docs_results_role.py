"""The docs' ``{result}`` role: numbers in the prose are read from ``results/`` at build time, and
a reference that no longer resolves fails the build (it raises here)."""

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
frbcas_docs = pytest.importorskip("frbcas_docs")


def test_json_keys_and_csv_reductions_read_the_results_files():
    summary = json.loads((ROOT / "results" / "transient" / "summary.json").read_text())
    assert frbcas_docs.result_value("transient/summary.json:settings.solver_stats.nsteps:d") == \
        format(summary["settings"]["solver_stats"]["nsteps"], "d")
    assert frbcas_docs.result_value("transient/summary.json:revs_per_wall_s*2:.17g") == \
        format(summary["revs_per_wall_s"] * 2, ".17g")
    # CSV: the largest |table_diff| of the Sommerfeld numbers on the test grid, by hand
    import csv
    with (ROOT / "results" / "raimondi_boyd.csv").open() as fh:
        rows = [r for r in csv.DictReader(fh) if r["quantity"] == "sommerfeld" and r["is_test_grid"] == "True"]
    by_hand = max(abs(float(r["table_diff"])) for r in rows) * 100
    got = frbcas_docs.result_value("raimondi_boyd.csv:maxabs(table_diff)[quantity=sommerfeld,is_test_grid=True]*100:.6g")
    assert got == format(by_hand, ".6g")
    assert frbcas_docs.result_value("raimondi_boyd.csv:count(value)[quantity=sommerfeld,is_test_grid=True]") == \
        str(len(rows))


@pytest.mark.parametrize("ref, match", [
    ("nothing/here.json:a", "no file"),
    ("transient/summary.json:no_such_key", "no key 'no_such_key'"),
    ("raimondi_boyd.csv:max(no_column)", "no column 'no_column'"),
    ("raimondi_boyd.csv:max(value)[quantity=nothing]", "selects no row"),
    ("raimondi_boyd.csv:median(value)", "reduce"),
    ("no colon", "expected FILE"),
])
def test_a_reference_that_does_not_resolve_raises(ref, match):
    with pytest.raises((ValueError, KeyError, FileNotFoundError), match=match):
        frbcas_docs.result_value(ref)
