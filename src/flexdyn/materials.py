"""Isotropic elastic materials for flexures, with a few sourced presets.

Examples
--------
>>> steel = material("AISI 1045")
>>> steel.E, steel.nu, steel.rho
(205000000000.0, 0.29, 7850.0)
>>> round(steel.G / 1e9, 2)
79.46
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InputError
from .units import to_si

__all__ = ["BARE_RANGES", "PRESETS", "Material", "bare_constant_problem", "check_safety_factor", "is_bare", "material"]


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic material, SI units.

    Parameters
    ----------
    name : str
        What the material is called ("AISI 1045").
    E : float
        Young's modulus, Pa, > 0.
    nu : float
        Poisson's ratio, in (-1, 0.5).
    rho : float
        Density, kg/m^3, > 0.
    yield_strength : float or None
        0.2 % proof stress, Pa (None when unknown; then a stress limit must be given explicitly).
    source : str
        Where the values come from.

    Raises
    ------
    InputError
        A value outside its range.

    Examples
    --------
    >>> Material("brass", 100e9, 0.34, 8500.0).G    # shear modulus, Pa
    37313432835.82089
    """

    name: str
    E: float
    nu: float
    rho: float
    yield_strength: float | None = None
    source: str = "given by the user"

    def __post_init__(self) -> None:
        if not self.E > 0:
            raise InputError(f"material '{self.name}': E = {self.E} Pa, must be > 0")
        if not -1.0 < self.nu < 0.5:
            raise InputError(f"material '{self.name}': nu = {self.nu}, must be in (-1, 0.5)")
        if not self.rho > 0:
            raise InputError(f"material '{self.name}': rho = {self.rho} kg/m^3, must be > 0")
        if self.yield_strength is not None and not self.yield_strength > 0:
            raise InputError(f"material '{self.name}': yield strength = {self.yield_strength} Pa, must be > 0")

    @property
    def G(self) -> float:
        """Shear modulus E / (2 (1 + nu)), Pa."""
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def E_plane_strain(self) -> float:
        """Modulus of a wide hinge, E / (1 - nu^2), Pa."""
        return self.E / (1.0 - self.nu**2)

    @classmethod
    def from_quantities(cls, name: str = "custom", *, E, nu, rho=7850.0, yield_strength=None,
                        source: str = "given by the user") -> Material:
        """Build from quantity strings or SI numbers: ``Material.from_quantities(E="205 GPa", nu=0.29)``.

        Parameters
        ----------
        name : str
            What the material is called.
        E : str or float
            Young's modulus (``"205 GPa"`` or Pa).
        nu : str or float
            Poisson's ratio.
        rho : str or float
            Density (``"7.85 g/cm^3"`` or kg/m^3).
        yield_strength : str or float, optional
            0.2 % proof stress (``"530 MPa"`` or Pa).
        source : str
            Where the values come from.

        Returns
        -------
        Material
            In SI units.
        """
        def si(key: str, value, unit: str, said: str) -> float:
            number = float(to_si(value, unit, name=f"material '{name}' {said}"))
            problem = bare_constant_problem(key, number, value) if is_bare(value) else None
            if problem is not None:
                raise InputError(f"material '{name}' {problem}", parameter=key)
            return number

        return cls(
            name=name,
            E=si("E", E, "Pa", "E"),
            nu=float(to_si(nu, "", name=f"material '{name}' nu")),
            rho=si("rho", rho, "kg/m^3", "rho"),
            yield_strength=None if yield_strength is None
            else si("yield_strength", yield_strength, "Pa", "yield strength"),
            source=source,
        )


#: What a material constant given as a bare number (SI: Pa, kg/m^3) may be, as (lowest, highest or None, the unit it
#: was likely meant in, why): outside, no solid a flexure is made of has it, and the number is a unit slip (a
#: density in g/cm^3, a modulus in GPa, a strength in MPa). The densities run from the lightest solids machined
#: into a mechanism (balsa wood 160 kg/m^3, rigid foams from 100) to the densest there is (osmium, 22 590 kg/m^3),
#: so a density in g/cm^3 (0.9 to 22.6) is never one; the softest material of a flexure is a silicone rubber
#: (about 1 MPa), and the weakest yields above 1 MPa (soft polymers 10 MPa, pure aluminium 20 MPa), so a modulus in
#: GPa or MPa or a strength in MPa is never one either. A constant written with its unit is taken as written.
BARE_RANGES: dict[str, tuple[float, float | None, str, str]] = {
    "E": (1e6, None, "GPa", "no solid a flexure is made of is softer than 1 MPa (a silicone rubber)"),
    "rho": (100.0, 23000.0, "g/cm^3", "the solids a flexure is made of weigh 100 kg/m^3 (rigid foam, balsa) to "
            "22 590 kg/m^3 (osmium)"),
    "yield_strength": (1e6, None, "MPa", "no solid a flexure is made of yields below 1 MPa"),
}

