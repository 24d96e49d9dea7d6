"""fgrasp: grasp quality under uncertain friction.

Implements "Friction Coefficients and Grasp Synthesis" (Hang, Pokorny, Kragic, IROS 2013):
the L1 grasp quality ``Q_mu`` and its signed form, computed by a C++ core (Eigen, libqhull_r,
OpenMP) and exposed over numpy arrays.
"""

from fgrasp.quality import force_closure, quality, wrenches
from fgrasp.sampling import sample_generic
from fgrasp.sensitivity import first_stable_index, friction_grid, min_friction, phi, sensitivity
from fgrasp.tolerances import QUALITY_REL_TOL

__all__ = ["wrenches", "quality", "force_closure", "sample_generic", "sensitivity", "phi", "min_friction", "friction_grid", "first_stable_index", "QUALITY_REL_TOL"]
__version__ = "0.1.0"
