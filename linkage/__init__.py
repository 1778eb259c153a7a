"""The physical systems of the triple linkage: geometry, MuJoCo twin, reduced equations, torque laws, rendering."""

__version__ = "0.1.0"
