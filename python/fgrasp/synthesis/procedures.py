"""The paper's synthesis procedures: plain ascent of ``F_mu`` (Sec. IV-E's baseline), ascent of
``Phi`` (Sec. IV-D) and Algorithm 1 (Sec. III-C), on any contact surface."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp._progress import progress_bar
from fgrasp.constants import FD_STEP, MU, SENSITIVITY_A, SENSITIVITY_B, SENSITIVITY_N
from fgrasp.contact_surface import ContactSurface, check_surface
from fgrasp.options import QualityOptions
from fgrasp.synthesis.ascent import AscentResult, ascend_objective, check_ascent, pack, run_ascent
from fgrasp.synthesis.gradients import check_coordinates
from fgrasp.synthesis.objectives import PhiObjective, SignedQuality

__all__ = ["ascend", "ascend_phi", "friction_schedule", "algorithm1"]


def ascend(
    surface: ContactSurface,
    coords: npt.ArrayLike,
    mu: float,
    *,
    steps: int,
    delta: float,
    h: float = FD_STEP,
    rule: str = "normalized",
    scheme: str = "forward",
    return_trajectory: bool = False,
    return_values: bool = False,
    progress: bool | str = False,
    options: QualityOptions | None = None,
    threads: int | None = None,
    gradient: str = "analytic",
) -> AscentResult:
    """Plain gradient ascent of ``F_mu`` (Sec. IV-E's baseline: ``F_0.2``, 200 steps of 0.05).

    Parameters
    ----------
    surface : ContactSurface
    coords : (G, m, ...) float
        Starting grasps.
    mu : float
        Friction coefficient of ``F_mu``.
    steps, delta, h, rule, scheme, return_trajectory, return_values, progress
        As in `gradient_ascent`.
    options : QualityOptions, optional
        Cone edges, torque scale and quality method.
    threads : int, optional
        OpenMP threads.
    gradient : {"analytic", "fd"}
        The exact gradient of ``F_mu`` (`fgrasp.quality_gradient`, one evaluation per grasp and
        step; default) or the finite differences of ``h`` and ``scheme``.

    Returns
    -------
    AscentResult
    """
    surface = check_surface(surface)
    objective = SignedQuality(surface, v.friction(mu), options or QualityOptions(), threads)
    settings = (steps, delta, h, rule, scheme, return_trajectory, return_values, progress)
    return ascend_objective(objective, coords, surface, *settings, gradient)


def ascend_phi(
    surface: ContactSurface,
    coords: npt.ArrayLike,
    *,
    mu: float = MU,
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    steps: int = 200,
    delta: float = 0.002,
    h: float = FD_STEP,
    rule: str = "normalized",
    scheme: str = "forward",
    return_trajectory: bool = False,
    return_values: bool = False,
    progress: bool | str = False,
    options: QualityOptions | None = None,
    threads: int | None = None,
    gradient: str = "analytic",
) -> AscentResult:
    """Fixed-step gradient ascent of ``H^n_{a,b,mu}`` = ``Phi`` (Sec. IV-D, Figs. 7-9).

    The paper gives no step size here; the default ``delta = 0.002`` keeps seeds off the
    ``Q = 0`` plateau at the edge of force closure, where ascent stops for good
    (``docs/algorithms/synthesis.md``). Start from force-closed grasps.

    Parameters
    ----------
    surface : ContactSurface
    coords : (G, m, ...) float
        Starting grasps, force-closed at ``mu``.
    mu, a, b, n
        Of ``Phi``; the paper's 0.6, 0.2, 1.0, 20.
    steps, delta, h, rule, scheme, return_trajectory, return_values, progress
        As in `gradient_ascent`.
    options, threads
        As in `ascend`.
    gradient : {"analytic", "fd"}
        The exact gradient of Phi (`fgrasp.phi_gradient`; default) or finite differences.

    Returns
    -------
    AscentResult
    """
    surface = check_surface(surface)
    mu = v.friction(mu)
    a, b, n = v.friction_interval(a, b, n)
    objective = PhiObjective(surface, mu, a, b, n, options, threads)
    settings = (steps, delta, h, rule, scheme, return_trajectory, return_values, progress)
    return ascend_objective(objective, coords, surface, *settings, gradient)


def friction_schedule(mu_start: float = 1.0, mu_end: float = 0.2, N: int = 50) -> np.ndarray:
    """The friction values of Algorithm 1: ``mu_i = mu_start - i/(N-1) (mu_start - mu_end)``.

    ``i = 0..N-1``, so the first is ``mu_start`` and the last ``mu_end``; ``N = 1`` gives
    ``[mu_end]`` (the formula's 0/0, resolved towards the target). Returns ``(N,)``.
    """
    mu_start = v.friction(mu_start, "mu_start")
    mu_end = v.friction(mu_end, "mu_end")
    if not 0.0 < mu_end < mu_start:
        raise v.fail("mu_end", f"0 < mu_end < mu_start = {mu_start:g} (Algorithm 1)", mu_end)
    N = v.count(N, "N", 1)
    if N == 1:
        return np.array([mu_end])
    return mu_start - np.arange(N) / (N - 1) * (mu_start - mu_end)


def algorithm1(
    surface: ContactSurface,
    coords: npt.ArrayLike,
    *,
    mu_start: float = 1.0,
    mu_end: float = 0.2,
    N: int = 50,
    M: int = 40,
    delta: float = 0.05,
    h: float = FD_STEP,
    rule: str = "normalized",
    scheme: str = "forward",
    levels: range | None = None,
    return_trajectory: bool = False,
    return_values: bool = False,
    progress: bool | str = False,
    options: QualityOptions | None = None,
    threads: int | None = None,
    gradient: str = "analytic",
) -> AscentResult:
    """Algorithm 1 (Sec. III-C): ascent of ``F_mu`` while ``mu`` descends to ``mu_end``.

    For ``i = 0..N-1``: ``mu = mu_start - i/(N-1) (mu_start - mu_end)`` (`friction_schedule`)
    and ``M`` steps of `gradient_ascent` on ``F_mu`` with step ``delta``, continuing from the
    previous iterate. ``SampleGrasp`` is the caller's: pass the starting grasps.

    Parameters
    ----------
    surface : ContactSurface
    coords : (G, m, ...) float
        Starting grasps.
    mu_start, mu_end : float
        ``0 < mu_end < mu_start``; the paper's 1.0 and 0.2.
    N : int
        Friction values, >= 1 (the paper's 50).
    M : int
        Ascent steps per friction value, >= 0 (the paper's 40).
    delta, h, rule, scheme, progress
        As in `gradient_ascent` (the paper's delta = 0.05).
    levels : range, optional
        Run only these friction values of the schedule (a ``range`` of step 1 within
        ``range(N)``; default all). Consecutive ranges, each started from the previous one's
        result, give exactly one full run: that is how a long run is checkpointed. The
        trajectory and values then cover these levels only.
    return_trajectory : bool
        Keep the ``N M + 1`` iterates.
    return_values : bool
        Keep ``F_mu`` at each iterate, with the ``mu`` of the step that starts there (the last
        row: ``F_mu_end`` of the result).
    options, threads, gradient
        As in `ascend`.

    Returns
    -------
    AscentResult
    """
    surface = check_surface(surface)
    mus = friction_schedule(mu_start, mu_end, N)
    M, delta, h = check_ascent(M, delta, h, rule, scheme, "M", gradient)
    x = check_coordinates(surface, coords)
    options = options or QualityOptions()
    if levels is None:
        levels = range(len(mus))
    if (
        not isinstance(levels, range)
        or levels.step != 1
        or not (0 <= levels.start <= levels.stop <= len(mus))
    ):
        raise v.fail("levels", f"a range of step 1 within range({len(mus)})", levels)
    last = levels.stop - 1
    trajectory = [x] if v.flag(return_trajectory, "return_trajectory") else None
    values = [] if v.flag(return_values, "return_values") else None
    label = progress if isinstance(progress, str) else "Algorithm 1"
    bar = progress_bar(total=len(levels) * M, desc=label, enabled=bool(progress))
    try:
        for i in levels:
            objective = SignedQuality(surface, float(mus[i]), options, threads)
            stage = [] if values is not None else None
            x = run_ascent(
                surface, objective, x, M, delta, h, rule, scheme, trajectory, stage, bar, gradient
            )
            if values is not None:
                # Rows at the iterates of this stage, under its mu; the stage's last row (its end
                # point) is the next stage's first, so only the final stage keeps it.
                values.extend(stage if i == last else stage[:-1])
    finally:
        bar.close()
    return pack(x, trajectory, values)
