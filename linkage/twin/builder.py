"""MjSpec builder of the triple-linkage twin: geometry, inertia, constraints, integrator and torque law."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from typing import Any

import mujoco
import numpy as np

from linkage import MODELS_DIR, geometry
from linkage.catalog import (
    DISK_INERTIA_DEFAULT,
    PAPER_MU,
    PAPER_NU,
    PARAMETERS,
    R_PIN_DEFAULT,
    R_ROD_DEFAULT,
    REGULARIZERS,
    ROD_MASS_DEFAULT,
    ROD_RADIUS_DEFAULT,
    TORQUES,
)
from linkage.twin import state as st
from linkage.twin.imperfections import Imperfections, apply

#: The shipped model file (``to_xml(TwinParams())``; a test checks it within :data:`FILE_DIGITS`).
MODEL_DIR = MODELS_DIR / "triple_linkage"
MODEL_XML = MODEL_DIR / "triple_linkage.xml"
SCENE_XML = MODEL_DIR / "scene.xml"

INTEGRATORS = {
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}
#: Largest impedance MuJoCo accepts (mjMAXIMP).
MAX_IMP = 0.9999
#: Significant digits of the numbers :func:`to_xml` writes: lengths, angles and inertias at 10 (the
#: closure of the pose they describe then holds to ~1e-10, far inside the engine's soft closure),
#: the keyframe velocity at 6 (a generic start; the twin lifts any state onto the surface itself).
FILE_DIGITS = 10
FILE_VELOCITY_DIGITS = 6

#: Element names (every element of the model is named).
DISK_BODIES = ("disk1", "disk2", "disk3")
ROD_BODIES = ("rod1", "rod2", "rod3")
DISK_JOINTS = ("theta1", "theta2", "theta3")
ROD_JOINTS = ("psi1", "psi2", "psi3")
PIN_SITES = ("P1", "P2", "P3")
END_SITES = ("P0", "end2", "end3")  # rod ends; rod1's end is the free hinge P0
EQUALITIES = ("close2", "close3")  # end2 -> P0, end3 -> P0
MOTORS = ("motor1", "motor2", "motor3")
#: Body diagonals d = (s1, s2, 1) (unnormalised) of law (15), by the signs (s1, s2).
DIAGONALS = {"diag_pp": (1, 1), "diag_pm": (1, -1), "diag_mp": (-1, 1), "diag_mm": (-1, -1)}
KEYFRAME = "start"

_HEADER = """
triple_linkage.xml: the Thurston-Weeks-MacKay-Hunt triple linkage of S. P. Kuznetsov, "Chaos in
three coupled rotators: from Anosov dynamics to hyperbolic attractors" (Sec. A.2, Fig. 3).
Units: length = the radius of the circle through the three axles; time = the paper's time unit;
mass such that each disk's moment of inertia about its axle is disk_inertia (1 = the paper's unit);
angles in radians. README.md beside this file says where every number comes from.
Parameters (linkage.twin.TwinParams): {summary}
Three disks turn about vertical axles at c_k = exp(2 pi i k/3); disk k carries a pin at radius r,
P_k = c_k (1 - r exp(i theta_k)): the hinge angle of joint theta_k is the paper's theta_k.
Rods of length R hinge on the pins (joints psi_k, rod angle relative to its disk) and meet at P0
(the end of rod1); connect constraints close2, close3 join the ends of rods 2 and 3 to P0, leaving
2 degrees of freedom. Torque law inside the engine: class motor's damping "a 0 c" gives
M_k = -a w_k - c w_k^3 on each axle (a = -mu); law (15) adds four fixed tendons (class diagonal)
along the body diagonals of the velocity cube with cubic damping.
Written by linkage.twin.builder (numbers rounded to 10 significant digits, the keyframe velocity
to 6); edit the builder, not this file: README.md says how to regenerate and check it.
"""


@dataclasses.dataclass(frozen=True)
class TwinParams:
    """Parameters of a twin variant (lengths in units of the disk-centre circle radius, time units).

    r, R : pin radius and rod length. disk_inertia : moment of inertia of a disk about its axle.
    rod_mass : mass of each rod (> 0; thin uniform rod of radius ``rod_radius``).
    timestep : engine step. integrator : ``"RK4"``, ``"Euler"``, ``"implicit"``, ``"implicitfast"``.
    solref : (timeconst, dampratio) of the loop-closure constraints; ``None`` = (2 timestep, 1).
    solimp : (dmin, dmax, width, midpoint, power) of the loop-closure constraints.
    tolerance, iterations : Newton solver settings. torque : ``"none"``, ``"energy"`` (15), ``"self"`` (18).
    mu, nu : the law's gain and saturation (``None`` = the paper's value for the law).
    regularizer : ``"mujoco"`` (MuJoCo's diagonal approximation: the closure mode that moves the
    disks gets an effective impedance well below solimp's, see :mod:`linkage.twin.closure`) or
    ``"calibrated"`` (every closure mode at least at solimp's impedance; applied to the compiled
    model, so the MJCF file is the same).
    imperfections : per-disk manufacturing imperfections (:class:`linkage.twin.imperfections.Imperfections`,
    or a dict of its fields; ``None`` or all zero: the ideal twin, stored as ``None``).
    """

    r: float = R_PIN_DEFAULT
    R: float = R_ROD_DEFAULT
    disk_inertia: float = DISK_INERTIA_DEFAULT
    rod_mass: float = ROD_MASS_DEFAULT
    rod_radius: float = ROD_RADIUS_DEFAULT
    timestep: float = 1e-3
    integrator: str = "RK4"
    solref: tuple[float, float] | None = None
    solimp: tuple[float, float, float, float, float] = (MAX_IMP, MAX_IMP, 0.001, 0.5, 2.0)
    tolerance: float = 1e-10
    iterations: int = 20
    torque: str = "self"
    mu: float | None = None
    nu: float | None = None
    regularizer: str = "mujoco"
    imperfections: Imperfections | None = None

    def __post_init__(self) -> None:
        r, R = geometry.check_lengths(self.r, self.R)
        object.__setattr__(self, "r", r)
        object.__setattr__(self, "R", R)
        imp = self.imperfections
        if isinstance(imp, dict):
            names = [f.name for f in dataclasses.fields(Imperfections)]
            unknown = sorted(set(imp) - set(names))
            if unknown:
                raise TypeError(f"imperfections: unknown field(s) {', '.join(unknown)}; the fields are "
                                f"{', '.join(names)}")
            imp = Imperfections(**imp)
        if imp is not None and not isinstance(imp, Imperfections):
            raise TypeError(f"imperfections must be None, an Imperfections or a dict of its fields, got {imp!r}")
        if imp is not None:
            imp.check(r, R)
        object.__setattr__(self, "imperfections", None if imp is None or imp.is_ideal else imp)
        for name in ("disk_inertia", "rod_mass", "rod_radius"):  # the catalog's ranges first
            object.__setattr__(self, name, PARAMETERS[name].check(getattr(self, name)))
        for name in ("disk_inertia", "rod_mass", "rod_radius", "timestep", "tolerance"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise TypeError(f"{name} must be a real number, got {v!r}")
            if not (math.isfinite(v) and v > 0):
                hint = (" (MuJoCo needs inertia on every moving body; use e.g. 1e-6 for nearly "
                        "massless rods)") if name == "rod_mass" else ""
                raise ValueError(f"{name} must be a positive finite number, got {v!r}{hint}")
            object.__setattr__(self, name, float(v))
        if not self.rod_radius <= self.R / 2.0:
            raise ValueError(f"rod_radius must be <= R / 2 = {self.R / 2.0:g} (a thin rod), got "
                             f"{self.rod_radius!r}")
        # MuJoCo refuses a moving body whose mass or principal inertia is below mjMINVAL
        smallest = (("rod_mass and rod_radius (the rod's inertia m a^2 / 2 about its axis)",
                     self.rod_mass * self.rod_radius ** 2 / 2.0, "e.g. rod_mass >= 1e-6 for nearly "
                     "massless rods"),
                    ("disk_inertia (I / 2 about a diameter of the disk)", self.disk_inertia / 2.0,
                     "disk_inertia is 1 in the paper's units"))
        for what, v, hint in smallest:
            if not v > mujoco.mjMINVAL:
                raise ValueError(f"{what} give {v:.3g}, at or below what MuJoCo accepts (> "
                                 f"{mujoco.mjMINVAL:g}); raise them ({hint})")
        if not isinstance(self.integrator, str) or self.integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {self.integrator!r}")
        if not isinstance(self.torque, str) or self.torque not in TORQUES:
            raise ValueError(f"torque must be one of {', '.join(TORQUES)} (energy = law (15), "
                             f"self = law (18)), got {self.torque!r}")
        if isinstance(self.iterations, bool) or not (isinstance(self.iterations, (int, np.integer))
                                                     and 1 <= self.iterations <= 10_000):
            raise ValueError(f"iterations (of MuJoCo's Newton solver) must be an integer in 1..10000, "
                             f"got {self.iterations!r}")
        mu = PAPER_MU[self.torque] if self.mu is None else self.mu
        nu = PAPER_NU if self.nu is None else self.nu
        object.__setattr__(self, "mu", PARAMETERS["mu"].check(mu))
        object.__setattr__(self, "nu", PARAMETERS["nu"].check(nu))
        solref = (2.0 * self.timestep, 1.0) if self.solref is None else tuple(float(x) for x in self.solref)
        if len(solref) != 2 or not all(math.isfinite(x) for x in solref) or solref[0] <= 0 or solref[1] <= 0:
            raise ValueError(f"solref must be (timeconst > 0, dampratio > 0), got {self.solref!r}")
        if solref[0] < 2.0 * self.timestep * (1.0 - 1e-12):
            raise ValueError(f"solref timeconst {solref[0]!r} is below 2 * timestep = {2 * self.timestep!r}; "
                             "MuJoCo would clamp it (refsafe): raise solref[0] or lower timestep")
        object.__setattr__(self, "solref", solref)
        try:
            solimp = tuple(float(x) for x in self.solimp)
        except (TypeError, ValueError):
            solimp = ()
        if len(solimp) != 5 or not (0 < solimp[0] <= MAX_IMP and 0 < solimp[1] <= MAX_IMP) \
                or not (0 < solimp[2] < math.inf and 0 < solimp[3] < 1 and 1 <= solimp[4] < math.inf):
            raise ValueError(f"solimp must be (dmin, dmax, width, midpoint, power) with 0 < dmin, dmax <= "
                             f"{MAX_IMP}, width > 0, 0 < midpoint < 1 and power >= 1, all finite, got "
                             f"{self.solimp!r}")
        object.__setattr__(self, "solimp", solimp)
        if not isinstance(self.regularizer, str) or self.regularizer not in REGULARIZERS:
            raise ValueError(f"regularizer must be 'mujoco' (MuJoCo's own) or 'calibrated' (every closure "
                             f"mode at solimp's impedance), got {self.regularizer!r}")

    def replace(self, **changes: Any) -> TwinParams:
        """A copy with ``changes`` applied (``solref`` re-derived from the timestep unless given)."""
        if "timestep" in changes and "solref" not in changes and self.solref == (2.0 * self.timestep, 1.0):
            changes["solref"] = None
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        """The parameters as a JSON-serialisable dict."""
        d = dataclasses.asdict(self)
        d["solref"] = list(self.solref)
        d["solimp"] = list(self.solimp)
        d["imperfections"] = None if self.imperfections is None else self.imperfections.as_dict()
        return d


def law_coefficients(torque: str, mu: float, nu: float) -> tuple[np.ndarray, np.ndarray]:
    """Damping polynomials ``(a, b, c)`` of the motors (per axle) and of the diagonal tendons.

    MuJoCo's damping force is ``-(a v + b v|v| + c v^3)``. Law (18): motors ``(-mu, 0, nu)``.
    Law (15): ``nu |w|^2 w`` is the gradient of ``nu |w|^4 / 4`` and
    ``|w|^4 = (2/3) sum_i w_i^4 + (3/4) sum_d (d.w)^4`` over the four unit body diagonals
    ``d = (+-1, +-1, 1)/sqrt(3)``, so motors ``(-mu, 0, 2 nu / 3)`` and, with unnormalised tendon
    coefficients ``(+-1, +-1, 1)`` (``(d.w)^3 d = (D.w)^3 D / 9``), tendons ``(0, 0, nu / 12)``.
    Returns (motor (3,), tendon (3,)).
    """
    if torque == "none":
        return np.zeros(3), np.zeros(3)
    if torque == "self":
        return np.array([-mu, 0.0, nu]), np.zeros(3)
    if torque == "energy":
        return np.array([-mu, 0.0, 2.0 * nu / 3.0]), np.array([0.0, 0.0, nu / 12.0])
    raise ValueError(f"torque must be one of {', '.join(TORQUES)}, got {torque!r}")


def disk_frame_angle(k: int) -> float:
    """Angle alpha_k = 2 pi k / 3 + pi (wrapped to (-pi, pi]) of disk k's body frame (k = 0, 1, 2).

    The pin sits at (r, 0) in that frame, so at hinge angle theta it is at angle
    ``theta + 2 pi k / 3 + pi`` around the axle: ``P_k = c_k (1 - r e^{i theta})``.
    """
    a = 2.0 * math.pi * k / 3.0 + math.pi
    return math.atan2(math.sin(a), math.cos(a))


def _quat_z(angle: float) -> list[float]:
    return [math.cos(angle / 2.0), 0.0, 0.0, math.sin(angle / 2.0)]


def keyframe_state(p: TwinParams) -> tuple[np.ndarray, np.ndarray]:
    """(theta (3,), theta_dot (3,)) of the keyframe ``start``.

    theta: the uniform-rotation pose ``theta_k = pi/2 - 2 pi k / 3`` (a rigid translation of the pin
    triangle, closed for every r at R = 1; for R != 1 the nearest closure-surface point along the
    uniform direction's gradient flow). theta_dot: ``(0, 0.2, 0)`` projected on the tangent plane
    of the closure surface (a generic velocity at the scale sqrt(mu / nu) of the self-rotators).
    """
    theta = np.array([math.pi / 2.0 - 2.0 * math.pi * k / 3.0 for k in range(3)])
    theta = st.project_theta(theta, p.r, p.R)
    omega = st.project_omega(theta, np.array([0.0, 0.2, 0.0]), p.r, p.R)
    return theta, omega


def _rounder(digits: int | None):
    """``num(x)``: ``x`` as a float, or rounded to ``digits`` significant digits (``-0`` -> ``0``)."""
    if digits is None:
        return float

    def num(x: float) -> float:
        return float(f"{float(x):.{digits}g}") + 0.0

    return num


#: The default class every body of the mechanism carries (``childclass``), and its sub-classes.
CLASS = "triple_linkage"
#: MuJoCo's visual geom group (Menagerie's convention: 2 visual, 3 collision; nothing collides here).
VISUAL_GROUP = 2
#: Named materials: the disks, their marks, the pins, and one colour per disk for its rod
#: (matplotlib's tab:blue, tab:orange, tab:green, the colours of the project's figures).
MATERIALS = {
    "disk": (0.55, 0.58, 0.62, 1.0),
    "mark": (0.15, 0.15, 0.15, 1.0),
    "pin": (0.1, 0.1, 0.1, 1.0),
    "rod1": (0.122, 0.467, 0.706, 1.0),
    "rod2": (1.0, 0.498, 0.055, 1.0),
    "rod3": (0.173, 0.627, 0.173, 1.0),
}
ROD_MATERIALS = ("rod1", "rod2", "rod3")


def _add_classes(s: mujoco.MjSpec, p: TwinParams, n, motor_poly: np.ndarray,
                 tendon_poly: np.ndarray) -> dict[str, mujoco.MjsDefault]:
    """Materials and the default classes of the model: what every element of a kind shares."""
    for name, rgba in MATERIALS.items():
        s.add_material(name=name, rgba=list(rgba))
    main = s.add_default(CLASS, s.default)
    main.joint.type = mujoco.mjtJoint.mjJNT_HINGE
    main.joint.axis = [0.0, 0.0, 1.0]
    main.geom.contype = 0
    main.geom.conaffinity = 0
    main.geom.group = VISUAL_GROUP
    main.site.group = VISUAL_GROUP
    cls = {}
    names = ["disk", "mark", "rod", "pin", "end", "hinge", "motor"]
    if p.torque == "energy":
        names.append("diagonal")
    for name in names:
        cls[name] = s.add_default(name, main)
    disk_radius = p.r + 2.0 * p.rod_radius
    cls["disk"].geom.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    cls["disk"].geom.size = [n(disk_radius), 0.01, 0.0]
    cls["disk"].geom.pos = [0.0, 0.0, -0.02]
    cls["disk"].geom.material = "disk"
    cls["mark"].geom.type = mujoco.mjtGeom.mjGEOM_BOX
    cls["mark"].geom.size = [n(p.r / 2.0), 0.004, 0.002]
    cls["mark"].geom.pos = [n(p.r / 2.0), 0.0, -0.008]
    cls["mark"].geom.material = "mark"
    cls["rod"].geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    cls["rod"].geom.size = [p.rod_radius, 0.0, 0.0]
    for name, size in (("pin", 0.015), ("end", 0.012), ("hinge", 0.02)):
        cls[name].site.size = [size, 0.0, 0.0]
        cls[name].site.material = "pin"
    cls["motor"].actuator.ctrlrange = [-1.0, 1.0]
    cls["motor"].actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    cls["motor"].actuator.damping = [n(x) for x in motor_poly]
    if "diagonal" in cls:
        cls["diagonal"].tendon.damping = [n(x) for x in tendon_poly]
    return cls


def build_spec(p: TwinParams | None = None, *, digits: int | None = None,
               velocity_digits: int | None = None) -> mujoco.MjSpec:
    """The :class:`mujoco.MjSpec` of the twin with parameters ``p`` (default :class:`TwinParams`).

    ``digits`` / ``velocity_digits``: round the computed numbers (pose, inertia, sizes / the
    keyframe velocity) to that many significant digits, as :func:`to_xml` does for a file a person
    reads; ``None`` (the default) keeps them exact, as the twin uses them.
    """
    p = TwinParams() if p is None else p
    n = _rounder(digits)
    nv = _rounder(velocity_digits)
    s = mujoco.MjSpec()
    s.modelname = "triple_linkage"
    summary = (f"r={p.r!r} R={p.R!r} disk_inertia={p.disk_inertia!r} rod_mass={p.rod_mass!r} "
               f"timestep={p.timestep!r} integrator={p.integrator} solref={list(p.solref)!r} "
               f"solimp={list(p.solimp)!r} torque={p.torque} mu={p.mu!r} nu={p.nu!r}")
    s.comment = _HEADER.format(summary=summary)
    s.compiler.degree = False
    o = s.option
    o.timestep = p.timestep
    o.integrator = INTEGRATORS[p.integrator]
    o.solver = mujoco.mjtSolver.mjSOL_NEWTON
    o.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    o.tolerance = p.tolerance
    o.iterations = int(p.iterations)
    s.stat.center = [0.0, 0.0, 0.0]
    s.stat.extent = 1.5

    # The model's reference configuration (qpos0) is the keyframe pose, so that a reset (and the
    # first frame of MuJoCo's viewer) is a closed linkage: the body frames are drawn at that pose
    # and the joints carry it as ``ref``; the hinge angle still equals theta_k exactly.
    theta0, omega0 = keyframe_state(p)
    qpos0, qvel0 = st.lift_arrays(theta0, omega0, p.r, p.R)
    motor_poly, tendon_poly = law_coefficients(p.torque, p.mu, p.nu)
    cls = _add_classes(s, p, n, motor_poly, tendon_poly)
    w = s.worldbody
    rod_z = (0.0, 0.025, 0.05)  # visual layering of the rods (their joints and ends are at z = 0)
    for k in range(3):
        c = geometry.CENTRES[k]
        disk = w.add_body(name=DISK_BODIES[k], childclass=CLASS, pos=[n(c[0]), n(c[1]), 0.0],
                          quat=[n(x) for x in _quat_z(disk_frame_angle(k) + float(theta0[k]))])
        disk.explicitinertial = True
        disk.mass = 1.0
        disk.inertia = [n(p.disk_inertia / 2.0), n(p.disk_inertia / 2.0), n(p.disk_inertia)]
        disk.ipos = [0.0, 0.0, 0.0]
        disk.add_joint(name=DISK_JOINTS[k], ref=n(theta0[k]))
        disk.add_geom(cls["disk"], name=f"{DISK_BODIES[k]}_plate")
        disk.add_geom(cls["mark"], name=f"{DISK_BODIES[k]}_mark")
        disk.add_site(cls["pin"], name=PIN_SITES[k], pos=[p.r, 0.0, 0.0])
        psi0 = float(qpos0[st.PSI_IDX[k]])
        rod = disk.add_body(name=ROD_BODIES[k], pos=[p.r, 0.0, 0.0], quat=[n(x) for x in _quat_z(psi0)])
        rod.explicitinertial = True
        rod.mass = p.rod_mass
        a = p.rod_radius
        transverse = p.rod_mass * (p.R ** 2 / 12.0 + a ** 2 / 4.0)
        rod.inertia = [n(p.rod_mass * a ** 2 / 2.0), n(transverse), n(transverse)]
        rod.ipos = [n(p.R / 2.0), 0.0, 0.0]
        rod.add_joint(name=ROD_JOINTS[k], ref=n(psi0))
        z = rod_z[k]
        rod.add_geom(cls["rod"], name=f"{ROD_BODIES[k]}_bar", fromto=[0.0, 0.0, z, p.R, 0.0, z],
                     material=ROD_MATERIALS[k])
        rod.add_site(cls["hinge" if k == 0 else "end"], name=END_SITES[k], pos=[p.R, 0.0, 0.0])
    for name, k in zip(EQUALITIES, (1, 2)):
        e = s.add_equality(name=name, type=mujoco.mjtEq.mjEQ_CONNECT, objtype=mujoco.mjtObj.mjOBJ_SITE,
                           name1=END_SITES[k], name2=END_SITES[0])
        e.solref = list(p.solref)
        e.solimp = list(p.solimp)

    if p.torque == "energy":
        for name, (s1, s2) in DIAGONALS.items():
            t = s.add_tendon(cls["diagonal"], name=name)
            for jname, coef in zip(DISK_JOINTS, (s1, s2, 1)):
                t.wrap_joint(jname, float(coef))
    for k in range(3):
        act = s.add_actuator(cls["motor"], name=MOTORS[k], target=DISK_JOINTS[k],
                             trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_motor()

    s.add_key(name=KEYFRAME, qpos=[n(x) for x in qpos0], qvel=[nv(x) for x in qvel0])
    if p.imperfections is not None:  # by element name; the keyframe stays the ideal pose
        apply(s, p, p.imperfections)
        s.comment += f"Imperfections (linkage.twin.imperfections): {p.imperfections.nonzero()}\n"
    return s


def build_model(p: TwinParams | None = None) -> mujoco.MjModel:
    """The compiled :class:`mujoco.MjModel` of :func:`build_spec` (regulariser calibrated if ``p`` asks)."""
    p = TwinParams() if p is None else p
    m = build_spec(p).compile()
    if p.regularizer == "calibrated":
        from linkage.twin.closure import calibrate_regularizer

        calibrate_regularizer(m, m.key(KEYFRAME).qpos.copy())
    return m


def to_xml(p: TwinParams | None = None) -> str:
    """The MJCF text of the twin with parameters ``p`` (the shipped file for the defaults).

    Computed numbers are rounded to :data:`FILE_DIGITS` significant digits (the keyframe velocity
    to :data:`FILE_VELOCITY_DIGITS`): a file a person reads, and one whose text does not depend on
    the last bit of a machine's ``atan2``.
    """
    spec = build_spec(p, digits=FILE_DIGITS, velocity_digits=FILE_VELOCITY_DIGITS)
    spec.compiler.savecompiled = False  # the numbers as given (the default writes 6 digits)
    return spec.to_xml()


def _numbers(text: str) -> list[float] | None:
    try:
        return [float(x) for x in text.split()]
    except ValueError:
        return None


def xml_differences(a: str, b: str, *, rtol: float = 10.0 ** (1 - FILE_DIGITS),
                    atol: float = 1e-12) -> list[str]:
    """Where two MJCF texts differ: element paths, attribute names, and numbers beyond tolerance.

    Numbers are compared with ``|x - y| <= atol + rtol |y|``. The default ``rtol`` is one unit in
    the last digit that :func:`to_xml` writes: a computed value whose last bit differs between two
    machines can round to either neighbour. Comments are ignored. Returns ``[]`` when they agree.
    """
    import xml.etree.ElementTree as ET

    out: list[str] = []

    def walk(x: ET.Element, y: ET.Element, path: str) -> None:
        here = f"{path}/{x.tag}" + (f"[{x.get('name')}]" if x.get("name") else "")
        if x.tag != y.tag:
            out.append(f"{here}: element {x.tag!r} against {y.tag!r}")
            return
        for key in sorted(set(x.attrib) | set(y.attrib)):
            u, v = x.get(key), y.get(key)
            if u is None or v is None:
                out.append(f"{here}@{key}: only in {'first' if v is None else 'second'}")
                continue
            nu, nv = _numbers(u), _numbers(v)
            if nu is not None and nv is not None and len(nu) == len(nv):
                if not np.allclose(nu, nv, rtol=rtol, atol=atol):
                    out.append(f"{here}@{key}: {u!r} against {v!r}")
            elif u != v:
                out.append(f"{here}@{key}: {u!r} against {v!r}")
        kx, ky = list(x), list(y)
        if len(kx) != len(ky):
            out.append(f"{here}: {len(kx)} children against {len(ky)}")
        for cx, cy in zip(kx, ky):
            walk(cx, cy, here)

    walk(ET.fromstring(a), ET.fromstring(b), "")
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m linkage.twin model [--write | --check]``: regenerate or check the shipped XML."""
    ap = argparse.ArgumentParser(prog="python -m linkage.twin model", description=main.__doc__)
    ap.add_argument("--write", action="store_true", help=f"write {MODEL_XML}")
    ap.add_argument("--check", action="store_true", help="exit 1 if the shipped file differs")
    args = ap.parse_args(argv)
    text = to_xml()
    if args.write:
        MODEL_XML.parent.mkdir(parents=True, exist_ok=True)
        MODEL_XML.write_text(text)
        print(f"wrote {MODEL_XML}", file=sys.stderr)
        return 0
    if args.check:
        diff = xml_differences(MODEL_XML.read_text(), text) if MODEL_XML.is_file() else ["missing"]
        print("up to date" if not diff else f"{MODEL_XML} differs from the builder's output: "
              + "; ".join(diff[:5]), file=sys.stderr)
        return 0 if not diff else 1
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
