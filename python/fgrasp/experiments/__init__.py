"""The experiments of `fgrasp reproduce`, in report order.

To add one: write a module here with an `Experiment` value (see `base.py`) and append it to
`EXPERIMENTS`. Its parameters per scale, its cache, its progress bars and its report section
then come for free.
"""

from __future__ import annotations

from fgrasp.experiments.base import Experiment
from fgrasp.experiments.dirichlet import DIRICHLET_MODEL
from fgrasp.experiments.generic import GENERIC_SENSITIVITY, GENERIC_STABILITY

EXPERIMENTS: tuple[Experiment, ...] = (
    GENERIC_STABILITY,
    GENERIC_SENSITIVITY,
    DIRICHLET_MODEL,
)


def by_name() -> dict[str, Experiment]:
    return {e.name: e for e in EXPERIMENTS}
