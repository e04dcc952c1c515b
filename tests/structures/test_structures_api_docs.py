"""Every public function of the structures modules of this package has a numpydoc docstring."""

import pytest
from api_docs import missing_numpydoc

MODULES = ["beam", "fem", "modal", "solid", "superelement", "reference", "cache"]


@pytest.mark.parametrize("mod", MODULES)
def test_public_api_is_documented(mod):
    missing = missing_numpydoc(f"structures.{mod}")
    assert not missing, f"structures.{mod}: {missing}"
