"""The one table of the project's names and defaults: systems, torque laws, regularisers, parameters, the paper's values.

It imports nothing of the project (and nothing outside the standard library), so that every layer
(the reduced equations, the twin, the sweeps, the report, the command line) reads the same names
from here. Units: lengths in units of the radius of the circle through the axles, time in the
paper's time unit (the circuits: the dimensionless time tau of (25)), unit disk inertia.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Law:
    """A torque law: its name, its integer code in the compiled kernels, a label and its source."""

    name: str
    code: int
    label: str
    formula: str
    source: str


#: The torque laws M(theta_dot) acting on the disks.
LAWS: dict[str, Law] = {
    "none": Law("none", 0, "no torque", "M = 0: the conservative geodesic flow", "eqs. (8), (13)"),
    "energy": Law("energy", 1, "law (15)", "M_i = (mu - nu |w|^2) w_i", "eq. (15)"),
    "self": Law("self", 2, "law (18)", "M_i = (mu - nu w_i^2) w_i", "eq. (18), docs/errata.md"),
}
TORQUES: tuple[str, ...] = tuple(LAWS)
#: The laws that drive the motion (the comparison and the paper's statistics use these).
DRIVING_LAWS: tuple[str, ...] = ("energy", "self")


def check_law_keywords(system: str, torque: str, given: object) -> None:
    """``TypeError`` if the keywords ``given`` mix the torque law's gains and the conservative W.

    With ``torque == "none"`` the gains mu, nu do not apply; with a law, W does not (the law sets
    the energy itself). ``system`` names the system in the message.
    """
    keys = set(given)  # type: ignore[call-overload]
    if torque == "none":
        bad = sorted({"mu", "nu"} & keys)
        if bad:
            raise TypeError(f"{system}: {', '.join(bad)} do not apply with torque 'none' (they are the "
                            f"gains of the torque laws energy/self)")
    elif "W" in keys:
        raise TypeError(f"{system}: W (kinetic energy of the conservative flow) applies only with "
                        f"torque 'none'; the torque law {torque!r} sets the energy itself")


@dataclass(frozen=True)
class SystemInfo:
    """A system of the project: its name, what it is, the paper's equations and its state."""

    name: str
    label: str
    equations: str
    state: tuple[str, ...]


_LINKAGE_STATE = ("theta1", "theta2", "theta3", "theta_dot1", "theta_dot2", "theta_dot3")
_CIRCUIT_STATE = ("theta1", "theta2", "theta3", "u1", "u2", "u3", "w")
#: The electronic twin's state: (27)'s and the theta demodulator's outputs x_k, y_k (V).
_SPICE_STATE = (*_CIRCUIT_STATE, "x1", "x2", "x3", "y1", "y2", "y3")

#: Every system :func:`linkage.registry.make_system` builds, in the order the CLI lists them.
SYSTEM_INFO: dict[str, SystemInfo] = {
    "geodesic": SystemInfo("geodesic", "geodesic flow on the Schwarz surface", "(8), (9)", _LINKAGE_STATE),
    "hinge": SystemInfo("hinge", "hinge model with a torque law", "(13), (14), (15)/(18)", _LINKAGE_STATE),
    "exact": SystemInfo("exact", "finite-r linkage, massless rods", "(10), (11)", _LINKAGE_STATE),
    "massive": SystemInfo("massive", "finite-r linkage, massive rods (the twin's reduced counterpart)",
                          "(10), (11) + rods", _LINKAGE_STATE),
    "twin": SystemInfo("twin", "the MuJoCo twin", "models/triple_linkage", _LINKAGE_STATE),
    "potential": SystemInfo("potential", "potential model", "(21)", _LINKAGE_STATE),
    "circuit": SystemInfo("circuit", "circuit equations", "(27)", _CIRCUIT_STATE),
    "circuit-averaged": SystemInfo("circuit-averaged", "averaged circuit equations", "(29)", _CIRCUIT_STATE),
    "circuit-spice": SystemInfo("circuit-spice", "the chaos generator in ngspice (the electronic twin)",
                                "models/chaos_generator, (22)-(24)", _SPICE_STATE),
}
SYSTEMS: tuple[str, ...] = tuple(SYSTEM_INFO)
#: The twins: simulated by an engine (MuJoCo, ngspice), not by the reduced package's kernels.
TWIN_SYSTEMS: tuple[str, ...] = ("twin", "circuit-spice")
REDUCED_SYSTEMS: tuple[str, ...] = tuple(n for n in SYSTEMS if n not in TWIN_SYSTEMS)
#: The systems without a tangent map (ngspice gives no derivatives): the tangent-based tools
#: (lyapunov spectra, angles, CLVs) refuse them; their largest exponent comes from nearby runs.
NO_TANGENT_SYSTEMS: tuple[str, ...] = ("circuit-spice",)
#: The reduced systems integrated on the closure constraint with a projection after each step
#: (the potential model and the circuits have no constraint; the twin's closure is the engine's).
CONSTRAINED_SYSTEMS: tuple[str, ...] = ("geodesic", "hinge", "exact", "massive")

