"""Every tolerance and default of fgrasp, in one place.

The quality tolerances are defined by the C++ core (``cpp/include/fgrasp/tolerance.hpp``) and
read from it here, so both languages share one value. Why each value is what it is:
``docs/architecture.md`` (tolerance policy) and the algorithm notes in ``docs/algorithms/``.
"""

from __future__ import annotations

from fgrasp._core import MAX_CONTACTS, MAX_EDGES, MAX_MAGNITUDE, MAX_SAMPLES, QUALITY_REL_TOL

__all__ = [
    "QUALITY_REL_TOL",
    "MAX_MAGNITUDE",
    "MAX_EDGES",
    "MAX_CONTACTS",
    "MAX_SAMPLES",
    "MAX_THREADS",
    "EDGES",
    "TORQUE_SCALE",
    "METHOD",
    "METHODS",
    "CONTACT",
    "CONTACTS",
    "SOFT_MODEL",
    "SOFT_MODELS",
    "MU",
    "SENSITIVITY_A",
    "SENSITIVITY_B",
    "SENSITIVITY_N",
    "MAX_SENSITIVITY_N",
    "MU_MAX",
    "MIN_FRICTION_TOL",
    "FD_STEP",
    "FRAME_STEP",
    "RADIUS_FD_STEP",
    "SAMPLING_GRID",
    "BISECTION_STEPS",
    "MAX_GRID",
    "MAX_TRIPLE_CONTACTS",
    "SIMPLEX_TOL",
    "BOUNDARY_TOL",
    "TABLE_I_Q_MINS",
    "TABLE_I_S_MAXS",
]

# -- Tolerances of the quality (shared with the C++ core) ---------------------------------------
# QUALITY_REL_TOL: |Q^| <= QUALITY_REL_TOL * max(1, max_ij |w_ij|) is snapped to exactly 0 (a facet
# through the origin), and a grasp is force-closed iff Q^ lies above that band.
# MAX_MAGNITUDE: friction values, torque scales, coordinates and lever arms above it, and normals or
# tangents whose norm lies outside [1 / MAX_MAGNITUDE, MAX_MAGNITUDE], are rejected (ValueError):
# beyond it the hull computations would overflow in doubles.
# MAX_EDGES (1024), MAX_CONTACTS (256 per grasp), MAX_SAMPLES (2^31 - 1 per call): the sizes the
# core accepts; beyond them a call would run for hours or exhaust memory, so it is refused.
MAX_THREADS = 4096
"""The most OpenMP threads a call may ask for."""

# -- Defaults of the quality (paper Sec. II-A) --------------------------------------------------
EDGES = 8
"""Edges l of the linearised friction cone (the paper's l = 8)."""
TORQUE_SCALE = 1.0
"""Multiplier of the torques (the paper uses none; GraspIt! divides by the object's radius)."""
METHOD = "auto"
"""Quality algorithm: the fast certified path with qhull where it cannot certify."""
METHODS = ("auto", "qhull", "fast")
CONTACT = "point"
"""Contact model: the paper's point contacts with Coulomb friction."""
CONTACTS = ("point", "soft")
SOFT_MODEL = "decoupled"
"""Soft contacts: torsion bounded independently of the tangential force."""
SOFT_MODELS = ("decoupled", "elliptic")

# -- Defaults of sensitivity and Phi (Definition 3.1, Sec. III-A) -------------------------------
MU = 0.6
"""The assumed friction coefficient of Q_mu and Phi."""
SENSITIVITY_A = 0.2
SENSITIVITY_B = 1.0
SENSITIVITY_N = 20
"""The friction interval [a, b] and its n sub-intervals of S^n_{a,b}."""
MAX_SENSITIVITY_N = 1_000_000
"""The most sub-intervals of a friction grid (the grid holds n + 1 values)."""
MU_MAX = 5.0
"""Upper end of the bisection of `fgrasp.min_friction`."""
MIN_FRICTION_TOL = 1e-6
"""Absolute tolerance of `fgrasp.min_friction`."""

# -- Synthesis (Sec. III-C, IV-D, IV-E) ---------------------------------------------------------
FD_STEP = 1e-4
"""Finite-difference step h of the ascent gradients, in surface coordinates: Q^ changes by about
|g| h ~ 1e-5 across a stencil, far above the core's rounding (~1e-14), and a stencil seldom
straddles a kink of the minimum over facets or a jump of S."""

FRAME_STEP = 1e-5
"""Step of the central differences of a contact frame (normals, cone tangents) along the surface
in the analytic gradients: the frame is smooth and computed without a hull, so rounding
(~1e-16 / h) and truncation (~h^2) both stay near 1e-10."""

# -- Parametric surfaces ------------------------------------------------------------------------
RADIUS_FD_STEP = 1e-4
"""Step of the 4th-order central difference of a radius function f without given derivatives:
truncation ~ h^4 |f^(5)| / 30 and rounding ~ 1.5 eps |f| / h stay near 1e-9 for features down to
a width of 0.02 in u."""
SAMPLING_GRID = 60
"""Simpson panels per axis of the area-uniform sampling tables (the moduli paper's 60 x 60)."""
BISECTION_STEPS = 30
"""Bisection steps inverting each sampling CDF (the moduli paper's 30; 2^-30 of the range)."""
MAX_GRID = 1024
"""The finest sampling grid: (2 MAX_GRID + 1)^2 tabulated area elements (34 MB)."""
MAX_TRIPLE_CONTACTS = 2345
"""The most contacts whose triples one evaluation takes: C(2345, 3) <= MAX_SAMPLES triples."""

# -- The Dirichlet model (Sec. IV-B) ------------------------------------------------------------
SIMPLEX_TOL = 1e-9
"""Points with a coordinate below -SIMPLEX_TOL or a row sum off by more are outside the simplex;
loose enough for the rounding of the affine map (~1e-16 per unit)."""
BOUNDARY_TOL = 1e-12
"""Simplex coordinates below this count as on the boundary when fitting: above the map's rounding,
far below any genuine coordinate."""
TABLE_I_Q_MINS = (0.02, 0.05, 0.10, 0.15)
TABLE_I_S_MAXS = (0.2, 0.4, 0.6)
"""The regions Q >= q_min, S <= s_max of Table I."""
