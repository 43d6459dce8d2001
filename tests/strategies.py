"""Hypothesis strategies for fuzzing flexdyn's inputs: mechanism descriptions (TOML) and measurement records.

:func:`descriptions` draws a whole mechanism file as TOML text, with what the generator expects of it:

- ``"valid"``: a ground block and 1 to 4 moving bodies (rectangles or polygons, with holes, possibly lumped),
  chained by notch hinges placed exactly in the gaps between them, with ports, sensors, actuators, point masses,
  damping, a length unit from mm / m / in / um, quantities in mixed units, a preset or custom material, names
  with rich markup and unicode; such a file must load;
- ``"invalid"``: the same with one deliberate defect that breaks a documented rule (a hinge that misses a body,
  t = 0, an unknown key, a wrong type or dimension, a duplicated name, a TOML syntax error, deep nesting, ...);
  such a file must be refused with one clear message (exit status 2);
- ``"either"``: a legal-looking file at the edge of what makes sense (t > 2R, t at a profile's limit, huge or
  tiny values, a BOM, a truncated file): it may load or be refused, but never with a traceback.

:func:`records` draws a measurement file (name and bytes): CSV text with headers and comments, NPY arrays of
various dtypes and shapes, WAV bytes (scipy.io.wavfile.write, then truncated or corrupted) and UFF 58 text,
clean or broken, with the same three expectations.

Both are plain hypothesis strategies: use them with ``@given``, or draw reproducibly with
:func:`for_each_example` (a fixed seed), as ``bench/fuzz.py`` does.
"""

from __future__ import annotations

import io
import json
import math
import re
from dataclasses import dataclass, field

import numpy as np
from hypothesis import strategies as st

__all__ = [
    "KINDS",
    "Description",
    "Outcome",
    "RecordFile",
    "descriptions",
    "for_each_example",
    "names",
    "outcome_problems",
    "records",
    "run_command",
    "to_toml",
    "valid_descriptions",
]

#: Metres per length unit of the file's coordinates.
LENGTH_UNITS = {"mm": 1e-3, "m": 1.0, "in": 0.0254, "um": 1e-6}
#: Unit strings a length quantity may be written in, with metres per unit.
_LENGTH_WORDS = {"mm": 1e-3, "m": 1.0, "um": 1e-6, "in": 0.0254, "cm": 1e-2}
# Exact names and unambiguous aliases; a generic word ("steel", "titanium") is refused as ambiguous.
_PRESETS = ("AISI 1045", "Al 7075-T6", "Ti-6Al-4V", "50CrV4 spring steel", "CuBe2 (C17200)", "c45", "7075",
            "ti6al4v", "aisi-1045")
_MODELS = {
    "circular": ("quadrature", "lobontiu", "paros-weisbord", "paros-weisbord-simplified", "wu-zhou"),
    "elliptical": ("quadrature", "lobontiu"), "corner-filleted": ("quadrature", "lobontiu"),
    "leaf": ("quadrature", "lobontiu"), "parabolic": ("quadrature",), "hyperbolic": ("quadrature",),
    "custom": ("quadrature",),
}


@dataclass(frozen=True)
class Description:
    """A drawn mechanism file: its TOML ``text``, what the generator expects and why."""

    text: str
    expect: str  # "valid", "invalid" or "either"
    why: str
    ports: tuple[str, ...] = ()
    drawn: bool = True  # every body has an outline and every hinge a profile: the FE model can mesh it
    lumped: bool = False


@dataclass(frozen=True)
class RecordFile:
    """A drawn measurement file: its ``name`` (the suffix picks the reader), ``data`` bytes and expectation."""

    name: str
    data: bytes = field(repr=False)
    expect: str
    why: str


# ----------------------------------------------------------------------------------------------- TOML text
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(key: str) -> str:
    return key if _BARE_KEY.match(key) else _string(key)


def _string(text: str) -> str:
    # JSON's escapes are TOML's (\" \\ \n \t \uXXXX), and non-ASCII stays as written; JSON leaves DEL (U+007F)
    # bare, which TOML forbids in a string
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, _Raw):
        return value.text
    raise TypeError(f"cannot write {value!r} as TOML")


@dataclass(frozen=True)
class _Raw:
    """TOML text written as is (for values no Python object spells, such as deep nesting)."""

    text: str


def to_toml(doc: dict) -> str:
    """TOML text of ``doc``: top-level values, then tables, then arrays of tables (``[[body]]``).

    A dict value becomes a ``[table]`` (its own dict values inline), a list of dicts an array of tables.
    """
    lines, tables, arrays = [], [], []
    for key, value in doc.items():
        if isinstance(value, dict):
            tables.append((key, value))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            arrays.append((key, value))
        else:
            lines.append(f"{_key(key)} = {_value(value)}")
    for key, table in tables:
        lines += ["", f"[{_key(key)}]"] + [f"{_key(k)} = {_value(v)}" for k, v in table.items()]
    for key, entries in arrays:
        for entry in entries:
            lines += ["", f"[[{_key(key)}]]"] + [f"{_key(k)} = {_value(v)}" for k, v in entry.items()]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------------- names
_MARKUP_NAMES = ("[/]", "[bold]x", "[red]lever[/red]", "[link=http://x]y", "[", "]", "[/bold]", "x[/]y",
                 "\\[bold]", "[#ff0000]", ":smile:", "%s", "{0}", "<b>x</b>")
_UNICODE_NAMES = ("Hébel", "杠杆", "рычаг", "ü", "Ω-stage", "e\u0301", "🦾", "tab\tname", "a b", "\"quoted\"",
                  "back\\slash", "ℌ", "x" * 40, "naïve café")


@st.composite
def names(draw, prefix: str = "n") -> str:
    """A non-empty name: plain, with rich markup, or unicode (all legal in a description)."""
    kind = draw(st.sampled_from(["plain", "plain", "markup", "unicode", "text"]))
    if kind == "plain":
        return f"{prefix}{draw(st.integers(0, 99))}"
    if kind == "markup":
        return draw(st.sampled_from(_MARKUP_NAMES))
    if kind == "unicode":
        return draw(st.sampled_from(_UNICODE_NAMES))
    text = draw(st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), min_size=1, max_size=8))
    return text if text.strip() else f"{prefix}{text!r}"


def _unique_names(draw, count: int, prefix: str) -> list[str]:
    return draw(st.lists(names(prefix), min_size=count, max_size=count, unique=True))


# ------------------------------------------------------------------------------------------------- numbers
def _quantity(draw, si: float, unit: str, words: dict[str, float] | None = None):
    """``si`` as the file may write it: a bare SI number or a string in one of ``words`` (unit -> SI factor)."""
    words = words or {unit: 1.0}
    choice = draw(st.sampled_from(["bare", *words]))
    if choice == "bare":
        return float(si)
    return f"{si / words[choice]!r} {choice}"


def _amount(draw, high: float) -> float:
    """0 (one time in five) or a value in [high / 1000, high]: no sub-normal masses the loader rightly refuses."""
    return 0.0 if draw(st.integers(0, 4)) == 0 else draw(st.floats(high / 1000, high))


def _length(draw, si: float):
    return _quantity(draw, si, "m", _LENGTH_WORDS)


def _mass(draw, si: float):
    return _quantity(draw, si, "kg", {"kg": 1.0, "g": 1e-3, "mg": 1e-6})


def _coordinate(draw, value_m: float, scale: float, unit: str):
    if draw(st.integers(0, 9)) == 0:
        return f"{value_m / 1e-3!r} mm"
    return float(value_m / scale)


