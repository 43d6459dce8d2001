"""Result types shared by every model (PRB, finite elements) and by measurement.

PRB, FE and identification produce these same types, so comparisons, tables and plots are written once. Each
result carries the ``assumptions`` that produced it (hinge model, idealisation, mass lumping, damping model,
mesh) as a tuple of sentences, and plots itself.

Port quantities are along the port's direction: a port ``p`` reads u_p = d_p . u(point), and a force at a port
acts along its direction.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["FrequencyResponse", "ModalResult", "StaticResult", "TimeResponse"]


@dataclass(frozen=True, eq=False)
class ModalResult:
    """Natural frequencies, damping ratios and mode shapes.

    Attributes
    ----------
    frequencies : ndarray, shape (m,)
        Undamped natural frequencies, Hz, ascending.
    damping_ratios : ndarray, shape (m,)
        Modal damping ratios (0 where the model has no damping).
    shapes : ndarray, shape (n, m)
        Mass-normalised mode shapes in the model's coordinates (shapes.T M shapes = I).
    port_shapes : dict of str to ndarray, shape (m,)
        Displacement of each port along its direction, per mass-normalised mode.
    effective_mass : dict of str to ndarray, shape (m,)
        Effective modal mass at each port along its direction, kg: 1 / port_shape^2 for a mass-normalised mode
        (the mass that, at the port, has the same kinetic energy as the mode).
    model : str
        "prb", "prb-compliance", "fem", "lumped", "measured".
    assumptions : tuple of str
    details : dict
        Model-specific extras (coordinate names, mesh size, ...).
    """

    frequencies: np.ndarray
    damping_ratios: np.ndarray
    shapes: np.ndarray | None = None
    port_shapes: dict[str, np.ndarray] = field(default_factory=dict)
    effective_mass: dict[str, np.ndarray] = field(default_factory=dict)
    model: str = ""
    assumptions: tuple[str, ...] = ()
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def omega(self) -> np.ndarray:
        """Undamped natural angular frequencies, rad/s."""
        return 2.0 * np.pi * np.asarray(self.frequencies)

    @property
    def damped_frequencies(self) -> np.ndarray:
        """f_d = f_n sqrt(1 - zeta^2), Hz (NaN for over-damped modes)."""
        zeta = np.asarray(self.damping_ratios, dtype=float)
        with np.errstate(invalid="ignore"):
            return np.asarray(self.frequencies) * np.sqrt(1.0 - zeta**2)

    def table(self) -> list[dict[str, float]]:
        """One dict per mode: frequency (Hz), damping_ratio, and the effective mass at each port."""
        rows = []
        for i, (f, z) in enumerate(zip(self.frequencies, self.damping_ratios, strict=True)):
            row = {"mode": i + 1, "frequency": float(f), "damping_ratio": float(z)}
            for port, mass in self.effective_mass.items():
                row[f"effective_mass[{port}]"] = float(mass[i])
            rows.append(row)
        return rows

    def plot(self, ax=None):
        """Bar chart of the natural frequencies; returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 3.5), layout="constrained")
        modes = np.arange(1, len(self.frequencies) + 1)
        ax.bar(modes, self.frequencies, color="tab:blue")
        for m, f in zip(modes, self.frequencies, strict=True):
            ax.annotate(f"{f:.4g} Hz", (m, f), ha="center", va="bottom", fontsize=8)
        ax.set_xlabel("mode")
        ax.set_ylabel("natural frequency (Hz)")
        ax.set_title(f"Natural frequencies ({self.model})")
        ax.set_xticks(modes)
        return ax


