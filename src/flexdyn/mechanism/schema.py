"""The structure of a mechanism description (TOML), as pydantic models that convert every value to SI.

Each model mirrors one table of the file; unknown keys are refused, quantities (``"4.7 mm"`` or a bare SI
number) become SI floats, coordinates (lists of numbers in the file's ``length_unit``, or quantity strings)
become metres. The loader (:mod:`flexdyn.mechanism.loader`) validates a parsed file with
``Document.model_validate(data, context={"length_scale": ...})`` and turns the errors into
:class:`~flexdyn.errors.InputError` messages; cross-references and geometry are checked afterwards
(:mod:`flexdyn.mechanism.validation`).

Validators raise :class:`pydantic_core.PydanticCustomError` of type ``"flexdyn"`` whose message is already
phrased for people: ``t = 0 mm, must be > 0``.
"""

from __future__ import annotations

import functools
import math
import typing
from typing import Annotated, Any

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictBool,
    StrictStr,
    ValidationInfo,
    model_validator,
)
from pydantic_core import PydanticCustomError

from ..errors import InputError
from ..hinges import PROFILE_TYPES
from ..materials import bare_constant_problem, is_bare
from ..units import to_si
from .parameters import Evaluated, Failed, si_unit

__all__ = [
    "ARRAY_TABLES",
    "CIRCLE_SEGMENTS",
    "FE_HINGE_MODELS",
    "MAX_SEGMENTS",
    "MAX_VERTICES",
    "PRB_HINGE_MODELS",
    "PROFILE_PARAMETERS",
    "RANGES",
    "TABLES",
    "ActuatorEntry",
    "BodyEntry",
    "DampingEntry",
    "Document",
    "HingeEntry",
    "LumpedEntry",
    "LumpedSpringEntry",
    "MaterialEntry",
    "PlateEntry",
    "PointMassEntry",
    "PortEntry",
    "RayleighEntry",
    "SensorEntry",
    "misplaced_keys",
    "show",
]

#: Keys of the file that are arrays of tables (``[[body]]``), with the entry kind used in messages.
ARRAY_TABLES = ("body", "hinge", "port", "sensor", "point_mass", "actuator")
#: The PRB engine's own hinge models, and those whose hinges take their 3x3 compliance from flexdyn's FE hinge
#: model: the values of the top-level ``hinge_model`` (re-exported by the loader as ``HINGE_MODELS`` and
#: ``FE_HINGE_MODELS``).
PRB_HINGE_MODELS = ("prb", "compliance")
FE_HINGE_MODELS = ("fe-plane-stress", "fe-plane-strain", "fe-3d")
#: Keys of the file that are single tables (``[material]``).
TABLES = ("material", "plate", "damping", "lumped")

#: Parameters of each hinge profile type (all lengths), as ``flexdyn.hinges.make_profile`` takes them.
PROFILE_PARAMETERS: dict[str, tuple[str, ...]] = dict(PROFILE_TYPES)

#: Sides of the polygon standing for a circular hole, unless the hole gives ``segments``.
CIRCLE_SEGMENTS = 64
#: The most sides a circular hole may ask for, and the most vertices a polygon (or samples a custom contour) may
#: have: beyond these no drawing of a flexure gains accuracy and the checks and meshes grow without use.
MAX_SEGMENTS = 10_000
MAX_VERTICES = 100_000

#: The magnitudes a quantity of each SI unit may have, as (smallest non-zero, largest), with their wording.
#: They are wide enough for any flexure from MEMS to machine tools, and narrow enough that no product of them
#: overflows a float or makes the eigen-solvers meaningless (a density of 1e-300 kg/m^3 gave f1 = 1e146 Hz).
#: Zero stays allowed wherever the field's own rule allows it; coordinates are bounded only by the largest length.
RANGES: dict[str, tuple[float, float, str]] = {
    "m": (1e-9, 100.0, "1 nm to 100 m"),
    "Pa": (1e3, 1e13, "1 kPa to 10 TPa"),
    "kg/m^3": (0.1, 1e5, "0.1 kg/m^3 to 1e5 kg/m^3"),
    "kg": (1e-12, 1e5, "1 ng to 100 t"),
    "kg m^2": (1e-24, 1e6, "1e-24 kg m^2 to 1e6 kg m^2"),
    "N m/rad": (1e-9, 1e12, "1e-9 N m/rad to 1e12 N m/rad"),
    "N m s/rad": (0.0, 1e12, "up to 1e12 N m s/rad"),
    "N/m": (1e-6, 1e13, "1e-6 N/m to 1e13 N/m"),
    "N s/m": (0.0, 1e12, "up to 1e12 N s/m"),
    "1/s": (0.0, 1e9, "up to 1e9 1/s"),
    "s": (0.0, 1.0, "up to 1 s"),
    "rad": (0.0, 1e4, "up to 1e4 rad"),
}

