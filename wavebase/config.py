"""Strict, typed configuration from TOML tables.

Every case file section maps onto a frozen dataclass. ``from_mapping`` builds one from a
dict, refusing unknown keys (naming the key and listing the valid ones) and wrong types,
so a typo in a case file is an error rather than a silently ignored setting. ``positive`` and
``choice`` are the range checks every package shares, so a bad value reads the same wherever
it is given.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, Mapping, TypeVar

from wavebase.errors import ConfigError

T = TypeVar("T")


def positive(name: str, value: Any, units: str = "-", allow_zero: bool = False) -> float:
    """Return ``value`` as a float after checking that it is finite and > 0 (>= 0 with
    ``allow_zero``).

    Parameters
    ----------
    name : str
        The parameter as the user gave it, e.g. ``"[tank].length"`` or ``"dt"``.
    value
        Anything ``float()`` accepts (a number, a numpy scalar).
    units : str
        Units of ``value`` for the message, e.g. ``"m"``; ``"-"`` for a ratio.
    allow_zero : bool
        Accept 0 (a setting where 0 means "choose it for me" or "none").

    Raises
    ------
    ConfigError
        Naming the parameter, the units and the value received.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}: expected a number in {units}, got {value!r}") from None
    if not (math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)):
        what = "non-negative" if allow_zero else "positive"
        raise ConfigError(f"{name}: expected a {what} finite number in {units}, got {value!r}")
    return v


def within(name: str, value: Any, low: float, high: float, expected: str, low_open: bool = False) -> float:
    """Return ``value`` as a float after checking that it is a number in ``[low, high]``
    (``(low, high]`` with ``low_open``).

    Raises
    ------
    ConfigError
        ``"{name}: expected {expected}, got {value!r}"``; ``expected`` says what the setting
        is and its range in the user's words, e.g. ``"an air density in kg/m3 between 0.5 and 2"``.
    """
    ok = isinstance(value, (int, float)) and (low < value if low_open else low <= value) and value <= high
    if not ok:
        raise ConfigError(f"{name}: expected {expected}, got {value!r}")
    return float(value)


def choice(name: str, value: Any, allowed: typing.Iterable[str]) -> str:
    """Return ``value`` after checking that it is one of ``allowed`` (exact match).

    Raises
    ------
    ConfigError
        ``"<name>: expected one of a, b, c, got 'x'"``.
    """
    allowed = tuple(allowed)
    if value not in allowed:
        raise ConfigError(f"{name}: expected one of {', '.join(map(str, allowed))}, got {value!r}")
    return value


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file, turning a missing file or a syntax error into a ConfigError."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: case file not found")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})") from None


def _check_type(value: Any, annotation: Any, where: str) -> Any:
    """Check/convert ``value`` against a simple annotation (float, int, str, bool, tuples,
    lists, Optional, nested dataclasses). Ints are accepted where floats are expected."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if annotation is Any:
        return value
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _check_type(value, arg, where)
            except ConfigError as exc:
                errors.append(str(exc))
        raise ConfigError(errors[0] if errors else f"{where}: unexpected value {value!r}")
    if dataclasses.is_dataclass(annotation):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a table, got {value!r}")
        return from_mapping(annotation, value, where)
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise ConfigError(f"{where}: expected {len(args)} values, got {len(value)}")
            items = [_check_type(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(value, args))]
        else:
            item_type = args[0] if args else Any
            items = [_check_type(v, item_type, f"{where}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict or annotation is dict:
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a table, got {value!r}")
        return dict(value)
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    return value


def from_mapping(cls: type[T], data: Mapping[str, Any], where: str = "") -> T:
    """Build dataclass ``cls`` from ``data``; unknown keys and bad types raise ConfigError.

    ``where`` is the table path used in messages, e.g. ``"case.toml [physics]"``.
    Missing keys take the dataclass defaults; a missing key without default is an error.
    ``__post_init__`` of the dataclass may raise ConfigError for range checks.
    """
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(data) - set(fields))
    label = where or cls.__name__
    if unknown:
        raise ConfigError(
            f"{label}: unknown key(s) {', '.join(unknown)}; valid keys are {', '.join(sorted(fields))}"
        )
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, field in fields.items():
        if name in data:
            kwargs[name] = _check_type(data[name], hints.get(name, Any), f"{label}.{name}")
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ConfigError(f"{label}: missing required key {name!r}")
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{label}: {exc}") from None


def to_mapping(obj: Any) -> dict[str, Any]:
    """A dataclass as a plain dict (for writing the resolved case back out)."""
    return dataclasses.asdict(obj)


def dump_toml(data: Mapping[str, Any]) -> str:
    """Write a nested dict of scalars, lists, tables and arrays of tables (lists of dicts,
    written as ``[[name]]`` blocks) as TOML text (no external writer needed for the flat
    cases we produce)."""
    lines: list[str] = []

    def is_array_of_tables(v: Any) -> bool:
        return isinstance(v, (list, tuple)) and bool(v) and all(isinstance(x, Mapping) for x in v)

    def scalar(v: Any) -> str:
        if hasattr(v, "item") and getattr(v, "ndim", None) == 0:
            v = v.item()  # numpy scalar -> Python scalar (repr would give "np.float64(...)")
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(scalar(x) for x in v) + "]"
        if v is None:
            raise ConfigError("TOML has no null: drop the key instead")
        return scalar(str(v))

    def table(prefix: str, d: Mapping[str, Any], header: str = "[{}]") -> None:
        arrays = {k: v for k, v in d.items() if is_array_of_tables(v)}
        simple = {k: v for k, v in d.items() if not isinstance(v, Mapping) and v is not None and k not in arrays}
        nested = {k: v for k, v in d.items() if isinstance(v, Mapping)}
        if prefix:
            lines.append(header.format(prefix))
        for k, v in simple.items():
            lines.append(f"{k} = {scalar(v)}")
        lines.append("")
        for k, v in nested.items():
            table(f"{prefix}.{k}" if prefix else k, v)
        for k, rows in arrays.items():
            for row in rows:
                table(f"{prefix}.{k}" if prefix else k, row, "[[{}]]")

    table("", data)
    return "\n".join(lines).strip() + "\n"


def setting_override(text: str, example: str) -> tuple[str, Any]:
    """One ``--set TABLE.KEY=VALUE`` of a command line as ``(key, value)``: the value is read
    as a TOML value (numbers, booleans, quoted strings, arrays), else kept as a bare string.

    Raises
    ------
    ConfigError
        If ``text`` has no ``=``; the message shows ``example`` (e.g. ``"grid.dx=8000"``).
    """
    if "=" not in text:
        raise ConfigError(f"--set {text}: expected TABLE.KEY=VALUE, e.g. {example}")
    key, raw = text.split("=", 1)
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare string
    return key.strip(), value