# ------------------------------------------------------------------------------------------------ profiles
@st.composite
def _profile(draw) -> tuple[dict, float, float]:
    """A valid profile in SI: (its SI parameters with type, length l, end height)."""
    kind = draw(st.sampled_from(sorted(_MODELS)))
    mm = 1e-3
    t = draw(st.floats(0.05, 1.0)) * mm
    if kind == "circular":
        R = draw(st.floats(0.5, 6.0)) * mm
        return {"type": kind, "R": R, "t": t}, 2 * R, 2 * R + t
    if kind == "elliptical":
        a, c = draw(st.floats(0.5, 6.0)) * mm, draw(st.floats(0.5, 6.0)) * mm
        return {"type": kind, "a": a, "c": c, "t": t}, 2 * a, 2 * c + t
    if kind == "corner-filleted":
        length = draw(st.floats(1.0, 12.0)) * mm
        r = draw(st.floats(0.05, 1.0)) * length / 2
        return {"type": kind, "l": length, "r": r, "t": t}, length, 2 * r + t
    if kind == "leaf":
        length = draw(st.floats(1.0, 12.0)) * mm
        return {"type": kind, "l": length, "t": t}, length, t
    if kind in ("parabolic", "hyperbolic"):
        length = draw(st.floats(1.0, 12.0)) * mm
        H = t * draw(st.floats(1.5, 20.0))
        return {"type": kind, "l": length, "t": t, "H": H}, length, H
    length = draw(st.floats(1.0, 12.0)) * mm
    n = draw(st.integers(2, 7))
    xs = np.linspace(-length / 2, length / 2, n)
    hs = [t * draw(st.floats(1.0, 8.0)) for _ in range(n)]
    return {"type": "custom", "l": length, "h": list(zip(xs.tolist(), hs, strict=True))}, length, max(hs[0], hs[-1])


def _write_profile(draw, profile: dict) -> dict:
    out = {"type": profile["type"]}
    for key, value in profile.items():
        if key == "type":
            continue
        if key == "h":
            out["h"] = [[_length(draw, x), _length(draw, h)] for x, h in value]
        else:
            out[key] = _length(draw, value)
    return out


# -------------------------------------------------------------------------------------------------- layout
def _rotate(points, phi: float, offset) -> list[tuple[float, float]]:
    c, s = math.cos(phi), math.sin(phi)
    return [(offset[0] + c * x - s * y, offset[1] + s * x + c * y) for x, y in points]


def _body_outline(draw, x0: float, width: float, height: float) -> list[tuple[float, float]]:
    """A rectangle [x0, x0 + width] x [-height/2, height/2], optionally with a bump or dip on its top edge."""
    top, bottom = height / 2, -height / 2
    points = [(x0, bottom), (x0 + width, bottom), (x0 + width, top)]
    if draw(st.booleans()):
        bump = draw(st.floats(-0.3, 0.5)) * height
        if abs(bump) > max(0.02 * height, 2e-5):
            points.append((x0 + width * draw(st.floats(0.3, 0.7)), top + bump))
    points.append((x0, top))
    return points


@st.composite
def _layout(draw):
    """Ground and a chain of moving bodies along local +x (and optionally a second chain along -x).

    Returns (bodies, hinges) in SI, local frame: bodies as dicts with x0, width, height, outline; hinges as
    (profile, l, end height, centre, index of body on the -x side, index on the +x side) with body 0 the ground.
    """
    n = draw(st.integers(1, 4))
    profiles = [draw(_profile()) for _ in range(n)]
    left = draw(st.integers(0, n - 1)) if n > 1 and draw(st.booleans()) else 0  # bodies on the ground's -x side
    sides = [-1] * left + [1] * (n - left)
    mm = 1e-3
    heights = [0.0] * (n + 1)
    # a body is at least as tall as every hinge end face on it
    chains = {1: [i for i in range(n) if sides[i] > 0], -1: [i for i in range(n) if sides[i] < 0]}
    attach = {}  # hinge i joins body prev -> body i + 1
    for chain in chains.values():
        prev = 0
        for i in chain:
            attach[i] = (prev, i + 1)
            prev = i + 1
    for i, (_, _, h) in enumerate(profiles):
        for b in attach[i]:
            heights[b] = max(heights[b], h)
    heights = [h + draw(st.sampled_from([0.0, draw(st.floats(0.1, 20.0)) * mm])) for h in heights]
    widths = [max(draw(st.floats(2.0, 40.0)) * mm, 0.5 * h) for h in heights]
    ground_width = widths[0]
    bodies = [{"x0": -ground_width, "width": ground_width, "height": heights[0]}]
    bodies += [None] * n
    hinges = [None] * n
    for side, chain in chains.items():
        edge = 0.0 if side > 0 else -ground_width
        for i in chain:
            profile, length, h = profiles[i]
            a, b = attach[i]
            room = (min(heights[a], heights[b]) - h) / 2
            y = draw(st.floats(-room, room)) if room > 1e-9 else 0.0
            centre = (edge + side * length / 2, y)
            near = edge + side * length
            x0 = near if side > 0 else near - widths[b]
            bodies[b] = {"x0": x0, "width": widths[b], "height": heights[b]}
            hinges[i] = (profile, length, h, centre, a, b)
            edge = near + side * widths[b]
    for body in bodies:
        body["outline"] = _body_outline(draw, body["x0"], body["width"], body["height"])
    return bodies, hinges


# ---------------------------------------------------------------------------------------------- materials
@st.composite
def _material(draw):
    kind = draw(st.sampled_from(["preset", "preset", "table", "override", "custom"]))
    if kind == "preset":
        return draw(st.sampled_from(_PRESETS))
    if kind == "table":
        return {"name": draw(st.sampled_from(_PRESETS))}
    if kind == "override":
        return {"name": draw(st.sampled_from(_PRESETS)),
                "E": _quantity(draw, draw(st.floats(50e9, 250e9)), "Pa", {"GPa": 1e9, "MPa": 1e6}),
                "yield_strength": _quantity(draw, draw(st.floats(100e6, 2e9)), "Pa", {"MPa": 1e6})}
    material = {"name": draw(names("mat")),
                "E": _quantity(draw, draw(st.floats(1e9, 400e9)), "Pa", {"GPa": 1e9, "N/mm^2": 1e6}),
                "nu": draw(st.floats(-0.9, 0.49)),
                "rho": _quantity(draw, draw(st.floats(500.0, 20000.0)), "kg/m^3", {"kg/m^3": 1.0, "g/cm^3": 1e3})}
    if draw(st.booleans()):
        material["yield_strength"] = f"{draw(st.floats(50.0, 2000.0))!r} MPa"
    if draw(st.booleans()):
        material["source"] = draw(names("src"))
    return material


@st.composite
def _damping(draw):
    kind = draw(st.sampled_from(["none", "modal", "scalar", "rayleigh"]))
    if kind == "none":
        return None
    if kind == "modal":
        return {"modal": [_amount(draw, 0.2) for _ in range(draw(st.integers(1, 4)))]}
    if kind == "scalar":
        return {"modal": _amount(draw, 0.2)}
    return {"rayleigh": {"alpha": _quantity(draw, _amount(draw, 50.0), "1/s", {"1/s": 1.0, "Hz": 1.0}),
                         "beta": _quantity(draw, _amount(draw, 1e-5), "s", {"s": 1.0, "ms": 1e-3})}}


