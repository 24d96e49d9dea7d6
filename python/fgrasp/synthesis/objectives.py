"""The objectives of grasp synthesis as functions of contact coordinates on a surface.

* ``F_mu(x) = Q^_mu(g(x))``, the signed quality of Sec. III-C (negative outside force closure,
  so that it has gradients there), ascended by Algorithm 1 and the plain baseline of Sec. IV-E;
* ``H^n_{a,b,mu}(x) = Phi^n_{a,b,mu}(g(x)) = Q_mu / S^n_{a,b}`` of Sec. III-A, ascended in
  Sec. IV-D.

The grasp ``g(x)`` at coordinates ``x`` ``(K, m, ...)`` takes the points, inward normals and cone
tangents of the surface's `contact_frame` and its centre of mass as ``z``. Each objective is one
batch call into the core.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp.constants import MU, SENSITIVITY_A, SENSITIVITY_B, SENSITIVITY_N
from fgrasp.contact_surface import ContactSurface, check_surface
from fgrasp.gradient import phi_gradient, quality_gradient
from fgrasp.options import QualityOptions
from fgrasp.quality import evaluate
from fgrasp.sensitivity import ALGORITHMS, phi_of
from fgrasp.synthesis.gradients import check_coordinates, frame_with_derivatives, to_local

__all__ = ["F_mu", "H", "SignedQuality", "PhiObjective", "grasps_at"]


def grasps_at(surface: ContactSurface, coords: np.ndarray) -> v.GraspBatch:
    """The batch of grasps at checked coordinates ``(K, m, ...)`` on ``surface``."""
    points, normals, tangents = surface.contact_frame(coords)
    return v.grasp_batch(points, normals, surface.center_of_mass, tangents)


def _contact_keywords(options: QualityOptions) -> dict:
    """The contact model of ``options`` as the keywords of the gradient functions."""
    return {
        "contact": options.contact,
        "soft_model": options.soft_model,
        "torsion": options.torsion,
        "torsion_per_mu": options.torsion_per_mu,
    }


class SignedQuality:
    """``F_mu`` as an objective ``(K, m, ...) -> (K,)`` on checked coordinates (stencil points
    are made canonical first, as `F_mu` does).

    It accepts ``similar`` (``accepts_similar``): the ascent passes the stencil size, and each
    stencil's neighbours are then solved from the certificates of its centre (see
    `fgrasp.quality`'s ``similar``), which gives the same values in less time.
    """

    accepts_similar = True
    per_grasp = True  # each grasp's value depends on it alone (the ascent may reuse it)

    def __init__(
        self, surface: ContactSurface, mu: float, options: QualityOptions, threads: int | None
    ) -> None:
        self.surface, self.mu, self.options, self.threads = surface, mu, options, threads

    def __call__(self, coords: np.ndarray, similar: int = 1) -> np.ndarray:
        if len(coords) == 0:
            return np.zeros(0)
        g = grasps_at(self.surface, self.surface.canonical(coords))
        return evaluate(
            g, np.array([self.mu]), "signed", self.options, self.threads, similar=similar
        )[:, 0]

    def value_and_gradient(self, coords: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``F_mu`` and its exact gradient in local tangent coordinates, ``(K,)`` and
        ``(K, m, 2)``: one quality evaluation per grasp (`fgrasp.quality_gradient`), by the
        chain rule through the surface's contact frame (`frame_derivatives`)."""
        x = self.surface.canonical(coords)
        (points, normals, tangents), frame_d = frame_with_derivatives(self.surface, x)
        g = quality_gradient(
            points,
            normals,
            self.mu,
            edges=self.options.edges,
            center=self.surface.center_of_mass,
            torque_scale=self.options.torque_scale,
            tangents=tangents,
            method=self.options.method,
            threads=self.threads,
            **_contact_keywords(self.options),
        )
        grad = to_local(self.surface, x, g.contacts, g.normals, g.tangents, frame_d)
        return np.atleast_1d(g.value), grad


