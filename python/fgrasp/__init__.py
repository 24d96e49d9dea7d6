"""fgrasp: grasp quality under uncertain friction.

Implements "Friction Coefficients and Grasp Synthesis" (Hang, Pokorny, Kragic, IROS 2013): the
L1 grasp quality ``Q_mu`` and its signed form, the friction sensitivity ``S`` and the score
``Phi``, computed by a C++ core (Eigen, libqhull_r, OpenMP) over numpy arrays. Surfaces and
synthesis live in the subpackages `fgrasp.surfaces`, `fgrasp.synthesis` and `fgrasp.stats`;
``docs/architecture.md`` shows how the parts fit.
"""

from fgrasp import _core
from fgrasp.constants import MAX_MAGNITUDE, QUALITY_REL_TOL
from fgrasp.contact_surface import ContactSurface
from fgrasp.gradient import (
    QualityGradient,
    phi_gradient,
    quality_gradient,
    sensitivity_gradient,
    unresisted_wrench,
)
from fgrasp.mesh import Mesh, MeshWarning
from fgrasp.options import QualityOptions
from fgrasp.quality import force_closure, quality, quality_bounds, wrenches
from fgrasp.robust import RobustQuality, robust_quality
from fgrasp.sampling import sample_generic
from fgrasp.scoring.pipeline import score
from fgrasp.sensitivity import (
    first_stable_index,
    friction_grid,
    min_friction,
    phi,
    phi_from,
    sensitivity,
)

__all__ = [
    "wrenches",
    "quality",
    "force_closure",
    "quality_bounds",
    "quality_gradient",
    "unresisted_wrench",
    "sensitivity_gradient",
    "phi_gradient",
    "QualityGradient",
    "sample_generic",
    "sensitivity",
    "phi",
    "phi_from",
    "min_friction",
    "friction_grid",
    "first_stable_index",
    "robust_quality",
    "RobustQuality",
    "score",
    "QualityOptions",
    "ContactSurface",
    "Mesh",
    "MeshWarning",
    "QUALITY_REL_TOL",
    "MAX_MAGNITUDE",
]
__version__: str = _core.__version__
