"""``flexdyn hinge``: stiffness, compliance matrix and strength of one notch hinge, every model side by side.

Example::

    flexdyn hinge circular --R "4.7 mm" --t "0.6 mm" --b "10 mm" --E "205 GPa" --json
    flexdyn hinge circular --R "4.7 mm" --t "0.6 mm" --b "10 mm" --model all

``--json`` keys (SI units): ``stiffness`` (model name -> N m/rad: the beam models, flexdyn's FE-fitted
``fit-plane-stress``, ``fit-plane-strain``, ``fit-3d`` for every contour with a fit (a warning in ``assumptions``
outside the fitted range), and ``fe-plane-stress``, ``fe-plane-strain``, ``fe-3d`` when --model names one or is
``all``), ``deviation_from_quadrature`` (model name -> relative deviation
of K), ``deviation_from_fe`` (FE model -> model -> relative deviation of K), ``compliance_matrix`` (3x3, rows
[u_x, u_y, theta_z], columns [F_x, F_y, M_z]), ``compliance_model``, ``out_of_plane`` (C_z_Fz, C_z_My, C_thy_My,
C_thx_Mx), ``fe`` (FE model -> its mesh levels, DOFs, estimated discretisation error, observed order, cache),
``max_rotation`` (rad, null when no allowable stress is known), ``max_moment`` (N m), ``stress_concentration``,
``allowable_stress``, ``yield_strength``, ``safety_factor``, ``load_case`` (with --moment/--angle), ``profile``,
``material``, ``assumptions`` (list of strings).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import typer
from rich.markup import escape

from ..errors import InputError
from ..hinges import PROFILE_TYPES, HingeEvaluation, evaluate, make_profile
from ..materials import Material, bare_constant_problem, is_bare, material
from ..units import to_si
from ._common import console, print_json
from ._stages import stage_clock

__all__ = ["hinge", "hinge_report", "register"]

_GEOMETRY_OPTIONS = ("R", "t", "l", "r", "a", "c", "H")
_DEFAULT_MATERIAL = "AISI 1045"
#: How :func:`flexdyn.hinges.evaluate` words what it was given, here: the flags.
_NAMES = {"safety_factor": "--safety-factor", "allowable_stress": "--allowable-stress", "moment": "--moment",
          "angle": "--angle", "material": "a material given by --E",
          "yield_strength": "--yield-strength, or --material"}
# No notch hinge is a metre long: a bare number above this, for a length option, was meant in mm (bare numbers are
# SI). The same bound as the description files' (flexdyn.mechanism.schema._LARGEST_HINGE).
_LARGEST_HINGE = 1.0


def _length(value, option: str) -> float:
    """The SI value of the length option ``--option``, refusing a bare number that means more than a metre."""
    si = float(to_si(value, "m", name=f"--{option}"))
    bare = isinstance(value, int | float) or (isinstance(value, str) and _is_number(value))
    if bare and si > _LARGEST_HINGE:
        raise InputError(f"--{option} = {str(value).strip()} means {si:g} m (bare numbers are SI) and no notch hinge "
                         f"is over {_LARGEST_HINGE:g} m: write the unit, e.g. --{option} \"{str(value).strip()} mm\"")
    return si


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _material(name, E, nu, yield_strength) -> tuple[Material, list[str]]:
    notes = []
    if name is not None and (E is not None or nu is not None):
        raise InputError("give either --material or --E (with --nu), not both")
    if name is None and E is None:
        if nu is not None:
            raise InputError("--nu needs --E (or use --material)")
        name = _DEFAULT_MATERIAL
        notes.append(f"material: neither --material nor --E given, using the preset {_DEFAULT_MATERIAL}")
    if name is not None:
        chosen = material(name, field="--material", other="give --E (and --nu, --yield-strength)")
        if yield_strength is not None:
            chosen = Material(chosen.name, chosen.E, chosen.nu, chosen.rho, _yield_strength(yield_strength),
                              chosen.source + "; yield strength given by the user")
        return chosen, notes
    if nu is None:
        notes.append("nu: not given, using 0.3")
        nu = 0.3
    chosen = Material.from_quantities("given by --E/--nu", E=E, nu=nu, yield_strength=yield_strength)
    return chosen, notes


def _yield_strength(written) -> float:
    """``--yield-strength`` in Pa; a bare number no material has (below 1 MPa: '503' meant MPa) is refused."""
    value = float(to_si(written, "Pa", name="--yield-strength"))
    problem = bare_constant_problem("yield_strength", value, written) if is_bare(written) else None
    if problem:
        raise InputError(f"--yield-strength: {problem}", parameter="yield_strength")
    return value


def _profile(profile_type: str, geometry: dict):
    """The profile of ``TYPE`` and its geometry options (SI), refusing options the type does not take."""
    key = profile_type.strip().lower()
    if key == "custom":
        raise InputError("a custom profile needs a function or samples of h(x): use the Python API "
                         "flexdyn.hinges.make_profile('custom', l=..., h=...)")
    if key not in PROFILE_TYPES:
        types = ", ".join(k for k in PROFILE_TYPES if k != "custom")
        raise InputError(f"unknown hinge profile {profile_type!r}; types are: {types}")
    names = PROFILE_TYPES[key]
    extra = sorted(k for k, v in geometry.items() if v is not None and k not in names)
    if extra:
        raise InputError(f"a {key} hinge takes {', '.join('--' + n for n in names)}; "
                         f"{', '.join('--' + n for n in extra)} does not apply")
    missing = [n for n in names if geometry.get(n) is None]
    if missing:
        raise InputError(f"a {key} hinge needs {', '.join('--' + n for n in missing)} "
                         f"(it takes {', '.join('--' + n for n in names)})")
    return key, {n: _length(geometry[n], n) for n in names}


def _quantity(value, unit: str, flag: str) -> float | None:
    """The SI value of an optional quantity option (None when not given)."""
    return None if value is None else float(to_si(value, unit, name=flag))


def _fe_hinge(profile, chosen: Material, b: float, idealization: str):
    """flexdyn's FE hinge model (:func:`flexdyn.fem.hinge_compliance`, cached on disk), imported when asked."""
    from ..fem import hinge_compliance  # scikit-fem: when an FE model is asked, not at start-up

    return hinge_compliance(profile, chosen, b, idealization)


