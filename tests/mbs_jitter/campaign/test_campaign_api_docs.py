"""Every public name of the campaign package, the parallel engine and the campaign job has a docstring."""

import pytest
from api_docs import undocumented

MODULES = ["mbs_jitter.campaign." + m for m in ("engine", "lft_worst", "plan", "plots", "store", "study", "summary",
                                                "tables", "task", "screen", "nodes", "mirror", "rerun")] + ["mbs_jitter.parallel", "mbs_jitter.jobs.campaign"]


@pytest.mark.parametrize("mod", MODULES)
def test_public_api_is_documented(mod):
    missing = undocumented(mod)
    assert not missing, f"{mod}: {missing}"
