"""Compliance matrix and rotational stiffness of a notch hinge, by quadrature or by a published closed form.

Conventions (``docs/hinges.md``): the hinge axis is x, the clamped end at x = -l/2, the loaded (free) end at
x = +l/2, the thickness h(x) along y and the width b along z (right-handed). The in-plane compliance relates
the free-end displacements to the loads applied there,

    [u_x, u_y, theta_z] = C [F_x, F_y, M_z],
    C = [[C_x,Fx, 0, 0], [0, C_y,Fy, C_y,Mz], [0, C_thz,Fy, C_thz,Mz]]

with s = l/2 - x the distance from the loaded end and E' the in-plane modulus (E, or E/(1 - nu^2) for a wide
hinge):

    C_thz,Mz = 12/(E' b) int dx/h^3        C_thz,Fy = C_y,Mz = 12/(E' b) int s dx/h^3
    C_y,Fy   = 12/(E' b) int s^2 dx/h^3 + alpha/(G b) int dx/h        C_x,Fx = 1/(E' b) int dx/h

The out-of-plane terms swap the roles of h and b (bending about y with I_y = h b^3 / 12) and add Saint-Venant
torsion of the local h x b rectangle; they always use E (the wide-hinge argument concerns in-plane bending).

Examples
--------
>>> from flexdyn.hinges import make_profile
>>> p = make_profile("circular", R=4.7e-3, t=0.6e-3)
>>> round(float(stiffness(p, E=205e9, b=10e-3, model="lobontiu")), 5)
18.96099
>>> c = compliance(p, E=205e9, b=10e-3, nu=0.29)
>>> c.matrix.shape
(3, 3)
>>> bool(abs(c.C_thz_Fy / (4.7e-3 * c.C_thz_Mz) - 1) < 1e-13)   # symmetric hinge: coupling = (l/2) C_thz,Mz
True
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import InputError
from . import closed_forms as cf
from . import fitted
from .profiles import Profile
from .quadrature import moments

__all__ = [
    "APPLICABLE_MODELS",
    "DEFAULT_NU",
    "FIT_MODELS",
    "MODELS",
    "MODULI",
    "Compliance",
    "OutOfPlane",
    "applicable_models",
    "compliance",
    "models_for",
    "stiffness",
]

#: model names accepted by :func:`compliance` and :func:`stiffness`
MODELS: tuple[str, ...] = ("quadrature", "lobontiu", "paros-weisbord", "paros-weisbord-simplified", "wu-zhou")
#: modulus options: plane stress (E) or a wide hinge (E / (1 - nu^2))
MODULI: tuple[str, ...] = ("plane-stress", "wide")
#: Poisson's ratio used when none is given and one is needed (shear, wide modulus, torsion)
DEFAULT_NU = 0.3

APPLICABLE_MODELS: dict[str, tuple[str, ...]] = {
    "circular": MODELS,
    "elliptical": ("quadrature", "lobontiu"),
    "corner-filleted": ("quadrature", "lobontiu"),
    "leaf": ("quadrature", "lobontiu"),
    "parabolic": ("quadrature",),
    "hyperbolic": ("quadrature",),
    "custom": ("quadrature",),
}

#: flexdyn's FE-fitted models (:mod:`flexdyn.hinges.fitted`), accepted by :func:`compliance` and :func:`stiffness`
#: for the contours :func:`models_for` lists them for; they need ``nu`` (no default).
FIT_MODELS: tuple[str, ...] = tuple(fitted.FIT_MODELS)

_SOURCES = {
    "quadrature": "Gauss-Legendre quadrature of the Euler-Bernoulli/Timoshenko integrals (exact beam theory)",
    "lobontiu": "Lobontiu closed forms (Compliant Mechanisms: Design of Flexure Hinges, CRC 2002)",
    "paros-weisbord": "Paros & Weisbord 1965 full formula (Machine Design 37)",
    "paros-weisbord-simplified": "Paros & Weisbord 1965 simplified, t << R (Machine Design 37)",
    "wu-zhou": "Wu & Zhou 2002 (Rev. Sci. Instrum. 73, 3101)",
}
_ANGULAR_ONLY = {
    "paros-weisbord": cf.paros_weisbord_angular,
    "paros-weisbord-simplified": cf.paros_weisbord_simplified_angular,
    "wu-zhou": cf.wu_zhou_angular,
}


def applicable_models(profile_type: str) -> tuple[str, ...]:
    """The model names that apply to a profile type (``"quadrature"`` applies to all).

    Parameters
    ----------
    profile_type : str
        One of :data:`~flexdyn.hinges.PROFILE_TYPES` ("circular", "leaf", ...).

    Returns
    -------
    tuple of str
        The names of :data:`MODELS` that :func:`compliance` and :func:`stiffness` accept for it.

    Examples
    --------
    >>> import flexdyn as fd
    >>> fd.hinges.applicable_models("leaf")
    ('quadrature', 'lobontiu')
    """
    return APPLICABLE_MODELS[profile_type]


def models_for(profile_type: str) -> tuple[str, ...]:
    """Every model :func:`stiffness` and :func:`compliance` accept for a profile type: the beam models of
    :func:`applicable_models`, then flexdyn's FE-fitted ones fitted for that contour (:data:`FIT_MODELS`).

    Parameters
    ----------
    profile_type : str
        One of :data:`~flexdyn.hinges.PROFILE_TYPES`.

    Returns
    -------
    tuple of str
        Model names.

    Examples
    --------
    >>> import flexdyn as fd
    >>> fd.hinges.models_for("circular")[-3:]
    ('fit-plane-stress', 'fit-plane-strain', 'fit-3d')
    """
    fits = tuple(m for m in FIT_MODELS if profile_type in fitted.fitted_types(m))
    return APPLICABLE_MODELS[profile_type] + fits


def _model_name(model: str, profile: Profile) -> str:
    key = str(model).strip().lower().replace("_", "-").replace(" ", "-")
    aliases = {"pw": "paros-weisbord", "pw-simplified": "paros-weisbord-simplified",
               "paros-weisbord-full": "paros-weisbord", "wuzhou": "wu-zhou", "numerical": "quadrature"}
    key = aliases.get(key, key)
    if key not in MODELS + FIT_MODELS:
        raise InputError(f"unknown hinge model {model!r}; models are: {', '.join(MODELS + FIT_MODELS)}",
                         parameter="model")
    allowed = models_for(profile.type)
    if key not in allowed:
        raise InputError(f"hinge model {key!r} does not apply to a {profile.type} hinge; "
                         f"models for {profile.type}: {', '.join(allowed)}", parameter="model")
    return key


def _positive(name: str, value, upper=None):
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"hinge {name} = {value!r} is not a number") from None
    if not (np.all(np.isfinite(array)) and np.all(array > 0)):
        raise InputError(f"hinge {name} = {value!r}, must be > 0 and finite")
    return float(array) if array.ndim == 0 else array


def _poisson(nu):
    if nu is None:
        return DEFAULT_NU, True
    array = np.asarray(nu, dtype=float)
    if not (np.all(np.isfinite(array)) and np.all(array > -1.0) and np.all(array < 0.5)):
        raise InputError(f"hinge nu = {nu!r}, must be in (-1, 0.5)")
    return (float(array) if array.ndim == 0 else array), False


def _modulus_name(modulus: str) -> str:
    key = str(modulus).strip().lower().replace("_", "-").replace(" ", "-")
    key = {"plane-strain": "wide", "planestress": "plane-stress", "stress": "plane-stress"}.get(key, key)
    if key not in MODULI:
        raise InputError(f"unknown modulus option {modulus!r}; options are: plane-stress (E), "
                         "wide (E/(1 - nu^2))", parameter="modulus")
    return key


def _show(value, unit: str) -> str:
    return f"{float(value):.6g} {unit}" if np.ndim(value) == 0 else f"(array {np.shape(value)}) {unit}"


def _angular(profile: Profile, model: str, E_in, b):
    prm = profile.params
    if model in _ANGULAR_ONLY:
        return cf.blockwise(_ANGULAR_ONLY[model], E_in, b, prm["R"], prm["t"])
    if model == "lobontiu":
        if profile.type == "circular":
            return cf.blockwise(cf.lobontiu_circular_angular, E_in, b, prm["R"], prm["t"])
        if profile.type == "elliptical":
            return cf.blockwise(_elliptical_angular, E_in, b, prm["a"], prm["c"], prm["t"])
        if profile.type == "corner-filleted":
            return cf.blockwise(_corner_filleted_angular, E_in, b, prm["l"], prm["r"], prm["t"])
        return 12.0 * prm["l"] / (E_in * b * prm["t"] ** 3)
    return 12.0 / (E_in * b) * moments(profile)["h3_0"]


def _source(model: str, profile: Profile) -> str:
    if model in FIT_MODELS:
        return fitted.describe(profile.type, fitted.FIT_MODELS[model])
    return _SOURCES[model]


def _require_nu(model: str, nu) -> None:
    """The fitted models depend on nu (shear, the Poisson contraction the end sections hold): no default."""
    if model in FIT_MODELS and nu is None:
        raise InputError(f"hinge model {model!r} needs nu, Poisson's ratio (its correction depends on it; no default "
                         "is assumed): pass nu=", parameter="nu")


def _fit(profile: Profile, model: str, E, b, nu, stacklevel: int) -> np.ndarray:
    """K by a fitted model, warning (:class:`flexdyn.hinges.fitted.FitRangeWarning`) outside its fitted range."""
    idealization = fitted.FIT_MODELS[model]
    for note in fitted.range_notes(profile, nu, idealization, b):
        warnings.warn(note, fitted.FitRangeWarning, stacklevel=stacklevel + 1)
    return np.asarray(fitted.fit_stiffness(profile, E, b, nu, idealization))


def _elliptical_angular(E, b, a, c, t):
    return a / c * cf.lobontiu_circular_angular(E, b, c, t)


def _corner_filleted_angular(E, b, l, r, t):
    return 12.0 * (l - 2.0 * r) / (E * b * t**3) + cf.lobontiu_circular_angular(E, b, r, t)


def _closed_in_plane(profile: Profile, E_in, G, b):
    prm = profile.params
    if profile.type == "circular":
        return cf.blockwise(cf.lobontiu_circular_in_plane, E_in, G, b, prm["R"], prm["t"])
    if profile.type == "elliptical":
        return cf.blockwise(cf.elliptical_in_plane, E_in, G, b, prm["a"], prm["c"], prm["t"])
    if profile.type == "corner-filleted":
        return cf.blockwise(cf.corner_filleted_in_plane, E_in, G, b, prm["l"], prm["r"], prm["t"])
    return cf.blockwise(cf.leaf_in_plane, E_in, G, b, prm["l"], prm["t"])


@dataclass(frozen=True, eq=False)
class OutOfPlane:
    """Out-of-plane compliances at the free end (rows [u_z, theta_x, theta_y], columns [F_z, M_x, M_y]).

    Read from :attr:`Compliance.out_of_plane`. With s the distance from the loaded end and J the Saint-Venant
    torsion constant of the local h x b rectangle (:func:`flexdyn.hinges.quadrature.torsion_constant`):

    Parameters
    ----------
    C_z_Fz : ndarray
        ``12/E int s^2 dx/(h b^3) + alpha/(G b) int dx/h``, m/N.
    C_z_My : ndarray
        ``-12/E int s dx/(h b^3)`` = C_thy,Fz, m/(N m) (negative in the right-handed frame: F_z along +z tilts
        the free end about -y).
    C_thy_My : ndarray
        ``12/E int dx/(h b^3)``, rad/(N m).
    C_thx_Mx : ndarray
        ``int dx/(G J(h, b))``, rad/(N m).
    """

    C_z_Fz: np.ndarray
    C_z_My: np.ndarray
    C_thy_My: np.ndarray
    C_thx_Mx: np.ndarray

    @property
    def matrix(self) -> np.ndarray:
        """(..., 3, 3) out-of-plane compliance, rows [u_z, theta_x, theta_y], columns [F_z, M_x, M_y]."""
        zero = np.zeros_like(self.C_z_Fz)
        rows = [[self.C_z_Fz, zero, self.C_z_My], [zero, self.C_thx_Mx, zero],
                [self.C_z_My, zero, self.C_thy_My]]
        return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


@dataclass(frozen=True, eq=False)
class Compliance:
    """Free-end compliance of a hinge (other end clamped), SI units, arrays of the broadcast shape.

    Made by :func:`compliance`.

    Parameters
    ----------
    profile : Profile
        The notch geometry.
    model : str
        Hinge model used (one of :data:`MODELS`).
    modulus : str
        Modulus option used ("plane-stress" or "wide").
    E : float or ndarray
        Young's modulus, Pa.
    E_in_plane : float or ndarray
        The modulus of the in-plane terms, E or E/(1 - nu^2), Pa.
    G : float or ndarray
        Shear modulus E/(2(1 + nu)), Pa.
    nu : float or ndarray
        Poisson's ratio used.
    b : float or ndarray
        Out-of-plane width, m.
    C_x_Fx : ndarray
        Axial compliance, m/N.
    C_y_Fy : ndarray
        Transverse compliance with shear, m/N.
    C_thz_Fy : ndarray
        Coupling, rad/N (equal to C_y,Mz, m/(N m)).
    C_thz_Mz : ndarray
        Angular compliance, rad/(N m).
    assumptions : tuple of str
        Everything a report should state about how the numbers were obtained.

    Examples
    --------
    >>> import flexdyn as fd
    >>> p = fd.hinges.make_profile("leaf", l=10e-3, t=0.5e-3)
    >>> c = fd.hinges.compliance(p, E=205e9, b=10e-3)
    >>> round(float(c.stiffness), 3), c.matrix.shape        # N m/rad
    (2.135, (3, 3))
    """

    profile: Profile = field(repr=False)
    model: str
    modulus: str
    E: object
    E_in_plane: object
    G: object
    nu: object
    b: object
    C_x_Fx: np.ndarray
    C_y_Fy: np.ndarray
    C_thz_Fy: np.ndarray
    C_thz_Mz: np.ndarray
    assumptions: tuple[str, ...]

    @property
    def C_y_Mz(self) -> np.ndarray:
        """Transverse displacement per end moment, m/(N m) (= C_thz,Fy by Maxwell reciprocity)."""
        return self.C_thz_Fy

    @property
    def stiffness(self) -> np.ndarray:
        """Rotational stiffness K = 1/C_thz,Mz, N m/rad."""
        return 1.0 / self.C_thz_Mz

    @property
    def matrix(self) -> np.ndarray:
        """(..., 3, 3) in-plane compliance, rows [u_x, u_y, theta_z], columns [F_x, F_y, M_z]."""
        cx, cy, cc, ct = np.broadcast_arrays(self.C_x_Fx, self.C_y_Fy, self.C_thz_Fy, self.C_thz_Mz)
        zero = np.zeros_like(cx)
        rows = [[cx, zero, zero], [zero, cy, cc], [zero, cc, ct]]
        return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)

    @cached_property
    def out_of_plane(self) -> OutOfPlane:
        """Out-of-plane compliances (computed by quadrature on first access)."""
        m = moments(self.profile, b=self.b)
        b3 = np.asarray(self.b, float) ** 3
        alpha = cf.SHEAR_COEFFICIENT
        return OutOfPlane(
            C_z_Fz=12.0 / (self.E * b3) * m["h1_2"] + alpha / (self.G * self.b) * m["h1_0"],
            C_z_My=-12.0 / (self.E * b3) * m["h1_1"],
            C_thy_My=12.0 / (self.E * b3) * m["h1_0"],
            C_thx_Mx=m["torsion"] / self.G,
        )

    def plot(self, ax=None, x=None, xlabel: str = "hinge index"):
        """Plot the rotational stiffness (N mm/rad): a bar for one hinge, a curve over ``x`` for a sweep.

        Returns the matplotlib Axes.
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 3.5))
        K = np.ravel(self.stiffness)
        if K.size == 1:
            ax.bar([self.model], K, color="0.5")
        else:
            ax.plot(np.arange(K.size) if x is None else np.ravel(x), K, "k-")
            ax.set_xlabel(xlabel)
        ax.set_ylabel("K (N m/rad)")
        ax.set_title(f"{self.profile.type} hinge, {self.model}, {self.modulus}")
        return ax


