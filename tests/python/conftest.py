import numpy as np
import pytest


def random_grasps(rng: np.random.Generator, count: int, contacts: int = 3, radius: float = 2.0):
    """Grasps from D(r): contacts uniform in the ball, area-uniform unit normals."""
    d = rng.normal(size=(count, contacts, 3))
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    c = d * radius * rng.random((count, contacts, 1)) ** (1 / 3)
    n = rng.normal(size=(count, contacts, 3))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return c, n


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"  # Debian's libcgal-demo (tools/setup.sh)


@pytest.fixture(scope="session")
def cgal_meshes(tmp_path_factory):
    """The directory of CGAL's data meshes (data/meshes of libcgal-demo), extracted once."""
    import tarfile
    from pathlib import Path

    root = tmp_path_factory.mktemp("cgal")
    with tarfile.open(CGAL_DATA) as archive:
        members = [
            m for m in archive.getmembers() if m.name.startswith("data/meshes/") and m.isfile()
        ]
        archive.extractall(root, members=members, filter="data")
    return Path(root) / "data" / "meshes"