# ------------------------------------------------------------------------------------------ valid drawings
@st.composite
def _drawn_document(draw) -> tuple[dict, dict]:
    """A valid drawn mechanism as a dict (TOML structure), and facts the mutations need."""
    unit = draw(st.sampled_from(sorted(LENGTH_UNITS)))
    scale = LENGTH_UNITS[unit]
    bodies, hinges = draw(_layout())
    phi = draw(st.sampled_from([0.0, math.pi / 2, draw(st.floats(-math.pi, math.pi))]))
    offset = (draw(st.floats(-0.05, 0.05)), draw(st.floats(-0.05, 0.05)))
    n = len(bodies) - 1
    body_names = _unique_names(draw, n + 1, "body")
    hinge_names = _unique_names(draw, n, "hinge")

    def coords(point):
        (p,) = _rotate([point], phi, offset)
        return [_coordinate(draw, p[0], scale, unit), _coordinate(draw, p[1], scale, unit)]

    lumped_bodies = set()
    body_entries = []
    for k, body in enumerate(bodies):
        entry = {"name": body_names[k]}
        if k == 0:
            entry["fixed"] = True
        elif draw(st.booleans()) and draw(st.booleans()):
            entry["fixed"] = False
        outline = [coords(p) for p in body["outline"]]
        if draw(st.booleans()):
            outline.reverse()
        if draw(st.integers(0, 5)) == 0:
            outline.append(list(outline[0]))
        lumped = k > 0 and draw(st.integers(0, 9)) == 0
        if lumped:
            lumped_bodies.add(k)
            entry["mass"] = _mass(draw, draw(st.floats(1e-3, 0.5)))
            entry["inertia"] = f"{draw(st.floats(1e-8, 1e-4))!r} kg m^2"
            entry["centroid"] = coords((body["x0"] + body["width"] / 2, 0.0))
        else:
            entry["outline"] = outline
            holes = _holes(draw, body, coords, scale)
            if holes:
                entry["holes"] = holes
            if k > 0 and draw(st.integers(0, 5)) == 0:
                entry["mass"] = _mass(draw, draw(st.floats(1e-3, 0.5)))
        body_entries.append(entry)
    hinge_entries = []
    for i, (profile, _, _, centre, a, b) in enumerate(hinges):
        pair = [body_names[a], body_names[b]]
        if draw(st.booleans()):
            pair.reverse()
        entry = {"name": hinge_names[i], "between": pair, "at": coords(centre),
                 "axis": _angle(draw, phi), "profile": _write_profile(draw, profile)}
        if draw(st.integers(0, 5)) == 0:
            entry["stiffness"] = f"{draw(st.floats(0.1, 100.0))!r} N m/rad"
        elif draw(st.booleans()):
            entry["model"] = draw(st.sampled_from(_MODELS[profile["type"]]))
        if draw(st.integers(0, 3)) == 0:
            entry["damping"] = f"{_amount(draw, 1e-3)!r} N m s/rad"
        hinge_entries.append(entry)
    doc = {"name": draw(names("mech")), "length_unit": unit, "material": draw(_material())}
    if draw(st.booleans()):
        doc["description"] = draw(st.text(max_size=30))
    if draw(st.integers(0, 3)) == 0:
        doc["hinge_model"] = draw(st.sampled_from(["prb", "compliance"]))
    doc["plate"] = {"thickness": _length(draw, draw(st.floats(1.0, 20.0)) * 1e-3)}
    damping = draw(_damping())
    if damping is not None:
        doc["damping"] = damping
    doc["body"] = body_entries
    doc["hinge"] = hinge_entries
    extras = _attachments(draw, bodies, body_names, coords, phi)
    doc.update(extras)
    facts = {"phi": phi, "scale": scale, "unit": unit, "bodies": bodies, "hinges": hinges,
             "ports": tuple(p["name"] for p in doc.get("port", [])),
             "drawn": not lumped_bodies and not any("stiffness" in h and "profile" not in h for h in hinge_entries),
             "coords": coords}
    return doc, facts


def _angle(draw, phi: float):
    kind = draw(st.sampled_from(["deg", "rad", "vector", "bare"]))
    if kind == "deg":
        return f"{math.degrees(phi)!r} deg"
    if kind == "rad":
        return f"{phi!r} rad"
    if kind == "vector":
        length = draw(st.floats(0.1, 10.0))
        return [length * math.cos(phi), length * math.sin(phi)]
    return phi


def _holes(draw, body: dict, coords, scale: float) -> list:
    """Holes well inside the body's base rectangle (clear of a dip in its top edge and of the ports)."""
    if draw(st.integers(0, 3)) != 0:
        return []
    width, height = body["width"], body["height"]
    room = min(0.1 * width, 0.15 * height)
    if room < 1e-4:  # features must stand well clear of the checks' 1 um tolerance
        return []
    radius = draw(st.floats(0.2, 1.0)) * room
    centre = (body["x0"] + 0.3 * width, 0.0)
    if draw(st.booleans()):
        hole = {"center": coords(centre), "radius": float(radius / scale)}
        if draw(st.booleans()):
            hole["segments"] = draw(st.integers(8, 200))
        return [hole]
    half = radius / 2
    square = [(centre[0] - half, -half), (centre[0] + half, -half), (centre[0] + half, half), (centre[0] - half, half)]
    return [[coords(p) for p in square]]


def _attachments(draw, bodies, body_names, coords, phi):
    """Ports, sensors, actuators and point masses on the moving bodies."""
    n = len(bodies) - 1
    extras: dict = {}
    port_count = draw(st.sampled_from([1, 2, 3, 0]))
    port_names = _unique_names(draw, port_count, "port")
    ports = []
    for name in port_names:
        k = draw(st.integers(1, n))
        body = bodies[k]
        y = draw(st.floats(-0.15, 0.15)) * body["height"]
        at = coords((body["x0"] + 0.8 * body["width"], y))
        direction = draw(st.sampled_from([[0, 1], [1, 0], _angle(draw, phi + math.pi / 2), [0.6, -0.8]]))
        ports.append({"name": name, "body": body_names[k], "at": at, "direction": direction})
    if ports:
        extras["port"] = ports
        chosen = draw(st.lists(st.sampled_from(port_names), max_size=2, unique=True))
        sensor_names = _unique_names(draw, len(chosen), "sensor")
        sensors = [{"name": s, "port": p, "mass": _mass(draw, _amount(draw, 0.02))}
                   for s, p in zip(sensor_names, chosen, strict=True)]
        if sensors:
            extras["sensor"] = sensors
        chosen = draw(st.lists(st.sampled_from(port_names), max_size=2, unique=True))
        actuator_names = _unique_names(draw, len(chosen), "act")
        actuators = []
        for a, p in zip(actuator_names, chosen, strict=True):
            entry = {"name": a, "port": p, "stiffness": f"{draw(st.floats(0.1, 100.0))!r} N/um"}
            if draw(st.booleans()):
                entry["moving_mass"] = _mass(draw, _amount(draw, 0.01))
            if draw(st.booleans()):
                entry["damping"] = f"{_amount(draw, 10.0)!r} N s/m"
            actuators.append(entry)
        if actuators:
            extras["actuator"] = actuators
    masses = []
    for name in _unique_names(draw, draw(st.integers(0, 2)), "mass"):
        k = draw(st.integers(1, n))
        body = bodies[k]
        entry = {"name": name, "body": body_names[k], "at": coords((body["x0"] + 0.6 * body["width"], 0.0)),
                 "mass": _mass(draw, draw(st.floats(1e-4, 0.05)))}
        if draw(st.booleans()):
            entry["inertia"] = f"{_amount(draw, 1e-6)!r} kg m^2"
        masses.append(entry)
    if masses:
        extras["point_mass"] = masses
    return extras