_SI_UNITS = {"E": "Pa", "rho": "kg/m^3", "yield_strength": "Pa"}


def is_bare(value) -> bool:
    """Whether ``value`` was given without a unit: a number, or text that is only a number.

    Parameters
    ----------
    value : object
        A value as a file or a command line gives it.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_bare(2.81), is_bare(" 2.81 "), is_bare("2.81 g/cm^3"), is_bare(True)
    (True, True, False, False)
    """
    if isinstance(value, bool):
        return False
    if isinstance(value, int | float):
        return True
    if getattr(value, "plain", True) is False:  # an expression of parameters (mechanism.parameters.Evaluated)
        return False
    try:
        float(str(value))
    except ValueError:
        return False
    return True


def bare_constant_problem(key: str, value: float, written) -> str | None:
    """Why a material constant given as a bare number is a unit slip (:data:`BARE_RANGES`), or None.

    Parameters
    ----------
    key : {"E", "rho", "yield_strength"}
        The constant (any other key has no rule: None).
    value : float
        Its value in SI (Pa, kg/m^3).
    written : object
        How it was written, for the message.

    Returns
    -------
    str or None
        ``"rho = 2.81 has no unit, so it is 2.81 kg/m^3 (...)"``, or None when the value is one a solid has.

    Examples
    --------
    >>> bare_constant_problem("rho", 2.81, 2.81)[:60]
    'rho = 2.81 has no unit, so it is 2.81 kg/m^3 (bare numbers a'
    >>> bare_constant_problem("rho", 2810.0, 2810) is None
    True
    """
    if key not in BARE_RANGES:
        return None
    low, high, meant, why = BARE_RANGES[key]
    if low <= abs(value) and (high is None or abs(value) <= high):
        return None
    shown = str(written).strip()
    shown = shown[:-2] if shown.endswith(".0") else shown
    return (f"{key} = {shown} has no unit, so it is {value:g} {_SI_UNITS[key]} (bare numbers are SI), and {why}: "
            f"write it with its unit, e.g. '{shown} {meant}'")


PRESETS: dict[str, Material] = {
    m.name: m
    for m in (
        # E and nu as used in the seed paper (Nguyen et al. 2020); rho and the cold-drawn yield strength
        # (530 MPa) from the AISI 1045 data sheet in ASM Handbook Vol. 1 / MatWeb.
        Material("AISI 1045", 205e9, 0.29, 7850.0, 530e6,
                 "E, nu: Nguyen et al. 2020 (seed paper); rho, yield (cold drawn): ASM Handbook Vol. 1"),
        # ASM Aerospace Specification Metals data sheet for 7075-T6 plate.
        Material("Al 7075-T6", 71.7e9, 0.33, 2810.0, 503e6, "ASM Aerospace Specification Metals, 7075-T6"),
        # ASM Aerospace Specification Metals data sheet, Ti-6Al-4V (Grade 5), annealed.
        Material("Ti-6Al-4V", 113.8e9, 0.342, 4430.0, 880e6,
                 "ASM Aerospace Specification Metals, Ti-6Al-4V Grade 5 annealed"),
        # EN 10089 minimum proof stress for quenched and tempered 50CrV4; E and rho from the same standard's
        # informative annex, nu typical of steels.
        Material("50CrV4 spring steel", 210e9, 0.30, 7800.0, 1200e6,
                 "EN 10089 (quenched and tempered 50CrV4, 1.8159)"),
        # Copper Development Association data for C17200, solution treated and aged (TH04).
        Material("CuBe2 (C17200)", 131e9, 0.30, 8250.0, 1000e6,
                 "Copper Development Association, C17200 TH04"),
    )
}

