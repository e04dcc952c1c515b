"""Docstring checks shared by the packages' API tests."""

from __future__ import annotations

import importlib
import inspect


def undocumented(name: str) -> list[str]:
    """Public names (``__all__``) of module ``name`` without a docstring, and their public methods."""
    mod = importlib.import_module(name)
    missing = [] if (mod.__doc__ or "").strip() else ["<module>"]
    for attr in getattr(mod, "__all__", []):
        obj = getattr(mod, attr)
        if (inspect.isclass(obj) or inspect.isfunction(obj)) and not (obj.__doc__ or "").strip():
            missing.append(attr)
        if inspect.isclass(obj) and obj.__module__ == name:
            for meth_name, meth in vars(obj).items():
                if meth_name.startswith("_"):
                    continue
                target = meth.fget if isinstance(meth, property) else meth
                if callable(target) and not (getattr(target, "__doc__", "") or "").strip():
                    missing.append(f"{attr}.{meth_name}")
    return missing


def missing_numpydoc(name: str, classes_and_functions_only: bool = False) -> list[str]:
    """Public names of module ``name`` whose docstring lacks the numpydoc sections they need
    (Parameters when a function takes arguments, Returns when it returns something)."""
    m = importlib.import_module(name)
    missing = [] if (m.__doc__ or "").strip() else ["<module>: no module docstring"]
    for attr in m.__all__:
        obj = getattr(m, attr)
        if classes_and_functions_only and not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        doc = inspect.getdoc(obj) or ""
        if not doc.strip():
            missing.append(f"{attr}: no docstring")
        elif inspect.isfunction(obj) and inspect.signature(obj).parameters and "Parameters" not in doc:
            missing.append(f"{attr}: no Parameters section")
        elif inspect.isfunction(obj) and "Returns" not in doc and inspect.signature(obj).return_annotation not in (None, "None"):
            missing.append(f"{attr}: no Returns section")
    return missing
