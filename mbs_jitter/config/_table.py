"""What every scenario table shares: fields that carry their unit and source, provenance methods.

A field made with :func:`field` states its unit (in the description and in
``json_schema_extra["unit"]``) and its source: ``paper`` (Sanfedino et al. 2017) or
``assumption`` (this project's, listed in every result that rests on it).
"""

from __future__ import annotations

from typing import Any, get_args

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from mbs_io import toml_key_line

__all__ = ["PAPER", "ASSUMPTION", "DERIVED", "field", "Table", "validation_messages", "Boolean", "NoBoolFields",
           "refuse_bool"]

PAPER = "paper"
ASSUMPTION = "assumption"
DERIVED = "derived"


def field(default: Any, source: str, unit: str, description: str, **bounds: Any) -> Any:
    """A pydantic field with its unit and source in the metadata and its unit in the description."""
    return Field(default, description=f"{description} [{unit}]", json_schema_extra={"source": source, "unit": unit},
                 **bounds)


def _takes_bool(annotation: Any, seen: frozenset = frozenset()) -> bool:
    """Whether a type admits ``bool`` anywhere: ``bool``, ``bool | None``, ``tuple[bool, ...]``, or a
    field of a model it holds (at any depth)."""
    if annotation is bool:
        return True
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        if annotation in seen:
            return False
        return any(_takes_bool(f.annotation, seen | {annotation}) for f in annotation.model_fields.values())
    return any(_takes_bool(a, seen) for a in get_args(annotation) if not isinstance(a, (str, int, float)))


_TAKES_BOOL: dict[tuple[type, str], bool] = {}


def _bool_at(value: Any) -> tuple[int, ...] | None:
    """The key path of the first ``bool`` in ``value`` (``()``: ``value`` itself), or None."""
    if isinstance(value, bool):
        return ()
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, (list, tuple)) else ()
    for i, item in items:
        at = _bool_at(item)
        if at is not None:
            return (i, *at)
    return None


class Boolean:
    """A ``true``/``false`` of a file where the field takes no boolean: no type accepts it, so the
    field's own error is raised at its exact key (list item included), the value shown as in TOML."""

    __slots__ = ("value",)

    def __init__(self, value: bool):
        self.value = value

    def __repr__(self) -> str:
        return "true" if self.value else "false"


def _marked(value: Any) -> Any:
    if isinstance(value, bool):
        return Boolean(value)
    if isinstance(value, (list, tuple)):
        return type(value)(_marked(v) for v in value)
    if isinstance(value, dict):
        return {k: _marked(v) for k, v in value.items()}
    return value


def refuse_bool(model: type[BaseModel], data: Any) -> Any:
    """``data`` (the raw values of ``model``) with every ``true``/``false`` of a field that takes no
    boolean made a :class:`Boolean`, which that field refuses: pydantic's lax mode would read them
    as 1 and 0 (a mass of ``true`` would be 1 kg)."""
    if not isinstance(data, dict):
        return data
    out = None
    for key, value in data.items():
        info = model.model_fields.get(key) if isinstance(key, str) else None
        if info is None or _bool_at(value) is None:
            continue
        takes = _TAKES_BOOL.get((model, key))
        if takes is None:
            takes = _TAKES_BOOL[(model, key)] = _takes_bool(info.annotation)
        if takes:
            continue
        out = dict(data) if out is None else out
        out[key] = _marked(value)
    return data if out is None else out


class NoBoolFields(BaseModel):
    """A model whose fields refuse ``true``/``false`` unless their type is ``bool`` (:func:`refuse_bool`)."""

    @model_validator(mode="before")
    @classmethod
    def _no_bool(cls, data: Any) -> Any:
        return refuse_bool(cls, data)