#: Other names of one preset: standard designations and their short forms. Each of these names one alloy.
_ALIASES = {
    "aisi1045": "AISI 1045", "1045": "AISI 1045", "c45": "AISI 1045",
    "al7075t6": "Al 7075-T6", "7075t6": "Al 7075-T6", "7075": "Al 7075-T6",
    "ti6al4v": "Ti-6Al-4V", "tigrade5": "Ti-6Al-4V",
    "50crv4springsteel": "50CrV4 spring steel", "50crv4": "50CrV4 spring steel",
    "cube2c17200": "CuBe2 (C17200)", "cube2": "CuBe2 (C17200)", "c17200": "CuBe2 (C17200)",
}

#: Generic words that name a family of alloys, not one alloy, with the presets of that family. The alloys of a
#: family differ in strength, some in stiffness too (6061-T6 yields at 276 MPa, 7075-T6 at 503 MPa; annealed
#: 1045 steel at 310 MPa, 50CrV4 at 1200 MPa), so a generic word is refused with the candidates, never resolved
#: silently to one of them.
_FAMILIES = {
    "steel": ("AISI 1045", "50CrV4 spring steel"),
    "springsteel": ("50CrV4 spring steel",),
    "aluminium": ("Al 7075-T6",), "aluminum": ("Al 7075-T6",), "al": ("Al 7075-T6",),
    "titanium": ("Ti-6Al-4V",), "ti": ("Ti-6Al-4V",),
    "berylliumcopper": ("CuBe2 (C17200)",), "copperberyllium": ("CuBe2 (C17200)",), "cube": ("CuBe2 (C17200)",),
}


def _key(name: str) -> str:
    return "".join(ch for ch in name.lower() if ch.isalnum())


def _describe(preset: Material) -> str:
    strength = "" if preset.yield_strength is None else f", yield {preset.yield_strength / 1e6:.4g} MPa"
    return f"{preset.name!r} (E {preset.E / 1e9:.4g} GPa{strength})"


def material(name: str, *, field: str = "material", other: str = "give its E, nu and rho") -> Material:
    """The preset called ``name`` (case, spaces and dashes ignored: "aisi-1045", "Al 7075-T6", "ti6al4v").

    Parameters
    ----------
    name : str
        A preset's name or an alias naming one alloy ("7075", "ti6al4v", "1045", "c45").
    field : str
        What ``name`` was given as, for the message (``"--material"`` on the command line).
    other : str
        How to give an alloy that is not a preset, for the message.

    Returns
    -------
    Material
        The preset, with its sources.

    Raises
    ------
    InputError
        ``name`` is not a preset; or it is a generic word ("steel", "aluminium", "titanium", "spring steel") that
        names a family of alloys: the message lists the presets of the family.

    Examples
    --------
    >>> material("ti6al4v").name
    'Ti-6Al-4V'
    >>> material("steel")
    Traceback (most recent call last):
    ...
    flexdyn.errors.InputError: material = 'steel' is ambiguous: it names a family of alloys ...
    """
    key = _key(name)
    for preset in PRESETS.values():
        if _key(preset.name) == key:
            return preset
    if key in _ALIASES:
        return PRESETS[_ALIASES[key]]
    if key in _FAMILIES:
        family = _FAMILIES[key]
        candidates = ", ".join(_describe(PRESETS[c]) for c in family)
        which = "the preset of that family is" if len(family) == 1 else "the presets of that family are"
        raise InputError(f"{field} = {name!r} is ambiguous: it names a family of alloys that differ in strength "
                         f"(and some in stiffness), not one alloy; name the alloy: {which} {candidates}; for "
                         f"another alloy {other}", parameter="name")
    raise InputError(f"{field} = {name!r} is not a preset; presets are: {', '.join(PRESETS)}; for another "
                     f"material {other}", parameter="name")


def check_safety_factor(safety_factor: float, flag: str | None = None) -> float:
    """The safety factor of an allowable stress (yield strength / safety factor), refused unless finite and >= 1.

    Parameters
    ----------
    safety_factor : float
        The factor (1).
    flag : str, optional
        How the caller names it (the command line: ``"--safety-factor"``); default the parameter's name.

    Returns
    -------
    float
        ``safety_factor``.

    Raises
    ------
    InputError
        Naming the value and the rule.

    Examples
    --------
    >>> check_safety_factor(2.0)
    2.0
    """
    if not (math.isfinite(safety_factor) and safety_factor >= 1.0):
        said = f"{flag} {safety_factor:g}:" if flag else f"safety factor = {safety_factor:g},"
        raise InputError(f"{said} must be a finite number >= 1 (allowable stress = yield strength / safety factor)",
                         parameter="safety_factor")
    return float(safety_factor)
