"""Tests of fgrasp.synthesis: objectives on surface coordinates, finite-difference gradients,
fixed-step ascent and Algorithm 1 (paper Sec. III-C, IV-D, IV-E)."""

from __future__ import annotations

import numpy as np
import pytest

import fgrasp
from fgrasp import synthesis as sy
from fgrasp.surfaces import SURFACES, all_triples

TWO_PI = 2.0 * np.pi


def _triples(name: str, count: int, seed: int) -> np.ndarray:
    uv, _, _ = SURFACES[name].sample(count, seed=seed)
    return uv[all_triples(count)]


def _brute_gradient(fn, x: np.ndarray, h: float, scheme: str = "forward") -> np.ndarray:
    """One grasp at a time, one coordinate at a time, each point its own call."""
    grad = np.zeros_like(x)
    for g in range(x.shape[0]):
        for i in range(x.shape[1]):
            for k in range(2):
                plus, minus = x[g].copy(), x[g].copy()
                plus[i, k] += h
                if scheme == "central":
                    minus[i, k] -= h
                if k == 0:
                    if scheme == "forward" and plus[i, k] > 1.0:
                        plus[i, k] = x[g, i, k] - h  # backward at the upper end of u
                    plus[i, k], minus[i, k] = min(plus[i, k], 1.0), max(minus[i, k], 0.0)
                grad[g, i, k] = (fn(plus) - fn(minus)) / (plus[i, k] - minus[i, k])
    return grad


def _single_quality(surface, mu):
    def fn(x):  # (m, 2) -> float, one grasp through fgrasp.quality's single-grasp form
        return fgrasp.quality(
            surface.point(x),
            surface.normal(x),
            mu,
            signed=True,
            center=surface.center_of_mass,
            tangents=surface.cone_tangent(x),
        )

    return fn


@pytest.mark.parametrize("scheme", ["forward", "central"])
@pytest.mark.parametrize("name", ["bottle", "box"])
def test_fd_gradient_of_F_matches_brute_force(name, scheme):
    s = SURFACES[name]
    x = _triples(name, 6, seed=1)[:3].copy()
    x[0, 0, 0] = 0.0  # at an end: one-sided difference
    x[1, 1, 0] = 1.0 - 3e-5  # within h of the other end: a shorter one-sided spacing
    x[2, 2, 1] = TWO_PI - 3e-5  # theta +- h straddles 2 pi
    x = s.wrap(x)
    value, grad = sy.fd_gradient(lambda y: sy.F_mu(s, y, 0.6), x, scheme=scheme)
    fn = _single_quality(s, 0.6)
    np.testing.assert_allclose(value, [fn(g) for g in x], rtol=0, atol=1e-13)
    np.testing.assert_allclose(
        grad, _brute_gradient(fn, x, sy.FD_STEP, scheme), rtol=1e-7, atol=1e-8
    )


def test_fd_gradient_of_H_matches_brute_force():
    s = SURFACES["bottle"]
    x = _triples("bottle", 8, seed=4)
    phi = sy.H(s, x)
    x = x[np.flatnonzero((phi > 0) & np.isfinite(phi))[:2]]
    assert len(x) == 2

    def fn(y):
        return fgrasp.phi(
            s.point(y),
            s.normal(y),
            0.6,
            0.2,
            1.0,
            20,
            center=s.center_of_mass,
            tangents=s.cone_tangent(y),
        )

    value, grad = sy.fd_gradient(lambda y: sy.H(s, y), x)
    np.testing.assert_allclose(value, [fn(g) for g in x], rtol=1e-12)
    np.testing.assert_allclose(grad, _brute_gradient(fn, x, sy.FD_STEP), rtol=1e-6, atol=1e-6)


def _smooth(y):
    """A smooth test objective, 2 pi-periodic in theta, with its max inside the domain."""
    u, t = y[..., 0], y[..., 1]
    return np.sum(np.cos(t - 1.0 - 0.5 * np.arange(y.shape[-2])) - 2.0 * (u - 0.3) ** 2, axis=-1)


def _smooth_grad(y):
    u, t = y[..., 0], y[..., 1]
    return np.stack([-4.0 * (u - 0.3), -np.sin(t - 1.0 - 0.5 * np.arange(y.shape[-2]))], axis=-1)


def test_fd_gradient_is_the_gradient_of_a_smooth_function(rng):
    x = np.stack([0.05 + 0.9 * rng.random((5, 3)), TWO_PI * rng.random((5, 3))], axis=-1)
    value, grad = sy.fd_gradient(_smooth, x, scheme="central")
    np.testing.assert_allclose(value, _smooth(x))
    np.testing.assert_allclose(grad, _smooth_grad(x), atol=1e-8)
    _, forward = sy.fd_gradient(_smooth, x)  # first order: error about h |F''| / 2
    np.testing.assert_allclose(forward, _smooth_grad(x), atol=5e-4)