@dataclass(frozen=True, eq=False)
class StaticResult:
    """Static stiffness and kinematic transmission.

    Attributes
    ----------
    port_stiffness : dict of str to float
        Force over displacement at each port along its direction with every other port free, N/m.
    amplification : dict of (str, str) to float
        Displacement amplification ratio u_out / u_in for a force at the input port: key (input, output).
    hinge_rotations : dict of str to float
        Rotation of each hinge (rad) for the load case in ``load``.
    hinge_stresses : dict of str to float
        Maximum bending stress of each hinge (Pa) for that load case.
    stroke : dict of str to float
        Largest displacement at each port (m) before the first hinge reaches its allowable angle.
    load : dict
        The load case the rotations and stresses belong to, e.g. {"port": "input", "force": 1.0}.
    model : str
    assumptions : tuple of str
    details : dict
    """

    port_stiffness: dict[str, float] = field(default_factory=dict)
    amplification: dict[tuple[str, str], float] = field(default_factory=dict)
    hinge_rotations: dict[str, float] = field(default_factory=dict)
    hinge_stresses: dict[str, float] = field(default_factory=dict)
    stroke: dict[str, float] = field(default_factory=dict)
    load: dict[str, Any] = field(default_factory=dict)
    model: str = ""
    assumptions: tuple[str, ...] = ()
    details: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class TimeResponse:
    """Displacement, velocity and acceleration at ports over time.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Time, s.
    displacement, velocity, acceleration : dict of str to ndarray, shape (k,)
        Along each port's direction, m, m/s, m/s^2 (rad, rad/s, rad/s^2 for a rotational coordinate; the
        ``units`` attribute says which).
    units : dict of str to str
        Unit of the displacement of each channel ("m" or "rad").
    model : str
    method : str
        How it was computed: "exact (matrix exponential)", "modal superposition", "RK45 rtol=1e-10", ...
    assumptions : tuple of str
    """

    t: np.ndarray
    displacement: dict[str, np.ndarray]
    velocity: dict[str, np.ndarray]
    acceleration: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)
    model: str = ""
    method: str = ""
    assumptions: tuple[str, ...] = ()

    def to_csv(self, path: str | Path) -> None:
        """Write t and x, v, a of every channel as columns with SI units in the header."""
        names = list(self.displacement)
        header = ["t [s]"]
        columns = [self.t]
        for name in names:
            u = self.units.get(name, "m")
            header += [f"{name} displacement [{u}]", f"{name} velocity [{u}/s]", f"{name} acceleration [{u}/s^2]"]
            columns += [self.displacement[name], self.velocity[name], self.acceleration[name]]
        with open(path, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(header)
            writer.writerows(np.column_stack(columns).tolist())

    def plot(self, channels: list[str] | None = None, quantities=("displacement", "velocity", "acceleration")):
        """One row of axes per quantity, every channel overlaid; returns the Figure."""
        import matplotlib.pyplot as plt

        channels = list(self.displacement) if channels is None else channels
        fig, axes = plt.subplots(len(quantities), 1, figsize=(7, 2.2 * len(quantities)), sharex=True,
                                 layout="constrained", squeeze=False)
        for ax, quantity in zip(axes[:, 0], quantities, strict=True):
            data = getattr(self, quantity)
            for name in channels:
                u = self.units.get(name, "m")
                unit = {"displacement": u, "velocity": f"{u}/s", "acceleration": f"{u}/s²"}[quantity]
                ax.plot(self.t, data[name], lw=0.8, label=f"{name} ({unit})")
            ax.set_ylabel(quantity)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, loc="upper right")
        axes[-1, 0].set_xlabel("time (s)")
        fig.suptitle(f"{self.model}: {self.method}", fontsize=9)
        return fig


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """Receptance (displacement per force) between ports.

    Attributes
    ----------
    f : ndarray, shape (k,)
        Frequency, Hz.
    H : dict of (str, str) to complex ndarray, shape (k,)
        H[(input, output)] = u_output / F_input, m/N.
    model : str
    assumptions : tuple of str
    """

    f: np.ndarray
    H: dict[tuple[str, str], np.ndarray]
    model: str = ""
    assumptions: tuple[str, ...] = ()

    def plot(self, fig=None):
        """Bode plot (magnitude and phase) of every pair; returns the Figure."""
        import matplotlib.pyplot as plt

        if fig is None:
            fig = plt.figure(figsize=(7, 5), layout="constrained")
        mag, phase = fig.subplots(2, 1, sharex=True)
        for (source, target), h in self.H.items():
            mag.loglog(self.f, np.abs(h), lw=0.9, label=f"{target} / {source}")
            phase.semilogx(self.f, np.degrees(np.angle(h)), lw=0.9)
        mag.set_ylabel("|H| (m/N)")
        mag.grid(alpha=0.3, which="both")
        mag.legend(fontsize=8)
        phase.set_ylabel("phase (deg)")
        phase.set_xlabel("frequency (Hz)")
        phase.grid(alpha=0.3, which="both")
        return fig