#: Loop-closure regularisers of the twin (linkage.twin.closure, docs/twin.md).
REGULARIZERS: dict[str, str] = {
    "mujoco": "MuJoCo's own diagonal estimate (the closure mode that moves the disks gets an "
              "impedance of 0.5-0.77)",
    "calibrated": "the rods' inverse weights rescaled after compiling, so that every closure mode "
                  "gets solimp's impedance",
}


@dataclass(frozen=True)
class Parameter:
    """A physical parameter common to the systems: flag, unit, help text and valid range.

    ``lo``: the lower bound (``None``: any finite value); ``strict``: the bound itself excluded.
    """

    name: str
    flag: str
    unit: str
    help: str
    lo: float | None = None
    strict: bool = False

    def check(self, value: object, what: str | None = None) -> float:
        """``value`` as a finite float within the range; else ``TypeError``/``ValueError`` naming it."""
        import math

        name = what or self.name
        if isinstance(value, bool) or (not isinstance(value, (int, float)) and not _is_real(value)):
            raise TypeError(f"{name} must be a real number ({self.unit}), got {value!r}")
        f = float(value)  # type: ignore[arg-type]
        if not math.isfinite(f):
            raise ValueError(f"{name} must be finite ({self.unit}), got {value!r}")
        if self.lo is not None and (f <= self.lo if self.strict else f < self.lo):
            raise ValueError(f"{name} must be {'>' if self.strict else '>='} {self.lo:g} "
                             f"({self.help}), got {f!r}")
        return f


def _is_real(value: object) -> bool:
    """True for numpy's real scalars, without importing numpy here."""
    kind = getattr(getattr(value, "dtype", None), "kind", None)
    return kind in ("f", "i", "u") and getattr(value, "shape", None) == ()


#: The common physical parameters, in the order of ``make_system``'s keywords and the CLI's options.
PARAMETERS: dict[str, Parameter] = {p.name: p for p in (
    Parameter("mu", "--mu", "1/time", "torque-law gain mu (laws (15), (18), model (21), (27), (29))"),
    Parameter("nu", "--nu", "time", "torque-law saturation nu", lo=0.0),
    Parameter("W", "--W", "energy", "kinetic energy W of the conservative geodesic flow (8)",
              lo=0.0, strict=True),
    Parameter("r", "--r", "length", "pin radius r of the linkage, in units of the disk-centre "
              "circle radius", lo=0.0, strict=True),
    Parameter("R", "--R", "length", "rod length R (R = 1: the Schwarz surface at r -> 0)",
              lo=0.0, strict=True),
    Parameter("rod_mass", "--rod-mass", "mass", "mass of each rod (twin: > 0; massive: >= 0, 0 is the "
              "exact model)", lo=0.0),
    Parameter("rod_radius", "--rod-radius", "length", "radius of each rod (twin, massive): its inertia "
              "m (R^2/12 + a^2/4) about its centre", lo=0.0),
    Parameter("disk_inertia", "--disk-inertia", "mass length^2", "moment of inertia of each disk about "
              "its axle (twin, massive; the paper's: 1)", lo=0.0, strict=True),
    Parameter("gamma", "--gamma", "1/tau", "leak rate gamma of the circuit models (27), (29)", lo=0.0),
    Parameter("Omega", "--Omega", "rad/tau", "reference frequency Omega of the circuit model (27)",
              lo=0.0, strict=True),
)}
#: The keyword names alone (``make_system``'s common keywords, the sweepable parameters).
COMMON: tuple[str, ...] = tuple(PARAMETERS)