class PhiObjective:
    """``H = Phi^n_{a,b,mu}`` as an objective ``(K, m, ...) -> (K,)`` (`H` with fixed
    arguments), with its exact gradient in local tangent coordinates (`fgrasp.phi_gradient`
    through the contact frame): 0 on the ``Phi = 0`` plateau and where ``Phi = inf``; at a jump
    of ``S`` the one of the side the grasp is on."""

    per_grasp = True  # each grasp's value depends on it alone (the ascent may reuse it)

    def __init__(self, surface, mu, a, b, n, options: QualityOptions | None, threads) -> None:
        self.surface, self.mu, self.a, self.b, self.n = surface, mu, a, b, n
        self.options, self.threads = options or QualityOptions(), threads

    def __call__(self, coords: np.ndarray) -> np.ndarray:
        return H(
            self.surface, coords, self.mu, self.a, self.b, self.n,
            options=self.options, threads=self.threads,
        )  # fmt: skip

    def value_and_gradient(self, coords: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``Phi`` ``(K,)`` and its gradient ``(K, m, 2)`` in local tangent coordinates."""
        x = self.surface.canonical(coords)
        (points, normals, tangents), frame_d = frame_with_derivatives(self.surface, x)
        g = phi_gradient(
            points, normals, self.mu, self.a, self.b, self.n,
            edges=self.options.edges, center=self.surface.center_of_mass,
            torque_scale=self.options.torque_scale, tangents=tangents,
            method=self.options.method, threads=self.threads, **_contact_keywords(self.options),
        )  # fmt: skip
        grad = to_local(self.surface, x, g.contacts, g.normals, g.tangents, frame_d)
        return np.atleast_1d(g.value), grad


def F_mu(
    surface: ContactSurface,
    coords: npt.ArrayLike,
    mu: float,
    *,
    options: QualityOptions | None = None,
    threads: int | None = None,
    similar: int = 1,
) -> np.ndarray:
    """``F_mu``: the signed quality ``Q^_mu`` as a function of contact coordinates (Sec. III-C).

    Parameters
    ----------
    surface : ContactSurface
        A parametric `fgrasp.surfaces.Surface` or a mesh.
    coords : (K, m, ...) float
        Coordinates of the m contacts of K grasps (``(u, theta)``, u in [0, 1], on a parametric
        surface).
    mu : float
        Friction coefficient, >= 0.
    options : QualityOptions, optional
        Cone edges, torque scale and quality method.
    threads, similar
        As in `fgrasp.quality`.

    Returns
    -------
    (K,) float
    """
    surface = check_surface(surface)
    x = check_coordinates(surface, coords)
    objective = SignedQuality(surface, v.friction(mu), options or QualityOptions(), threads)
    return objective(x, similar=v.count(similar, "similar", 1))


def H(
    surface: ContactSurface,
    coords: npt.ArrayLike,
    mu: float = MU,
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    *,
    algorithm: str = "bisection",
    options: QualityOptions | None = None,
    threads: int | None = None,
) -> np.ndarray:
    """``H^n_{a,b,mu}``: ``Phi = Q_mu / S^n_{a,b}`` of contact coordinates (Sec. IV-D).

    ``Phi = 0`` where ``Q_mu = 0`` and ``inf`` where ``Q_mu > 0 = S`` (`fgrasp.phi_from`).

    Parameters
    ----------
    surface : ContactSurface
    coords : (K, m, ...) float
    mu, a, b, n, algorithm
        As in `fgrasp.phi`; the paper's 0.6, 0.2, 1.0, 20.
    options, threads
        As in `F_mu`.

    Returns
    -------
    (K,) float
    """
    surface = check_surface(surface)
    x = check_coordinates(surface, coords)
    mu = v.friction(mu)
    a, b, n = v.friction_interval(a, b, n)
    algorithm = v.choice(algorithm, "algorithm", ALGORITHMS)
    if len(x) == 0:
        return np.zeros(0)
    return phi_of(
        grasps_at(surface, x), mu, a, b, n, algorithm, options or QualityOptions(), threads
    )
