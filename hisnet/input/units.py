"""The one unit registry of hisnet and the conversion of quantity strings to SI floats.

Quantities in circuit files are strings such as ``"7.07 mm"`` or ``"20 kN/m"``. They are parsed by
pint, checked against the dimension the parameter expects and converted to a plain SI float once,
at load time. Past the loader no code sees a unit.
"""

from __future__ import annotations

import functools
import math
import re

#: SI unit of each dimension name used by parameter declarations, and how to name it to a user.
DIMENSIONS: dict[str, tuple[str, str]] = {
    "dimensionless": ("dimensionless", "a plain number"),
    "length": ("m", "a length"),
    "area": ("m**2", "an area"),
    "volume": ("m**3", "a volume"),
    "mass": ("kg", "a mass"),
    "time": ("s", "a time"),
    "force": ("N", "a force"),
    "moment": ("N*m", "a moment"),
    "pressure": ("Pa", "a pressure"),
    "stiffness": ("N/m", "force/length"),
    "damping": ("N*s/m", "force/velocity"),
    "inertia": ("kg*m**2", "a moment of inertia"),
    "density": ("kg/m**3", "a density"),
    "viscosity": ("Pa*s", "a dynamic viscosity"),
    "flow": ("m**3/s", "a volume flow"),
    "angle": ("rad", "an angle"),
    "velocity": ("m/s", "a velocity"),
    "angular_stiffness": ("N*m/rad", "moment/angle"),
    "frequency": ("Hz", "a frequency"),
    "acceleration": ("m/s**2", "an acceleration"),  # lateral acceleration of handling scenarios
}


@functools.lru_cache(maxsize=1)
def registry():
    """The shared pint registry, created on first use.

    Building pint's registry from its definition files takes 0.2 s; pint can keep the parsed
    definitions in the user's cache folder, which cuts that to 0.02 s from the second run on.
    Where the cache cannot be written the registry is built without it."""
    import pint

    try:
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:  # an unwritable or corrupt cache must not stop a run
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


class QuantityError(ValueError):
    """A quantity string could not be parsed or has the wrong dimension."""

    def __init__(self, message: str, found_dimension: str | None = None):
        self.found_dimension = found_dimension
        super().__init__(message)


def describe_dimension(dimension: str) -> str:
    return DIMENSIONS[dimension][1]


def _name_of_dimensionality(dim) -> str:
    for key, (unit, name) in DIMENSIONS.items():
        if key == "angle":
            continue
        if registry().Quantity(1, unit).dimensionality == dim:
            return name
    return str(dim)


def to_si(value: object, dimension: str) -> float:
    """Convert ``value`` (a string like ``"20 kN/m"`` or a plain number) to an SI float.

    Plain numbers are accepted only for dimensionless parameters, and zero for any dimension
    (``0`` needs no unit). Raises :class:`QuantityError` with a message a user can act on.

    >>> round(to_si("7.07 mm", "length"), 12)
    0.00707
    >>> to_si("20 kN/m", "stiffness")
    20000.0
    """
    si_unit = DIMENSIONS[dimension][0]
    if isinstance(value, bool):
        raise QuantityError(f"expected {describe_dimension(dimension)}, got a boolean")
    if isinstance(value, (int, float)):
        try:
            number = float(value)
        except OverflowError:  # a YAML integer of hundreds of digits
            raise QuantityError(f"the number {str(value)[:20]}... is too large") from None
        if not math.isfinite(number):
            raise QuantityError(f"expected a finite number, got {value!r}")
        if dimension == "dimensionless" or value == 0:
            return number
        raise QuantityError(f"expected {describe_dimension(dimension)} with a unit, got the bare number {value!r}")
    if not isinstance(value, str):
        raise QuantityError(
            f"expected {describe_dimension(dimension)} as a string such as '1.0 {si_unit}', got {type(value).__name__}"
        )
    q = parse(value)
    try:
        out = float(q.to(si_unit).magnitude)
    except Exception:
        found = _name_of_dimensionality(q.dimensionality)
        raise QuantityError(f"expected {describe_dimension(dimension)}, got '{value}' ({found})", found) from None
    if not math.isfinite(out):
        raise QuantityError(f"'{value}' is not a finite number")
    return out


