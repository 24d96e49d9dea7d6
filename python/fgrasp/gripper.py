"""Parallel-jaw grippers: where two pads close on a mesh, and the contacts that gives.

A `ParallelJaw` is described in its grasp frame: the fingers close along one axis (``closing``),
the hand approaches along another (``approach``), and each pad is a rectangle spanning
``depth`` along the approach axis and ``pad_width`` along the third axis. For a pose of the frame
in the object's frame, each pad sweeps from its open position towards the centre until it
touches the surface. Pads are areas, not points: ``docs/algorithms/grippers.md`` says how the
contact a pad makes is chosen (`CONTACT_RULES`) and why ``"flush"`` is the default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fgrasp import _core
from fgrasp import _validate as v
from fgrasp.io import check_poses
from fgrasp.mesh import Mesh

__all__ = ["ParallelJaw", "PadContacts", "CONTACT_RULES", "METHODS"]

CONTACT_RULES = ("flush", "first_touch", "center")
"""How a pad's contact is taken from the surface it closes on:

- ``"flush"``: the pad squeezes the object until it lies flush with it: the contact is the
  centroid of the part of the surface within ``squeeze`` of the pad's first touch, and its normal
  is the pad's own (the closing direction), as when a light object turns to lie flat on a rigid
  pad;
- ``"first_touch"``: the point where the pad first touches, with the surface's normal there;
- ``"center"``: the surface point on the line through the pads' centres (Dex-Net's and
  graspnetAPI's line of action), with the surface's normal there.