def hinge_report(profile_type: str, geometry: dict, b, *, material_name=None, E=None, nu=None,
                 yield_strength=None, modulus: str = "plane-stress", model: str = "quadrature",
                 kt_model: str = "roark", safety_factor=1.0, allowable_stress=None, moment=None,
                 angle=None, progress: Callable[[str], None] | None = None) -> HingeEvaluation:
    """The options of ``flexdyn hinge`` (quantities may carry units) to :func:`flexdyn.hinges.evaluate`;
    ``progress(stage)`` names each FE hinge model as it begins (the models with a closed form are instant)."""
    key, params = _profile(profile_type, geometry)
    if b is None:
        raise InputError("missing --b, the out-of-plane width of the hinge")
    width = _length(b, "b")
    profile = make_profile(key, **params)
    chosen, notes = _material(material_name, E, nu, yield_strength)
    return evaluate(profile, width, chosen, modulus=modulus, model=model, kt_model=kt_model,
                    safety_factor=float(to_si(safety_factor, "", name="--safety-factor")),
                    allowable_stress=_quantity(allowable_stress, "Pa", "--allowable-stress"),
                    moment=_quantity(moment, "N m", "--moment"), angle=_quantity(angle, "rad", "--angle"),
                    notes=notes, names=_NAMES, fe=_fe_hinge if progress is None else _announced(progress, key))


def _announced(progress: Callable[[str], None], key: str) -> Callable:
    """:func:`_fe_hinge` that first calls ``progress`` with the FE model it computes."""

    def fe(profile, chosen: Material, b: float, idealization: str):
        progress(f"FE hinge model of the {key} hinge ({idealization})")
        return _fe_hinge(profile, chosen, b, idealization)

    return fe