class Table(NoBoolFields):
    """A frozen, validated scenario table: unknown keys refused, defaults validated, booleans refused
    where a number is expected (:func:`refuse_bool`)."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)

    def sources(self) -> dict[str, str]:
        """Field name -> ``paper`` or ``assumption``."""
        return {n: (f.json_schema_extra or {}).get("source", ASSUMPTION) for n, f in type(self).model_fields.items()}

    def units(self) -> dict[str, str]:
        """Field name -> unit."""
        return {n: (f.json_schema_extra or {}).get("unit", "-") for n, f in type(self).model_fields.items()}

    def assumptions(self) -> dict[str, Any]:
        """The fields that are assumptions of this project (not the paper's), with their values."""
        return {k: getattr(self, k) for k, s in self.sources().items() if s == ASSUMPTION}

    def with_updates(self, **changes: Any) -> "Table":
        """A new validated table with ``changes`` applied."""
        return type(self).model_validate({**self.model_dump(), **changes})


#: pydantic's union/discriminator tags in error locations (not keys of a file)
_UNION_TAGS = ("rigid", "revolute", "wing", "antenna", "list[constrained-float]", "constrained-float",
               "function-after[_nonzero(), list[float]]", "[key]")


#: the tables whose keys are names given in the file (never union tags)
_NAMED_TABLES = ("appendages", "wheel_models", "wheels", "harmonic", "broadband")


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


#: unit suffixes of key names (longest first) -> the unit in words, for the messages
_SUFFIX_UNITS = (("_kg_m2", "kg m^2"), ("_N_m_per_rad", "N m/rad"), ("_N_m_s_per_rad", "N m s/rad"), ("_N_m_s", "N m s"),
                 ("_N_m", "N m"),
                 ("_rad_s", "rad/s"), ("_deg_s", "deg/s"), ("_hz", "Hz"), ("_kg", "kg"), ("_deg", "deg"),
                 ("_rad", "rad"), ("_ms", "ms"), ("_m", "m"), ("_s", "s"), ("_A", "A"), ("_V", "V"), ("_H", "H"))

_BOUNDS = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}


def _unit_of(loc: tuple) -> str:
    name = next((p for p in reversed(loc) if isinstance(p, str)), "")
    for suffix, unit in _SUFFIX_UNITS:
        if name.endswith(suffix) or name.endswith(suffix.lower()):
            return unit
    return ""


def _plain_message(err: dict, unit: str) -> str:
    """pydantic's message for ``err`` in plain words, with the bound and its unit where there is one."""
    kind = err["type"]
    ctx = err.get("ctx") or {}
    if isinstance(err.get("input"), Boolean):
        if kind.startswith("int"):
            return "must be a whole number, not a boolean"
        if kind.startswith(("float", "decimal", "complex")):
            return "must be a number, not a boolean"
        return "must not be a boolean"
    if kind in _BOUNDS:
        bound = next(iter(ctx.values()), None)
        text = f"{bound:g}" if isinstance(bound, (int, float)) else str(bound)
        return f"must be {_BOUNDS[kind]} {text}{' ' + unit if unit else ''}"
    if kind == "finite_number":
        return "must be a finite number"
    if kind in ("float_parsing", "float_type"):
        return "must be a number"
    if kind in ("int_parsing", "int_type", "int_from_float"):
        return "must be a whole number"
    if kind in ("too_short", "too_long"):
        n = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        return f"must have {'at least' if kind == 'too_short' else 'at most'} {n} item(s)"
    msg = str(err["msg"])
    for lead in ("Value error, ", "Assertion failed, "):
        msg = msg.removeprefix(lead)
    return msg


def validation_messages(exc: ValidationError, *, where: str, text: str | None = None,
                        prefix: tuple[str, ...] = ()) -> list[str]:
    """One human line per error of a pydantic validation: place, key, what is wrong, what was given.

    Parameters
    ----------
    exc : ValidationError
        the validation error.
    where : str
        the file (or ``"command line"``) the values came from.
    text : str or None, optional
        the file's TOML text, to find each key's line (:func:`mbs_io.toml_key_line`).
    prefix : tuple of str, optional
        the key path of the validated table in the file, e.g. ``("campaign",)``.

    Returns
    -------
    list[str]
        list of ``"<where>:<line>: key 'a.b': <message> (got <value>)"`` lines; pydantic's own
        text (type names, documentation links) never appears.
    """
    msgs = []
    for err in exc.errors():
        raw = prefix + tuple(err["loc"])
        # a tag is dropped, but not a name of the file that happens to spell one (an appendage "antenna")
        loc = tuple(p for i, p in enumerate(raw)
                    if not (isinstance(p, str) and p in _UNION_TAGS and not (i and raw[i - 1] in _NAMED_TABLES)))
        key = ".".join(str(p) for p in loc) or "(table)"
        line = toml_key_line(text, loc) if text is not None and loc else None
        place = f"{where}:{line}" if line else where
        msg = _plain_message(err, _unit_of(loc))
        if err["type"] == "extra_forbidden":
            msgs.append(f"{place}: unknown key {key!r}")
        elif err["type"] == "missing":
            msgs.append(f"{place}: missing value for key {key!r}")
        else:
            given = err.get("input")
            # a whole table is not repeated: the message of a table's check names the values it compares
            got = "" if isinstance(given, dict) else f" (got {_short(given)})"
            msgs.append(f"{place}: key {key!r}: {msg}{got}")
    return msgs