def test_one_objective_call_per_step_with_every_stencil_point():
    calls = []

    def objective(y):
        calls.append(y.shape)
        return _smooth(y)

    x = np.stack([np.full((4, 3), 0.5), np.ones((4, 3))], axis=-1)
    sy.gradient_ascent(objective, x, steps=5, delta=0.05)
    assert calls == [(4 * 7, 3, 2)] * 5
    calls.clear()
    sy.gradient_ascent(objective, x, steps=2, delta=0.05, scheme="central")
    assert calls == [(4 * 13, 3, 2)] * 2


@pytest.mark.parametrize("start", [0, 1, 2])
def test_gradient_rule_never_lowers_a_smooth_objective(rng, start):
    # L = 4 (the u term), so delta = 0.2 < 2 / L: textbook monotone ascent, also when projected.
    x = np.stack([rng.random((6, 3)), TWO_PI * rng.random((6, 3))], axis=-1)
    # Central differences: the forward ones' O(h) bias overshoots the maximum by ~1e-11.
    values = sy.gradient_ascent(
        _smooth, x, steps=60, delta=0.2, rule="gradient", return_values=True, scheme="central"
    ).values
    assert np.all(np.diff(values, axis=0) >= -1e-12)
    np.testing.assert_allclose(values[-1], 3.0, atol=1e-6)  # converged to the maximum


def test_normalized_rule_rises_until_within_a_step_of_the_maximum(rng):
    # f(x + delta d) >= f(x) + delta |g| - L delta^2 / 2 with d = g / |g|:
    # a rise while |g| > L delta / 2.
    x = np.stack([rng.random((6, 3)), TWO_PI * rng.random((6, 3))], axis=-1)
    delta, L = 0.01, 4.0
    r = sy.gradient_ascent(
        _smooth,
        x,
        steps=800,
        delta=delta,
        return_trajectory=True,
        return_values=True,
        scheme="central",
    )
    traj, values = r.trajectory, r.values
    gnorm = np.linalg.norm(_smooth_grad(traj[:-1]).reshape(800, 6, -1), axis=-1)
    rise = np.diff(values, axis=0)
    assert np.all(rise[gnorm > L * delta / 2] > 0)
    steps = np.linalg.norm((traj[1:] - traj[:-1]).reshape(800, 6, -1), axis=-1)
    assert np.all(
        (np.abs(steps - delta) < 1e-9) | (steps < 1e-12) | (steps > 6)
    )  # > 6: a 2 pi wrap
    assert np.all(values[-1] > 3.0 - L * delta**2)


def test_theta_wraps_and_u_stays_in_its_domain():
    seen = []

    def objective(y):  # max at u = 1 (outside pull) for contact 0, u = 0 for contact 1, theta = 0.3
        seen.append(y.copy())
        u, t = y[..., 0], y[..., 1]
        return (
            -((u[:, 0] - 1.5) ** 2)
            - (u[:, 1] + 0.5) ** 2
            + np.cos(t[:, 0] - 0.3)
            + np.cos(t[:, 1] - 0.3)
        )

    x = np.array([[[0.9, 6.1], [0.1, 6.2]]])
    r = sy.gradient_ascent(objective, x, steps=100, delta=0.02, return_trajectory=True)
    end, traj = r.coords, r.trajectory
    pts = np.concatenate([s.reshape(-1, 2) for s in seen])
    assert pts[:, 0].min() >= 0.0 and pts[:, 0].max() <= 1.0  # never evaluated outside [0, 1]
    assert np.all((traj[..., 1] >= 0.0) & (traj[..., 1] < TWO_PI))
    assert np.any(traj[:, 0, 0, 1] > 6.0) and np.any(traj[:, 0, 0, 1] < 1.0)  # crossed 2 pi
    np.testing.assert_allclose(end[0, :, 0], [1.0, 0.0])  # pressed against the ends
    np.testing.assert_allclose(end[0, :, 1], 0.3, atol=0.02)  # slid along them to the max


def test_F_on_the_box_never_leaves_u_domain():
    s = SURFACES["box"]
    x = _triples("box", 5, seed=2)[:2].copy()
    x[:, :, 0] = [[0.0, 1.0, 0.5], [1.0, 0.0, 0.99999]]
    end = sy.ascend(s, x, 0.6, steps=3, delta=0.05).coords
    assert np.all((end[..., 0] >= 0) & (end[..., 0] <= 1))
    assert np.all(np.isfinite(sy.F_mu(s, end, 0.6)))


