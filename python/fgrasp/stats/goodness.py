"""Pearson chi-square goodness of fit against a Dirichlet law, Monte-Carlo p-value (Sec. IV-B)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import stats

from fgrasp import _validate as v
from fgrasp._progress import progress_bar
from fgrasp.stats.dirichlet import fit_dirichlet

__all__ = ["Chi2Result", "chi2_test"]


@dataclass(frozen=True)
class Chi2Result:
    """Result of :func:`chi2_test`.

    Attributes
    ----------
    statistic : float
        Pearson's ``sum (O - E)^2 / E`` over the cells.
    p_value : float
        Monte-Carlo p-value ``(1 + #{T_sim >= T_obs}) / (1 + n_sim)``.
    dof : int
        Asymptotic degrees of freedom, for reference only: ``cells - 1``, less ``K`` when
        ``refit``. The p-value does not use it.
    bins : tuple of int
        Number of cells along each stick-breaking coordinate; ``prod(bins)`` cells in all.
    n_sim : int
        Number of simulated datasets.
    refit : bool
        Whether each simulated dataset was refitted.
    """

    statistic: float
    p_value: float
    dof: int
    bins: tuple[int, ...]
    n_sim: int
    refit: bool


def _stick(x: np.ndarray) -> np.ndarray:
    # Stick-breaking ratios v_j = x_j / (x_j + ... + x_K), j < K; under Dir(alpha) they are
    # independent Beta(a_j, a_{j+1} + ... + a_K) (complete neutrality).
    tail = np.cumsum(x[:, ::-1], axis=1)[:, ::-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        v = x[:, :-1] / tail[:, :-1]
    return np.where(np.isfinite(v), v, 0.5)


def _cell_edges(alpha: np.ndarray, bins: tuple[int, ...]) -> list[np.ndarray]:
    tails = np.cumsum(alpha[::-1])[::-1]
    return [
        stats.beta.ppf(np.linspace(0.0, 1.0, b + 1)[1:-1], alpha[j], tails[j + 1])
        for j, b in enumerate(bins)
    ]


def _pearson(x: np.ndarray, alpha: np.ndarray, bins: tuple[int, ...]) -> float:
    v = _stick(x)
    idx = np.zeros(x.shape[0], dtype=np.int64)
    for j, edges in enumerate(_cell_edges(alpha, bins)):
        idx = idx * bins[j] + np.searchsorted(edges, v[:, j], side="right")
    cells = math.prod(bins)
    counts = np.bincount(idx, minlength=cells)
    n = x.shape[0]
    return float(cells / n * np.sum(counts.astype(float) ** 2) - n)


def chi2_test(
    x: npt.ArrayLike,
    alpha: npt.ArrayLike,
    *,
    bins: int | tuple[int, ...] | None = None,
    n_sim: int = 1000,
    seed: int | np.random.Generator | None = None,
    refit: bool = False,
    progress: bool = False,
) -> Chi2Result:
    """Pearson chi-square goodness of fit of ``x`` against ``Dir(alpha)``, Monte-Carlo p-value.

    Sec. IV-B (the paper used Mathematica's Monte-Carlo Pearson test and reports p = 0.833,
    the mean of 10 runs).

    Cells are equiprobable under ``Dir(alpha)`` (a grid in stick-breaking coordinates, whose
    quantiles are exact); the p-value is ``(1 + #{T_sim >= T_obs}) / (1 + n_sim)`` over
    ``n_sim`` simulated datasets, with ``alpha`` taken as known (``refit=False``, as in the
    paper) or refitted to each simulated set (``refit=True``, a parametric bootstrap for a
    fitted ``alpha``). ``docs/algorithms/dirichlet.md`` explains both.

    Parameters
    ----------
    x : (n, K) float
        Points on the simplex (as in :func:`fit_dirichlet`; boundary points are binned
        as they are).
    alpha : (K,) float
        Null parameters, > 0.
    bins : int or tuple of int, optional
        Cells per stick-breaking coordinate (an int applies to each of the ``K - 1``). Default:
        ``floor((n / 5) ** (1 / (K - 1)))`` clipped to [2, 10]. Each must be >= 2 (>= 1 for a
        tuple entry) and the expected count per cell ``n / prod(bins)`` at least 5.
    n_sim : int
        Number of simulated datasets, >= 1.
    seed : int or numpy.random.Generator, optional
        Seed of the simulation.
    refit : bool
        See above.
    progress : bool
        Show a tqdm progress bar over the simulated datasets.

    Returns
    -------
    Chi2Result

    Raises
    ------
    ValueError
        On bad ``x`` (as in :func:`fit_dirichlet`), ``alpha`` (shape not (K,), non-finite,
        <= 0), ``bins`` (too few, or fewer than 5 expected points per cell), or ``n_sim``.
    RuntimeError
        With ``refit=True``, if a refit does not converge.
    """
    arr = v.simplex_points(x)
    n, k = arr.shape
    a = v.concentrations(alpha, k)
    if bins is None:
        per = int(np.clip(math.floor((n / 5.0) ** (1.0 / (k - 1))), 2, 10))
        bins_t = (per,) * (k - 1)
    elif np.ndim(bins) == 0:
        bins_t = (v.integer(bins, "bins", 2, 1000),) * (k - 1)
    else:
        bins_t = tuple(v.integer(b, "bins", 1, 1000) for b in bins)
        if len(bins_t) != k - 1 or math.prod(bins_t) < 2:
            raise v.fail("bins", f"{k - 1} integers >= 1 with at least 2 cells", bins)
    cells = math.prod(bins_t)
    if n / cells < 5:
        raise ValueError(
            f"bins: {cells} cells leave {n / cells:.2g} < 5 expected points per cell for n = {n}"
        )
    n_sim = v.count(n_sim, "n_sim", 1)
    rng = np.random.default_rng(seed)

    t_obs = _pearson(arr, a, bins_t)
    if not refit:
        counts = rng.multinomial(n, np.full(cells, 1.0 / cells), size=n_sim).astype(float)
        t_sim = cells / n * np.sum(counts**2, axis=1) - n
    else:
        it = progress_bar(
            range(n_sim), desc="chi2_test", unit="dataset", enabled=v.flag(progress, "progress")
        )
        t_sim = np.empty(n_sim)
        for i in it:
            y = rng.dirichlet(a, size=n)
            t_sim[i] = _pearson(y, fit_dirichlet(y), bins_t)
    # Round-off guard so that ties (equal counts) count as >=.
    exceed = int(np.sum(t_sim >= t_obs - 1e-9 * max(1.0, abs(t_obs))))
    return Chi2Result(
        statistic=t_obs,
        p_value=(1.0 + exceed) / (1.0 + n_sim),
        dof=cells - 1 - (k if refit else 0),
        bins=bins_t,
        n_sim=n_sim,
        refit=bool(refit),
    )
