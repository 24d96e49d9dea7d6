"""The contact-surface protocol: what synthesis and triple evaluation need of an object.

A grasp with ``m`` contacts on an object is an array of contact *coordinates* ``x`` of shape
``(m, *coordinate_shape)``: ``(u, theta)`` on a parametric surface, a point on a mesh. Around
each contact the surface has local tangent coordinates ``v = (v_1, v_2)``: a gradient is taken
and a step is made in them, and `displace` moves a contact along the surface by such a step.
Everything above this protocol (finite differences, ascent, Algorithm 1, triple statistics)
works on any object that implements it; ``docs/architecture.md`` shows the data flow.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from fgrasp import _validate as v

__all__ = ["ContactSurface", "check_surface"]


@runtime_checkable
class ContactSurface(Protocol):
    """An object's surface as fgrasp's synthesis and statistics see it.

    Coordinates ``x`` have shape ``(..., *coordinate_shape)``, local tangent steps ``v`` shape
    ``(..., 2)``, with the same leading axes.
    """

    name: str

    @property
    def coordinate_shape(self) -> tuple[int, ...]:
        """Shape of one contact's coordinates: ``(2,)`` for ``(u, theta)``, ``(3,)`` for a point."""
        ...

    @property
    def center_of_mass(self) -> np.ndarray:
        """The centre of mass ``z`` of the object, ``(3,)``: the origin of the torques."""
        ...

    def check_coordinates(self, x, name: str) -> np.ndarray:
        """``x`` as a float array of contact coordinates on the surface, or ValueError naming it."""
        ...

    def contact_frame(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Contact points, inward unit normals and unit cone tangents at ``x``, each ``(..., 3)``.

        The cone tangent starts the edges of the linearised friction cone; it must vary smoothly
        along the surface, or the quality jumps where it does.
        """
        ...

    def displace(self, x, step) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each contact moved along the surface by the local tangent step ``step`` ``(..., 2)``.

        Returns ``(x_new, taken, stopped)``: the new coordinates, the step actually taken in local
        coordinates (shorter where the surface ends) and, per component, whether it was cut short.
        """
        ...

    def canonical(self, x) -> np.ndarray:
        """The canonical coordinates of the same contacts (``theta`` wrapped into [0, 2 pi))."""
        ...

    def constrain(self, x, direction) -> np.ndarray:
        """``direction`` ``(..., 2)`` without its components that point off the surface at ``x``."""
        ...

    def sample_coordinates(self, count: int, seed) -> np.ndarray:
        """``count`` area-uniform contact coordinates, seeded, ``(count, *coordinate_shape)``."""
        ...


def check_surface(surface, name: str = "surface") -> ContactSurface:
    """``surface`` if it implements the contact-surface protocol, else ValueError naming it."""
    if not isinstance(surface, ContactSurface):
        raise v.fail(
            name,
            "a contact surface (fgrasp.surfaces.Surface or fgrasp.Mesh)",
            type(surface).__name__,
        )
    return surface
