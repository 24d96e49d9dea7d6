"""How well a score predicts a binary label: ROC curves and the area under them, with bootstrap
intervals. Pure numpy/scipy."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy import stats

from fgrasp import _validate as v

__all__ = ["auroc", "auroc_interval", "roc_curve"]


def _labels_scores(labels: npt.ArrayLike, scores: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    y = np.asarray(labels)
    if y.ndim != 1 or not np.isin(y, (0, 1)).all():
        raise v.fail("labels", "a 1-d array of 0/1 or booleans", f"shape {y.shape}")
    s = v.real_array(scores, "scores")
    if s.shape != y.shape:
        raise v.fail("scores", f"shape {y.shape} like labels", f"shape {s.shape}")
    if np.isnan(s).any():
        raise v.fail("scores", "no NaN (give a missing score the worst value, -inf)", "NaN")
    y = y.astype(bool)
    if y.all() or not y.any():
        raise v.fail("labels", "both classes present", f"only {'1' if y.any() else '0'}s")
    return y, s


def auroc(labels: npt.ArrayLike, scores: npt.ArrayLike) -> float:
    """Area under the ROC curve of ``scores`` (higher predicts label 1): the probability that a
    random positive scores above a random negative, ties counting one half (the Mann-Whitney U
    statistic over the number of pairs). ``-inf`` and ``inf`` are ordinary ranks."""
    y, s = _labels_scores(labels, scores)
    ranks = stats.rankdata(s)
    positives = int(y.sum())
    negatives = len(y) - positives
    u = ranks[y].sum() - positives * (positives + 1) / 2
    return float(u / (positives * negatives))


def auroc_interval(
    labels: npt.ArrayLike,
    scores: npt.ArrayLike,
    *,
    confidence: float = 0.95,
    resamples: int = 2000,
    seed: int = 0,
) -> tuple[float, float]:
    """A bootstrap confidence interval for `auroc`: grasps resampled with replacement
    (``scipy.stats.bootstrap``, paired, percentile method, seeded)."""
    y, s = _labels_scores(labels, scores)
    confidence = v.real(confidence, "confidence", minimum=0.0, maximum=1.0, exclusive_minimum=True)
    if confidence == 1:
        raise v.fail("confidence", "a level < 1", confidence)
    resamples = v.integer(resamples, "resamples", 1, 10**6)

    def statistic(yy, ss):
        if yy.all() or not yy.any():
            return 0.5  # a resample of one class only carries no ranking
        return auroc(yy, ss)

    res = stats.bootstrap(
        (y, s),
        statistic,
        paired=True,
        vectorized=False,
        n_resamples=resamples,
        confidence_level=confidence,
        method="percentile",
        random_state=np.random.default_rng(seed),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def roc_curve(labels: npt.ArrayLike, scores: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``(false positive rate, true positive rate)`` of every threshold, from (0, 0) to (1, 1);
    tied scores form one step."""
    y, s = _labels_scores(labels, scores)
    order = np.argsort(-s, kind="stable")
    ys, ss = y[order], s[order]
    last = np.r_[np.flatnonzero(ss[1:] != ss[:-1]), len(ss) - 1]  # end of each tie group
    tp = np.cumsum(ys)[last]
    fp = (last + 1) - tp
    return np.r_[0.0, fp / (~y).sum()], np.r_[0.0, tp / y.sum()]