@dataclass(frozen=True)
class PaperValue:
    """A number of the paper with the equation or figure it comes from."""

    value: float
    source: str


#: The paper's values (dimensionless), each with its source.
PAPER: dict[str, PaperValue] = {
    "nu": PaperValue(1.5, "Figs. 4-14"),
    "mu_energy": PaperValue(0.12, "Fig. 4, law (15)"),
    "mu_self": PaperValue(0.06, "Figs. 6, 10, law (18) and model (21)"),
    "mu_energy_strong": PaperValue(0.75, "Fig. 5"),
    "mu_self_strong": PaperValue(0.39, "Figs. 9, 14"),
    "W_geodesic": PaperValue(0.3, "Fig. 2"),
    "kappa": PaperValue(0.70, "lambda = +- kappa sqrt(W) of the geodesic flow (8), Sec. 2"),
    "mu_potential_transition": PaperValue(0.54, "Figs. 12, 13: chaos -> limit cycle"),
    "circuit_mu": PaperValue(0.07497, "eq. (30)"),
    "circuit_nu": PaperValue(1.73156, "eq. (30)"),
    "circuit_gamma": PaperValue(0.05, "eq. (30)"),
    "circuit_Omega": PaperValue(20.1062, "eq. (30)"),
    "circuit_mu_nonhyperbolic": PaperValue(0.4544, "Fig. 24 (d)-(f), R1 = 2.5 kOhm"),
}
#: Default gain of each law (the paper's): law (15) at Fig. 4, law (18) at Fig. 6; 0 without torque.
PAPER_MU: dict[str, float] = {"none": 0.0, "energy": PAPER["mu_energy"].value,
                              "self": PAPER["mu_self"].value}
PAPER_NU: float = PAPER["nu"].value
#: The circuit's parameters (30) from the nominal components.
CIRCUIT_DEFAULTS: dict[str, float] = {k: PAPER[f"circuit_{k}"].value for k in ("mu", "nu", "gamma", "Omega")}
#: The paper's four parameter sets of the statistics (Figs. 4-10): (law, mu) at nu = PAPER_NU.
PAPER_CASES: tuple[tuple[str, float], ...] = (
    ("energy", PAPER["mu_energy"].value), ("energy", PAPER["mu_energy_strong"].value),
    ("self", PAPER["mu_self"].value), ("self", PAPER["mu_self_strong"].value),
)
#: Default kinetic energy of the conservative flows (Fig. 2).
W_DEFAULT: float = PAPER["W_geodesic"].value
#: Default pin radius and rod length of the finite-r models and the twin.
R_PIN_DEFAULT: float = 0.1
R_ROD_DEFAULT: float = 1.0
#: Default rods and disks of the models with inertia (the twin, ``massive``): rod mass and radius
#: (a uniform cylinder), disk moment of inertia (the paper's unit).
ROD_MASS_DEFAULT: float = 0.01
ROD_RADIUS_DEFAULT: float = 0.01
DISK_INERTIA_DEFAULT: float = 1.0

