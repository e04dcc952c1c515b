"""Every public function and class of the viewer has a numpydoc docstring."""

import pytest
from api_docs import missing_numpydoc

MODULES = ["geometry", "modes", "scene", "playback", "meshcat_adapter"]


@pytest.mark.parametrize("mod", MODULES)
def test_public_api_is_documented(mod):
    missing = missing_numpydoc(f"mbs_jitter.viewer.{mod}", classes_and_functions_only=True)
    assert not missing, f"mbs_jitter.viewer.{mod}: {missing}"
