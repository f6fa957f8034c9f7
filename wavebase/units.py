"""Units of the quantities read from files, honoured or refused through pint.

A reader names the unit it needs (``"m s-1"``, ``"m"``, ``"s"``, ``"degree"``, ``"Pa"``,
``"K"``); :func:`conversion` parses the file's ``units`` attribute with pint and returns the
affine map ``value_needed = scale * value_file + offset`` (an offset only for temperatures),
or raises :class:`~wavebase.errors.WavechainError` naming the file, the variable, the unit
found and the unit needed when the two are not of one dimension (a wind in K, a height in s)
or the unit cannot be read. So a wind in knots is converted to m/s, never read as m/s.

The spellings of the file conventions are mapped before pint reads them: CF and ERA5
exponents (``m s-1``, ``m s**-1``), ERA5's ``Degree true`` for a direction, ``degrees``,
``degrees_true``, ``meters``, and ``1`` / empty for none (then the needed unit is assumed,
as the CF conventions leave it to the variable).
"""

from __future__ import annotations

import functools
import re

from wavebase.errors import WavechainError

__all__ = ["conversion", "parse"]

_ALIASES = {
    "degree true": "degree", "degrees true": "degree", "degree_true": "degree", "degrees_true": "degree",
    "degrees": "degree", "deg": "degree", "meters": "meter", "metres": "meter", "kts": "knot", "kt": "knot",
}


@functools.lru_cache(maxsize=1)
def _registry():
    import pint

    return pint.UnitRegistry()


def _normalise(text: str) -> str:
    t = " ".join(str(text).strip().split())
    t = _ALIASES.get(t.lower(), t)
    # CF / UDUNITS exponents: "m s-1", "m2 s-3", "m s**-1" -> pint's "m s**-1", "m**2 s**-3"
    t = re.sub(r"\*\*", "^", t)
    t = re.sub(r"([A-Za-z_]+)\^?(-?\d+)\b", r"\1**\2", t)
    return t.replace("^", "**")


def parse(text: str):
    """The pint unit of a units string (file conventions allowed, module docstring)."""
    return _registry().Unit(_normalise(text))


@functools.lru_cache(maxsize=256)
def _affine(found: str, needed: str) -> tuple[float, float]:
    reg = _registry()
    zero = reg.Quantity(0.0, parse(found)).to(parse(needed)).magnitude
    one = reg.Quantity(1.0, parse(found)).to(parse(needed)).magnitude
    return float(one - zero), float(zero)


def conversion(units, needed: str, source: str, variable: str) -> tuple[float, float]:
    """(scale, offset) taking values in ``units`` (the file's attribute; None or empty = the
    needed unit) to ``needed``.

    Raises
    ------
    WavechainError
        ``"<source>: <variable> has units '<units>': not a <needed> quantity ..."`` when the
        dimensions differ, or ``"... cannot be read as a unit"`` when pint cannot parse it.
    """
    import pint

    if units is None or str(units).strip() in ("", "1"):
        return 1.0, 0.0
    try:
        return _affine(str(units), needed)
    except pint.DimensionalityError:
        raise WavechainError(f"{source}: {variable} has units {units!r}: not a quantity in {needed} "
                             f"(expected units convertible to {needed})") from None
    except (pint.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AssertionError, TypeError,
            ValueError, AttributeError) as exc:
        raise WavechainError(f"{source}: {variable} has units {units!r}, which cannot be read as a unit "
                             f"(expected {needed}): {exc}") from None