def test_plateaus_and_infinities():
    x = np.array([[[0.5, 1.0], [0.2, 2.0]]] * 2)
    assert np.array_equal(
        sy.gradient_ascent(lambda y: np.zeros(len(y)), x, steps=3, delta=0.1).coords, x
    )
    assert np.array_equal(
        sy.gradient_ascent(lambda y: np.full(len(y), np.inf), x, steps=3, delta=0.1).coords, x
    )

    def towards_inf(y):  # +inf just above u = 0.5 of contact 0, flat elsewhere
        return np.where(y[:, 0, 0] > 0.5, np.inf, 0.0)

    end = sy.gradient_ascent(towards_inf, x, steps=1, delta=0.1).coords
    np.testing.assert_allclose(end[:, 0, 0], 0.6)
    with pytest.raises(ValueError, match="objective"):
        sy.gradient_ascent(lambda y: np.full(len(y), np.nan), x, steps=1, delta=0.1)
    with pytest.raises(ValueError, match="objective"):
        sy.gradient_ascent(lambda y: np.zeros(3), x, steps=1, delta=0.1)


def test_shapes_and_trajectories():
    s = SURFACES["bottle"]
    x = _triples("bottle", 5, seed=3)[:2]
    r = sy.ascend(s, x, 0.6, steps=2, delta=0.05, return_trajectory=True, return_values=True)
    end, traj, values = r.coords, r.trajectory, r.values
    assert end.shape == (2, 3, 2) and traj.shape == (3, 2, 3, 2) and values.shape == (3, 2)
    np.testing.assert_array_equal(traj[0], x)
    np.testing.assert_array_equal(traj[-1], end)
    np.testing.assert_allclose(values[-1], sy.F_mu(s, end, 0.6))
    r = sy.algorithm1(s, x, N=3, M=2, return_trajectory=True, return_values=True)
    end, traj, values = r.coords, r.trajectory, r.values
    assert traj.shape == (7, 2, 3, 2) and values.shape == (7, 2)
    np.testing.assert_allclose(values[-1], sy.F_mu(s, end, 0.2))
    np.testing.assert_allclose(values[0], sy.F_mu(s, x, 1.0))
    np.testing.assert_allclose(values[2], sy.F_mu(s, traj[2], 0.6))  # stage 1 starts at step 2
    end2 = sy.algorithm1(s, x, N=3, M=2, threads=1).coords
    np.testing.assert_array_equal(end, end2)  # thread count does not change the result
    plain = sy.ascend_phi(s, x, steps=0)
    assert plain.coords.shape == (2, 3, 2) and plain.trajectory is None and plain.values is None
    np.testing.assert_allclose(sy.friction_schedule(1.0, 0.2, 5), [1.0, 0.8, 0.6, 0.4, 0.2])


def test_validation():
    s = SURFACES["bottle"]
    x = np.array([[[0.5, 1.0], [0.2, 2.0], [0.7, 3.0]]])
    cases = [
        (lambda: sy.F_mu(s, x[0], 0.6), "^coords"),
        (lambda: sy.F_mu(s, x + [1.0, 0.0], 0.6), "^coords"),
        (lambda: sy.F_mu(s, np.full((1, 3, 2), np.nan), 0.6), "^coords"),
        (lambda: sy.F_mu(s, x, -1.0), "mu"),
        (lambda: sy.F_mu("bottle", x, 0.6), "surface"),
        (lambda: sy.ascend(s, x, 0.6, steps=-1, delta=0.05), "steps"),
        (lambda: sy.ascend(s, x, 0.6, steps=1, delta=0.0), "delta"),
        (lambda: sy.ascend(s, x, 0.6, steps=1, delta=0.05, h=0.7), "h"),
        (lambda: sy.ascend(s, x, 0.6, steps=1, delta=0.05, rule="adam"), "rule"),
        (lambda: sy.ascend_phi(s, x, n=0, steps=1), "n"),
        (lambda: sy.algorithm1(s, x, mu_start=0.1, mu_end=0.2), "mu_end"),
        (lambda: sy.algorithm1(s, x, N=0), "N"),
        (lambda: sy.algorithm1(s, x, M=1.5), "M"),
        (lambda: sy.gradient_ascent(3, x, steps=1, delta=0.1), "objective"),
    ]
    for fn, name in cases:
        with pytest.raises(ValueError, match=name):
            fn()


def test_algorithm1_raises_the_stable_share_at_low_friction():
    # A small seeded run of Sec. IV-E: 40 of the 120 triples of 10 contacts, N = M = 8.
    s = SURFACES["bottle"]
    x = _triples("bottle", 10, seed=7)[::3]

    def stable(y):
        return np.mean(
            fgrasp.force_closure(
                s.point(y), s.normal(y), 0.2, center=s.center_of_mass, tangents=s.cone_tangent(y)
            )
        )

    before = stable(x)
    after = stable(sy.algorithm1(s, x, N=8, M=8, delta=0.05).coords)
    assert before <= 0.05
    assert after >= before + 0.3