@st.composite
def _lumped_document(draw) -> tuple[dict, dict]:
    """A valid ``[lumped]`` description like the seed paper's."""
    n = draw(st.integers(1, 4))
    hinge_names = _unique_names(draw, n, "h")
    hinges = []
    for name in hinge_names:
        if draw(st.integers(0, 3)) == 0:
            hinges.append({"name": name, "stiffness": f"{draw(st.floats(0.1, 100.0))!r} N m/rad"})
        else:
            profile, _, _ = draw(_profile())
            hinges.append({"name": name, "profile": _write_profile(draw, profile)})
    springs = [{"hinge": h, "coefficient": draw(st.sampled_from([1, 6, 9, 0.5, 2.25]))} for h in hinge_names]
    doc = {"name": draw(names("lumped")), "material": draw(_material()),
           "plate": {"thickness": _length(draw, draw(st.floats(1.0, 20.0)) * 1e-3)},
           "lumped": {"coordinate": draw(st.sampled_from(["q", "theta_1", "φ"])),
                      "inertia": f"{draw(st.floats(1e-5, 1e-2))!r} kg m^2", "springs": springs},
           "hinge": hinges}
    damping = draw(_damping())
    if damping is not None:
        doc["damping"] = damping
    return doc, {"ports": (doc["lumped"]["coordinate"],), "drawn": False, "lumped": True}


@st.composite
def valid_descriptions(draw, drawn_only: bool = False) -> Description:
    """A description the generator builds to be valid (``drawn_only``: every body drawn, FE-ready)."""
    if drawn_only:
        doc, facts = draw(_drawn_document().filter(lambda df: df[1]["drawn"]))
    elif draw(st.sampled_from(range(6))) == 5:
        doc, facts = draw(_lumped_document())
    else:
        doc, facts = draw(_drawn_document())
    return Description(to_toml(doc), "valid", "built valid", facts["ports"], facts["drawn"],
                       facts.get("lumped", False))


# -------------------------------------------------------------------------------------------- broken ones
def _entries(doc: dict, kind: str) -> list[dict]:
    return [e for e in doc.get(kind, []) if isinstance(e, dict)]


def _hinge_with_profile(draw, doc):
    hinges = [h for h in _entries(doc, "hinge") if "profile" in h]
    return draw(st.sampled_from(hinges)) if hinges else None


def _break_value(draw, doc: dict, facts: dict) -> str | None:
    """Set a quantity to zero, a negative, nan or a bound-breaking value."""
    bad = draw(st.sampled_from(["0 mm", "-1 mm", 0, -0.001, float("nan"), float("inf"), "-0.5 mm"]))
    target = draw(st.sampled_from(["plate", "profile", "point_mass", "actuator", "nu", "modal", "rho"]))
    if target == "plate":
        doc["plate"]["thickness"] = bad
        return f"plate thickness = {bad!r}"
    if target == "profile":
        hinge = _hinge_with_profile(draw, doc)
        if hinge is None:
            return None
        key = draw(st.sampled_from([k for k in hinge["profile"] if k not in ("type", "h")] or ["l"]))
        hinge["profile"][key] = bad
        return f"hinge {key} = {bad!r}"
    if target == "point_mass" and _entries(doc, "point_mass"):
        doc["point_mass"][0]["mass"] = draw(st.sampled_from([0, -1.0, "-5 g", "0 kg"]))
        return "point mass with mass <= 0"
    if target == "actuator" and _entries(doc, "actuator"):
        doc["actuator"][0]["stiffness"] = draw(st.sampled_from([0, -1.0, "-5 N/um", "0 N/m"]))
        return "actuator with stiffness <= 0"
    if target == "nu":
        doc["material"] = {"name": "custom alloy", "E": "70 GPa", "rho": "2700 kg/m^3",
                           "nu": draw(st.sampled_from([0.5, 0.7, -1.0, -3.0, float("nan")]))}
        return "nu out of (-1, 0.5)"
    if target == "modal":
        doc["damping"] = {"modal": draw(st.sampled_from([[1.0], [-0.01], [8.8], [0.01, 1.5], []]))}
        return "modal ratio out of [0, 1)"
    doc["material"] = {"name": "custom alloy", "E": "70 GPa", "nu": 0.33,
                       "rho": draw(st.sampled_from([0, -2700.0, "0 kg/m^3", float("nan")]))}
    return "rho <= 0"


def _break_relation(draw, doc: dict, facts: dict) -> str | None:
    """A profile just past its rule: r > l/2, H <= t, custom samples not spanning l or h <= 0."""
    hinge = _hinge_with_profile(draw, doc)
    if hinge is None:
        return None
    kind = draw(st.sampled_from(["corner-filleted", "parabolic", "hyperbolic", "custom"]))
    if kind == "corner-filleted":
        hinge["profile"] = {"type": kind, "l": "4 mm", "r": draw(st.sampled_from(["2.0001 mm", "3 mm", "40 mm"])),
                            "t": "0.3 mm"}
        return "fillet r > l/2"
    if kind in ("parabolic", "hyperbolic"):
        hinge["profile"] = {"type": kind, "l": "4 mm", "t": "0.5 mm", "H": draw(st.sampled_from(["0.5 mm", "0.4 mm"]))}
        return "H <= t"
    h = draw(st.sampled_from([[["-2 mm", "1 mm"], ["1 mm", "1 mm"]], [["-2 mm", "1 mm"], ["2 mm", "0 mm"]],
                              [["2 mm", "1 mm"], ["-2 mm", "1 mm"]], [["-2 mm", "1 mm"]], "1 mm"]))
    hinge["profile"] = {"type": "custom", "l": "4 mm", "h": h}
    return "custom samples break a rule"


def _break_geometry(draw, doc: dict, facts: dict) -> str | None:
    """A hinge that misses a body, a port off its body, or a body overlapping another."""
    if "hinges" not in facts:
        return None
    kind = draw(st.sampled_from(["slide", "lift", "port", "overlap"]))
    coords = facts["coords"]
    if kind in ("slide", "lift"):
        i = draw(st.integers(0, len(facts["hinges"]) - 1))
        _, length, h, centre, a, b = facts["hinges"][i]
        entry = doc["hinge"][i]
        if "profile" not in entry:
            return None
        lumped = [k for k in (a, b) if "outline" not in doc["body"][k]]
        if lumped:
            return None
        if kind == "slide":  # along the axis by a quarter of its length: one end face hangs in the gap
            side = 1 if facts["bodies"][b]["x0"] > facts["bodies"][a]["x0"] else -1
            shift = (side * draw(st.sampled_from([0.25, 0.45, 3.0])) * length, 0.0)
        else:  # across the axis, past the taller of the two bodies
            top = max(facts["bodies"][a]["height"], facts["bodies"][b]["height"])
            shift = (0.0, draw(st.sampled_from([1, -1])) * (top / 2 + h))
        entry["at"] = coords((centre[0] + shift[0], centre[1] + shift[1]))
        entry.pop("stiffness", None)
        return f"hinge {kind} off its bodies"
    if kind == "port":
        if not _entries(doc, "port"):
            return None
        port = doc["port"][0]
        k = [b["name"] for b in doc["body"]].index(port["body"])
        if "outline" not in doc["body"][k]:
            return None
        body = facts["bodies"][k]
        port["at"] = coords((body["x0"] + body["width"] * 5 + 0.01, body["height"] * 3))
        return "port outside its body"
    if len(doc["body"]) < 2 or "outline" not in doc["body"][1]:
        return None
    doc["body"][1]["outline"] = doc["body"][0]["outline"]
    return "two bodies with the same outline"


