"""How wrench points and their quality are computed: one value that travels together."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from fgrasp import _validate as v
from fgrasp.constants import (
    CONTACT,
    CONTACTS,
    EDGES,
    MAX_EDGES,
    METHOD,
    SOFT_MODEL,
    SOFT_MODELS,
    TORQUE_SCALE,
)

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
    contact : {"point", "soft"}
        Point contacts (the paper's) or soft fingers with torsional friction
        ``|tau_n| <= gamma f_n`` about the normal (``docs/algorithms/contacts.md``).
    soft_model : {"decoupled", "elliptic"}
        Soft contacts: torsion independent of the tangential force (``"decoupled"``, Dex-Net's
        and MuJoCo's) or GraspIt!'s ellipsoid ``|f_t|^2 / mu^2 + tau_n^2 / gamma^2 <= f_n^2``.
        Ignored for point contacts.
    torsion : float, optional
        Soft contacts: ``gamma``, a length in the units of the contacts, fixed as ``mu`` varies.
    torsion_per_mu : float, optional
        Soft contacts: ``rho`` of ``gamma = rho mu`` (Dex-Net's convention), so ``gamma`` scales
        with ``mu``. Exactly one of ``torsion`` and ``torsion_per_mu`` for soft contacts, neither
        for point contacts.
    """

    edges: int = EDGES
    torque_scale: float = TORQUE_SCALE
    method: str = METHOD
    contact: str = CONTACT
    soft_model: str = SOFT_MODEL
    torsion: float | None = None
    torsion_per_mu: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "edges", v.integer(self.edges, "edges", 3, MAX_EDGES))
        object.__setattr__(self, "torque_scale", v.positive(self.torque_scale, "torque_scale"))
        object.__setattr__(self, "method", v.method(self.method))
        contact = v.choice(self.contact, "contact", CONTACTS)
        object.__setattr__(self, "contact", contact)
        object.__setattr__(self, "soft_model", v.choice(self.soft_model, "soft_model", SOFT_MODELS))
        given = [name for name in ("torsion", "torsion_per_mu") if getattr(self, name) is not None]
        if contact == "point" and given:
            raise v.fail(
                given[0], "None for contact='point' (soft contacts only)", getattr(self, given[0])
            )
        if contact == "soft" and len(given) != 1:
            raise ValueError(
                "torsion, torsion_per_mu: expected exactly one for contact='soft', got "
                + ("both" if given else "neither")
            )
        for name in given:
            object.__setattr__(self, name, v.positive(getattr(self, name), name))

    @property
    def core_contact(self) -> dict[str, Any]:
        """The contact model as the core's keywords (``torsion = 0`` for point contacts)."""
        per_mu = self.torsion_per_mu is not None
        return {
            "contact": self.contact,
            "soft_model": self.soft_model,
            "torsion": float(self.torsion_per_mu if per_mu else (self.torsion or 0.0)),
            "torsion_per_mu": per_mu,
        }
