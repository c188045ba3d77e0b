"""Test options: ``--runslow`` also runs the full versions of the slow studies (marked ``slow``);
CI runs their reduced versions, which are unmarked."""

import os

import matplotlib
import pytest

matplotlib.use("Agg")
# compiled CasADi libraries of the tests go to a per-session cache folder, not the user's
os.environ.setdefault("FRBCAS_CACHE", os.path.join(os.path.dirname(__file__), "..", "output", "test-cache"))


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False, help="run tests marked slow")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --runslow (a reduced version runs by default)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