# No notch hinge is a metre long: a bare number above this was meant in mm (bare numbers are SI).
_LARGEST_HINGE = 1.0


def show(value: Any) -> str:
    """A value as the user wrote it, for messages: strings bare, lists and numbers as in TOML.

    Parameters
    ----------
    value : object
        A value of a parsed TOML file (str, number, bool, list, dict).

    Returns
    -------
    str
        Its TOML spelling (an integral float without its ``.0``).

    Examples
    --------
    >>> show("0 mm"), show(0), show([1, 2.5]), show(True)
    ('0 mm', '0', '[1, 2.5]', 'true')
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Evaluated) and not value.plain:  # an expression: as written, and its value
        return f"'{value}' ({value.si:.6g} {si_unit(value.dims)})"
    if isinstance(value, str):
        return value
    if isinstance(value, list | tuple):
        return "[" + ", ".join(show(v) if not isinstance(v, str) else repr(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {show(v)}" for k, v in value.items()) + "}"
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e16:
        return str(int(value))
    return str(value)


def _fail(message: str):
    raise PydanticCustomError("flexdyn", message)


def _si_scalar(value: Any, unit: str, field: str, *, position: bool = False) -> float:
    """``value`` in the SI unit ``unit``, within :data:`RANGES` (a ``position`` only below the largest length)."""
    if isinstance(value, list | tuple | dict):
        _fail(f"{field} = {show(value)} is not a single quantity (expected a number or a string like "
              f"'1 {unit}')")
    try:
        si = _to_si(value, unit, field)
    except InputError as error:
        _fail(str(error))
    return _in_range(si, value, unit, field, position=position)


def _to_si(value: Any, unit: str, field: str) -> float:
    """:func:`flexdyn.units.to_si` for one value, taking an evaluated expression's value (and reporting a failed
    one's reason); text is converted once per process (the same text, unit and entry give the same value)."""
    if isinstance(value, Evaluated):
        return value.value_in(unit, field)
    if isinstance(value, Failed):
        raise InputError(f"{field} = {str(value)!r}: {value.message}")
    if type(value) is str:
        return _text_to_si(value, unit, field)
    if type(value) in (int, float) and math.isfinite(value):
        return float(value)  # a bare number is SI (what to_si returns for it, without building the unit)
    return float(to_si(value, unit, name=field))


@functools.lru_cache(maxsize=4096)
def _text_to_si(text: str, unit: str, field: str) -> float:
    return float(to_si(text, unit, name=field))


def _leading_number(text: str) -> float | None:
    try:
        return float(text.split()[0])
    except (ValueError, IndexError):
        return None


def _in_range(si: float, raw: Any, unit: str, field: str, *, position: bool = False) -> float:
    if unit not in RANGES or si == 0.0:
        return si
    low, high, words = RANGES[unit]
    # The value in SI, where the user wrote another unit: "1e300 mm is 1e+297 m".
    written = isinstance(raw, str) and not (isinstance(raw, Evaluated) and not raw.plain)
    si_text = f" is {si:.3g} {unit}" if written and _leading_number(raw) != si else ""
    if position and abs(si) > high:
        _fail(f"{field} = {show(raw)}{si_text}: flexdyn takes coordinates within {high:g} {unit} of the origin")
    if not position and not low <= abs(si) <= high:
        _fail(f"{field} = {show(raw)}{si_text}, outside the range flexdyn accepts ({words})")
    return si


def _check_bounds(value: float, raw: Any, field: str, gt=None, ge=None, lt=None, le=None) -> float:
    rules = [(gt, lambda v, b: v > b, "> "), (ge, lambda v, b: v >= b, ">= "),
             (lt, lambda v, b: v < b, "< "), (le, lambda v, b: v <= b, "<= ")]
    for bound, ok, word in rules:
        if bound is not None and not ok(value, bound):
            _fail(f"{field} = {show(raw)}, must be {word}{show(bound)}")
    return value


def quantity(unit: str, *, gt=None, ge=None, lt=None, le=None, bare=None):
    """An annotated float field: a quantity with the dimension of ``unit``, converted to it, with bounds; ``bare``
    (si, written, field) -> a message or None: the unit-slip rule of a value written without a unit."""

    def validate(value: Any, info: ValidationInfo) -> float:
        if bare is not None and is_bare(value):
            try:
                number = _to_si(value, unit, info.field_name)
            except InputError as error:
                _fail(str(error))
            problem = bare(number, value, info.field_name)
            if problem is not None:
                _fail(problem)
        si = _si_scalar(value, unit, info.field_name)
        return _check_bounds(si, value, info.field_name, gt, ge, lt, le)

    return Annotated[float, BeforeValidator(validate)]