#: a number: ASCII digits with at most one decimal point, an optional exponent of at most three digits
_NUMBER = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]{1,3})?"
#: a unit name (letters, with the micro sign, degree sign and ohm), optionally raised to a small integer power
_FACTOR = r"(?:[A-Za-z_\u00b5\u03bc\u00b0\u2126\u03a9%]+|\(\s*1\s*\))(?:\s*(?:\^|\*\*)\s*[+-]?[0-9]{1,2})?"
_UNIT = rf"\(?\s*{_FACTOR}(?:\s*[*/\u00b7]\s*\(?\s*{_FACTOR}\s*\)?)*\s*\)?"
_QUANTITY = re.compile(rf"\s*(?P<number>{_NUMBER})\s*(?P<unit>{_UNIT})?\s*")
#: longer strings are refused before any parsing (no circuit value needs more)
MAX_LENGTH = 100


def parse(value: str):
    """``value`` as a pint quantity, read strictly: one number, then at most one unit expression,
    nothing left over. ``"2,8 cm"``, ``"2 8 mm"``, ``"m"``, ``"0.6 MPa=1"``, ``"1.5.2 mm"`` and
    ``"9**9**9 m"`` are refused (pint alone would read the first five as other numbers and evaluate
    the last for ever)."""
    if len(value) > MAX_LENGTH:
        raise QuantityError(f"cannot read a {len(value)}-character text as a quantity (at most {MAX_LENGTH})")
    m = _QUANTITY.fullmatch(value)
    if m is None:
        raise QuantityError(f"cannot read '{value}' as a quantity: {_what_is_wrong(value)}")
    number = float(m["number"])
    if not math.isfinite(number):
        raise QuantityError(f"'{value}' is not a finite number")
    ureg = registry()
    unit = m["unit"]
    if not unit:
        return ureg.Quantity(number, "dimensionless")
    try:
        parsed = ureg.parse_units(unit.strip())
    except Exception as exc:  # pint raises several unrelated types for unknown units
        raise QuantityError(
            f"cannot read '{value}' as a quantity: unknown unit '{unit.strip()}' ({exc.__class__.__name__})"
        ) from None
    return ureg.Quantity(number, parsed)


def _what_is_wrong(value: str) -> str:
    """Why a text is not one number followed by one unit, in words a user can act on."""
    text = value.strip()
    if not text:
        return "it is empty"
    if "," in text:
        return "a comma is not a decimal point (write 2.8, not 2,8; one number per value)"
    head = re.match(_NUMBER, text)
    if head is None:
        return "it must start with a number in ASCII digits (write e.g. 1 m, not m)"
    rest = text[head.end() :].strip() if head else text
    if rest[:1].isdigit() or rest[:1] == ".":
        return f"one number only, then its unit; '{rest}' follows the number {head.group(0)}"
    return f"'{rest}' after the number {head.group(0)} is not a unit expression (e.g. kN/m, kg*m^2)"


def example_unit(dimension: str) -> str:
    """A unit a user would write for ``dimension`` (for hints)."""
    return {
        "length": "mm",
        "area": "mm^2",
        "volume": "ml",
        "mass": "kg",
        "time": "s",
        "force": "kN",
        "moment": "kN*m",
        "pressure": "MPa",
        "stiffness": "kN/m",
        "damping": "N*s/m",
        "inertia": "kg*m^2",
        "density": "kg/m^3",
        "viscosity": "Pa*s",
        "flow": "l/min",
        "angle": "deg",
        "velocity": "m/s",
        "angular_stiffness": "kN*m/rad",
        "frequency": "Hz",
        "acceleration": "g_n",
        "dimensionless": "",
    }[dimension]


def unit_factor(from_unit: str, to_unit: str) -> float:
    """Factor that converts a value in ``from_unit`` to ``to_unit`` (multiplicative units only).

    >>> round(unit_factor("m^3/s", "l/min"), 6)
    60000.0
    """
    if from_unit == to_unit:
        return 1.0
    ureg = registry()
    try:
        return float(ureg.Quantity(1.0, from_unit).to(to_unit).magnitude)
    except Exception as exc:  # pint raises several types for unknown or incompatible units
        raise ValueError(f"cannot convert {from_unit} to {to_unit}: {exc}") from None
