"""The Dirichlet model of (quality, sensitivity) pairs (paper Sec. IV-B, Figs. 3-4, Table I).

The ``(Q_0.6, S)`` pairs of the stable grasps are enclosed in the smallest isosceles triangle
with apex at the origin and mapped onto the 2-simplex (`fgrasp.stats.simplex`), fitted by a
Dirichlet distribution by maximum likelihood (`fgrasp.stats.dirichlet`), checked with a Pearson
chi-square test (`fgrasp.stats.goodness`) and used to predict region probabilities
(`fgrasp.stats.regions`). Pure numpy/scipy; ``docs/algorithms/dirichlet.md`` explains the
choices (boundary points, binning, quadrature).
"""

from fgrasp.constants import BOUNDARY_TOL, SIMPLEX_TOL
from fgrasp.stats.dirichlet import dirichlet_covariance, fit_dirichlet
from fgrasp.stats.goodness import Chi2Result, chi2_test
from fgrasp.stats.regions import observed_frequency, region_probability, table_one
from fgrasp.stats.simplex import envelope_triangle, from_simplex, to_simplex

__all__ = [
    "BOUNDARY_TOL",
    "SIMPLEX_TOL",
    "Chi2Result",
    "envelope_triangle",
    "to_simplex",
    "from_simplex",
    "fit_dirichlet",
    "dirichlet_covariance",
    "chi2_test",
    "region_probability",
    "observed_frequency",
    "table_one",
]