def _bare_constant(si: float, raw: Any, field: str) -> str | None:
    """A material constant without a unit that no solid has (:data:`flexdyn.materials.BARE_RANGES`)."""
    return bare_constant_problem(field, si, show(raw) if not isinstance(raw, str) else raw)


def _bare_length(si: float, raw: Any, field: str) -> str | None:
    """A plate or notch dimension without a unit above :data:`_LARGEST_HINGE` (1 m): meant in mm."""
    if abs(si) <= _LARGEST_HINGE:
        return None
    shown = show(raw) if not isinstance(raw, str) else raw.strip()
    return (f"{field} = {shown} means {si:g} m (bare numbers are SI), and no flexure's plate or notch is over "
            f"{_LARGEST_HINGE:g} m; write it with its unit, e.g. '{shown} mm'")


def _length_scale(info: ValidationInfo) -> float:
    return float((info.context or {}).get("length_scale", 1e-3))


def _coordinate(value: Any, scale: float, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        _fail(f"{field} = {show(value)}: a coordinate is a number (in the file's length_unit) or a length "
              "string like '4.7 mm'")
    if isinstance(value, str):
        if _leading_number(value) is not None and len(value.split()) == 1 and not isinstance(value, Evaluated):
            unit = _unit_name(scale)
            _fail(f"{field} = {value!r} is text without a unit: a bare number is in the file's length_unit "
                  f"({unit}): write {value.strip()} without quotes, or '{value.strip()} {unit}'")
        return _si_scalar(value, "m", field, position=True)
    if not math.isfinite(value):
        _fail(f"{field} = {show(value)} is not finite")
    return _in_range(float(value) * scale, value, "m", field, position=True)


def _unit_name(scale: float) -> str:
    """The name of a length unit of ``scale`` m, for messages (the common ones; else its size in m)."""
    names = {"mm": 1e-3, "m": 1.0, "cm": 1e-2, "um": 1e-6, "in": 0.0254, "ft": 0.3048, "mil": 2.54e-5}
    return next((n for n, s in names.items() if math.isclose(s, scale, rel_tol=1e-12)), f"{scale:g} m")


def _point_value(value: Any, scale: float, field: str) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        _fail(f"{field} = {show(value)}, expected a point [x, y]")
    return (_coordinate(value[0], scale, f"{field}[0]" if isinstance(value[0], str) else field),
            _coordinate(value[1], scale, f"{field}[1]" if isinstance(value[1], str) else field))


def _point(value: Any, info: ValidationInfo) -> tuple[float, float]:
    return _point_value(value, _length_scale(info), info.field_name)


def _polygon_value(value: Any, scale: float, field: str) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, list | tuple) or not all(isinstance(p, list | tuple) for p in value):
        _fail(f"{field} = {show(value)}, expected a list of points [[x1, y1], [x2, y2], ...]")
    if len(value) > MAX_VERTICES:
        _fail(f"{field} has {len(value)} vertices, at most {MAX_VERTICES} are accepted")
    points = [_point_value(p, scale, f"{field} vertex {i + 1}") for i, p in enumerate(value)]
    if len(points) > 3 and np.allclose(points[0], points[-1], rtol=0, atol=1e-12):
        points = points[:-1]  # a closing repeat of the first vertex is harmless
    if len(points) < 3:
        _fail(f"{field} has {len(points)} vertices, a polygon needs at least 3")
    return tuple(points)


def _polygon(value: Any, info: ValidationInfo):
    return _polygon_value(value, _length_scale(info), info.field_name)


def _circle_value(value: dict, scale: float, field: str) -> tuple[tuple[float, float], ...]:
    """``{ center = [x, y], radius = r, segments = n }`` as an n-gon of the circle's area."""
    unknown = sorted(set(value) - {"center", "radius", "segments"})
    if unknown:
        _fail(f"{field}: unknown key {unknown[0]!r} of a circular hole (keys: center, radius, segments)")
    if "center" not in value or "radius" not in value:
        _fail(f"{field}: a circular hole needs center = [x, y] and radius")
    cx, cy = _point_value(value["center"], scale, f"{field} center")
    radius = _check_bounds(_coordinate(value["radius"], scale, f"{field} radius"), value["radius"],
                           f"{field} radius", gt=0)
    radius = _in_range(radius, value["radius"], "m", f"{field} radius")
    segments = value.get("segments", CIRCLE_SEGMENTS)
    if isinstance(segments, bool) or not isinstance(segments, int) or segments < 8:
        _fail(f"{field} segments = {show(segments)}, must be an integer >= 8")
    if segments > MAX_SEGMENTS:
        _fail(f"{field} segments = {show(segments)}, must be at most {MAX_SEGMENTS} (a finer polygon changes no "
              "result and only slows the checks and the mesh)")
    step = 2 * math.pi / segments
    # The polygon's circumradius is chosen so that its area is the circle's: mass properties stay exact to
    # O(step^4) instead of O(step^2).
    rho = radius * math.sqrt(step / math.sin(step))
    return tuple((cx + rho * math.cos(k * step), cy + rho * math.sin(k * step)) for k in range(segments))


