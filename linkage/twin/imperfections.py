"""Manufacturing imperfections of the twin (geometry, inertia, bearings, motors) as MjSpec edits by element name.

Every imperfection is one value per disk k = 1..3, independent of the others, named and ranged in
``linkage.catalog.IMPERFECTIONS``. Units are the model's (length = the radius of the axle circle,
time = the paper's time unit, unit disk inertia); :class:`TableTop` converts them to SI for a
table-top build. Zero imperfections give the ideal twin's model exactly (a test compares the
compiled models).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from linkage import geometry
from linkage.catalog import IMPERFECTIONS

#: The imperfection fields, in the catalog's order.
FIELDS: tuple[str, ...] = tuple(IMPERFECTIONS)
#: The geometric fields (they move the closure surface: see :meth:`Imperfections.geometric_scale`).
GEOMETRIC: tuple[str, ...] = ("axle_dx", "axle_dy", "pin_radius_dev", "rod_length_dev")
_ZERO = (0.0, 0.0, 0.0)


def _triple(name: str, value: Any) -> tuple[float, float, float]:
    """``value`` (a number, the same for each disk, or three numbers) checked by the catalog."""
    par = IMPERFECTIONS[name]
    if np.ndim(value) == 0:
        value = (value,) * 3
    try:
        vals = list(value)
    except TypeError:
        raise TypeError(f"{name} must be a number or three numbers, one per disk ({par.unit}), "
                        f"got {value!r}") from None
    if len(vals) != 3:
        raise ValueError(f"{name} must be a number or three numbers, one per disk ({par.unit}), got "
                         f"{len(vals)}")
    return tuple(par.check(v, f"{name}[{k}]") for k, v in enumerate(vals))  # type: ignore[return-value]


@dataclasses.dataclass(frozen=True)
class Imperfections:
    """Per-disk imperfections of the twin, each a 3-tuple (disk 1, 2, 3); all zero is the ideal twin.

    Attributes
    ----------
    axle_dx, axle_dy : offsets (length) of each axle from the vertex c_k of the equilateral triangle.
    pin_radius_dev, rod_length_dev : relative deviations e of the pin radii r_k = r (1 + e) and the
        rod lengths R_k = R (1 + e) (the mechanism must still assemble: refused otherwise with
        :func:`linkage.geometry.check_lengths`' error).
    disk_inertia_dev, rod_mass_dev : relative deviations of the disk inertias and rod masses.
    axle_friction, pin_friction : Coulomb friction torques (mass length^2/time^2; MuJoCo's
        ``frictionloss``) of the disk axles (joints theta_k) and the rod pins (joints psi_k).
    axle_damping, pin_damping : viscous damping (mass length^2/time) of the same joints.
    mu_dev, nu_dev : relative deviations of each motor's law coefficients, mu_k = mu (1 + e),
        nu_k = nu (1 + e) (law (15): the motors' own cubic term; its four diagonal tendons keep nu).

    A number given for a field applies to each disk.
    """

    axle_dx: tuple[float, float, float] = _ZERO
    axle_dy: tuple[float, float, float] = _ZERO
    pin_radius_dev: tuple[float, float, float] = _ZERO
    rod_length_dev: tuple[float, float, float] = _ZERO
    disk_inertia_dev: tuple[float, float, float] = _ZERO
    rod_mass_dev: tuple[float, float, float] = _ZERO
    axle_friction: tuple[float, float, float] = _ZERO
    axle_damping: tuple[float, float, float] = _ZERO
    pin_friction: tuple[float, float, float] = _ZERO
    pin_damping: tuple[float, float, float] = _ZERO
    mu_dev: tuple[float, float, float] = _ZERO
    nu_dev: tuple[float, float, float] = _ZERO

    def __post_init__(self) -> None:
        for name in FIELDS:
            object.__setattr__(self, name, _triple(name, getattr(self, name)))

    @property
    def is_ideal(self) -> bool:
        """True if every imperfection is zero."""
        return all(v == 0.0 for name in FIELDS for v in getattr(self, name))

    @property
    def is_geometric(self) -> bool:
        """True if an axle, pin radius or rod length deviates (the closure surface moves)."""
        return any(v != 0.0 for name in GEOMETRIC for v in getattr(self, name))

    def geometric_scale(self, r: float, R: float) -> float:
        """Largest displacement (length, relative to R) of an axle, pin or rod end the geometry makes."""
        axle = max(math.hypot(x, y) for x, y in zip(self.axle_dx, self.axle_dy))
        pin = r * max(abs(e) for e in self.pin_radius_dev)
        rod = R * max(abs(e) for e in self.rod_length_dev)
        return (axle + pin + rod) / R

    def lengths(self, r: float, R: float) -> tuple[np.ndarray, np.ndarray]:
        """Pin radii r_k (3,) and rod lengths R_k (3,) (length): ``r (1 + e)``, ``R (1 + e)``."""
        rk = np.array([r * (1.0 + e) for e in self.pin_radius_dev])
        Rk = np.array([R * (1.0 + e) for e in self.rod_length_dev])
        return rk, Rk

    def check(self, r: float, R: float) -> None:
        """Refuse a mechanism that cannot be built: each disk's lengths must assemble.

        Disk k, with its axle at distance rho_k = |c_k + (dx_k, dy_k)| from the centre, is checked
        by :func:`linkage.geometry.check_assembly` at (r_k / rho_k, R_k / rho_k), the lengths in
        that disk's own unit (its error is raised, with the disk named).
        """
        rk, Rk = self.lengths(r, R)
        for k in range(3):
            c = geometry.CENTRES[k]
            rho = math.hypot(float(c[0]) + self.axle_dx[k], float(c[1]) + self.axle_dy[k])
            try:
                geometry.check_assembly(float(rk[k]) / rho, float(Rk[k]) / rho)
            except ValueError as exc:
                raise ValueError(f"imperfections of disk {k + 1} (axle offset ({self.axle_dx[k]!r}, "
                                 f"{self.axle_dy[k]!r}), pin_radius_dev {self.pin_radius_dev[k]!r}, "
                                 f"rod_length_dev {self.rod_length_dev[k]!r}) do not assemble, in units "
                                 f"of its axle distance {rho:.6g}: {exc}") from None

    def replace(self, **changes: Any) -> Imperfections:
        """A copy with ``changes`` applied (each a number or three numbers)."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict[str, list[float]]:
        """The imperfections as a JSON-ready dict (field -> [disk 1, disk 2, disk 3])."""
        return {name: list(getattr(self, name)) for name in FIELDS}

    def nonzero(self) -> dict[str, list[float]]:
        """Only the fields with a nonzero entry (a compact record)."""
        return {k: v for k, v in self.as_dict().items() if any(x != 0.0 for x in v)}


def apply(spec, p, imp: Imperfections) -> None:
    """Edit the twin's ``spec`` (built by :func:`linkage.twin.builder.build_spec` for ``p``) in place.

    By element name: disk bodies ``disk1..3`` (position, inertia), their pin sites ``P1..3`` and the
    rod bodies ``rod1..3`` (pin radius: the rod's hinge moves with its pin), the rods' bars, end
    sites and inertia (length, mass), joints ``theta1..3`` and ``psi1..3`` (friction, damping) and
    motors ``motor1..3`` (the law's coefficients). Nothing else is touched.
    """
    from linkage.twin import builder as b

    if imp.is_ideal:
        return
    imp.check(p.r, p.R)
    rk, Rk = imp.lengths(p.r, p.R)
    motor, _tendon = b.law_coefficients(p.torque, p.mu, p.nu)
    for k in range(3):
        disk = spec.body(b.DISK_BODIES[k])
        rod = spec.body(b.ROD_BODIES[k])
        if imp.axle_dx[k] or imp.axle_dy[k]:
            disk.pos = [disk.pos[0] + imp.axle_dx[k], disk.pos[1] + imp.axle_dy[k], disk.pos[2]]
        if imp.disk_inertia_dev[k]:
            inertia = p.disk_inertia * (1.0 + imp.disk_inertia_dev[k])
            disk.inertia = [inertia / 2.0, inertia / 2.0, inertia]
        if imp.pin_radius_dev[k]:
            spec.site(b.PIN_SITES[k]).pos = [float(rk[k]), 0.0, 0.0]
            rod.pos = [float(rk[k]), rod.pos[1], rod.pos[2]]
        if imp.rod_length_dev[k] or imp.rod_mass_dev[k]:
            length, mass, a = float(Rk[k]), p.rod_mass * (1.0 + imp.rod_mass_dev[k]), p.rod_radius
            transverse = mass * (length ** 2 / 12.0 + a ** 2 / 4.0)
            rod.mass = mass
            rod.inertia = [mass * a ** 2 / 2.0, transverse, transverse]
            rod.ipos = [length / 2.0, 0.0, 0.0]
            bar = spec.geom(f"{b.ROD_BODIES[k]}_bar")
            z = bar.fromto[2]
            bar.fromto = [0.0, 0.0, z, length, 0.0, z]
            spec.site(b.END_SITES[k]).pos = [length, 0.0, 0.0]
        for jname, fric, damp in ((b.DISK_JOINTS[k], imp.axle_friction[k], imp.axle_damping[k]),
                                  (b.ROD_JOINTS[k], imp.pin_friction[k], imp.pin_damping[k])):
            j = spec.joint(jname)
            if fric:
                j.frictionloss = fric
            if damp:
                j.damping = [damp, 0.0, 0.0]  # polynomial damping (a, b, c): viscous a
        if imp.mu_dev[k] or imp.nu_dev[k]:
            act = spec.actuator(b.MOTORS[k])
            act.damping = [motor[0] * (1.0 + imp.mu_dev[k]), motor[1], motor[2] * (1.0 + imp.nu_dev[k])]


def law_peak_torque(torque: str, mu: float, nu: float) -> float:
    """Largest torque (model units) the law asks of one motor on its own axle: (2 mu / 3) sqrt(mu / (3 nu)).

    Both laws give M(w) = mu w - nu w^3 along one axle (law (15) with the other rates zero), whose
    maximum over w > 0 is at w = sqrt(mu / (3 nu)). Zero without torque or for mu <= 0.
    """
    if torque == "none" or mu <= 0.0:
        return 0.0
    if nu <= 0.0:
        raise ValueError("the law's peak torque is unbounded for nu = 0; give nu > 0")
    return 2.0 * mu / 3.0 * math.sqrt(mu / (3.0 * nu))


@dataclasses.dataclass(frozen=True)
class TableTop:
    """A table-top build in SI units: the scale that turns the model's units into metres, seconds, newton-metres.

    length_m : the axle circle's radius (m; model length 1). time_s : the time unit (s).
    disk_radius_m, disk_thickness_m, density : steel disks (uniform cylinders, kg/m^3), whose
    moment of inertia about the axle is the model's unit of inertia (disk_inertia = 1).
    """

    length_m: float = 0.2
    time_s: float = 0.1
    disk_radius_m: float = 0.08
    disk_thickness_m: float = 0.02
    density: float = 7850.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise ValueError(f"TableTop.{f.name} must be a positive finite number, got {v!r}")

    @property
    def disk_mass_kg(self) -> float:
        """Mass of one steel disk (kg)."""
        return self.density * math.pi * self.disk_radius_m ** 2 * self.disk_thickness_m

    @property
    def inertia_si(self) -> float:
        """The model's unit of moment of inertia: one disk's about its axle (kg m^2)."""
        return 0.5 * self.disk_mass_kg * self.disk_radius_m ** 2

    @property
    def mass_kg(self) -> float:
        """The model's unit of mass (kg): inertia unit / length unit^2."""
        return self.inertia_si / self.length_m ** 2

    @property
    def torque_nm(self) -> float:
        """The model's unit of torque (N m): inertia unit / time unit^2."""
        return self.inertia_si / self.time_s ** 2

    @property
    def rate_si(self) -> float:
        """The model's unit of angular velocity (rad/s)."""
        return 1.0 / self.time_s

    def damping_si(self) -> float:
        """The model's unit of viscous damping (N m s/rad)."""
        return self.inertia_si / self.time_s

    def as_dict(self) -> dict[str, float]:
        """The scale and its derived units as a JSON-ready dict."""
        d = dataclasses.asdict(self)
        d.update(disk_mass_kg=self.disk_mass_kg, inertia_kg_m2=self.inertia_si, mass_unit_kg=self.mass_kg,
                 torque_unit_nm=self.torque_nm, rate_unit_rad_s=self.rate_si,
                 damping_unit_nms=self.damping_si())
        return d