def _print_report(data: dict) -> None:
    from rich.table import Table

    p = data["profile"]
    shown = ", ".join(f"{k} = {p[k] * 1e3:.6g} mm" for k in PROFILE_TYPES[p["type"]])
    m = data["material"]
    console.print(f"[bold]{p['type']} hinge[/bold]: {escape(shown)}, b = {p['b'] * 1e3:.6g} mm", markup=True)
    console.print(f"material: {m['name']} (E = {m['E'] / 1e9:.6g} GPa, nu = {m['nu']:.6g}); "
                  f"modulus: {data['modulus']}")

    _print_stiffness(data)
    if data["fe"]:
        _print_fe(data["fe"])

    C = data["compliance_matrix"]
    units = [["m/N", "m/N", "m/(N m)"], ["m/N", "m/N", "m/(N m)"], ["rad/N", "rad/N", "rad/(N m)"]]
    table = Table(title=f"In-plane compliance at the free end ({data['compliance_model']})")
    table.add_column("")
    for col in ("F_x", "F_y", "M_z"):
        table.add_column(col, justify="right")
    for i, row in enumerate(("u_x", "u_y", "theta_z")):
        table.add_row(row, *(f"{C[i][j]:.6g} {units[i][j]}" if C[i][j] != 0 else "0" for j in range(3)))
    console.print(table)
    o = data["out_of_plane"]
    console.print(f"out of plane: C_z,Fz = {float(o['C_z_Fz']):.6g} m/N, C_z,My = {float(o['C_z_My']):.6g} "
                  f"m/(N m), C_thy,My = {float(o['C_thy_My']):.6g} rad/(N m), C_thx,Mx = "
                  f"{float(o['C_thx_Mx']):.6g} rad/(N m)")

    table = Table(title="Strength at the neck")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    kt = data["stress_concentration"]
    table.add_row(f"K_t ({kt['model']})", f"{kt['kt']:.4f}" + ("" if kt["in_range"] else " (extrapolated)"))
    ys = data["yield_strength"]
    table.add_row("yield strength", "unknown" if ys is None else f"{ys / 1e6:.6g} MPa")
    table.add_row("safety factor", f"{data['safety_factor']:.6g}")
    sa = data["allowable_stress"]
    table.add_row("allowable stress", "needs --allowable-stress" if sa is None else f"{sa / 1e6:.6g} MPa")
    if data["max_moment"] is not None:
        table.add_row("stress-limited moment", f"{data['max_moment']:.6g} N m")
        table.add_row("stress-limited angle", f"{data['max_rotation']:.6g} rad = "
                      f"{math.degrees(data['max_rotation']):.4g} deg")
    else:
        table.add_row("stress-limited angle", "needs --allowable-stress")
    case = data["load_case"]
    if case is not None:
        table.add_row("load case", f"M = {case['moment']:.6g} N m, theta = {case['angle']:.6g} rad")
        table.add_row("peak stress", f"{case['max_stress'] / 1e6:.6g} MPa"
                      + ("" if case["utilisation"] is None else f" ({case['utilisation'] * 100:.3g} % of allowable)"))
    console.print(table)
    console.print("assumptions:")
    for note in data["assumptions"]:
        console.print(f"  - {note}", markup=False)


def _deviation(dev: float, reference: bool) -> str:
    if reference:
        return "reference"
    if abs(dev) < 1e-12:
        return "< 1e-12 (round-off)"
    return f"{dev * 100:+.3g} %"


def _print_stiffness(data: dict) -> None:
    """Every model's K with its deviation from quadrature and from each FE model computed."""
    from rich.table import Table

    table = Table(title="Rotational stiffness K = 1/C_thz,Mz")
    table.add_column("model")
    table.add_column("K (N m/rad)", justify="right")
    table.add_column("K (N mm/rad)", justify="right")
    table.add_column("vs quadrature", justify="right")
    for fe_name in data["deviation_from_fe"]:
        table.add_column(f"vs {fe_name}", justify="right")
    for name, value in data["stiffness"].items():
        row = [_deviation(data["deviation_from_quadrature"][name], name == "quadrature")]
        row += [_deviation(dev[name], name == fe_name) for fe_name, dev in data["deviation_from_fe"].items()]
        table.add_row(name, f"{value:#.7g}", f"{value * 1e3:,.2f}".replace(",", " "), *row)
    console.print(table)