def _holes(value: Any, info: ValidationInfo):
    if not isinstance(value, list | tuple):
        _fail(f"holes = {show(value)}, expected a list of polygons or circles")
    scale = _length_scale(info)
    return tuple(_circle_value(h, scale, f"hole #{i + 1}") if isinstance(h, dict)
                 else _polygon_value(h, scale, f"hole #{i + 1}") for i, h in enumerate(value))


def _vector_numbers(value: Any, field: str) -> Any:
    """A direction vector whose components are expressions (dimensionless numbers), as numbers."""
    if isinstance(value, list | tuple) and any(isinstance(c, Evaluated | Failed) for c in value):
        try:
            return [_to_si(c, "", field) if isinstance(c, Evaluated | Failed) else c for c in value]
        except InputError as error:
            _fail(str(error))
    return value


def _angle_or_vector(value: Any, field: str) -> float:
    """An angle from +x: "90 deg", a bare number (rad) or a direction vector [x, y]."""
    value = _vector_numbers(value, field)
    angle = _bare_angle(value, field)
    if angle is not None:
        return angle
    if isinstance(value, list | tuple):
        if len(value) != 2 or not all(isinstance(c, int | float) and not isinstance(c, bool) for c in value):
            _fail(f"{field} = {show(value)}, expected an angle ('90 deg', radians) or a direction [x, y]")
        if math.hypot(*value) == 0 or not all(math.isfinite(c) for c in value):
            _fail(f"{field} = {show(value)}, a direction vector must be finite and non-zero")
        return math.atan2(value[1], value[0])
    if isinstance(value, str):
        try:
            angle = _to_si(value, "rad", field)
        except InputError as error:
            if isinstance(value, Evaluated | Failed):
                _fail(str(error))
            _fail(f"{field} = {value!r} is not an angle (write '90 deg', a number in radians, or a direction "
                  "vector [x, y])")
        return _in_range(angle, value, "rad", field)
    return _si_scalar(value, "rad", field)


def _bare_angle(value: Any, field: str) -> float | None:
    """A bare angle (radians), refused beyond one turn (2 pi) as a likely slip for degrees; None for the rest."""
    if isinstance(value, list | tuple) or not is_bare(value):
        return None
    try:
        angle = _to_si(value, "rad", field)
    except InputError as error:
        _fail(str(error))
    if abs(angle) > 2 * math.pi:
        shown = show(value) if not isinstance(value, str) else value.strip()
        _fail(f"{field} = {shown} has no unit, so it is {shown} rad = {math.degrees(angle):.6g} deg (bare angles "
              f"are radians); a bare angle beyond one turn (2 pi) is a likely unit slip: for degrees write "
              f"'{shown} deg'")
    return angle if math.isfinite(angle) else _si_scalar(value, "rad", field)


def _axis(value: Any, info: ValidationInfo) -> float:
    return _angle_or_vector(value, info.field_name)


def _direction(value: Any, info: ValidationInfo) -> tuple[float, float]:
    value = _vector_numbers(value, info.field_name)
    if isinstance(value, list | tuple) and len(value) == 2 \
            and all(isinstance(c, int | float) and not isinstance(c, bool) for c in value):
        norm = math.hypot(*value)
        if norm == 0 or not math.isfinite(norm):
            _fail(f"{info.field_name} = {show(value)}, a direction vector must be finite and non-zero")
        return (value[0] / norm, value[1] / norm)
    angle = _angle_or_vector(value, info.field_name)
    return (math.cos(angle), math.sin(angle))


def _name(value: Any, info: ValidationInfo) -> str:
    if not isinstance(value, str):
        _fail(f"{info.field_name} = {show(value)}, expected a text string")
    if not value.strip():
        _fail(f"{info.field_name} is empty")
    return value


