"""Objects the experiments beyond the paper use: CGAL's data meshes and the paper's surfaces as
meshes."""

from __future__ import annotations

import tarfile
import warnings
from pathlib import Path

import numpy as np

from fgrasp.mesh import Mesh, MeshWarning

CGAL_DATA = Path("/usr/share/doc/libcgal-dev/data.tar.gz")
"""The data archive of Debian's libcgal-demo package (tools/setup.sh installs it)."""


def cgal_mesh_file(name: str, cache: Path) -> Path:
    """``data/meshes/<name>`` of CGAL's data archive, extracted into ``cache`` once."""
    target = Path(cache) / "cgal-data" / name
    if target.is_file():
        return target
    if not CGAL_DATA.is_file():
        raise ValueError(
            f"mesh {name}: CGAL's data archive {CGAL_DATA} is missing "
            "(Debian package libcgal-demo; tools/setup.sh installs it)"
        )
    with tarfile.open(CGAL_DATA) as archive:
        try:
            member = archive.getmember(f"data/meshes/{name}")
        except KeyError:
            raise ValueError(f"mesh {name}: not in {CGAL_DATA}") from None
        target.parent.mkdir(parents=True, exist_ok=True)
        source = archive.extractfile(member)
        partial = target.with_suffix(target.suffix + ".part")
        partial.write_bytes(source.read())
        partial.replace(target)
    return target


def unit_mesh(mesh: Mesh) -> Mesh:
    """``mesh`` scaled about its centre of mass to a largest radius of 1 and moved to put that
    centre at the origin: the paper's surfaces fit in the unit ball, so Q, S, the step sizes
    and the axes of the figures carry over."""
    vertices = (mesh.vertices - mesh.center_of_mass) / mesh.max_radius
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)  # already said when mesh was made
        return Mesh(vertices, mesh.faces, name=mesh.name)


def surface_mesh(surface, nu: int, ntheta: int) -> Mesh:
    """A parametric surface tessellated into an ``(nu + 1) x ntheta`` grid mesh (open ends)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)  # the surfaces are open by design
        return Mesh(*surface.tessellate(nu, ntheta), name=f"{surface.name} {nu}x{ntheta}")


def length_scale(surface) -> float:
    """A surface's length per unit of (u, theta): sqrt(area / 2 pi), the ratio of its area to
    that of the parameter domain [0, 1] x [0, 2 pi). Steps given in (u, theta) units become
    lengths on a mesh by it, so an ascent crosses the object in as many steps on both."""
    return float(np.sqrt(surface.area / (2.0 * np.pi)))