def _break_reference(draw, doc: dict, facts: dict) -> str | None:
    kind = draw(st.sampled_from(["between", "port body", "sensor port", "dup body", "dup hinge", "self"]))
    missing = "no such body \u2013 [/]"
    if kind == "between" and _entries(doc, "hinge") and "between" in doc["hinge"][0]:
        doc["hinge"][0]["between"] = [doc["hinge"][0]["between"][0], missing]
        return "hinge between an unknown body"
    if kind == "self" and _entries(doc, "hinge") and "between" in doc["hinge"][0]:
        doc["hinge"][0]["between"] = [doc["hinge"][0]["between"][0]] * 2
        return "hinge between a body and itself"
    if kind == "port body" and _entries(doc, "port"):
        doc["port"][0]["body"] = missing
        return "port on an unknown body"
    if kind == "sensor port" and _entries(doc, "port"):
        doc.setdefault("sensor", []).append({"name": "orphan", "port": "no port", "mass": "1 g"})
        return "sensor on an unknown port"
    if kind == "dup body" and len(_entries(doc, "body")) >= 2:
        doc["body"][1]["name"] = doc["body"][0]["name"]
        return "duplicated body name"
    if len(_entries(doc, "hinge")) >= 2:
        doc["hinge"][1]["name"] = doc["hinge"][0]["name"]
        return "duplicated hinge name"
    if _entries(doc, "hinge"):
        doc["hinge"].append(dict(doc["hinge"][0]))
        return "a hinge given twice"
    return None


def _break_units(draw, doc: dict, facts: dict) -> str | None:
    kind = draw(st.sampled_from(["R", "thickness", "E", "mass", "length_unit", "axis", "inertia"]))
    if kind == "length_unit":
        doc["length_unit"] = draw(st.sampled_from(["kg", "bananas", "", "s", "mm mm", "1/mm", 5]))
        return "length_unit not a length"
    if kind == "thickness":
        doc["plate"]["thickness"] = draw(st.sampled_from(["10 N", "10 s", "10 kg", "ten mm", "10 mm/s", "mm"]))
        return "plate thickness of the wrong dimension"
    if kind == "E":
        doc["material"] = {"name": "custom alloy", "E": draw(st.sampled_from(["205 mm", "205 kg", "205"])),
                           "nu": 0.3, "rho": "7850 kg/m^3"}
        return "E of the wrong dimension"
    if kind == "mass" and _entries(doc, "point_mass"):
        doc["point_mass"][0]["mass"] = draw(st.sampled_from(["5 mm", "5 N", "5 kg m^2"]))
        return "mass of the wrong dimension"
    if kind == "axis" and _entries(doc, "hinge"):
        doc["hinge"][0]["axis"] = draw(st.sampled_from(["90 mm", "north", [0, 0], [1, 2, 3], "1 kg"]))
        return "axis not an angle"
    if kind == "inertia" and "lumped" in doc:
        doc["lumped"]["inertia"] = draw(st.sampled_from(["1e-3 kg", "1 mm", "-1e-3 kg m^2", 0]))
        return "lumped inertia wrong"
    hinge = _hinge_with_profile(draw, doc)
    if hinge is None:
        return None
    key = next(k for k in hinge["profile"] if k not in ("type", "h"))
    hinge["profile"][key] = draw(st.sampled_from(["4.7 kg", "4.7 s", "4.7 Pa", "4.7 furlongs/s", "4.7 parsec"]))
    return f"profile {key} of the wrong dimension"


def _break_keys(draw, doc: dict, facts: dict) -> str | None:
    kind = draw(st.sampled_from(["top", "body", "hinge", "profile", "damping", "plate", "hole"]))
    key = draw(st.sampled_from(["materil", "modle", "Rr", "x", "[bold]", "ünknown", "thickness2", "nam"]))
    if kind == "top":
        doc[key] = 1
    elif kind == "body" and _entries(doc, "body"):
        doc["body"][-1][key] = 1
    elif kind == "hinge" and _entries(doc, "hinge"):
        doc["hinge"][0][key] = "x"
    elif kind == "profile" and _hinge_with_profile(draw, doc) is not None:
        _hinge_with_profile(draw, doc)["profile"][key] = "1 mm"
    elif kind == "damping":
        doc["damping"] = {"modal": [0.01], key: 2}
    elif kind == "plate":
        doc["plate"][key] = "1 mm"
    elif kind == "hole" and _entries(doc, "body") and "outline" in doc["body"][-1]:
        doc["body"][-1]["holes"] = [{"center": [0, 0], "radius": 1, key: 3}]
    else:
        doc["unknown_" + key] = True
    return f"unknown key {key!r} in {kind}"


def _break_types(draw, doc: dict, facts: dict) -> str | None:
    kind = draw(st.sampled_from(["fixed", "name", "outline", "at", "between", "modal", "segments", "direction",
                                 "body table", "plate", "material", "springs", "description"]))
    if kind == "fixed" and _entries(doc, "body"):
        doc["body"][0]["fixed"] = draw(st.sampled_from(["yes", 1, "true", [True]]))
    elif kind == "name" and _entries(doc, "body"):
        doc["body"][0]["name"] = draw(st.sampled_from([5, 1.5, True, [], "", "   ", ["a"]]))
    elif kind == "outline" and _entries(doc, "body") and "outline" in doc["body"][0]:
        doc["body"][0]["outline"] = draw(st.sampled_from(["square", [[0, 0], [1, 1]], [1, 2, 3], [[0, 0, 0]] * 4,
                                                          [[0, 0], [0, 0], [0, 0]], [["a", "b"]] * 3,
                                                          [[0, 0], [1, 1], [1, 0], [0, 1]]]))
    elif kind == "at" and _entries(doc, "port"):
        doc["port"][0]["at"] = draw(st.sampled_from([[1, 2, 3], "here", [True, False], [[0, 0]], 5]))
    elif kind == "between" and _entries(doc, "hinge") and "between" in doc["hinge"][0]:
        doc["hinge"][0]["between"] = draw(st.sampled_from(["ground", [1, 2], ["a", "b", "c"], {}]))
    elif kind == "modal":
        doc["damping"] = {"modal": draw(st.sampled_from(["0.01", {"a": 1}, [True], [[0.01]], ["x"]]))}
    elif kind == "segments" and _entries(doc, "body") and "outline" in doc["body"][0]:
        doc["body"][0]["holes"] = [{"center": [0, 0], "radius": 0.1,
                                    "segments": draw(st.sampled_from([4, 4.5, 1e8, -8, "64", 7, True]))}]
    elif kind == "direction" and _entries(doc, "port"):
        doc["port"][0]["direction"] = draw(st.sampled_from([[0, 0], [float("nan"), 1], "up", [1], [1, 2, 3]]))
    elif kind == "body table":
        doc["body"] = _Raw('{ name = "x" }')  # [body] written as a table, not an array of tables
    elif kind == "plate":
        doc["plate"] = draw(st.sampled_from([{}, "10 mm", _Raw("[]")]))
    elif kind == "material":
        doc["material"] = draw(st.sampled_from([{}, "unobtainium", 7, {"E": "1 GPa"}, _Raw("[]")]))
    elif kind == "springs" and "lumped" in doc:
        doc["lumped"]["springs"] = draw(st.sampled_from([[], [{"hinge": "nope", "coefficient": 1}],
                                                         [{"hinge": doc["hinge"][0]["name"], "coefficient": 0}]]))
    else:
        doc["description"] = draw(st.sampled_from([5, [], {"a": 1}, True]))
    return f"wrong type of {kind}"