def _materials(profile, E, b, nu, modulus):
    E = _positive("E", E)
    b = _positive("b", b)
    nu_value, defaulted = _poisson(nu)
    modulus = _modulus_name(modulus)
    shapes = {"geometry": profile.shape, "E": np.shape(E), "b": np.shape(b), "nu": np.shape(nu_value)}
    try:
        np.broadcast_shapes(*shapes.values())
    except ValueError:
        shown = ", ".join(f"{k} {v}" for k, v in shapes.items() if v != ())
        raise InputError(f"hinge arrays do not broadcast together: shapes {shown} (numpy broadcasting rules)") \
            from None
    E_in = E if modulus == "plane-stress" else E / (1.0 - np.asarray(nu_value) ** 2)
    G = E / (2.0 * (1.0 + np.asarray(nu_value)))
    return E, b, nu_value, defaulted, modulus, E_in, G


def compliance(profile: Profile, E, b, nu=None, model: str = "quadrature",
               modulus: str = "plane-stress") -> Compliance:
    """In-plane compliance matrix (and, lazily, the out-of-plane terms) of a hinge at its free end.

    Parameters
    ----------
    profile : Profile
        From :func:`flexdyn.hinges.make_profile`; its parameter arrays broadcast with ``E``, ``b``, ``nu``.
    E : float or array_like
        Young's modulus, Pa.
    b : float or array_like
        Out-of-plane width, m.
    nu : float or array_like, optional
        Poisson's ratio, for the shear modulus, the wide modulus and torsion; default 0.3 (stated in
        ``assumptions``). Required by the fitted models (:data:`FIT_MODELS`).
    model : str
        One of :func:`models_for` the profile type: a beam model (:data:`APPLICABLE_MODELS`) or a fitted one
        (:data:`FIT_MODELS`). A model that gives only C_thz,Mz takes the other terms from quadrature, as
        ``assumptions`` says; a fitted model outside its range warns (``FitRangeWarning``, and in
        ``assumptions``).
    modulus : {"plane-stress", "wide"}
        In-plane modulus E (thin plate, plane stress) or E/(1 - nu^2) (wide hinge, b >> t).

    Returns
    -------
    Compliance
        The in-plane terms, the out-of-plane ones on first access, and the assumptions.

    Raises
    ------
    InputError
        Unknown or inapplicable model, unknown modulus option, non-positive E or b, nu outside (-1, 0.5).

    Examples
    --------
    >>> import flexdyn as fd
    >>> p = fd.hinges.make_profile("circular", R=4.7e-3, t=0.6e-3)
    >>> c = fd.hinges.compliance(p, E=205e9, b=10e-3, nu=0.29)
    >>> round(float(c.stiffness), 3), f"{float(c.C_y_Fy):.3e}", f"{float(c.C_x_Fx):.3e}"   # N m/rad, m/N, m/N
    (18.961, '1.217e-06', '3.228e-09')
    """
    model = _model_name(model, profile)
    _require_nu(model, nu)
    E, b, nu_value, nu_defaulted, modulus, E_in, G = _materials(profile, E, b, nu, modulus)
    alpha = cf.SHEAR_COEFFICIENT
    notes = [f"hinge model: {model}: {_source(model, profile)}"]
    if model == "lobontiu":
        terms = {k: np.asarray(v) for k, v in _closed_in_plane(profile, E_in, G, b).items()}
        notes.append("all in-plane terms closed form")
    else:
        m = moments(profile)
        terms = {
            "C_x_Fx": m["h1_0"] / (E_in * b),
            "C_y_Fy": 12.0 / (E_in * b) * m["h3_2"] + alpha / (G * b) * m["h1_0"],
            "C_thz_Fy": 12.0 / (E_in * b) * m["h3_1"],
            "C_thz_Mz": 12.0 / (E_in * b) * m["h3_0"],
        }
        if model in FIT_MODELS:
            # The fit corrects the bending compliance of the neck: all of it, so C_thz,Fy and the bending part
            # of C_y,Fy scale with C_thz,Mz. Replacing C_thz,Mz alone by a stiffer value left the [y, theta]
            # block indefinite (a wire-EDM neck at b/t 250: det -5.3e-4 with fit-3d, +4.0e-5 by quadrature), so
            # the compliance hinge model found a singular stiffness.
            scale = 1.0 / _fit(profile, model, E, b, nu_value, stacklevel=3) / terms["C_thz_Mz"]
            terms["C_thz_Mz"] = terms["C_thz_Mz"] * scale
            terms["C_thz_Fy"] = terms["C_thz_Fy"] * scale
            terms["C_y_Fy"] = scale * 12.0 / (E_in * b) * m["h3_2"] + alpha / (G * b) * m["h1_0"]
            notes += fitted.range_notes(profile, nu_value, fitted.FIT_MODELS[model], b)
            notes.append(f"{model} gives C_thz,Mz; C_thz,Fy = C_y,Mz and the bending part of C_y,Fy scale with it "
                         "(the quadrature values times the fit's ratio to quadrature); C_x,Fx and the shear part "
                         "of C_y,Fy from quadrature")
        elif model != "quadrature":
            terms["C_thz_Mz"] = _angular(profile, model, E_in, b)
        if model not in FIT_MODELS and model != "quadrature":
            notes.append(f"{model} gives only C_thz,Mz; C_x,Fx, C_y,Fy and C_thz,Fy = C_y,Mz from quadrature")
    if modulus == "plane-stress":
        notes.append(f"modulus: plane stress, E = {_show(E, 'Pa')}")
    else:
        notes.append(f"modulus: wide hinge (plane strain), E/(1 - nu^2) = {_show(E_in, 'Pa')}")
    notes += [
        f"nu = {_show(nu_value, '').strip()}" + (" (default, not given)" if nu_defaulted else ""),
        f"Euler-Bernoulli bending; Timoshenko shear in C_y,Fy with coefficient alpha = 6/5, "
        f"G = E/(2(1 + nu)) = {_show(G, 'Pa')}",
        "free end at x = +l/2, other end clamped; rows [u_x, u_y, theta_z], columns [F_x, F_y, M_z]",
        "out-of-plane terms by quadrature with E (not the wide modulus); torsion: Saint-Venant constant of "
        "the local h x b rectangle, warping restraint neglected",
    ]
    shape = np.broadcast_shapes(*(np.shape(v) for v in terms.values()))
    terms = {k: np.broadcast_to(np.asarray(v, float), shape).copy() for k, v in terms.items()}
    return Compliance(profile=profile, model=model, modulus=modulus, E=E, E_in_plane=E_in, G=G, nu=nu_value,
                      b=b, assumptions=tuple(notes), **terms)