def _between(value: Any, info: ValidationInfo) -> tuple[str, str]:
    if not isinstance(value, list | tuple) or len(value) != 2 or not all(isinstance(v, str) for v in value):
        shown = f'"{value}"' if isinstance(value, str) else show(value)
        _fail(f"between = {shown}, expected the names of two bodies [\"a\", \"b\"]")
    if value[0] == value[1]:
        _fail(f"between = {show(value)}, a hinge joins two different bodies")
    return (value[0], value[1])


def _modal(value: Any, info: ValidationInfo) -> tuple[float, ...]:
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list | tuple) or not value:
        shown = f'"{value}"' if isinstance(value, str) else show(value)
        _fail(f"modal = {shown}, expected a list of damping ratios like [0.0088]")
    ratios = []
    for i, z in enumerate(value):
        ratio = _si_scalar(z, "", f"modal ratio #{i + 1}")
        if not 0.0 <= ratio < 1.0:
            _fail(f"modal ratio #{i + 1} = {show(z)}, must be in [0, 1) (a damping ratio, not a percentage)")
        ratios.append(ratio)
    return tuple(ratios)


Name = Annotated[str, BeforeValidator(_name)]
Point = Annotated[tuple[float, float], BeforeValidator(_point)]
Polygon = Annotated[tuple[tuple[float, float], ...], BeforeValidator(_polygon)]
Holes = Annotated[tuple[tuple[tuple[float, float], ...], ...], BeforeValidator(_holes)]
Angle = Annotated[float, BeforeValidator(_axis)]
Direction = Annotated[tuple[float, float], BeforeValidator(_direction)]


class _Entry(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)


class MaterialEntry(_Entry):
    """``[material]``: a preset by ``name``, optionally with overrides, or a full custom material.

    Parameters
    ----------
    name : str, optional
        A preset of :data:`flexdyn.materials.PRESETS` (or an alias), or the name of a custom material.
    E : float, optional
        Young's modulus, Pa.
    nu : float, optional
        Poisson's ratio, in (-1, 0.5).
    rho : float, optional
        Density, kg/m^3.
    yield_strength : float, optional
        0.2 % proof stress, Pa.
    source : str, optional
        Where the values come from.
    """

    name: Name | None = None
    E: quantity("Pa", gt=0, bare=_bare_constant) | None = None
    nu: quantity("", gt=-1, lt=0.5) | None = None
    rho: quantity("kg/m^3", gt=0, bare=_bare_constant) | None = None
    yield_strength: quantity("Pa", gt=0, bare=_bare_constant) | None = None
    source: StrictStr | None = None


class PlateEntry(_Entry):
    """``[plate]``: the thickness of the monolithic part along z, which is every hinge's width b.

    Parameters
    ----------
    thickness : float
        Plate thickness, m, > 0.
    """

    thickness: quantity("m", gt=0, bare=_bare_length)


class BodyEntry(_Entry):
    """``[[body]]``: a rigid link drawn as an ``outline`` (with ``holes``), lumped, or both.

    Parameters
    ----------
    name : str
        Unique among the bodies.
    fixed : bool
        Clamped to ground.
    outline : tuple of (float, float), optional
        Outer boundary polygon, m (the file's coordinates times its ``length_unit``).
    holes : tuple of polygons
        Inner boundaries (a polygon, or a circle ``{center, radius, segments}`` made a polygon), m.
    mass : float, optional
        Mass given instead of (or overriding) the drawn one, kg.
    inertia : float, optional
        Moment of inertia about the centroid, about z, kg m^2.
    centroid : tuple (float, float), optional
        Centre of mass, m.
    """

    name: Name
    fixed: StrictBool = False
    outline: Polygon | None = None
    holes: Holes = ()
    mass: quantity("kg", ge=0) | None = None
    inertia: quantity("kg m^2", ge=0) | None = None
    centroid: Point | None = None

    @model_validator(mode="after")
    def _lumped_needs_mass(self):
        if self.holes and self.outline is None:
            _fail("holes are given without an outline")
        if self.outline is None and not self.fixed:
            missing = [k for k in ("mass", "inertia", "centroid") if getattr(self, k) is None]
            if missing:
                _fail("a moving body without an outline needs mass, inertia and centroid; missing: "
                      + ", ".join(missing))
        return self


