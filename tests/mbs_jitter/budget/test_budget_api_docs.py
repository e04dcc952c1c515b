"""The budget's public API is documented: every module, class, method and function, numpydoc sections."""

from __future__ import annotations

import pytest

from api_docs import missing_numpydoc, undocumented

MODULES = ["mbs_jitter.budget", "mbs_jitter._kernels.closed_loop", "mbs_jitter.budget.closed_loop",
           "mbs_jitter.budget.study",
           "mbs_jitter.budget.report", "mbs_jitter.budget.calibrate", "mbs_jitter.budget.calibrate.gearbox",
           "mbs_jitter.budget.calibrate.parameters", "mbs_jitter.budget.calibrate.findings", "mbs_jitter.budget.calibrate.paper",
           "mbs_jitter.budget.calibrate.probe", "mbs_jitter.budget.frequency",
           "mbs_jitter.budget.plots", "mbs_jitter.budget.loop", "mbs_jitter.jobs.budget", "mbs_jitter.jobs.calibrate", "mbs_jitter.jobs.demo"]


@pytest.mark.parametrize("name", MODULES)
def test_public_names_have_docstrings(name):
    assert undocumented(name) == []


@pytest.mark.parametrize("name", MODULES)
def test_functions_have_their_numpydoc_sections(name):
    assert missing_numpydoc(name, classes_and_functions_only=True) == []