def _break_missing(draw, doc: dict, facts: dict) -> str | None:
    kind = draw(st.sampled_from(["plate", "material", "body name", "hinge profile", "ground", "empty body",
                                 "empty port", "moving"]))
    if kind in ("plate", "material"):
        doc.pop(kind)
    elif kind == "body name" and _entries(doc, "body"):
        doc["body"][-1].pop("name")
    elif kind == "hinge profile" and _entries(doc, "hinge"):
        doc["hinge"][0].pop("profile", None)
        doc["hinge"][0].pop("stiffness", None)
        doc["hinge"][0].pop("model", None)
    elif kind == "ground" and _entries(doc, "body") and "lumped" not in doc:
        doc["body"][0]["fixed"] = False
    elif kind == "empty body":
        doc["body"] = [*doc.get("body", []), {}]
        return "an empty [[body]]"
    elif kind == "moving" and "lumped" not in doc and len(_entries(doc, "body")) >= 2:
        doc["body"] = doc["body"][:1]
        doc.pop("hinge", None)
        for key in ("port", "sensor", "actuator", "point_mass"):
            doc.pop(key, None)
        return "only a ground"
    else:
        doc["port"] = [*doc.get("port", []), {}]
        return "an empty [[port]]"
    return f"missing {kind}"


_BREAKERS = (_break_value, _break_relation, _break_geometry, _break_reference, _break_units, _break_keys,
             _break_types, _break_missing)


def _break_text(draw, text: str) -> tuple[str, str, str]:
    """A defect in the text itself: (text, expectation, why)."""
    kind = draw(st.sampled_from(["syntax", "duplicate key", "nesting", "nesting", "bom", "truncate", "binary",
                                 "empty", "dotted"]))
    if kind == "syntax":
        line = draw(st.sampled_from(["= = =", "x = {", "[[body]", "profile = { type = 'circular', R = }",
                                     "name = \"unterminated", "[plate]\nthickness = 1\n[plate]"]))
        return text + "\n" + line + "\n", "invalid", f"TOML syntax error {line!r}"
    if kind == "duplicate key":
        return text.replace("\n", '\nname = "again"\n', 1) if text.startswith("name") else \
            'plate = 1\nplate = 2\n' + text, "invalid", "a key given twice"
    if kind == "nesting":
        depth = draw(st.sampled_from([50, 500, 5000, 50000]))
        inner = draw(st.sampled_from(["1", "{ a = 1 }", ""]))
        return f"description = {'[' * depth}{inner}{']' * depth}\n" + text.split("\n", 1)[1], "invalid", \
            f"description nested {depth} deep"
    if kind == "bom":
        return "\ufeff" + text, "either", "a UTF-8 byte-order mark"
    if kind == "truncate":
        cut = draw(st.integers(0, max(len(text) - 1, 0)))
        return text[:cut], "either", f"truncated at {cut} of {len(text)} characters"
    if kind == "binary":
        return text[:40] + "\x00\x01\x02\ud7ff" + text[40:], "invalid", "control characters"
    if kind == "empty":
        return draw(st.sampled_from(["", "\n", "# only a comment\n", "   "])), "invalid", "an empty file"
    depth = draw(st.sampled_from([3, 100]))
    return text + "\n[" + ".".join(f"k{i}" for i in range(depth)) + "]\nx = 1\n", "invalid", \
        f"unknown table nested {depth} deep"


def _edge(draw, doc: dict, facts: dict) -> str:
    """A legal-looking value at the edge of sense: t > 2R, t at a limit, huge or tiny values."""
    kind = draw(st.sampled_from(["t>2R", "thin", "limit r", "limit H", "huge E", "tiny plate", "huge mass",
                                 "tiny mass", "stiff", "many segments", "many vertices"]))
    hinge = _hinge_with_profile(draw, doc)
    if kind == "t>2R" and hinge is not None:
        hinge["profile"] = {"type": "circular", "R": "0.5 mm", "t": draw(st.sampled_from(["1.01 mm", "5 mm"]))}
    elif kind == "thin" and hinge is not None:
        for key in [k for k in hinge["profile"] if k == "t"]:
            hinge["profile"][key] = draw(st.sampled_from(["1e-9 m", "1 nm", 1e-12, "1e-300 m"]))
    elif kind == "limit r" and hinge is not None:
        hinge["profile"] = {"type": "corner-filleted", "l": "4 mm", "r": "2 mm", "t": "0.3 mm"}
    elif kind == "limit H" and hinge is not None:
        hinge["profile"] = {"type": draw(st.sampled_from(["parabolic", "hyperbolic"])), "l": "4 mm",
                            "t": "0.5 mm", "H": draw(st.sampled_from(["0.5000001 mm", "0.50000000001 mm"]))}
    elif kind == "huge E":
        doc["material"] = {"name": "x", "E": draw(st.sampled_from(["1e30 Pa", "1e300 Pa", "1e-30 Pa"])),
                           "nu": 0.3, "rho": draw(st.sampled_from(["1e-30 kg/m^3", "1e30 kg/m^3", "1 kg/m^3"]))}
    elif kind == "tiny plate":
        doc["plate"]["thickness"] = draw(st.sampled_from(["1e-12 m", "1e-300 m", "1e6 m", 1e-200]))
    elif kind in ("huge mass", "tiny mass") and _entries(doc, "point_mass"):
        doc["point_mass"][0]["mass"] = "1e30 kg" if kind == "huge mass" else "1e-300 kg"
    elif kind == "stiff" and _entries(doc, "actuator"):
        doc["actuator"][0]["stiffness"] = draw(st.sampled_from(["1e30 N/m", "1e-30 N/m"]))
    elif kind == "many segments" and _entries(doc, "body") and "outline" in doc["body"][0]:
        body = facts.get("bodies", [None])[0]
        if body is not None:
            hole = {"center": facts["coords"]((body["x0"] + 0.5 * body["width"], 0.0)),
                    "radius": float(0.1 * min(body["width"], body["height"]) / facts["scale"]),
                    "segments": draw(st.sampled_from([1000, 20000]))}
            doc["body"][0]["holes"] = [hole]
    elif kind == "many vertices" and _entries(doc, "body") and "outline" in doc["body"][0]:
        n = draw(st.sampled_from([500, 5000]))
        doc["body"][0]["outline"] = [[math.cos(2 * math.pi * k / n) * 1e3, math.sin(2 * math.pi * k / n) * 1e3]
                                     for k in range(n)]
    else:
        doc["damping"] = {"modal": [0.999999]}
    return kind


#: What :func:`descriptions` can draw: built valid, broken by one rule, broken in the text, at the edge of sense.
KINDS = ("valid", "broken", "text", "edge")


@st.composite
def descriptions(draw, kind: str | None = None) -> Description:
    """A mechanism description of ``kind`` (one of :data:`KINDS`; default: any).

    Hypothesis favours the first options of a choice, so bulk runs should ask for each kind in turn rather
    than rely on the mix of ``kind=None``.
    """
    kind = kind or draw(st.sampled_from(KINDS))
    if draw(st.sampled_from(range(6))) == 5:
        doc, facts = draw(_lumped_document())
    else:
        doc, facts = draw(_drawn_document())
    ports, drawn, lumped = facts["ports"], facts["drawn"], facts.get("lumped", False)
    if kind == "valid":
        return Description(to_toml(doc), "valid", "built valid", ports, drawn, lumped)
    if kind == "edge":
        why = _edge(draw, doc, facts)
        return Description(to_toml(doc), "either", f"edge: {why}", ports, drawn, lumped)
    if kind == "text":
        text, expect, why = _break_text(draw, to_toml(doc))
        return Description(text, expect, why, ports, drawn, lumped)
    for _ in range(10):
        breaker = draw(st.sampled_from(_BREAKERS))
        why = breaker(draw, doc, facts)
        if why is not None:
            return Description(to_toml(doc), "invalid", why, ports, drawn, lumped)
    doc.pop("plate")
    return Description(to_toml(doc), "invalid", "missing plate", ports, drawn, lumped)