def _custom_samples(raw: Any) -> tuple[np.ndarray, np.ndarray]:
    """``h = [[x1, h1], [x2, h2], ...]``: thickness samples of a custom contour, x from the neck centre."""
    if not isinstance(raw, list | tuple) or len(raw) < 2 \
            or not all(isinstance(p, list | tuple) and len(p) == 2 for p in raw):
        _fail(f"h = {show(raw)}, expected a list of at least 2 pairs [x, h] (x from the neck centre, h the "
              "thickness there; lengths as quantities like '1 mm' or SI numbers)")
    if len(raw) > MAX_VERTICES:
        _fail(f"h has {len(raw)} samples, at most {MAX_VERTICES} are accepted")
    xs = [_si_scalar(p[0], "m", f"h #{i + 1} x", position=True) for i, p in enumerate(raw)]
    hs = [_check_bounds(_si_scalar(p[1], "m", f"h #{i + 1} h"), p[1], f"h #{i + 1} h", gt=0)
          for i, p in enumerate(raw)]
    slip = next((_bare_length(h, p[1], f"h #{i + 1} h") for i, (p, h) in enumerate(zip(raw, hs, strict=True))
                 if is_bare(p[1]) and h > _LARGEST_HINGE), None)
    if slip is not None:
        _fail(slip)
    return (np.array(xs), np.array(hs))


def _profile(value: Any, info: ValidationInfo) -> dict[str, Any]:
    """Check a profile table's type and parameters; returns {"type": ..., params in SI}."""
    if not isinstance(value, dict):
        _fail(f"profile = {show(value)}, expected a table like {{ type = \"circular\", R = \"4.7 mm\", "
              "t = \"0.6 mm\" }")
    if "type" not in value:
        _fail("profile has no type (one of " + ", ".join(PROFILE_PARAMETERS) + ")")
    kind = value["type"]
    if kind not in PROFILE_PARAMETERS:
        _fail(f"profile type = {show(kind)}, must be one of " + ", ".join(PROFILE_PARAMETERS))
    expected = PROFILE_PARAMETERS[kind]
    unknown = [k for k in value if k != "type" and k not in expected]
    if unknown:
        _fail(f"profile type {kind} has no parameter {', '.join(unknown)} (its parameters: "
              + ", ".join(expected) + ")")
    missing = [k for k in expected if k not in value]
    if missing:
        _fail(f"profile type {kind} needs " + ", ".join(missing))
    params: dict[str, Any] = {}
    for key in expected:
        raw = value[key]
        if kind == "custom" and key == "h":
            params[key] = _custom_samples(raw)
        else:
            params[key] = _check_bounds(_si_scalar(raw, "m", key), raw, key, gt=0)
            if is_bare(raw) and params[key] > _LARGEST_HINGE:
                shown = show(raw) if not isinstance(raw, str) else raw.strip()
                _fail(f"{key} = {shown} means {shown} m (bare numbers are SI); write it with its unit, "
                      f"e.g. '{shown} mm'")
    return {"type": kind, **params}


class HingeEntry(_Entry):
    """``[[hinge]]``: a notch hinge between two bodies, by ``profile`` (geometry) and/or ``stiffness``.

    Parameters
    ----------
    name : str
        Unique among the hinges.
    between : tuple of two str, optional
        The bodies it joins (in any order; the loader orders them).
    at : tuple (float, float), optional
        Centre of the neck, m.
    axis : float
        Direction of the hinge's length from +x, rad (``"90 deg"`` in the file).
    profile : dict, optional
        ``{"type": ..., parameter: SI value}`` as :func:`flexdyn.hinges.make_profile` takes it, lengths in m.
    model : str, optional
        The stiffness model (:data:`flexdyn.hinges.MODELS`).
    stiffness : float, optional
        Rotational stiffness given directly, N m/rad.
    damping : float
        Viscous rotational damper in parallel, N m s/rad.
    """

    name: Name
    between: Annotated[tuple[str, str], BeforeValidator(_between)] | None = None
    at: Point | None = None
    axis: Angle = 0.0
    profile: Annotated[dict[str, Any], BeforeValidator(_profile)] | None = None
    model: StrictStr | None = None
    stiffness: quantity("N m/rad", gt=0) | None = None
    damping: quantity("N m s/rad", ge=0) = 0.0

    @model_validator(mode="after")
    def _profile_or_stiffness(self):
        if self.profile is None and self.stiffness is None:
            _fail("a hinge needs a profile (its geometry) or a stiffness (e.g. stiffness = \"2.0 N m/rad\")")
        return self


class PortEntry(_Entry):
    """``[[port]]``: a point and direction on a body where force goes in or motion is read.

    Parameters
    ----------
    name : str
        Unique among the ports.
    body : str
        The body it is on.
    at : tuple (float, float)
        The point, m.
    direction : tuple (float, float)
        Its direction (normalised to a unit vector).
    """

    name: Name
    body: Name
    at: Point
    direction: Direction


class SensorEntry(_Entry):
    """``[[sensor]]``: a transducer of some mass mounted at a port (an accelerometer).

    Parameters
    ----------
    name : str
        Unique among the sensors.
    port : str
        The port it is mounted at.
    mass : float
        Its mass, kg.
    """

    name: Name
    port: Name
    mass: quantity("kg", ge=0)


