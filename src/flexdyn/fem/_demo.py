"""Small mechanisms built directly from the dataclasses, for examples and tests of the FE layer.

They do not depend on the TOML loader. The hinge profile comes from :mod:`flexdyn.hinges` when it is available;
otherwise a minimal right-circular notch with the same attributes is used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..materials import Material
from ..mechanism.model import Body, Hinge, Mechanism, Port, Sensor

__all__ = ["circular_profile", "lever_body", "single_hinge_lever"]


@dataclass(frozen=True)
class _CircularNotch:
    R: float
    t: float
    type: str = "circular"

    @property
    def params(self) -> dict[str, float]:
        return {"R": self.R, "t": self.t}

    @property
    def length(self) -> float:
        return 2 * self.R

    @property
    def height(self) -> float:
        return self.t + 2 * self.R

    def thickness(self, x):
        x = np.clip(np.asarray(x, dtype=float), -self.R, self.R)
        return self.t + 2 * self.R - 2 * np.sqrt(self.R**2 - x**2)


def circular_profile(R: float, t: float):
    """A right-circular notch profile (the hinge library's when it is importable)."""
    try:
        from ..hinges import make_profile
    except ImportError:
        return _CircularNotch(R, t)
    return make_profile("circular", R=R, t=t)


def lever_body(name: str, x0: float, x1: float, height: float, rho: float, b: float, fixed: bool = False) -> Body:
    """A rectangular body [x0, x1] x [-height/2, height/2] with its rigid-body mass properties."""
    outline = np.array([[x0, -height / 2], [x1, -height / 2], [x1, height / 2], [x0, height / 2]])
    length = x1 - x0
    mass = rho * b * length * height
    return Body(name, fixed, mass, np.array([(x0 + x1) / 2, 0.0]), mass * (length**2 + height**2) / 12, outline)


def single_hinge_lever(R: float = 4.7e-3, t: float = 0.6e-3, lever: float = 60e-3, sensor_mass: float = 5e-3,
                       b: float = 10e-3) -> Mechanism:
    """A clamped block, one circular hinge (centre at x = R) and a 60 x 10 mm steel lever, plate 10 mm.

    A port ``tip`` at the lever end points along +y; an accelerometer of ``sensor_mass`` sits on it (0 for none).
    """
    steel = Material("AISI 1045", 205e9, 0.29, 7850.0)
    height = t + 2 * R
    ground = Body("ground", True, 1.0, np.array([-10e-3, 0.0]), 1.0,
                  np.array([[-20e-3, -20e-3], [0.0, -20e-3], [0.0, 20e-3], [-20e-3, 20e-3]]))
    arm = lever_body("lever", 2 * R, 2 * R + lever, height, steel.rho, b)
    hinge = Hinge("H1", ("ground", "lever"), np.array([R, 0.0]), 0.0, circular_profile(R, t))
    port = Port("tip", "lever", np.array([2 * R + lever, 0.0]), np.array([0.0, 1.0]))
    sensors = (Sensor("accelerometer", "tip", sensor_mass),) if sensor_mass > 0 else ()
    return Mechanism("single hinge lever", "example:single-hinge-lever (built in flexdyn.fem._demo)", steel, b,
                     (ground, arm), (hinge,), (port,), sensors)
