"""The validated description of a planar flexure mechanism, in SI units.

These frozen dataclasses are what :func:`flexdyn.mechanism.load` returns and what every model builder
(:mod:`flexdyn.prb`, :mod:`flexdyn.fem`) consumes: one description feeds every analysis. All lengths are in m,
angles in rad, masses in kg, inertias in kg m^2 (about the z axis, normal to the plate), stiffnesses in SI.

The plane of the mechanism is x-y; the plate is extruded along z with thickness ``Mechanism.thickness``, which is
also the out-of-plane width ``b`` of every hinge.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import lookup
from ..materials import Material

__all__ = [
    "Actuator",
    "Body",
    "Damping",
    "Hinge",
    "Lumped",
    "LumpedSpring",
    "Mechanism",
    "PointMass",
    "Port",
    "Sensor",
]


@dataclass(frozen=True, eq=False)
class Body:
    """A rigid link (or the ground when ``fixed``).

    Parameters
    ----------
    name : str
        Unique among the bodies.
    fixed : bool
        Clamped to the world (ground). A mechanism may have several fixed bodies.
    mass : float
        Own mass, kg: from the outline area, plate thickness and density, or as given (lumped body).
        Sensors and point masses are not included here.
    centroid : ndarray, shape (2,)
        Centre of mass, m.
    inertia : float
        Moment of inertia about the centroid, about z, kg m^2.
    outline : ndarray, shape (n, 2), or None
        Outer boundary polygon, counter-clockwise, m. None for a lumped body (no drawing).
    holes : tuple of ndarray
        Inner boundary polygons (material removed), clockwise or counter-clockwise, m.
    """

    name: str
    fixed: bool
    mass: float
    centroid: np.ndarray
    inertia: float
    outline: np.ndarray | None = None
    holes: tuple[np.ndarray, ...] = ()


@dataclass(frozen=True, eq=False)
class Hinge:
    """A notch flexure hinge between two bodies.

    Parameters
    ----------
    name : str
        Unique among the hinges.
    between : tuple of two str, or None
        The names of the bodies it joins, ordered (body at -l/2, body at +l/2) once loaded; None in a lumped
        description.
    at : ndarray, shape (2,), or None
        Centre of the neck, m.
    axis : float
        Direction of the hinge's length (the neck's beam axis) from +x, rad.
    profile : flexdyn.hinges profile or None
        The notch geometry (``flexdyn.hinges.make_profile``); None when the hinge is known only by ``stiffness``.
    model : str
        Stiffness model for the PRB ("lobontiu", "quadrature", ...; see ``flexdyn.hinges.MODELS``), or "given".
    stiffness : float or None
        Rotational stiffness given directly, N m/rad (then ``profile`` may be None).
    damping : float
        Viscous rotational damper in parallel, N m s/rad.
    compliance : object or None
        A compliance of this hinge computed elsewhere, for the PRB hinge models "fe-plane-stress",
        "fe-plane-strain" and "fe-3d" (None by default; no description file sets it): an object with ``matrix``
        (3x3, rows [u_x, u_y, theta_z], columns [F_x, F_y, M_z] of the +l/2 end section with the -l/2 one
        clamped, in the hinge's frame, as ``flexdyn.hinges.compliance``; SI), ``model`` (its name, "fe-3d")
        and ``assumptions`` (tuple of str), such as the ``flexdyn.fem.HingeCompliance`` that
        ``flexdyn.compare.with_fe_hinges`` attaches.
    """

    name: str
    between: tuple[str, str] | None
    at: np.ndarray | None
    axis: float
    profile: Any | None
    model: str = "lobontiu"
    stiffness: float | None = None
    damping: float = 0.0
    compliance: Any | None = field(default=None, repr=False, metadata={"json": False})


@dataclass(frozen=True, eq=False)
class Port:
    """A point on a body, with a unit direction, where force goes in or motion is read.

    Parameters
    ----------
    name : str
        Unique among the ports.
    body : str
        The body it is on.
    at : ndarray, shape (2,)
        The point, m.
    direction : ndarray, shape (2,)
        The direction of the force or of the displacement read (a unit vector in the plane).
    """

    name: str
    body: str
    at: np.ndarray
    direction: np.ndarray


@dataclass(frozen=True)
class Sensor:
    """A transducer (e.g. an accelerometer) mounted at a port; its mass loads the mechanism there.

    Parameters
    ----------
    name : str
        Unique among the sensors.
    port : str
        The port it is mounted at.
    mass : float
        Its mass, kg.
    """

    name: str
    port: str
    mass: float


@dataclass(frozen=True, eq=False)
class PointMass:
    """An added mass on a body (a screw, a payload), with its own inertia about its centre.

    Parameters
    ----------
    name : str
        Unique among the point masses.
    body : str
        The body it is fixed to.
    at : ndarray, shape (2,)
        Its centre, m.
    mass : float
        Its mass, kg.
    inertia : float
        Its moment of inertia about its centre, about z, kg m^2.
    """

    name: str
    body: str
    at: np.ndarray
    mass: float
    inertia: float = 0.0


@dataclass(frozen=True)
class Actuator:
    """A linear actuator (e.g. a piezo stack) acting at a port along the port's direction, reacting on ground.

    Parameters
    ----------
    name : str
        Unique among the actuators.
    port : str
        The port it drives.
    stiffness : float
        Axial stiffness of the actuator, N/m, in series between ground and the port.
    moving_mass : float
        Effective mass moving with the port, kg (for a stack of mass m fixed at one end, m/3).
    damping : float
        Axial viscous damping, N s/m.
    """

    name: str
    port: str
    stiffness: float
    moving_mass: float = 0.0
    damping: float = 0.0


@dataclass(frozen=True)
class Damping:
    """How damping enters the model; at most one of ``modal`` and ``rayleigh`` is set.

    Hinge dampers (``Hinge.damping``) and actuator damping add to either.

    Parameters
    ----------
    modal : tuple of float or None
        Modal damping ratios of the first modes (the last value applies to all higher modes).
    rayleigh : tuple (alpha, beta) or None
        C = alpha M + beta K: alpha in 1/s, beta in s.
    """

    modal: tuple[float, ...] | None = None
    rayleigh: tuple[float, float] | None = None

    @property
    def description(self) -> str:
        """One line for a report: which damping, with its values."""
        if self.modal is not None:
            return "modal damping ratios " + ", ".join(f"{z:g}" for z in self.modal)
        if self.rayleigh is not None:
            return f"Rayleigh damping C = {self.rayleigh[0]:g} M + {self.rayleigh[1]:g} K"
        return "no modal or Rayleigh damping (hinge and actuator dampers only)"


@dataclass(frozen=True)
class LumpedSpring:
    """One term c_i K_i of a lumped equivalent stiffness K_eq = sum c_i K_i.

    Parameters
    ----------
    hinge : str
        The hinge whose stiffness K_i (N m/rad) the term takes.
    coefficient : float
        c_i, the square of the hinge's rotation per unit of the coordinate (dimensionless for a rotation).
    """

    hinge: str
    coefficient: float


@dataclass(frozen=True)
class Lumped:
    """A one-coordinate model given as numbers (the seed paper's form): J_eq q'' + K_eq q = 0.

    Parameters
    ----------
    coordinate : str
        What the coordinate q is, for reports ("theta_1").
    inertia : float
        Equivalent inertia J_eq, kg m^2.
    springs : tuple of LumpedSpring
        The terms of K_eq = sum c_i K_i.
    """

    coordinate: str
    inertia: float
    springs: tuple[LumpedSpring, ...]


@dataclass(frozen=True, eq=False)
class Mechanism:
    """A validated planar flexure mechanism, in SI units: what :func:`flexdyn.mechanism.load` returns.

    Parameters
    ----------
    name : str
        Its name (the file's ``name``, or the file's stem).
    source : str
        Where it came from: a file path, or ``example:NAME``.
    material : Material
        The plate's material.
    thickness : float
        Plate thickness along z, m: the out-of-plane width b of every hinge.
    bodies : tuple of Body
        The links, ground among them.
    hinges : tuple of Hinge
        The notch hinges.
    ports : tuple of Port
        Where forces go in and motion is read.
    sensors : tuple of Sensor
        Transducers mounted at ports.
    point_masses : tuple of PointMass
        Added masses on bodies.
    actuators : tuple of Actuator
        Linear actuators at ports.
    damping : Damping
        Modal or Rayleigh damping (hinge and actuator dampers add to it).
    lumped : Lumped or None
        Set for a lumped description (then bodies may be empty and hinges carry no placement).
    hinge_model : str
        Default hinge model of the PRB engine: "prb" (revolute joint + torsional spring) or "compliance"
        (3-DOF elastic element from the hinge's full compliance matrix).

    Examples
    --------
    >>> import flexdyn as fd
    >>> mech = fd.load_example("lever-1-3")
    >>> mech.port("output").body, [b.name for b in mech.bodies if b.fixed]
    ('lever', ['ground-left', 'ground-right'])
    >>> mech.port("outptu")
    Traceback (most recent call last):
    ...
    flexdyn.errors.InputError: no port 'outptu' (did you mean 'output'?); the ports are: input, output
    """

    name: str
    source: str
    material: Material
    thickness: float
    bodies: tuple[Body, ...] = ()
    hinges: tuple[Hinge, ...] = ()
    ports: tuple[Port, ...] = ()
    sensors: tuple[Sensor, ...] = ()
    point_masses: tuple[PointMass, ...] = ()
    actuators: tuple[Actuator, ...] = ()
    damping: Damping = field(default_factory=Damping)
    lumped: Lumped | None = None
    hinge_model: str = "prb"

    def body(self, name: str) -> Body:
        """The body called ``name`` (an InputError naming the bodies, and the closest, otherwise)."""
        return _by_name(self.bodies, name, "body")

    def hinge(self, name: str) -> Hinge:
        """The hinge called ``name`` (an InputError naming the hinges, and the closest, otherwise)."""
        return _by_name(self.hinges, name, "hinge")

    def port(self, name: str) -> Port:
        """The port called ``name`` (an InputError naming the ports, and the closest, otherwise)."""
        return _by_name(self.ports, name, "port")

    def input_port(self, ports=None) -> str | None:
        """The port a load case loads when none is named: an actuator's port, else the port named "input", else
        the first port; the one rule of ``flexdyn analyze``, ``compare``, ``report`` and the design loop.

        Parameters
        ----------
        ports : iterable of str, optional
            The ports to choose from (a model's, in its order); default this description's.

        Returns
        -------
        str or None
            The port's name; None without ports.

        Examples
        --------
        >>> import flexdyn as fd
        >>> fd.load_example("lever-1-3").input_port(), fd.load_example("bridge-amplifier").input_port()
        ('input', 'push-left')
        """
        names = [p.name for p in self.ports] if ports is None else list(ports)
        for actuator in self.actuators:
            if actuator.port in names:
                return actuator.port
        return "input" if "input" in names else (names[0] if names else None)

    @property
    def moving_bodies(self) -> tuple[Body, ...]:
        """The bodies that are not fixed."""
        return tuple(b for b in self.bodies if not b.fixed)


def _by_name(items, name: str, kind: str):
    """The item of ``items`` called ``name``; an InputError listing the names (and the closest) otherwise."""
    return lookup(items, name, kind, parameter="name")