class PointMassEntry(_Entry):
    """``[[point_mass]]``: an added mass on a body (a screw, a mirror, a clamp).

    Parameters
    ----------
    name : str
        Unique among the point masses.
    body : str
        The body it is on.
    at : tuple (float, float)
        Its centre, m.
    mass : float
        Its mass, kg, > 0.
    inertia : float
        Its moment of inertia about its centre, kg m^2.
    """

    name: Name
    body: Name
    at: Point
    mass: quantity("kg", gt=0)
    inertia: quantity("kg m^2", ge=0) = 0.0


class ActuatorEntry(_Entry):
    """``[[actuator]]``: a linear actuator (piezo stack) at a port, along its direction, reacting on ground.

    Parameters
    ----------
    name : str
        Unique among the actuators.
    port : str
        The port it drives.
    stiffness : float
        Axial stiffness, N/m.
    moving_mass : float
        Effective mass moving with the port, kg.
    damping : float
        Axial viscous damping, N s/m.
    """

    name: Name
    port: Name
    stiffness: quantity("N/m", gt=0)
    moving_mass: quantity("kg", ge=0) = 0.0
    damping: quantity("N s/m", ge=0) = 0.0


class RayleighEntry(_Entry):
    """``rayleigh = { alpha = ..., beta = ... }``: C = alpha M + beta K.

    Parameters
    ----------
    alpha : float
        Mass-proportional coefficient, 1/s.
    beta : float
        Stiffness-proportional coefficient, s.
    """

    alpha: quantity("1/s", ge=0) = 0.0
    beta: quantity("s", ge=0) = 0.0


class DampingEntry(_Entry):
    """``[damping]``: modal ratios or Rayleigh coefficients (hinge and actuator dampers add to either).

    Parameters
    ----------
    modal : tuple of float, optional
        Damping ratios of the first modes (the last applies to all higher modes).
    rayleigh : RayleighEntry, optional
        Rayleigh coefficients; not with ``modal``.
    """

    modal: Annotated[tuple[float, ...], BeforeValidator(_modal)] | None = None
    rayleigh: RayleighEntry | None = None

    @model_validator(mode="after")
    def _one_kind(self):
        if self.modal is not None and self.rayleigh is not None:
            _fail("give modal or rayleigh damping, not both")
        return self


class LumpedSpringEntry(_Entry):
    """One term of K_eq = sum c_i K_i.

    Parameters
    ----------
    hinge : str
        The hinge whose stiffness K_i (N m/rad) the term takes.
    coefficient : float
        c_i (dimensionless), > 0.
    """

    hinge: Name
    coefficient: quantity("", gt=0, le=1e12)


class LumpedEntry(_Entry):
    """``[lumped]``: a one-coordinate model given as numbers.

    Parameters
    ----------
    coordinate : str
        What the coordinate is called.
    inertia : float
        Equivalent inertia J_eq, kg m^2.
    springs : list of LumpedSpringEntry
        The terms of K_eq, at least one.
    """

    coordinate: Name = "q"
    inertia: quantity("kg m^2", gt=0)
    springs: list[LumpedSpringEntry] = Field(min_length=1)


def _hinge_model(value: Any, info: ValidationInfo) -> str:
    if value in PRB_HINGE_MODELS + FE_HINGE_MODELS:
        return value
    _fail(f"{info.field_name} = {show(value)}, must be one of " + " or ".join(map(repr, PRB_HINGE_MODELS))
          + ", or an FE hinge model: " + ", ".join(map(repr, FE_HINGE_MODELS)))


def _material_shorthand(value: Any) -> Any:
    return {"name": value} if isinstance(value, str) else value


