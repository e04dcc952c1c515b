"""Every public name of the sources' modules has a docstring with its numpydoc sections."""

from __future__ import annotations

import pytest
from api_docs import missing_numpydoc, undocumented

MODULES = ["mbs_jitter.sources.model", "mbs_jitter.sources.wheel", "mbs_jitter.sources.generic",
           "mbs_jitter.sources.sources", "mbs_jitter.sources.registry", "mbs_jitter.config.sources", "mbs_jitter.budget.sources",
           "mbs_jitter.budget.sources.response", "mbs_jitter.budget.sources.frequency",
           "mbs_jitter.budget.sources.time_domain", "mbs_jitter.budget.sources.sweep", "mbs_jitter.budget.sources.case",
           "mbs_jitter._kernels.modal", "mbs_jitter.budget.source_plots", "mbs_jitter.jobs.sources"]


@pytest.mark.parametrize("name", MODULES)
def test_documented(name):
    assert undocumented(name) == []
    assert missing_numpydoc(name, True) == []
