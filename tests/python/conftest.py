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