# --------------------------------------------------------------------------------------------------- records
def _decay(draw, n: int, fs: float) -> np.ndarray:
    """A free decay of at least ``n`` samples at ``fs``: long enough for 15 cycles (fewer is no record to fit)."""
    ratio = draw(st.floats(0.02, 0.2))
    f = ratio * fs
    zeta = draw(st.floats(0.002, 0.05))
    n = max(n, math.ceil(15 / ratio))
    t = np.arange(n) / fs
    noise = draw(st.floats(0.0, 0.01))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    x = np.exp(-zeta * 2 * np.pi * f * t) * np.cos(2 * np.pi * f * np.sqrt(1 - zeta**2) * t)
    return x + noise * rng.standard_normal(n)


def _csv(draw) -> RecordFile:
    fs = float(draw(st.sampled_from([1000, 2048, 25600, 44100])))
    n = draw(st.integers(200, 3000))
    x = _decay(draw, n, fs)
    n = x.size
    t = np.arange(n) / fs
    delimiter = draw(st.sampled_from([",", ";", "\t", " "]))
    header = draw(st.sampled_from(["time [s]{d}acc [m/s^2]", "t{d}x", "time (s){d}velocity (mm/s)", None,
                                   "time{d}force [N]{d}acc [g]"]))
    comments = draw(st.sampled_from(["", f"# fs = {fs:g} Hz\n", "# exported by a DAQ\n# channel 1\n"]))
    columns = [t, x] if header is None or header.count("{d}") == 1 else [t, np.zeros(n), x]
    if header and "force" in header:
        columns[1][:3] = [0.0, 1.0, 0.0]
    if header and delimiter == " ":
        header = header.replace(" [", "[").replace(" (", "(")
    rows = "\n".join(delimiter.join(f"{v:.9g}" for v in row) for row in zip(*columns, strict=True))
    text = comments + (header.format(d=delimiter) + "\n" if header else "") + rows + "\n"
    defect = draw(st.sampled_from(["none", "none", "none", "header only", "letters", "ragged", "decimal comma",
                                   "nan", "non-uniform", "short", "binary", "latin-1", "empty", "huge",
                                   "duplicate time", "one column", "all zero"]))
    expect = "invalid"
    lines = text.splitlines()
    if defect == "none":
        expect = "valid"
    elif defect == "header only":
        text = "\n".join(lines[: 1 + comments.count("\n")]) + "\n"
    elif defect == "letters":
        lines[len(lines) // 2] = "abc" + delimiter + "def"
        text = "\n".join(lines)
    elif defect == "ragged":
        lines[len(lines) // 2] += delimiter + "1" + delimiter + "2"
        text = "\n".join(lines)
    elif defect == "decimal comma":
        text = text.replace(".", ",").replace(",", ";", 0)
        expect = "either"
    elif defect == "nan":
        lines[-3] = delimiter.join(["nan"] * len(columns))
        text = "\n".join(lines)
    elif defect == "non-uniform":
        t2 = t * (1 + 0.3 * np.sin(np.arange(n)))
        t2 = np.cumsum(np.abs(np.diff(np.concatenate([[0], t2]))) + 1e-6)
        text = "t,x\n" + "\n".join(f"{a:.9g},{b:.9g}" for a, b in zip(t2, x, strict=True))
    elif defect == "short":
        text = "t,x\n" + "\n".join(lines[-draw(st.integers(0, 10)):])
        expect = "invalid"
    elif defect == "binary":
        return RecordFile("rec.csv", bytes(draw(st.binary(min_size=0, max_size=300))), "invalid", "binary CSV")
    elif defect == "latin-1":
        return RecordFile("rec.csv", ("temps [s],accél\n" + rows).encode("latin-1"), "either", "latin-1 CSV")
    elif defect == "empty":
        text = draw(st.sampled_from(["", "\n\n", "# nothing\n"]))
    elif defect == "huge":
        text = "t,x\n0,1e308\n1e-3,-1e308\n" + "\n".join(f"{(k + 2) * 1e-3:g},{v:g}e300" for k, v in
                                                         enumerate(x[:300]))
        expect = "either"
    elif defect == "duplicate time":
        text = "t,x\n" + "\n".join(f"{0.0},{v:.6g}" for v in x[:300])
    elif defect == "one column":
        text = "\n".join(f"{v:.9g}" for v in x)
        expect = "either"  # no time column and no --fs: refused, unless the reader assumes one
    else:
        text = "t,x\n" + "\n".join(f"{a:.9g},0" for a in t)
    name = draw(st.sampled_from(["rec.csv", "rec.txt", "rec.tsv", "[bold]rec.csv", "réc.csv"]))
    return RecordFile(name, text.encode("utf-8"), expect, f"csv {defect}")


def _npy(draw) -> RecordFile:
    fs = 1000.0
    x = _decay(draw, draw(st.integers(100, 3000)), fs)
    n = x.size
    t = np.arange(n) / fs
    kind = draw(st.sampled_from(["rows", "rows", "columns", "1d", "3d", "empty", "scalar", "int16", "float32",
                                 "complex", "bool", "object", "structured", "nan", "inf", "corrupt", "2xN random",
                                 "one sample"]))
    expect = "invalid"
    if kind == "rows":
        array, expect = np.vstack([t, x]), "valid"
    elif kind == "columns":
        array, expect = np.column_stack([t, x]), "valid"
    elif kind == "1d":
        array, expect = x, "either"  # no time: needs --fs
    elif kind == "3d":
        array = np.zeros((2, 3, n))
    elif kind == "empty":
        array = np.zeros(draw(st.sampled_from([(0,), (2, 0), (0, 0)])))
    elif kind == "scalar":
        array = np.array(1.5)
    elif kind == "int16":
        array, expect = np.vstack([np.arange(n), (x * 1000).astype(np.int16)]).astype(np.int16), "either"
    elif kind == "float32":
        array, expect = np.vstack([t, x]).astype(np.float32), "either"
    elif kind == "complex":
        array, expect = np.vstack([t, x]).astype(complex) * (1 + 1j), "either"
    elif kind == "bool":
        array, expect = np.vstack([t > 0, x > 0]), "either"
    elif kind == "object":
        array = np.array([t, "x"], dtype=object)
    elif kind == "structured":
        array = np.zeros(n, dtype=[("time", "f8"), ("acc", "f8")])
        array["time"], array["acc"] = t, x
        expect = "either"
    elif kind == "nan":
        x[n // 2] = np.nan
        array = np.vstack([t, x])
    elif kind == "inf":
        x[n // 3] = np.inf
        array = np.vstack([t, x])
    elif kind == "one sample":
        array = np.array([[0.0], [1.0]])
    elif kind == "2xN random":
        rng = np.random.default_rng(draw(st.integers(0, 1000)))
        array, expect = rng.standard_normal((2, n)), "either"
    else:
        buffer = io.BytesIO()
        np.save(buffer, np.vstack([t, x]))
        data = bytearray(buffer.getvalue())
        return RecordFile("rec.npy", _corrupt(draw, bytes(data)), "either", "npy corrupted")
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=True)
    return RecordFile("rec.npy", buffer.getvalue(), expect, f"npy {kind}")


def _corrupt(draw, data: bytes) -> bytes:
    kind = draw(st.sampled_from(["truncate", "flip", "zero header", "append"]))
    if kind == "truncate":
        return data[: draw(st.integers(0, max(len(data) - 1, 0)))]
    if kind == "flip":
        out = bytearray(data)
        for _ in range(draw(st.integers(1, 8))):
            k = draw(st.integers(0, len(out) - 1))
            out[k] = draw(st.integers(0, 255))
        return bytes(out)
    if kind == "zero header":
        return b"\x00" * min(64, len(data)) + data[64:]
    return data + bytes(draw(st.binary(max_size=64)))


def _wav(draw) -> RecordFile:
    from scipy.io import wavfile

    rate = draw(st.sampled_from([1000, 8000, 44100, 1, 3]))
    n = draw(st.integers(0, 4000))
    x = _decay(draw, n, float(rate)) if n else np.zeros(0)
    n = x.size
    dtype = draw(st.sampled_from(["float32", "float64", "int16", "int32", "uint8", "random int16"]))
    channels = draw(st.sampled_from([1, 1, 2]))
    if dtype == "float32":
        data = x.astype(np.float32)
    elif dtype == "float64":
        data = x.astype(np.float64)
    elif dtype == "int16":
        data = (x * 30000).astype(np.int16)
    elif dtype == "int32":
        data = (x * 2e9).astype(np.int32)
    elif dtype == "uint8":
        data = (x * 100 + 128).astype(np.uint8)
    else:
        rng = np.random.default_rng(draw(st.integers(0, 1000)))
        data = rng.integers(-32768, 32767, n, dtype=np.int16)
    if channels == 2:
        data = np.column_stack([data, data])
    buffer = io.BytesIO()
    wavfile.write(buffer, rate, data)
    raw = buffer.getvalue()
    expect = "either"  # a clean decay should identify; tiny rates or n, clipping and noise may be refused
    why = f"wav {dtype} x{channels} at {rate} Hz, {n} samples"
    if draw(st.booleans()):
        raw = _corrupt(draw, raw)
        why += ", corrupted"
    return RecordFile("rec.wav", raw, expect, why)


def _uff(draw) -> RecordFile:
    import os
    import tempfile

    from flexdyn.identify.record import Record
    from flexdyn.identify.writers import write_record

    fs = 1000.0
    x = _decay(draw, draw(st.integers(100, 2000)), fs)
    record = Record(x, 1.0 / fs, quantity=draw(st.sampled_from(["acceleration", "velocity", "displacement"])),
                    unit=draw(st.sampled_from(["", "m/s^2", "g"])))
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "rec.uff")
        write_record(record, path, binary=draw(st.booleans()))
        with open(path, "rb") as handle:
            raw = handle.read()
    kind = draw(st.sampled_from(["clean", "clean", "corrupt", "garbage", "type 15", "empty"]))
    if kind == "clean":
        return RecordFile("rec.uff", raw, "valid", "uff clean")
    if kind == "corrupt":
        return RecordFile(draw(st.sampled_from(["rec.uff", "rec.unv"])), _corrupt(draw, raw), "either",
                          "uff corrupted")
    if kind == "garbage":
        text = draw(st.sampled_from(["    -1\n    58\nnonsense\n    -1\n", "    -1\n    -1\n", "hello\n",
                                     "    -1\n    58\n" + "1 2 3\n" * 20 + "    -1\n"]))
        return RecordFile("rec.uff", text.encode(), "invalid", "uff garbage")
    if kind == "type 15":
        text = "    -1\n    15\n         1         0         0         0 0.0 0.0 0.0\n    -1\n"
        return RecordFile("rec.uff", text.encode(), "invalid", "uff without a type 58 set")
    return RecordFile("rec.uff", b"", "invalid", "uff empty")


@st.composite
def records(draw) -> RecordFile:
    """A measurement file: CSV, NPY, WAV or UFF, clean or broken, or a file of an unknown type."""
    kind = draw(st.sampled_from(["csv", "csv", "npy", "npy", "wav", "uff", "other"]))
    if kind == "csv":
        return _csv(draw)
    if kind == "npy":
        return _npy(draw)
    if kind == "wav":
        return _wav(draw)
    if kind == "uff":
        return _uff(draw)
    return RecordFile(draw(st.sampled_from(["rec.mat", "rec", "rec.CSV.bak", "rec.h5"])),
                      bytes(draw(st.binary(max_size=100))), "invalid", "unknown file type")


# ---------------------------------------------------------------------------------------------- reproducible
def for_each_example(strategy, count: int, seed: int, function) -> int:
    """Call ``function(example)`` on ``count`` examples of ``strategy`` drawn reproducibly from ``seed``.

    Runs hypothesis' generation phase only (no shrinking, no example database), so the same seed and count give
    the same examples on the same hypothesis version. ``function`` must not raise (catch what it tests).
    Returns the number of examples run.
    """
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as seeded

    calls = []

    @seeded(seed)
    @settings(max_examples=count, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck), derandomize=False)
    @given(strategy)
    def run(example):
        calls.append(None)
        function(example)

    run()
    return len(calls)


# ------------------------------------------------------------------------------------------ running commands
@dataclass(frozen=True)
class Outcome:
    """What one in-process run of the command line gave: exit status, standard output and error, traceback."""

    code: int | None
    out: str
    err: str
    traceback: str | None  # the uncaught exception's traceback, if the command raised one


def run_command(argv: list[str]) -> Outcome:
    """Run ``flexdyn.cli.main(argv)`` in this process with standard output and error captured.

    ``FLEXDYN_DEBUG=1`` is set meanwhile, so an internal error (exit status 1) raises and its traceback is kept.
    """
    import contextlib
    import os
    import traceback

    from flexdyn.cli import main

    out, err = io.StringIO(), io.StringIO()
    before = os.environ.get("FLEXDYN_DEBUG")
    os.environ["FLEXDYN_DEBUG"] = "1"
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    except BaseException as error:  # a fuzzer records whatever escapes
        if isinstance(error, KeyboardInterrupt):
            raise
        return Outcome(None, out.getvalue(), err.getvalue(), traceback.format_exc())
    finally:
        if before is None:
            os.environ.pop("FLEXDYN_DEBUG")
        else:
            os.environ["FLEXDYN_DEBUG"] = before
    return Outcome(code, out.getvalue(), err.getvalue(), None)


def outcome_problems(outcome: Outcome, name: str, expect: str) -> list[str]:
    """What is wrong with ``outcome`` for a file called ``name`` that the generator expects to be ``expect``.

    The rules: no traceback; exit status 0 or 2; with 2, standard error holds exactly one message, starting
    ``flexdyn: error:``, naming the file, and no traceback; a "valid" file exits 0 and an "invalid" one 2.
    """
    if outcome.traceback is not None:
        return ["traceback: " + outcome.traceback.strip().splitlines()[-1]]
    problems = []
    if outcome.code not in (0, 2):
        problems.append(f"exit status {outcome.code}")
    if outcome.code == 2:
        err = outcome.err
        if not err.startswith("flexdyn: error:"):
            problems.append(f"stderr does not start with 'flexdyn: error:': {err[:200]!r}")
        if err.count("flexdyn: error:") != 1:
            problems.append(f"{err.count('flexdyn: error:')} error messages on stderr")
        if name not in err:
            problems.append(f"the message does not name the file {name!r}: {err[:300]!r}")
        if "Traceback" in err:
            problems.append("a traceback on stderr")
    if "Traceback" in outcome.out:
        problems.append("a traceback on stdout")
    if expect == "valid" and outcome.code != 0:
        problems.append(f"valid input refused: {outcome.err.strip()[:400]}")
    if expect == "invalid" and outcome.code != 2:
        problems.append(f"invalid input accepted (exit {outcome.code})")
    return problems
