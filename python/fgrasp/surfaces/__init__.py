"""Parametric surfaces with cylindrical coordinates, their area-uniform sampling, the four
surfaces of the friction paper's Fig. 5, and the statistics of all contact triples (friction
paper Sec. III-B and IV-C; "Grasp Moduli Spaces", Pokorny, Hang, Kragic, RSS 2013).

- `fgrasp.surfaces.parametric`: `Surface`, the geometry of S_{f,a,b};
- `fgrasp.surfaces.sampling`: Arvo's area-uniform stratified sampling;
- `fgrasp.surfaces.catalogue`: `bottle`, `jar`, `box`, `twisted_tube` and `SURFACES`;
- `fgrasp.surfaces.triples`: `all_triples`, `triple_grasps`, `evaluate_triples`.
"""

from fgrasp.constants import BISECTION_STEPS, RADIUS_FD_STEP, SAMPLING_GRID
from fgrasp.surfaces.catalogue import SURFACES, bottle, box, jar, twisted_tube
from fgrasp.surfaces.parametric import Surface
from fgrasp.surfaces.triples import (
    TripleEvaluation,
    all_triples,
    evaluate_contacts,
    evaluate_triples,
    triple_grasps,
)

__all__ = [
    "RADIUS_FD_STEP",
    "SAMPLING_GRID",
    "BISECTION_STEPS",
    "Surface",
    "SURFACES",
    "bottle",
    "jar",
    "box",
    "twisted_tube",
    "all_triples",
    "triple_grasps",
    "TripleEvaluation",
    "evaluate_triples",
    "evaluate_contacts",
]
