"""Type stub of the compiled core (cpp/bindings); use the fgrasp package's functions instead."""

import numpy as np
import numpy.typing as npt

__version__: str
QUALITY_REL_TOL: float
MAX_MAGNITUDE: float
MAX_EDGES: int
MAX_CONTACTS: int
MAX_SAMPLES: int

def quality_batch(
    contacts: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mus: list[float],
    centers: npt.NDArray[np.float64] | None,
    tangents: npt.NDArray[np.float64] | None,
    edges: int,
    torque_scale: float,
    want: str,
    method: str,
    mu_per_grasp: bool,
    threads: int,
    group: int = 1,
) -> npt.NDArray[np.float64]: ...
def wrenches(
    contacts: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mu: float,
    centers: npt.NDArray[np.float64] | None,
    tangents: npt.NDArray[np.float64] | None,
    edges: int,
    torque_scale: float,
) -> npt.NDArray[np.float64]: ...
def sample_generic(
    count: int, contacts: int, radius: float, normals: str, seed: int, threads: int
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