def stiffness(profile: Profile, E, b, nu=None, model: str = "quadrature", modulus: str = "plane-stress"):
    """Rotational stiffness K = 1/C_thz,Mz of a hinge, N m/rad (array of the broadcast shape).

    Only the angular term is evaluated, so closed-form models cost a few array operations per hinge.

    Parameters
    ----------
    profile : Profile
        From :func:`flexdyn.hinges.make_profile`; its parameter arrays broadcast with ``E``, ``b``, ``nu``.
    E : float or array_like
        Young's modulus, Pa.
    b : float or array_like
        Out-of-plane width (the plate thickness), m.
    nu : float or array_like, optional
        Poisson's ratio; for the beam models it matters only for ``modulus="wide"`` (default 0.3). The fitted
        models (:data:`FIT_MODELS`) require it.
    model : str
        One of :func:`models_for` the profile type: a beam model (:data:`APPLICABLE_MODELS`) or one of
        flexdyn's FE-fitted models (:data:`FIT_MODELS`; they set the modulus themselves and warn with a
        :class:`flexdyn.hinges.fitted.FitRangeWarning` outside their fitted range).
    modulus : {"plane-stress", "wide"}
        In-plane modulus E (thin plate) or E/(1 - nu^2) (wide hinge, b >> t).

    Returns
    -------
    float or ndarray
        K, N m/rad.

    Raises
    ------
    InputError
        Unknown or inapplicable model, unknown modulus option, non-positive E or b, nu outside (-1, 0.5), a
        fitted model without nu.

    Examples
    --------
    >>> import flexdyn as fd
    >>> p = fd.hinges.make_profile("corner-filleted", l=10e-3, r=1e-3, t=0.6e-3)
    >>> round(float(fd.hinges.stiffness(p, E=205e9, b=10e-3, model="lobontiu")) * 1e3, 1)   # N mm/rad
    4172.8
    >>> sweep = fd.hinges.make_profile("circular", R=4.7e-3, t=np.array([0.4e-3, 0.6e-3, 0.8e-3]))
    >>> np.round(fd.hinges.stiffness(sweep, E=205e9, b=10e-3), 2)                            # N m/rad
    array([ 6.84, 18.96, 39.14])
    """
    model = _model_name(model, profile)
    _require_nu(model, nu)
    E, b, nu_value, _, _, E_in, _ = _materials(profile, E, b, nu, modulus)
    if model in FIT_MODELS:
        return _fit(profile, model, E, b, nu_value, stacklevel=3)
    return 1.0 / np.asarray(_angular(profile, model, E_in, b))
