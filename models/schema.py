"""The one loader of the project's TOML inputs: parameter files, scenarios, studies.

A file is a set of sections; a section is a list of :class:`Field`. A field names its key
(the unit in the name: ``distal_length_mm``), the attribute it fills, its kind, the factor
to SI, its allowed range or choices and its default. :func:`parse_sections` checks a parsed
file against a schema and refuses, with the exception class the caller names, anything it
does not know: a missing or unknown section or key, a wrong type, a value out of range. Each
message names the file, the key, the value and what is allowed, so a key added in one line
gets its unit, range and message for free.

>>> schema = {"servo": [number("kp_nm_per_rad", "kp", 0.0, 1e5, lo_open=True)]}
>>> parse_sections({"servo": {"kp_nm_per_rad": 40}}, schema, "f.toml")
{'servo': {'kp': 40.0}}
>>> try:
...     parse_sections({"servo": {"kp_nm_per_rad": -1}}, schema, "f.toml")
... except ParameterError as exc:
...     print(exc)
f.toml: [servo] kp_nm_per_rad = -1 is out of range; allowed (0, 100000]
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from .errors import ParameterError

#: a field without a default must be given
REQUIRED = object()

#: factors from file units to SI, one place for each
MM = 1e-3
DEG = math.pi / 180.0
MS = 1e-3
N_PER_MM = 1e3  # N/mm -> N/m


@dataclass(frozen=True)
class Field:
    """One key of a section. ``kind``: "number", "int", "bool", "str", "choice", "numbers"
    (a list of ``length`` numbers) or "any" (checked by ``convert``)."""

    key: str
    attr: str
    kind: str = "number"
    factor: float = 1.0
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    default: Any = REQUIRED
    choices: tuple = ()
    length: int | None = None
    convert: Callable[[str, Any], Any] | None = None  # (name for messages, raw) -> value
    doc: str = ""

    def range_text(self) -> str:
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{'(' if self.lo_open else '['}{lo}, {hi}]"


def find_field(sections: Mapping[str, Sequence[Field]], section: str, key: str,
               where: str) -> Field:
    """The field of ``[section] key`` in a file's schema (``where`` names the file)."""
    for fld in sections.get(section, ()):
        if fld.key == key:
            return fld
    raise KeyError(f"{where} has no [{section}] {key}")


def in_file_unit(fld: Field, si_value: Any = REQUIRED) -> Field:
    """``fld`` for another schema that keeps the value in the file's unit (a scenario's
    ``k_i_n_per_mm``): the same key, kind and range, no conversion, filled into an attribute
    named as the key; ``si_value`` (a parameter set's value) becomes its default in the file
    unit. Scenario, study and FMU schemas take a parameter's unit and range from its file so.

    >>> f = in_file_unit(number("k_i_n_per_mm", "k_i", 0.0, 1e6, N_PER_MM, True), 15e3)
    >>> f.key, f.attr, f.factor, f.default, f.range_text()
    ('k_i_n_per_mm', 'k_i_n_per_mm', 1.0, 15.0, '(0, 1e+06]')
    """
    default = si_value if si_value is REQUIRED else si_value / fld.factor
    return replace(fld, attr=fld.key, factor=1.0, default=default)


def in_si(fld: Field, key: str) -> Field:
    """``fld`` for a schema that takes the value in SI under another ``key`` (a study's
    ``sample_period_s`` for the file's ``sample_period_ms``): the range converted, no default.

    >>> in_si(number("sample_period_ms", "sample_period", 0.0, 1000.0, MS, True),
    ...       "sample_period_s").range_text()
    '(0, 1]'
    """
    lo = None if fld.lo is None else fld.lo * fld.factor
    hi = None if fld.hi is None else fld.hi * fld.factor
    return replace(fld, key=key, attr=key, factor=1.0, lo=lo, hi=hi, default=REQUIRED)


def number(key: str, attr: str | None = None, lo: float | None = None, hi: float | None = None,
           factor: float = 1.0, lo_open: bool = False, default: Any = REQUIRED,
           doc: str = "") -> Field:
    return Field(key, attr or key, "number", factor, lo, hi, lo_open, default, doc=doc)


def integer(key: str, attr: str | None = None, lo: float | None = None,
            hi: float | None = None, default: Any = REQUIRED, doc: str = "") -> Field:
    return Field(key, attr or key, "int", 1.0, lo, hi, False, default, doc=doc)


def flag(key: str, attr: str | None = None, default: Any = REQUIRED, doc: str = "") -> Field:
    return Field(key, attr or key, "bool", default=default, doc=doc)


def text(key: str, attr: str | None = None, default: Any = REQUIRED, doc: str = "") -> Field:
    return Field(key, attr or key, "str", default=default, doc=doc)


def choice(key: str, choices: Sequence[str], attr: str | None = None,
           default: Any = REQUIRED, doc: str = "") -> Field:
    return Field(key, attr or key, "choice", default=default, choices=tuple(choices), doc=doc)


