"""Grasp synthesis by gradient ascent on contact coordinates (paper Sec. III-C, IV-D, IV-E).

A grasp with m contacts on a contact surface (`fgrasp.contact_surface`: a parametric
`fgrasp.surfaces.Surface` or a mesh) is an array of contact coordinates; the objectives are
functions of them, vectorised over batches of grasps:

- `fgrasp.synthesis.objectives`: ``F_mu`` (signed quality) and ``H`` (Phi);
- `fgrasp.synthesis.gradients`: finite-difference gradients in local tangent coordinates;
- `fgrasp.synthesis.ascent`: the fixed-step ascent engine and its `AscentResult`;
- `fgrasp.synthesis.procedures`: `ascend`, `ascend_phi` and `algorithm1`.
"""

from fgrasp.constants import FD_STEP
from fgrasp.synthesis.ascent import RULES, AscentResult, gradient_ascent
from fgrasp.synthesis.gradients import SCHEMES, fd_gradient, stencil
from fgrasp.synthesis.objectives import F_mu, H, SignedQuality
from fgrasp.synthesis.procedures import algorithm1, ascend, ascend_phi, friction_schedule

__all__ = [
    "FD_STEP",
    "RULES",
    "SCHEMES",
    "AscentResult",
    "F_mu",
    "H",
    "SignedQuality",
    "friction_schedule",
    "fd_gradient",
    "stencil",
    "gradient_ascent",
    "ascend",
    "ascend_phi",
    "algorithm1",
]
