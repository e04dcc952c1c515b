"""Every public function and class of the viewer has a numpydoc docstring."""

import importlib
import inspect

import pytest

MODULES = ["geometry", "modes", "scene", "playback", "meshcat_adapter"]


@pytest.mark.parametrize("mod", MODULES)
def test_public_api_is_documented(mod):
    m = importlib.import_module(f"mbs_jitter.viewer.{mod}")
    assert (m.__doc__ or "").strip(), f"mbs_jitter.viewer.{mod} has no module docstring"
    missing = []
    for name in m.__all__:
        obj = getattr(m, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        doc = inspect.getdoc(obj) or ""
        if not doc.strip():
            missing.append(f"{name}: no docstring")
        elif inspect.isfunction(obj) and inspect.signature(obj).parameters and "Parameters" not in doc:
            missing.append(f"{name}: no Parameters section")
        elif inspect.isfunction(obj) and "Returns" not in doc and inspect.signature(obj).return_annotation not in (None, "None"):
            missing.append(f"{name}: no Returns section")
    assert not missing, f"mbs_jitter.viewer.{mod}: {missing}"
