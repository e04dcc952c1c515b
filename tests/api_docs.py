"""Docstring checks shared by the packages' API tests."""

from __future__ import annotations

import ast
import dataclasses
import enum
import importlib
import inspect
import pkgutil
import re
import textwrap
import warnings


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


# ---------------------------------------------------------------------------------------------
# The numpydoc rule, per parameter (tests/test_docstrings.py states it in full)

#: the sections whose entries are ``name : type`` with the description indented below
NAMED_SECTIONS = ("Parameters", "Other Parameters", "Attributes")
#: the sections whose entries are ``name : type`` or ``type``, with the description indented below
RETURN_SECTIONS = ("Returns", "Yields")
#: a type has at most this many words, counted with every bracketed group (``[...]``,
#: ``(...)``, ``{...}``) as one word: ``ndarray, shape (n, 3), optional`` is four
MAX_TYPE_WORDS = 6


def public_modules(packages: tuple[str, ...]) -> list[str]:
    """The importable modules of ``packages`` with no path component starting with ``_``
    (a package's ``__init__`` counts as the package)."""
    names = []
    for pkg in packages:
        names.append(pkg)
        root = importlib.import_module(pkg)
        for info in pkgutil.walk_packages(root.__path__, prefix=pkg + "."):
            if not any(part.startswith("_") for part in info.name.split(".")):
                names.append(info.name)
    return sorted(names)


def _is_public(name: str, module) -> bool:
    return name in getattr(module, "__all__", ()) or not name.startswith("_")


def public_objects(module_name: str) -> list[tuple[str, object]]:
    """(qualified name, object) of the public functions and classes defined in module
    ``module_name`` and of the public methods those classes define (properties excluded)."""
    mod = importlib.import_module(module_name)
    out: list[tuple[str, object]] = []
    for name, obj in sorted(vars(mod).items()):
        if not _is_public(name, mod) or getattr(obj, "__module__", None) != module_name:
            continue
        if inspect.isfunction(obj):
            out.append((name, obj))
        elif inspect.isclass(obj):
            out.append((name, obj))
            for meth_name, meth in vars(obj).items():
                if meth_name.startswith("_"):
                    continue
                if isinstance(meth, (staticmethod, classmethod)):
                    meth = meth.__func__
                if inspect.isfunction(meth):
                    out.append((f"{name}.{meth_name}", meth))
    return out


def _type_words(type_text: str) -> int:
    flat = type_text
    while True:
        shorter = re.sub(r"\[[^\[\]]*\]|\([^()]*\)|\{[^{}]*\}", "\N{MIDDLE DOT}", flat)
        if shorter == flat:
            break
        flat = shorter
    return len(flat.split())


def _entry_problems(where: str, section: str, entry, *, name_required: bool) -> list[str]:
    label = f"{where}: {section} entry {entry.name or entry.type!r}"
    problems = []
    if name_required and not entry.name:
        problems.append(f"{label}: no name")
    if not entry.type.strip():
        problems.append(f"{label}: no type (write 'name : type', the description indented below)")
    elif entry.type.rstrip().endswith("."):
        problems.append(f"{label}: the type {entry.type!r} ends with a period: a sentence, not a type")
    elif _type_words(entry.type) > MAX_TYPE_WORDS:
        problems.append(f"{label}: the type {entry.type!r} has more than {MAX_TYPE_WORDS} words: "
                        "a sentence, not a type")
    if not "".join(entry.desc).strip():
        problems.append(f"{label}: no description indented below 'name : type'")
    return problems


def _parse(obj, where: str):
    import numpydoc.docscrape as npd

    doc_text = inspect.getdoc(obj) or ""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            doc = npd.NumpyDocString(doc_text)
        except Exception as exc:  # numpydoc raises ValueError on a malformed section
            return None, [f"{where}: numpydoc cannot parse the docstring: {exc}"]
    return doc, [f"{where}: numpydoc: {w.message}" for w in caught]


def _documented_names(doc, sections) -> list[str]:
    names = []
    for section in sections:
        for entry in doc[section]:
            names.extend(n.strip().lstrip("*") for n in entry.name.split(",") if n.strip())
    return names


def _returns_value(func) -> bool:
    """Whether ``func`` returns something: an annotation other than None, or (unannotated)
    a ``return <value>`` in its own body."""
    ann = inspect.signature(func).return_annotation
    if ann is not inspect.Signature.empty:
        return ann not in (None, "None", type(None))
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    except (OSError, TypeError, SyntaxError):
        return False
    body = tree.body[0]
    stack = list(ast.iter_child_nodes(body))
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        if isinstance(node, ast.Return) and node.value is not None and not (
                isinstance(node.value, ast.Constant) and node.value.value is None):
            return True
        stack.extend(ast.iter_child_nodes(node))
    return False


def _is_generator(func) -> bool:
    """A generator function, or one wrapped by a decorator (``contextlib.contextmanager``)."""
    return inspect.isgeneratorfunction(inspect.unwrap(func))


def _class_fields(cls) -> list[str] | None:
    """The fields of a dataclass, NamedTuple or pydantic model; None for another class."""
    if dataclasses.is_dataclass(cls):
        return [f.name for f in dataclasses.fields(cls)]
    if issubclass(cls, tuple) and hasattr(cls, "_fields"):
        return list(cls._fields)
    model_fields = getattr(cls, "model_fields", None)
    if isinstance(model_fields, dict) and hasattr(cls, "model_validate"):
        return list(model_fields)
    return None