def _print_fe(fe: dict) -> None:
    """flexdyn's FE models: the finest mesh, its DOFs, the estimated discretisation error, where K came from."""
    from rich.table import Table

    table = Table(title="flexdyn's FE hinge models (two rigid end sections; Richardson over the mesh levels)")
    for column in ("model", "K (N m/rad)", "estimated error", "observed order", "elements across the neck",
                   "DOFs", "source"):
        table.add_column(column, justify="left" if column in ("model", "source") else "right")
    for name, entry in fe.items():
        across = ", ".join(str(level["elements_across_neck"]) for level in entry["mesh"]["levels"])
        order = "-" if entry["observed_order"] is None else f"{entry['observed_order']:.2f}"
        table.add_row(name, f"{entry['stiffness']:#.7g}", f"{entry['stiffness_error'] * 100:.2g} %", order,
                      across, str(entry["ndof"]), entry["source"])
    console.print(table)


def hinge(
    profile_type: str = typer.Argument(..., metavar="TYPE",
                                       help="circular, elliptical, corner-filleted, leaf, parabolic, hyperbolic"),
    R: str = typer.Option(None, "--R", help="notch radius (circular)"),
    t: str = typer.Option(None, "--t", help="minimum thickness at the neck"),
    b: str = typer.Option(None, "--b", help="out-of-plane width"),
    l: str = typer.Option(None, "--l", help="hinge length (corner-filleted, leaf, parabolic, hyperbolic)"),
    r: str = typer.Option(None, "--r", help="fillet radius (corner-filleted)"),
    a: str = typer.Option(None, "--a", help="semi-axis along the hinge (elliptical)"),
    c: str = typer.Option(None, "--c", help="semi-axis across the hinge, notch depth (elliptical)"),
    H: str = typer.Option(None, "--H", help="thickness at the ends (parabolic, hyperbolic)"),
    material_name: str = typer.Option(None, "--material", help="material preset, e.g. 'AISI 1045'"),
    E: str = typer.Option(None, "--E", help="Young's modulus, e.g. '205 GPa'"),
    nu: str = typer.Option(None, "--nu", help="Poisson's ratio (default 0.3 with --E)"),
    yield_strength: str = typer.Option(None, "--yield-strength", help="yield strength, e.g. '530 MPa'"),
    modulus: str = typer.Option("plane-stress", "--modulus", help="plane-stress (E) or wide (E/(1-nu^2))"),
    model: str = typer.Option("quadrature", "--model", help="model of the compliance matrix and strength: a beam "
                              "model, flexdyn's fit to its FE (fit-plane-stress, fit-plane-strain, fit-3d), "
                              "flexdyn's FE (fe-plane-stress, fe-plane-strain, fe-3d), or all"),
    kt_model: str = typer.Option("roark", "--kt-model", help="stress concentration: roark, tseytlin, nominal"),
    safety_factor: str = typer.Option("1", "--safety-factor", help="allowable = yield / safety factor"),
    allowable_stress: str = typer.Option(None, "--allowable-stress", help="allowable stress, e.g. '300 MPa'"),
    moment: str = typer.Option(None, "--moment", help="end moment for the stress table, e.g. '50 N mm'"),
    angle: str = typer.Option(None, "--angle", help="rotation for the stress table, e.g. '0.5 deg'"),
    json_output: bool = typer.Option(False, "--json", help="print JSON (SI units) instead of tables"),
) -> None:
    """Stiffness of a notch hinge by every applicable model, its compliance matrix and its strength."""
    with stage_clock(json_output) as clock:
        result = hinge_report(profile_type, {"R": R, "t": t, "l": l, "r": r, "a": a, "c": c, "H": H}, b,
                              material_name=material_name, E=E, nu=nu, yield_strength=yield_strength,
                              modulus=modulus, model=model, kt_model=kt_model, safety_factor=safety_factor,
                              allowable_stress=allowable_stress, moment=moment, angle=angle, progress=clock)
    if json_output:
        print_json(result.to_dict())
    else:
        _print_report(result.to_dict())


def register(app: typer.Typer) -> None:
    """Add ``flexdyn hinge`` to the app."""
    app.command()(hinge)