class Document(_Entry):
    """The whole file: its top-level keys and tables, converted to SI.

    Parameters
    ----------
    name : str, optional
        The mechanism's name (default: the file's stem).
    description : str
        Free text.
    length_unit : str
        The unit of the file's bare coordinates ("mm" by default).
    hinge_model : {"prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d"}
        Default hinge model of the PRB engine (the ``fe-*`` ones: PRB whose hinges take their 3x3 compliance
        from flexdyn's FE hinge model).
    parameters : dict, optional
        ``[parameters]``: named quantities the file's expressions use (:mod:`flexdyn.mechanism.parameters`);
        the loader evaluates them before validating, so a validated document has them only as written.
    material : MaterialEntry
        ``[material]`` (or ``material = "NAME"``).
    plate : PlateEntry
        ``[plate]``.
    body : list of BodyEntry
        ``[[body]]`` entries.
    hinge : list of HingeEntry
        ``[[hinge]]`` entries.
    port : list of PortEntry
        ``[[port]]`` entries.
    sensor : list of SensorEntry
        ``[[sensor]]`` entries.
    point_mass : list of PointMassEntry
        ``[[point_mass]]`` entries.
    actuator : list of ActuatorEntry
        ``[[actuator]]`` entries.
    damping : DampingEntry
        ``[damping]``.
    lumped : LumpedEntry, optional
        ``[lumped]``, for a one-coordinate description.
    """

    name: Name | None = None
    description: StrictStr = ""
    length_unit: StrictStr = "mm"
    hinge_model: Annotated[str, BeforeValidator(_hinge_model)] = "prb"
    parameters: dict[str, Any] | None = None
    material: Annotated[MaterialEntry, BeforeValidator(_material_shorthand)]
    plate: PlateEntry
    body: list[BodyEntry] = []
    hinge: list[HingeEntry] = []
    port: list[PortEntry] = []
    sensor: list[SensorEntry] = []
    point_mass: list[PointMassEntry] = []
    actuator: list[ActuatorEntry] = []
    damping: DampingEntry = DampingEntry()
    lumped: LumpedEntry | None = None


def _entry_model(annotation: Any) -> type[BaseModel] | None:
    """The entry model in a field's annotation (``list[BodyEntry]``, ``Annotated[MaterialEntry, ...]``)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _entry_model(arg)
        if found is not None:
            return found
    return None


def misplaced_keys(data: Any) -> list[str]:
    """Top-level keys that TOML put into a table because they were written after its header.

    In TOML every key after a ``[table]`` (or ``[[table]]``) header belongs to that table, so a file that opens
    with ``[parameters]`` and then says ``material = "Al 7075-T6"`` has a parameter called ``material``. A key
    that is one of :class:`Document`'s top-level keys and that the table does not take (every key, for
    ``[parameters]``) is reported once, with the fix.

    Parameters
    ----------
    data : mapping
        The parsed file (the dict ``tomllib`` gives).

    Returns
    -------
    list of str
        One message per misplaced key (empty when there is none).

    Examples
    --------
    >>> misplaced_keys({"parameters": {"t": "0.5 mm", "material": "Al 7075-T6"}})[0][:48]
    "'material' is a top-level key, but it sits in [p"
    """
    if not isinstance(data, dict):
        return []
    top = set(Document.model_fields) - {"parameters"}
    messages = []
    for key, value in data.items():
        field = Document.model_fields.get(key)
        if field is None:
            continue  # an unknown table: the schema names it
        model = _entry_model(field.annotation)
        allowed = set(model.model_fields) if model is not None else set()
        header = f"[[{key}]]" if key in ARRAY_TABLES else f"[{key}]"
        entries = [(header, value)] if isinstance(value, dict) else []
        if key in ARRAY_TABLES and isinstance(value, list):
            entries = [(f"{header} #{i + 1}", v) for i, v in enumerate(value) if isinstance(v, dict)]
        for number, (where, entry) in enumerate(entries, 1):
            for k in entry:
                if k not in top or k in allowed:
                    continue
                if allowed and (k in data or number < len(entries)):  # the file has it, or it is mid-array
                    named = entry.get("name") if isinstance(entry.get("name"), str) else None
                    messages.append(_per_entry_key(k, f"{key} {named!r} ({where})" if named else where, header,
                                                   allowed))
                else:
                    messages.append(f"{k!r} is a top-level key, but it sits in {where}: in TOML every key after a "
                                    f"[table] header belongs to that table; move {header} below the top-level keys")
    return messages


#: What to do instead of giving an entry its own value of a top-level key.
_PER_ENTRY = {
    "material": "a part is cut from one plate of one material (the top-level material, for every body); for a body "
                "of another material, or with parts added, give its mass, inertia and centroid in its [[body]] (they "
                "replace the values drawn from its outline) or add a [[point_mass]] on it",
    "hinge_model": "the top-level hinge_model is the model of every hinge; a hinge's own stiffness model is its "
                   "model key (flexdyn.hinges.MODELS)",
    "length_unit": "one length_unit holds for the whole file; write this entry's coordinates as lengths with their "
                   "unit ('3.1 in')",
}


def _per_entry_key(key: str, where: str, header: str, allowed: set[str]) -> str:
    """A top-level key given to one entry (an array entry that is not the last, or a key the file has already):
    the entry's own value was meant, and the entry has no such key."""
    keys = f"the keys of {header} are: {', '.join(sorted(allowed))}"
    rule = _PER_ENTRY.get(key, keys) if header.startswith("[[") else keys
    return f"{where} has {key} = ..., a top-level key of the file that {header} does not take: {rule}"
