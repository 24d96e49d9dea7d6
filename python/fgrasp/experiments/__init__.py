"""The experiments of `fgrasp reproduce`, in report order.

To add one: write a module here with an `Experiment` value (see `base.py`) and append it to
`EXPERIMENTS`. Its parameters per scale, its cache, its progress bars and its report section
then come for free.
"""

from __future__ import annotations

from fgrasp.experiments.acronym import ACRONYM_LABELS
from fgrasp.experiments.base import Experiment
from fgrasp.experiments.dirichlet import DIRICHLET_MODEL
from fgrasp.experiments.generic import GENERIC_SENSITIVITY, GENERIC_STABILITY
from fgrasp.experiments.meshes import MESH_EXPERIMENTS
from fgrasp.experiments.physics import PHYSICS_CHECK
from fgrasp.experiments.surfaces import FIG1_TWISTED_TUBE, FIG5_SURFACES, SURFACE_STATISTICS
from fgrasp.experiments.synthesis import SYNTHESIS_EXPERIMENTS

EXPERIMENTS: tuple[Experiment, ...] = (
    GENERIC_STABILITY,
    GENERIC_SENSITIVITY,
    DIRICHLET_MODEL,
    FIG5_SURFACES,
    SURFACE_STATISTICS,
    FIG1_TWISTED_TUBE,  # Sec. IV-C and Fig. 1; Fig. 6 runs before Fig. 1 needs it
    *SYNTHESIS_EXPERIMENTS,  # Sec. IV-D and IV-E: Figs. 7-10
    *MESH_EXPERIMENTS,  # beyond the paper: meshes
    ACRONYM_LABELS,  # beyond the paper: parallel-jaw grasps against physics labels
    PHYSICS_CHECK,  # beyond the paper: MuJoCo against min friction and Phi
)


def by_name() -> dict[str, Experiment]:
    return {e.name: e for e in EXPERIMENTS}
