"""Fixtures shared by the tests."""

from __future__ import annotations

import os

import numpy as np
import pytest

# Under the test command (scripts/test.sh, which installs everything the suite needs and
# builds the CLI), a skip means a test silently did not run: it fails instead.
_NO_SKIPS = os.environ.get("STEWART_TEST_NO_SKIPS") == "1"


def _fail_skip(report) -> None:
    if _NO_SKIPS and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped under the test command, which installs what the suite needs: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    _fail_skip(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    _fail_skip(outcome.get_result())


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240611)