def _described_fields(cls) -> set[str]:
    """The fields of a pydantic model that carry a ``description`` in their ``Field`` (the
    scenario's tables state each field's text, unit and source there, once)."""
    model_fields = getattr(cls, "model_fields", None)
    if not isinstance(model_fields, dict):
        return set()
    return {name for name, info in model_fields.items() if (getattr(info, "description", None) or "").strip()}


def _signature_params(obj) -> tuple[list[str], set[str]]:
    """(parameters that must be documented, every parameter name the signature has)."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return [], set()
    required, allowed = [], set()
    for pname, par in sig.parameters.items():
        if pname in ("self", "cls"):
            continue
        allowed.add(pname)
        if par.kind not in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD):
            required.append(pname)
    return required, allowed


def _typer_parameter_info(default) -> bool:
    try:
        from typer.models import ArgumentInfo, OptionInfo
    except ImportError:
        return False
    return isinstance(default, (OptionInfo, ArgumentInfo))


def registered_commands(module_name: str) -> set[int]:
    """``id`` of every function registered as a command on a ``typer.Typer`` app held by module
    ``module_name`` or by one of the packages above it (``mbs_jitter.cli`` holds the app)."""
    try:
        import typer
    except ImportError:
        return set()
    parts = module_name.split(".")
    ids: set[int] = set()
    for i in range(1, len(parts) + 1):
        mod = importlib.import_module(".".join(parts[:i]))
        for value in vars(mod).values():
            if isinstance(value, typer.Typer):
                ids |= {id(info.callback) for info in value.registered_commands if info.callback is not None}
    return ids


def is_typer_command(func, commands: set[int] = frozenset()) -> bool:
    """Whether ``func`` is a typer command: registered on an app (its ``id`` in ``commands``), or
    with a parameter whose default is a ``typer.Option(...)`` or ``typer.Argument(...)``."""
    if id(func) in commands:
        return True
    try:
        params = inspect.signature(func).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(_typer_parameter_info(par.default) for par in params)


def _typer_command_problems(func, where: str, doc) -> list[str]:
    """The rule for a typer command: its docstring is the ``--help`` text (summary line first),
    each parameter's ``typer.Option``/``typer.Argument`` carries a non-empty ``help``, and there
    is no Parameters section (``--help`` would print it after the options' own lines)."""
    problems = []
    for section in ("Parameters", "Other Parameters"):
        if doc[section]:
            problems.append(f"{where}: a typer command with a {section} section (--help would print it; "
                            "each option's help= documents it)")
    for pname, par in inspect.signature(func).parameters.items():
        if par.annotation in ("typer.Context", "Context") or getattr(par.annotation, "__name__", "") == "Context":
            continue
        if not _typer_parameter_info(par.default):
            problems.append(f"{where}: parameter {pname!r} is not a typer.Option or typer.Argument "
                            "(its help= is the documentation of a command's parameter)")
        elif not (par.default.help or "").strip():
            problems.append(f"{where}: parameter {pname!r}: its typer option has no help")
    return problems


def numpydoc_problems(module_name: str) -> list[str]:
    """Where the public functions, methods and classes of module ``module_name`` break the
    numpydoc rule of ``tests/test_docstrings.py``; empty when none does."""
    problems: list[str] = []
    commands = registered_commands(module_name)
    for qualname, obj in public_objects(module_name):
        where = f"{module_name}.{qualname}"
        if not (inspect.getdoc(obj) or "").strip():
            problems.append(f"{where}: no docstring")
            continue
        doc, found = _parse(obj, where)
        problems += found
        if doc is None:
            continue
        if inspect.isfunction(obj) and is_typer_command(obj, commands):
            problems += _typer_command_problems(obj, where, doc)
            continue
        for section in NAMED_SECTIONS:
            for entry in doc[section]:
                problems += _entry_problems(where, section, entry, name_required=True)
        for section in RETURN_SECTIONS:
            for entry in doc[section]:
                problems += _entry_problems(where, section, entry, name_required=False)
        documented = _documented_names(doc, ("Parameters", "Other Parameters"))
        if inspect.isclass(obj):
            problems += _class_problems(obj, where, doc, documented)
        else:
            required, allowed = _signature_params(obj)
            problems += [f"{where}: parameter {p!r} not under Parameters" for p in required
                         if p not in documented]
            problems += [f"{where}: documents {p!r}, which the signature lacks" for p in documented
                         if p not in allowed]
            if _is_generator(obj):
                if not doc["Yields"]:
                    problems.append(f"{where}: a generator without a Yields section")
            elif _returns_value(obj) and not doc["Returns"]:
                problems.append(f"{where}: returns a value but has no Returns section")
    return problems


def _class_problems(cls, where: str, doc, documented: list[str]) -> list[str]:
    if issubclass(cls, enum.Enum) or getattr(cls, "_is_protocol", False):
        return []
    fields = _class_fields(cls)
    problems = []
    init = vars(cls).get("__init__")
    if fields is None and init is None:
        return []  # the constructor is a parent's, documented there
    if init is not None and (inspect.getdoc(init) or "").strip() and init.__doc__:
        init_doc, found = _parse(init, where + ".__init__")
        problems += found
        if init_doc is not None:
            documented = documented + _documented_names(init_doc, ("Parameters", "Other Parameters"))
    required, allowed = _signature_params(cls)
    if fields is not None:
        listed = set(documented) | set(_documented_names(doc, ("Attributes",))) | _described_fields(cls)
        problems += [f"{where}: field {f!r} under neither Parameters nor Attributes" for f in fields
                     if f not in listed]
        allowed |= set(fields)
        required = [p for p in required if p not in fields]
    problems += [f"{where}: parameter {p!r} not under Parameters" for p in required if p not in documented]
    problems += [f"{where}: documents {p!r}, which the signature lacks" for p in documented if p not in allowed]
    return problems
