"""Typed parameter sets: frozen dataclasses built from user strings with validation.

Solver and case parameters are dataclass fields; a field's ``metadata`` may hold ``choices``
(allowed values), ``minimum`` / ``maximum`` (inclusive bounds) or ``exclusive_minimum``.
``build`` turns a mapping of names to strings or values into an instance, or raises an
``InputError`` naming the bad key or value and what is valid.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import typing

from swbench.errors import InputError

_TRUE = {"true", "yes", "on", "1"}
_FALSE = {"false", "no", "off", "0"}


def suggest(name, known, word="known"):
    """``"; did you mean 'x'? known: a, b"`` (the hint only when a close match exists)."""
    known = list(known)
    close = difflib.get_close_matches(str(name), [str(k) for k in known], n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ";"
    return f"{hint} {word}: {', '.join(map(str, known)) or '(none)'}"


def convert(value, kind, label):
    if kind is bool:
        if isinstance(value, bool):
            return value
        text = str(value).strip().lower()
        if text in _TRUE:
            return True
        if text in _FALSE:
            return False
        raise InputError(f"{label} must be true or false, got {value!r}")
    if kind is int:
        if isinstance(value, bool):
            raise InputError(f"{label} must be an integer, got {value!r}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InputError(f"{label} must be an integer, got {value!r}") from None
        if not number.is_integer():
            raise InputError(f"{label} must be an integer, got {value!r}")
        return int(number)
    if kind is float:
        if isinstance(value, bool):
            raise InputError(f"{label} must be a number, got {value!r}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InputError(f"{label} must be a number, got {value!r}") from None
        if not math.isfinite(number):
            raise InputError(f"{label} must be finite, got {value!r}")
        return number
    if kind is str:
        if not isinstance(value, str):
            raise InputError(f"{label} must be a string, got {value!r}")
        return value
    raise InputError(f"{label}: unsupported parameter type {kind!r}")


def positive_int(text, label):
    """``int(text)`` when it is a positive integer, else an InputError naming ``label``."""
    try:
        value = int(text)
    except (TypeError, ValueError):
        raise InputError(f"{label} must be a positive integer, got {text!r}") from None
    if value <= 0:
        raise InputError(f"{label} must be a positive integer, got {text!r}")
    return value


def check_field(field, value, label):
    """Check ``value`` against the field's metadata bounds and choices."""
    meta = field.metadata
    if "choices" in meta and value not in meta["choices"]:
        raise InputError(f"{label}={value!r} is not valid{suggest(value, meta['choices'], 'valid')}")
    if "minimum" in meta and value < meta["minimum"]:
        raise InputError(f"{label}={value!r} must be >= {meta['minimum']}")
    if "exclusive_minimum" in meta and value <= meta["exclusive_minimum"]:
        raise InputError(f"{label}={value!r} must be > {meta['exclusive_minimum']}")
    if "maximum" in meta and value > meta["maximum"]:
        raise InputError(f"{label}={value!r} must be <= {meta['maximum']}")


def build(cls, values, what):
    """Instance of the dataclass ``cls`` from ``values``; ``what`` names it in messages."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    kwargs = {}
    for key, raw in dict(values or {}).items():
        if key not in fields:
            raise InputError(f"unknown {what} parameter {key!r}{suggest(key, sorted(fields))}")
        label = f"{what} parameter {key}"
        value = convert(raw, hints[key], label)
        check_field(fields[key], value, label)
        kwargs[key] = value
    return cls(**kwargs)


def validate(instance, what):
    """Check every field of a dataclass instance (for defaults and ``replace``)."""
    for field in dataclasses.fields(instance):
        if field.init:
            check_field(field, getattr(instance, field.name), f"{what} parameter {field.name}")


def as_dict(instance):
    return {f.name: getattr(instance, f.name) for f in dataclasses.fields(instance) if f.init}


def describe(cls):
    """``name=default`` for each field, for listings."""
    parts = []
    for f in dataclasses.fields(cls):
        if f.init and f.default is not dataclasses.MISSING:
            parts.append(f"{f.name}={f.default}")
    return " ".join(parts)