_TORQUE_UNIT = "mass length^2/time^2"
#: Imperfections of the twin (``linkage.twin.imperfections``): one value per disk k = 1..3, each
#: independent. Relative deviations are fractions (0.001 = 0.1 %); torques in the model's units.
IMPERFECTIONS: dict[str, Parameter] = {p.name: p for p in (
    Parameter("axle_dx", "--axle-dx", "length", "x offset of each axle from its vertex c_k"),
    Parameter("axle_dy", "--axle-dy", "length", "y offset of each axle from its vertex c_k"),
    Parameter("pin_radius_dev", "--pin-radius-dev", "1", "relative deviation e of each pin radius, "
              "r_k = r (1 + e)", lo=-1.0, strict=True),
    Parameter("rod_length_dev", "--rod-length-dev", "1", "relative deviation e of each rod length, "
              "R_k = R (1 + e)", lo=-1.0, strict=True),
    Parameter("disk_inertia_dev", "--disk-inertia-dev", "1", "relative deviation e of each disk "
              "inertia, I_k = I (1 + e)", lo=-1.0, strict=True),
    Parameter("rod_mass_dev", "--rod-mass-dev", "1", "relative deviation e of each rod mass, "
              "m_k = m (1 + e)", lo=-1.0, strict=True),
    Parameter("axle_friction", "--axle-friction", _TORQUE_UNIT, "Coulomb friction torque "
              "(frictionloss) of each disk axle", lo=0.0),
    Parameter("axle_damping", "--axle-damping", "mass length^2/time", "viscous damping of each disk "
              "axle", lo=0.0),
    Parameter("pin_friction", "--pin-friction", _TORQUE_UNIT, "Coulomb friction torque "
              "(frictionloss) of each rod's pin joint", lo=0.0),
    Parameter("pin_damping", "--pin-damping", "mass length^2/time", "viscous damping of each rod's "
              "pin joint", lo=0.0),
    Parameter("mu_dev", "--mu-dev", "1", "relative deviation e of each motor's gain, mu_k = mu (1 + e)",
              lo=-1.0),
    Parameter("nu_dev", "--nu-dev", "1", "relative deviation e of each motor's saturation, "
              "nu_k = nu (1 + e)", lo=-1.0),
)}
#: Tolerances of the Monte Carlo of built devices (``linkage robustness``): half-widths of uniform
#: draws per element (friction and damping: drawn in [0, tolerance]), with their defaults.
TOLERANCES: dict[str, Parameter] = {p.name: p for p in (
    Parameter("axle", "--tol-axle", "length", "axle position tolerance (each of x, y)", lo=0.0),
    Parameter("pin_radius", "--tol-pin-radius", "1", "relative tolerance of the pin radii", lo=0.0),
    Parameter("rod_length", "--tol-rod-length", "1", "relative tolerance of the rod lengths", lo=0.0),
    Parameter("disk_inertia", "--tol-disk-inertia", "1", "relative tolerance of the disk inertias",
              lo=0.0),
    Parameter("rod_mass", "--tol-rod-mass", "1", "relative tolerance of the rod masses", lo=0.0),
    Parameter("friction", "--tol-friction", "1", "largest bearing friction torque (axles and pins), "
              "as a fraction of the law's peak torque per axle", lo=0.0),
    Parameter("damping", "--tol-damping", "1", "largest bearing viscous damping (axles and pins), as a "
              "fraction of the law's gain mu", lo=0.0),
    Parameter("mu", "--tol-mu", "1", "relative tolerance of the motors' gains mu_k", lo=0.0),
    Parameter("nu", "--tol-nu", "1", "relative tolerance of the motors' saturations nu_k", lo=0.0),
)}
#: Default tolerances: lengths +-0.1 %, inertias and masses +-1 %, bearing friction up to 2 % of the
#: law's peak torque and damping up to 2 % of mu, motor coefficients +-1 %.
TOLERANCE_DEFAULTS: dict[str, float] = {"axle": 1e-3, "pin_radius": 1e-3, "rod_length": 1e-3,
                                        "disk_inertia": 1e-2, "rod_mass": 1e-2, "friction": 0.02,
                                        "damping": 0.02, "mu": 1e-2, "nu": 1e-2}


def law_label(name: str) -> str:
    """'law (15)' for 'energy', and so on; a clear error for an unknown law."""
    try:
        return LAWS[name].label
    except KeyError:
        raise ValueError(f"unknown torque law {name!r}; choose one of: {', '.join(TORQUES)} "
                         "(energy = law (15), self = law (18))") from None


def check_torque(name: object) -> str:
    """``name`` if it is a torque law, else a ``ValueError`` listing the laws."""
    if not isinstance(name, str) or name not in LAWS:
        raise ValueError(f"unknown torque law {name!r}; choose one of: {', '.join(TORQUES)} "
                         "(energy = law (15), self = law (18))")
    return name