"""

METHODS = ("exact", "rays")
"""How `ParallelJaw.contacts` closes the pads: ``"exact"``, the swept prism clipped against the
triangles in the C++ core, or ``"rays"``, a grid of rays per pad (the reference)."""


@dataclass(frozen=True)
class PadContacts:
    """Where the two pads of N grasps touch the object.

    Attributes
    ----------
    contacts : (N, 2, 3) float
        Contact points, pad 0 (on the +closing side) first; NaN where invalid.
    normals : (N, 2, 3) float
        Inward unit contact normals; NaN where invalid.
    valid : (N,) bool
        Both pads touch the object inside their areas, and the object fits between the open pads.
    width : (N,) float
        The extent of the object between the pads along the closing axis (NaN where invalid).
    surface_normals : (N, 2, 3) float
        The surface's inward normals at the contacts (equal to ``normals`` but for ``"flush"``).
    """

    contacts: np.ndarray
    normals: np.ndarray
    valid: np.ndarray
    width: np.ndarray
    surface_normals: np.ndarray


@dataclass(frozen=True)
class ParallelJaw:
    """A parallel-jaw gripper's pads in its grasp frame.

    Parameters
    ----------
    opening : float
        Distance between the two pads when open (> 0).
    depth : (float, float)
        The pads' extent along the approach axis, from ``depth[0]`` to ``depth[1]``.
    pad_width : float
        The pads' extent along the third axis (> 0), centred on the closing axis.
    approach, closing : int
        The frame axes (0, 1, 2 for x, y, z) along which the hand approaches and the fingers
        close; they must differ.
    squeeze : float
        How far past its first touch a pad's contact patch reaches (rule ``"flush"``): the
        surface within ``squeeze`` of the first touch lies flush with the pad (>= 0).
    rule : {"flush", "first_touch", "center"}
        How a pad's contact is taken (`CONTACT_RULES`).
    """

    opening: float
    depth: tuple[float, float]
    pad_width: float
    approach: int = 2
    closing: int = 0
    squeeze: float = 0.001
    rule: str = "flush"

    def __post_init__(self) -> None:
        object.__setattr__(self, "opening", v.positive(self.opening, "opening"))
        d = v.real_array(self.depth, "depth", finite=True)
        if d.shape != (2,) or not d[1] > d[0]:
            raise v.fail(
                "depth", "(start, end) along the approach axis with end > start", self.depth
            )
        object.__setattr__(self, "depth", (float(d[0]), float(d[1])))
        object.__setattr__(self, "pad_width", v.positive(self.pad_width, "pad_width"))
        for name in ("approach", "closing"):
            object.__setattr__(self, name, v.integer(getattr(self, name), name, 0, 2))
        if self.approach == self.closing:
            raise v.fail("closing", f"an axis other than approach = {self.approach}", self.closing)
        object.__setattr__(self, "squeeze", v.real(self.squeeze, "squeeze", minimum=0.0))
        v.choice(self.rule, "rule", CONTACT_RULES)

    @classmethod
    def panda(cls, **kw) -> ParallelJaw:
        """The Franka hand as ACRONYM models it: the hand approaches along +z and closes along x;
        the open fingers sit at x = +-0.041 and their pads span z = 0.066 to 0.112
        (``create_gripper_marker``); the pads are 0.02 wide along y."""
        return cls(opening=0.082, depth=(0.066, 0.112), pad_width=0.02, approach=2, closing=0, **kw)

    @classmethod
    def graspnet(cls, width: float, height: float = 0.02, depth: float = 0.02, **kw) -> ParallelJaw:
        """graspnetAPI's gripper for one grasp (its grasp array's width, height and depth):
        the hand approaches along x and closes along y; the fingers reach ``depth`` past the
        grasp point and start 0.02 behind it, and are ``height`` thick along z
        (``plot_gripper_pro_max``)."""
        return cls(
            opening=width, depth=(-0.02, depth), pad_width=height, approach=0, closing=1, **kw
        )

    @property
    def third(self) -> int:
        return 3 - self.approach - self.closing

    def contacts(
        self,
        mesh,
        poses: npt.ArrayLike,
        *,
        method: str = "exact",
        grid: int = 7,
        threads: int | None = None,
    ) -> PadContacts:
        """Close the pads on ``mesh`` for each grasp frame ``poses`` ``(N, 4, 4)`` (in the mesh's
        frame) and return where they touch it.

        ``method="exact"`` (the default) sweeps each pad's rectangle through the mesh in the C++
        core: the triangles in the swept prism are clipped to it, so first touches and flush
        patches are exact. ``method="rays"`` is the reference it is tested against: each pad
        sampled by a ``grid x grid`` array of rays cast from its open face along its closing
        direction. ``valid`` is False where a pad misses the object (nothing before the other
        pad), the object does not fit (a pad's open face lies inside it) or the first touches
        pass each other (``docs/algorithms/grippers.md``, "Validity").
        """
        if not isinstance(mesh, Mesh):
            raise v.fail("mesh", "a fgrasp.Mesh", type(mesh).__name__)
        v.choice(method, "method", METHODS)
        grid = v.integer(grid, "grid", 1, 64)
        if method == "rays":
            return _ray_grid_contacts(self, mesh, check_poses(poses, "poses"), grid, threads)
        # The core checks the poses as check_poses does, at a fraction of numpy's cost.
        p = v.real_array(poses, "poses")
        if p.ndim == 2:
            p = p[None]
        if p.ndim != 3 or p.shape[1:] != (4, 4):
            raise v.fail("poses", "poses of shape (N, 4, 4)", p)
        contacts, normals, surface, valid, width = _core.pad_contacts(
            mesh._core,
            v.core_array(p),
            self.opening,
            self.depth[0],
            self.depth[1],
            self.pad_width,
            self.approach,
            self.closing,
            self.squeeze,
            self.rule,
            v.threads(threads),
        )
        return PadContacts(contacts, normals, valid, width, surface)


def _ray_grid_contacts(g: ParallelJaw, mesh, poses: np.ndarray, grid: int, threads) -> PadContacts:
    """The ray-grid reference: ``grid x grid`` rays per pad, in numpy on `Mesh.ray_hits`."""
    n = len(poses)
    R, t = poses[:, :3, :3], poses[:, :3, 3]
    close, approach, third = R[:, :, g.closing], R[:, :, g.approach], R[:, :, g.third]
    s = (np.arange(grid) + 0.5) / grid  # pad cell centres in [0, 1]
    aa, bb = np.meshgrid(
        g.depth[0] + s * (g.depth[1] - g.depth[0]), (s - 0.5) * g.pad_width, indexing="ij"
    )
    aa, bb = aa.ravel(), bb.ravel()
    half = 0.5 * g.opening
    out_c = np.full((n, 2, 3), np.nan)
    out_n = np.full((n, 2, 3), np.nan)
    out_s = np.full((n, 2, 3), np.nan)
    gap = np.full((n, 2), np.inf)
    collides = np.zeros(n, bool)
    rows = np.arange(n)
    for pad, side in enumerate((1.0, -1.0)):
        # Rays from the open pad's face, over its cells, along its closing direction.
        start = (
            t[:, None]
            + aa[None, :, None] * approach[:, None]
            + bb[None, :, None] * third[:, None]
            + side * half * close[:, None]
        )
        direction = -side * close
        hit, points, faces, bary = mesh.ray_hits(
            start.reshape(-1, 3), np.repeat(direction, len(aa), axis=0), threads=threads
        )
        normals = mesh.normals_at(faces, bary).reshape(n, -1, 3)
        facing = mesh.normals_at(faces, bary, smooth=False).reshape(n, -1, 3)
        hit, points = hit.reshape(n, -1), points.reshape(n, -1, 3)
        distance = np.where(hit, np.einsum("nkd,nd->nk", points - start, direction), np.inf)
        hit &= distance <= g.opening  # beyond the other pad is behind it
        distance = np.where(hit, distance, np.inf)
        # A first hit that leaves the object (the face's inward normal against the ray) means the
        # pad's open face is inside the object: the object does not fit. Face normals decide:
        # smooth ones turn around at sharp edges.
        leaving = hit & (np.einsum("nkd,nd->nk", facing, direction) < 0)
        collides |= leaving.any(axis=1)
        k = np.argmin(distance, axis=1)
        first = distance[rows, k]
        gap[:, pad] = first
        touched = np.isfinite(first)
        if g.rule == "center":
            c0 = t + (0.5 * (g.depth[0] + g.depth[1])) * approach + side * half * close
            h, p, nn, _ = mesh.raycast(c0, direction, threads=threads)
            h &= np.einsum("nd,nd->n", p - c0, direction) <= g.opening
            out_c[h, pad], out_s[h, pad] = p[h], nn[h]
            out_n[:, pad] = out_s[:, pad]
            continue
        out_c[touched, pad] = points[rows, k][touched]
        out_s[touched, pad] = normals[rows, k][touched]
        if g.rule == "flush":
            patch = distance <= (first + g.squeeze)[:, None]
            count = patch.sum(axis=1)
            centroid = (
                np.einsum("nk,nkd->nd", patch, np.nan_to_num(points))
                / np.maximum(count, 1)[:, None]
            )
            out_c[touched, pad] = centroid[touched]
            out_n[:, pad] = direction  # the pad pushes along its closing direction
        else:
            out_n[:, pad] = out_s[:, pad]
    valid = np.isfinite(gap).all(axis=1) & ~collides & np.isfinite(out_c).all(axis=(1, 2))
    width = np.where(valid, g.opening - gap.sum(axis=1), np.nan)
    for arr in (out_c, out_n, out_s):
        arr[~valid] = np.nan
    return PadContacts(out_c, out_n, valid, width, out_s)
