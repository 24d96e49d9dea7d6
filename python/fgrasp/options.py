"""How wrench points and their quality are computed: one value that travels together."""

from __future__ import annotations

from dataclasses import dataclass

from fgrasp import _validate as v
from fgrasp.constants import EDGES, MAX_EDGES, METHOD, TORQUE_SCALE

__all__ = ["QualityOptions"]


@dataclass(frozen=True)
class QualityOptions:
    """The model and algorithm options of `fgrasp.quality`, for functions that take many.

    Functions on surfaces and the synthesis procedures evaluate many grasps with the same
    options; they take one ``QualityOptions`` instead of repeating each keyword.

    Attributes
    ----------
    edges : int
        Edges ``l >= 3`` of each linearised friction cone (paper Sec. II-A).
    torque_scale : float
        Multiplier of the torques ``(c_i - z) x f``, > 0.
    method : {"auto", "qhull", "fast"}
        The quality algorithm (see `fgrasp.quality`).
    """

    edges: int = EDGES
    torque_scale: float = TORQUE_SCALE
    method: str = METHOD

    def __post_init__(self) -> None:
        object.__setattr__(self, "edges", v.integer(self.edges, "edges", 3, MAX_EDGES))
        object.__setattr__(self, "torque_scale", v.positive(self.torque_scale, "torque_scale"))
        object.__setattr__(self, "method", v.method(self.method))