def test_algorithm1_in_stages_is_one_run():
    # Consecutive level ranges, each from the previous result, equal one call; a batch of
    # several runs equals the runs one by one (the Fig. 10 experiment relies on both).
    s = SURFACES["box"]
    x = _triples("box", 6, seed=3)
    y = _triples("box", 6, seed=4)
    whole = sy.algorithm1(s, x, N=6, M=3).coords
    staged = x
    for levels in (range(0, 2), range(2, 5), range(5, 6)):
        staged = sy.algorithm1(s, staged, N=6, M=3, levels=levels).coords
    assert np.array_equal(whole, staged)
    both = sy.algorithm1(s, np.concatenate([x, y]), N=6, M=3).coords
    assert np.array_equal(both[: len(x)], whole)
    assert np.array_equal(both[len(x) :], sy.algorithm1(s, y, N=6, M=3).coords)
    for bad in (range(0, 7), range(0, 6, 2), [0, 1], range(-1, 2)):
        with pytest.raises(ValueError, match="^levels"):
            sy.algorithm1(s, x, N=6, M=3, levels=bad)


def test_stencil_batches_warm_start_to_the_same_values():
    # gradient_ascent hands F_mu its stencils as runs of 1 + 2m near-identical grasps
    # (similar=7): the values must be those of grasps solved one by one.
    s = SURFACES["bottle"]
    x = _triples("bottle", 8, seed=11)
    points, _ = sy.stencil(s, x, sy.FD_STEP, "forward")
    flat = points.reshape(-1, 3, 2)
    for mu in (0.2, 0.6, 1.0):
        grouped = sy.F_mu(s, flat, mu, similar=points.shape[1])
        alone = sy.F_mu(s, flat, mu)
        scale = np.abs(alone).max() + 1.0
        assert np.abs(grouped - alone).max() <= 1e-11 * scale
        assert np.mean(grouped == alone) >= 0.99


class _Counted:
    """A built-in objective seen through a wrapper that counts the grasps it evaluates; with
    ``reuse=False`` it hides ``per_grasp``, so the ascent evaluates every grasp at every step."""

    def __init__(self, inner, reuse: bool):
        self.inner, self.rows = inner, 0
        self.accepts_similar = getattr(inner, "accepts_similar", False)
        if reuse:
            self.per_grasp = inner.per_grasp

    def __call__(self, coords, **kwargs):
        self.rows += len(coords)
        return self.inner(coords, **kwargs)

    def value_and_gradient(self, coords):
        self.rows += len(coords)
        return self.inner.value_and_gradient(coords)


@pytest.mark.parametrize("gradient", ["analytic", "fd"])
@pytest.mark.parametrize("what", ["F_0.2", "F_0.6", "Phi"])
def test_grasps_that_stay_put_are_not_evaluated_again(what, gradient):
    # A grasp on a plateau (zero gradient) stays where it is, and its next value and step are
    # the same: the ascent reuses them. Everything it returns must be what evaluating every
    # grasp at every step gives, bit for bit, with fewer evaluations.
    from fgrasp.options import QualityOptions
    from fgrasp.synthesis.objectives import PhiObjective, SignedQuality

    s = SURFACES["box"]
    x = _triples("box", 7, seed=21)
    if what == "Phi":  # the grasps not force-closed at 0.6 sit on its Phi = 0 plateau
        make = lambda: PhiObjective(s, 0.6, 0.2, 1.0, 20, QualityOptions(), None)  # noqa: E731
        steps, delta = 30, 0.002
    else:
        make = lambda: SignedQuality(s, float(what[2:]), QualityOptions(), None)  # noqa: E731
        steps, delta = 30, 0.05
    runs = {}
    for reuse in (False, True):
        objective = _Counted(make(), reuse)
        r = sy.gradient_ascent(
            objective, x, steps=steps, delta=delta, surface=s, gradient=gradient,
            return_trajectory=True, return_values=True,
        )  # fmt: skip
        runs[reuse] = (r, objective.rows)
    (every, rows_every), (reused, rows_reused) = runs[False], runs[True]
    assert np.array_equal(every.coords, reused.coords)
    assert np.array_equal(every.trajectory, reused.trajectory)
    assert np.array_equal(every.values, reused.values)
    still = np.all((np.diff(every.trajectory, axis=0) == 0).reshape(steps, len(x), -1), axis=2)
    assert still[:-1].any()  # some grasp stays put before the last step: reuse is tested
    assert rows_reused < rows_every