def numbers(key: str, length: int, attr: str | None = None, lo: float | None = None,
            hi: float | None = None, factor: float = 1.0, default: Any = REQUIRED,
            doc: str = "") -> Field:
    return Field(key, attr or key, "numbers", factor, lo, hi, False, default, length=length,
                 doc=doc)


def custom(key: str, convert: Callable[[str, Any], Any], attr: str | None = None,
           default: Any = REQUIRED, doc: str = "") -> Field:
    return Field(key, attr or key, "any", default=default, convert=convert, doc=doc)


def _number(name: str, fld: Field, raw: Any, error: type[Exception]) -> float:
    # bool is an int in Python; a flag where a number belongs is a typo, not a 1.
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise error(f"{name} = {raw!r} is a {type(raw).__name__}; a number is required")
    v = float(raw)
    lo_ok = fld.lo is None or (v > fld.lo if fld.lo_open else v >= fld.lo)
    if not (math.isfinite(v) and lo_ok and (fld.hi is None or v <= fld.hi)):
        raise error(f"{name} = {raw!r} is out of range; allowed {fld.range_text()}")
    return v


def check_value(name: str, fld: Field, raw: Any, error: type[Exception] = ParameterError):
    """The value of ``raw`` for ``fld`` (SI), or ``error`` naming ``name``, value, allowed."""
    if fld.kind == "number":
        return _number(name, fld, raw, error) * fld.factor
    if fld.kind == "int":
        if isinstance(raw, bool) or not isinstance(raw, int):
            raise error(f"{name} = {raw!r} is a {type(raw).__name__}; an integer is required")
        return int(_number(name, fld, raw, error))
    if fld.kind == "bool":
        if not isinstance(raw, bool):
            raise error(f"{name} = {raw!r} must be true or false")
        return raw
    if fld.kind == "str":
        if not isinstance(raw, str) or not raw:
            raise error(f"{name} = {raw!r} must be a non-empty string")
        return raw
    if fld.kind == "choice":
        if raw not in fld.choices:
            raise error(f"{name} = {raw!r} must be one of {list(fld.choices)}")
        return raw
    if fld.kind == "numbers":
        if not isinstance(raw, list) or len(raw) != fld.length:
            raise error(f"{name} = {raw!r} must be a list of {fld.length} numbers")
        return tuple(_number(name, fld, v, error) * fld.factor for v in raw)
    return fld.convert(name, raw)


def parse_table(table: Any, fields: Sequence[Field], where: str, section: str | None,
                error: type[Exception] = ParameterError, label: str | None = None
                ) -> dict[str, Any]:
    """attr -> value of one table; unknown keys, missing required keys and bad values refused.
    Messages name a key as ``[section] key`` (or ``label key``)."""
    label = label or (f"[{section}]" if section else "")
    if not isinstance(table, Mapping):
        raise error(f"{where}: {label or 'the file'} must be a table, got {table!r}")
    allowed = {f.key for f in fields}
    extra = sorted(set(table) - allowed)
    if extra:
        place = f" in {label}" if label else ""
        raise error(f"{where}: unknown key(s) {extra}{place}; allowed {sorted(allowed)}")
    out = {}
    for fld in fields:
        ref = f"{label} {fld.key}" if label else fld.key
        if fld.key in table:
            out[fld.attr] = check_value(f"{where}: {ref}", fld, table[fld.key], error)
        elif fld.default is REQUIRED:
            raise error(f"{where}: missing key {ref}")
        else:
            out[fld.attr] = fld.default
    return out


def parse_sections(data: Mapping, schema: Mapping[str, Sequence[Field]], where: str,
                   error: type[Exception] = ParameterError, optional: bool = False,
                   extra_top: Sequence[str] = ()) -> dict[str, dict[str, Any]]:
    """section -> (attr -> value) for every section of ``schema``. ``optional``: a missing
    section takes its fields' defaults. ``extra_top``: top-level keys checked elsewhere."""
    unknown = sorted(set(data) - set(schema) - set(extra_top))
    if unknown:
        allowed = sorted([*schema, *extra_top])
        noun = "key(s)" if extra_top else "section(s)"
        raise error(f"{where}: unknown {noun} {unknown}; allowed {allowed}")
    out = {}
    for section, fields in schema.items():
        if section not in data and not optional:
            raise error(f"{where}: missing section [{section}]")
        out[section] = parse_table(data.get(section, {}), fields, where, section, error)
    return out


def read_toml(path: str | Path, error: type[Exception] = ParameterError,
              what: str = "file") -> dict:
    """A TOML file parsed, or one clear line: missing, a directory, unreadable, not UTF-8,
    not TOML."""
    path = Path(path)
    if path.is_dir():
        raise error(f"{what} {path} is a directory, not a file")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"cannot read {what} {path}: {exc.strerror}") from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{what} {path} is not UTF-8 text (byte 0x{raw[exc.start]:02x} at "
                    f"offset {exc.start}); save it as UTF-8") from exc
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from exc
