"""ROC curves and AUROC against counting every positive-negative pair."""

from __future__ import annotations

import numpy as np
import pytest

from fgrasp.stats.roc import auroc, auroc_interval, roc_curve


def _pairs(y, s):
    pos, neg = s[y], s[~y]
    above, tied = pos[:, None] > neg[None, :], pos[:, None] == neg[None, :]  # -inf == -inf
    return float((above + 0.5 * tied).mean())


@pytest.mark.parametrize("seed", range(5))
def test_auroc_is_the_share_of_correctly_ordered_pairs(seed):
    rng = np.random.default_rng(seed)
    y = rng.random(300) < 0.4
    s = np.round(rng.normal(size=300) + 0.8 * y, 1)  # ties on purpose
    s[rng.random(300) < 0.05] = -np.inf
    assert auroc(y, s) == pytest.approx(_pairs(y, s), abs=1e-12)
    fpr, tpr = roc_curve(y, s)
    assert fpr[0] == tpr[0] == 0 and fpr[-1] == tpr[-1] == 1
    assert np.all(np.diff(fpr) >= 0) and np.all(np.diff(tpr) >= 0)
    area = float(np.sum(np.diff(fpr) * (tpr[1:] + tpr[:-1]) / 2))  # trapezoids: ties as halves
    assert area == pytest.approx(auroc(y, s), abs=1e-12)


def test_perfect_reversed_and_uninformative_scores():
    y = np.array([0, 0, 1, 1, 1], bool)
    assert auroc(y, [1, 2, 3, 4, 5]) == 1.0
    assert auroc(y, [5, 4, 3, 2, 1]) == 0.0
    assert auroc(y, np.zeros(5)) == 0.5


def test_bootstrap_interval_holds_the_estimate_and_repeats_for_a_seed():
    rng = np.random.default_rng(7)
    y = rng.random(400) < 0.5
    s = rng.normal(size=400) + y
    low, high = auroc_interval(y, s, resamples=300, seed=3)
    assert low < auroc(y, s) < high and high - low < 0.2
    assert auroc_interval(y, s, resamples=300, seed=3) == (low, high)


@pytest.mark.parametrize(
    "labels, scores, name",
    [
        ([0, 1, 2], [0.0, 1.0, 2.0], "labels"),
        ([1, 1, 1], [0.0, 1.0, 2.0], "labels"),
        ([0, 1], [0.0, np.nan], "scores"),
        ([0, 1], [0.0, 1.0, 2.0], "scores"),
    ],
)
def test_bad_labels_and_scores_name_the_argument(labels, scores, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        auroc(labels, scores)
