"""The physics check: the friction at which a grasp holds an object in MuJoCo.

`slip_friction` simulates each grasp with kinematic (mocap) fingertips pushed slightly into the
object, disturbs the settled grasp with small wrenches in many directions and bisects on the
friction coefficient for the smallest one at which the object stays put. ``mujoco`` is an
optional dependency, imported on first use. ``docs/algorithms/physics-check.md`` explains the
model, the settings and the convexity rule.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, fields, replace
from multiprocessing import get_all_start_methods, get_context

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp.constants import MAX_MAGNITUDE, TORQUE_SCALE

__all__ = [
    "SimSettings",
    "SlipResult",
    "SimObject",
    "sim_object",
    "axis_directions",
    "disturbance_directions",
    "slip_friction",
    "slip_friction_details",
]

CONTACT_MODELS = ("point", "soft")


@dataclass(frozen=True)
class SimSettings:
    """How `slip_friction` simulates; every length is in metres of the simulated scene.

    The object is scaled about its centre so that its largest radius is ``size``; friction, the
    drift angle and the disturbance ratios do not depend on the scale.

    Attributes
    ----------
    impratio : float
        Ratio of frictional to normal constraint impedance. Near 100 a held grasp does not
        creep; MuJoCo's default 1 lets every grasp creep at any friction.
    noslip_iterations : int
        Iterations of MuJoCo's no-slip post-processor (0 turns it off); with ``impratio`` it
        removes the creep of the soft friction model.
    timestep : float
        Integration step, s.
    push_depth : float
        How far each fingertip sphere is pushed into the object along the contact normal, m.
        The normal forces come from the contact model's response to this overlap.
    finger_radius : float
        Radius of the fingertip spheres, m.
    size : float
        Largest radius of the object in the scene, m.
    density : float
        Density of the object, kg/m^3.
    settle_time : float
        Seconds the grasp settles before it is disturbed.
    hold_time : float
        Seconds each disturbance is applied.
    drift_distance : float
        The grasp holds while the centre of mass moves less than this from the settled state, m.
    drift_angle : float
        ... and the object turns by less than this, degrees.
    disturbance : float
        Size of the disturbing force relative to the mean normal force of the settled grasp; a
        unit torque component is this force times ``size / max radius / torque_scale`` (the
        object's length unit in the scene, divided by fgrasp's torque scale).
    torque_scale : float
        fgrasp's torque scale of the wrenches the disturbance directions are written in.
    random_directions : int
        Random unit wrench directions added to the 12 signed axis directions.
    axis_directions : bool
        Whether the 12 signed axis directions are among the disturbances (turn them off to
        test given directions alone).
    early_stop : bool
        End a disturbance early, after 0.25 s, once the object moves so slowly that at that
        speed it would drift less than ``rest_fraction`` of both thresholds in the time left.
        A held grasp comes to rest within the contact model's time constant; one that slips
        keeps moving (the disturbance does not let up). The experiment and
        ``bench/bench_sim.py`` compare it with full-length runs.
    rest_fraction : float
        See ``early_stop``.
    mu_max : float
        Upper end of the search: a grasp that does not hold at ``mu_max`` gets ``inf``.
    mu_min : float
        The geometric bisection runs on ``[mu_min, mu_max]``; a grasp that holds at ``mu_min``
        (but not at 0) gets ``mu_min``, one that holds without friction gets 0.
    bisection_steps : int
        Steps of the geometric bisection: the answer is within a factor
        ``(mu_max / mu_min) ** (2 ** -bisection_steps)`` above the threshold.
    contact : {"point", "soft"}
        Point contacts with friction (MuJoCo condim 3) or soft contacts (condim 4: friction plus
        a torsional coefficient).
    torsion : float, optional
        The soft contact's torsional coefficient in the object's length units (a torque of
        ``torsion`` times the normal force); scaled with the object.
    torsion_per_mu : float, optional
        The torsional coefficient as a multiple of the friction coefficient instead.
    tessellation : (int, int)
        Grid ``(nu, ntheta)`` a parametric surface is tessellated into.
    convexity_tol : float
        Vertices may lie this far inside their convex hull, relative to the largest radius.
    seed : int
        Seed of the random directions (grasp ``i`` draws from ``(seed, i)``).
    """

    impratio: float = 100.0
    noslip_iterations: int = 20
    timestep: float = 0.004
    push_depth: float = 1.5e-4
    finger_radius: float = 0.002
    size: float = 0.05
    density: float = 1000.0
    settle_time: float = 0.3
    hold_time: float = 1.0
    drift_distance: float = 0.002
    drift_angle: float = 2.0
    disturbance: float = 0.003
    torque_scale: float = TORQUE_SCALE
    random_directions: int = 4
    axis_directions: bool = True
    early_stop: bool = True
    rest_fraction: float = 0.01
    mu_max: float = 3.0
    mu_min: float = 0.01
    bisection_steps: int = 8
    contact: str = "point"
    torsion: float | None = None
    torsion_per_mu: float | None = None
    tessellation: tuple[int, int] = (64, 128)
    convexity_tol: float = 1e-6
    seed: int = 0

    def __post_init__(self) -> None:
        for name in (
            "impratio",
            "timestep",
            "push_depth",
            "finger_radius",
            "size",
            "density",
            "hold_time",
            "drift_distance",
            "drift_angle",
            "disturbance",
            "torque_scale",
            "mu_max",
            "mu_min",
            "convexity_tol",
            "rest_fraction",
        ):
            object.__setattr__(self, name, v.positive(getattr(self, name), name))
        object.__setattr__(
            self, "settle_time", v.real(self.settle_time, "settle_time", minimum=0.0)
        )
        for name, low, high in (
            ("noslip_iterations", 0, 10_000),
            ("random_directions", 0, 10_000),
            ("bisection_steps", 0, 60),
        ):
            object.__setattr__(self, name, v.integer(getattr(self, name), name, low, high))
        object.__setattr__(self, "seed", v.seed(self.seed))
        object.__setattr__(self, "early_stop", v.flag(self.early_stop, "early_stop"))
        axes = v.flag(self.axis_directions, "axis_directions")
        object.__setattr__(self, "axis_directions", axes)
        if self.mu_min >= self.mu_max:
            raise v.fail("mu_min", f"a value below mu_max = {self.mu_max:g}", self.mu_min)
        if self.push_depth >= self.finger_radius:
            raise v.fail(
                "push_depth", f"less than finger_radius = {self.finger_radius:g}", self.push_depth
            )
        contact = v.choice(self.contact, "contact", CONTACT_MODELS)
        object.__setattr__(self, "contact", contact)
        given = [n for n in ("torsion", "torsion_per_mu") if getattr(self, n) is not None]
        if contact == "point" and given:
            raise v.fail(given[0], 'None with contact="point"', getattr(self, given[0]))
        if contact == "soft":
            if len(given) != 1:
                raise v.fail(
                    "torsion", 'exactly one of torsion, torsion_per_mu with contact="soft"', given
                )
            object.__setattr__(
                self, given[0], v.real(getattr(self, given[0]), given[0], minimum=0.0)
            )
        t = self.tessellation
        if not (isinstance(t, (tuple, list)) and len(t) == 2):
            raise v.fail("tessellation", "a pair (nu, ntheta)", t)
        object.__setattr__(
            self,
            "tessellation",
            (v.integer(t[0], "tessellation", 1, 4096), v.integer(t[1], "tessellation", 3, 4096)),
        )

    def torsion_at(self, mu: float, length: float) -> float:
        """The torsional coefficient in the scene at friction ``mu`` (``length``: scene metres
        per object unit)."""
        if self.contact != "soft":
            return 0.0
        gamma = self.torsion if self.torsion is not None else self.torsion_per_mu * mu
        return gamma * length


@dataclass(frozen=True)
class SlipResult:
    """What `slip_friction_details` measured, one entry per grasp.

    Attributes
    ----------
    slip_friction : (N,) float
        The smallest simulated friction at which the grasp held (``inf``: not up to mu_max).
    load_share : (N,) float
        The least loaded finger's normal force over the mean, in the settled grasp at the
        answer's friction (at mu_max for ``inf``); near 0 for a nearly unloaded finger.
    mean_force : (N,) float
        The settled grasp's mean normal force there, N.
    normal_error : (N,) float
        The largest angle (radians) between a given normal and the inward normal of the
        simulated hull's facet under the contact: 0 when fgrasp analysed the simulated shape.
    """

    slip_friction: np.ndarray
    load_share: np.ndarray
    mean_force: np.ndarray
    normal_error: np.ndarray


@dataclass(frozen=True)
class SimObject:
    """The convex polyhedron a simulation collides with, in the object's own coordinates.

    ``vertices`` and ``faces`` (outward, counter-clockwise) are the convex hull of the object's
    mesh (a parametric surface's tessellation); ``planes`` ``(F, 4)`` are the hull's facets
    ``a . x + b <= 0`` inside with unit outward ``a``; ``center`` is the torque origin.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    planes: np.ndarray
    center: np.ndarray
    max_radius: float

    def signed_distance(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance of ``points`` ``(K, 3)`` to the hull (positive outside; exact inside,
        a lower bound outside) and the index of the facet attaining it."""
        values = points @ self.planes[:, :3].T + self.planes[:, 3]
        facet = np.argmax(values, axis=1)
        return values[np.arange(len(points)), facet], facet


def sim_object(obj, *, tessellation=(64, 128), convexity_tol: float = 1e-6) -> SimObject:
    """The convex polyhedron MuJoCo will collide for ``obj`` (an `fgrasp.Mesh` or a parametric
    `fgrasp.surfaces.Surface`), or ValueError if ``obj`` is not convex.

    MuJoCo collides a mesh as its convex hull, so a non-convex object would be simulated as a
    different shape from the one fgrasp analysed: it is refused, naming the deepest vertex
    inside the hull.
    """
    from scipy.spatial import ConvexHull

    from fgrasp.mesh import Mesh
    from fgrasp.surfaces.parametric import Surface

    if isinstance(obj, Mesh):
        vertices, name = np.asarray(obj.vertices, dtype=float), obj.name
    elif isinstance(obj, Surface):
        vertices, _ = obj.tessellate(*tessellation)
        name = f"{obj.name} {tessellation[0]}x{tessellation[1]}"
    else:
        raise v.fail("obj", "an fgrasp.Mesh or an fgrasp.surfaces.Surface", type(obj).__name__)
    center = np.asarray(obj.center_of_mass, dtype=float)
    max_radius = float(np.linalg.norm(vertices - center, axis=1).max())
    try:
        hull = ConvexHull(vertices)
    except Exception as e:  # qhull: flat or degenerate point sets
        raise v.fail("obj", "a solid object (its vertices span 3-D)", f"{name}: {e}") from None
    planes = hull.equations
    depth = np.empty(len(vertices))
    for start in range(0, len(vertices), 2048):  # bounded memory: vertices x facets
        chunk = vertices[start : start + 2048]
        depth[start : start + 2048] = -(chunk @ planes[:, :3].T + planes[:, 3]).max(axis=1)
    worst = int(np.argmax(depth))
    limit = convexity_tol * max_radius
    if depth[worst] > limit:
        raise v.fail(
            "obj",
            "a convex object (MuJoCo collides a mesh as its convex hull)",
            f"{name}: vertex {worst} lies {depth[worst]:.3g} inside the convex hull "
            f"(tolerance {limit:.3g})",
        )
    faces = hull.simplices.copy()
    tri = hull.points[faces]
    outward = np.einsum(
        "ij,ij->i", np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), planes[:, :3]
    )
    faces[outward < 0] = faces[outward < 0][:, ::-1]
    used, faces = np.unique(faces, return_inverse=True)
    return SimObject(
        name,
        hull.points[used],
        faces.reshape(-1, 3),
        planes,
        center,
        max_radius,
    )


def axis_directions() -> np.ndarray:
    """The 12 signed axis directions of wrench space ``(12, 6)``: +-force x, y, z, +-torque."""
    eye = np.eye(6)
    return np.concatenate([eye, -eye]).reshape(2, 6, 6).transpose(1, 0, 2).reshape(12, 6)


def disturbance_directions(
    count: int, random: int, seed: int, extra: np.ndarray | None = None, *, axes: bool = True
) -> np.ndarray:
    """Unit wrench directions ``(count, K, 6)`` per grasp: the 12 axis directions (with
    ``axes``), ``random`` seeded random ones (grasp ``i`` draws from ``(seed, i)``) and the rows
    of ``extra`` ``(count, E, 6)`` (normalised)."""
    out = []
    for i in range(count):
        rows = [axis_directions()] if axes else []
        if random:
            r = np.random.default_rng([seed, i]).standard_normal((random, 6))
            rows.append(r / np.linalg.norm(r, axis=1, keepdims=True))
        if extra is not None:
            e = extra[i]
            rows.append(e / np.linalg.norm(e, axis=1, keepdims=True))
        out.append(np.concatenate(rows) if rows else np.zeros((0, 6)))
    return np.stack(out) if out else np.zeros((0, 0, 6))


# -- the scene ----------------------------------------------------------------------------------
def _mjcf(body: SimObject, scale: float, fingers: int, s: SimSettings) -> str:
    """The scene: the scaled hull on a free joint and ``fingers`` mocap fingertip spheres."""
    vertices = (body.vertices - body.center) * scale
    condim = 4 if s.contact == "soft" else 3
    vert = " ".join(f"{x:.17g}" for x in vertices.ravel())
    face = " ".join(str(int(k)) for k in body.faces.ravel())
    tips = "\n".join(
        f'<body name="finger{k}" mocap="true"><geom name="tip{k}" type="sphere" '
        f'size="{s.finger_radius:.17g}" condim="{condim}" contype="2" conaffinity="1"/></body>'
        for k in range(fingers)
    )
    return f"""<mujoco model="fgrasp physics check">
  <compiler angle="radian"/>
  <option timestep="{s.timestep:.17g}" gravity="0 0 0" cone="elliptic"
          impratio="{s.impratio:.17g}" noslip_iterations="{s.noslip_iterations}"/>
  <asset><mesh name="object" vertex="{vert}" face="{face}"/></asset>
  <worldbody>
    <body name="object">
      <freejoint/>
      <geom name="object" type="mesh" mesh="object" density="{s.density:.17g}"
            condim="{condim}" contype="1" conaffinity="1"/>
    </body>
    {tips}
  </worldbody>
</mujoco>"""


class _Scene:
    """A compiled scene and the hold test on it (one per worker process)."""

    def __init__(self, xml: str, fingers: int, settings: SimSettings, length: float):
        mujoco = _mujoco()
        self.mj = mujoco
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self.saved = mujoco.MjData(self.model)
        self.s = settings
        self.length = length  # scene metres per object unit
        self.body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "object")
        self.object_geom = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "object")
        self.tip_geoms = [
            mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, f"tip{k}")
            for k in range(fingers)
        ]
        self.settle_steps = int(round(settings.settle_time / settings.timestep))
        self.hold_steps = max(1, int(round(settings.hold_time / settings.timestep)))
        self.chunk = max(1, min(self.hold_steps, int(round(0.05 / settings.timestep))))
        self.cos_half_angle = math.cos(math.radians(settings.drift_angle) / 2.0)
        self.angle = math.radians(settings.drift_angle)
        self.dof = int(self.model.jnt_dofadr[self.model.body_jntadr[self.body]])
        # Past the contact model's transient (its time constant is 0.02 s) a held object rests.
        self.rest_after = int(round(0.25 / settings.timestep))
        self.force6 = np.zeros(6)

    def _set_friction(self, mu: float) -> None:
        torsion = self.s.torsion_at(mu, self.length)
        self.model.geom_friction[:] = [mu, torsion, 0.0]

    def _pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.xipos[self.body].copy(), self.data.xquat[self.body].copy()

    def _drifted(self, pos0: np.ndarray, quat0: np.ndarray) -> bool:
        pos, quat = self._pose()
        if not np.all(np.isfinite(pos)) or not np.all(np.isfinite(quat)):
            return True
        if np.linalg.norm(pos - pos0) > self.s.drift_distance:
            return True
        return abs(float(quat @ quat0)) < self.cos_half_angle  # |<q, q0>| = cos(angle / 2)

    def _at_rest(self, steps_left: int) -> bool:
        """Whether the object moves so slowly that at its present speed it would drift less than
        ``rest_fraction`` of the thresholds in the time left (``early_stop``)."""
        if not self.s.early_stop:
            return False
        left = steps_left * self.s.timestep
        v, w = self.data.qvel[self.dof : self.dof + 3], self.data.qvel[self.dof + 3 : self.dof + 6]
        speed, spin = float(np.linalg.norm(v)), float(np.linalg.norm(w))
        frac = self.s.rest_fraction
        return speed * left < frac * self.s.drift_distance and spin * left < frac * self.angle

    def _finger_loads(self) -> np.ndarray:
        loads = np.zeros(len(self.tip_geoms))
        index = {g: k for k, g in enumerate(self.tip_geoms)}
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            k = index.get(int(c.geom1), index.get(int(c.geom2)))
            if k is None:
                continue
            self.mj.mj_contactForce(self.model, self.data, i, self.force6)
            loads[k] += self.force6[0]
        return loads

    def settle(self, tips: np.ndarray, mu: float) -> tuple[bool, np.ndarray]:
        """Settle the grasp at ``mu`` from rest; whether it stayed put, and the finger loads."""
        mj, d = self.mj, self.data
        self._set_friction(mu)
        mj.mj_resetData(self.model, d)
        d.mocap_pos[:] = tips
        mj.mj_forward(self.model, d)
        pos0, quat0 = self._pose()
        for _ in range(0, self.settle_steps, self.chunk):
            mj.mj_step(self.model, d, nstep=self.chunk)
            if self._drifted(pos0, quat0):
                return False, np.zeros(len(self.tip_geoms))
        mj.mj_forward(self.model, d)
        return True, self._finger_loads()

    def holds(self, tips: np.ndarray, mu: float, directions: np.ndarray, order: list[int]):
        """Whether the grasp holds at ``mu`` under every direction; ``(held, loads, failed)``
        with ``failed`` the index of the direction that broke it (or -1)."""
        mj, d = self.mj, self.data
        settled, loads = self.settle(tips, mu)
        mean = float(loads.mean())
        if not settled or not mean > 0.0:
            return False, loads, -1
        mj.mj_copyData(self.saved, self.model, d)
        pos0, quat0 = self._pose()
        force = self.s.disturbance * mean
        torque_arm = self.length / self.s.torque_scale
        for k in order:
            mj.mj_copyData(d, self.model, self.saved)
            w = directions[k]
            d.xfrc_applied[self.body, :3] = force * w[:3]
            d.xfrc_applied[self.body, 3:] = force * torque_arm * w[3:]
            for done in range(self.chunk, self.hold_steps + self.chunk, self.chunk):
                mj.mj_step(self.model, d, nstep=self.chunk)
                if self._drifted(pos0, quat0):
                    d.xfrc_applied[:] = 0.0
                    return False, loads, k
                if done >= self.rest_after and self._at_rest(self.hold_steps - done):
                    break
            d.xfrc_applied[:] = 0.0
        return True, loads, -1

    def slip_friction(self, tips: np.ndarray, directions: np.ndarray) -> tuple[float, float, float]:
        """Geometric bisection on mu for one grasp: ``(slip friction, load share, mean force)``."""
        s = self.s
        order = list(range(len(directions)))
        last = {}

        def test(mu):
            held, loads, failed = self.holds(tips, mu, directions, order)
            if failed >= 0:  # try the direction that broke the grasp first next time
                order.remove(failed)
                order.insert(0, failed)
            last[held] = loads
            return held

        def share(loads):
            mean = float(loads.mean())
            return (float(loads.min()) / mean if mean > 0 else 0.0), mean

        if test(0.0):
            return (0.0, *share(last[True]))
        lo, hi = math.log(s.mu_min), math.log(s.mu_max)
        held_at = None
        for _ in range(s.bisection_steps):
            mid = 0.5 * (lo + hi)
            if test(math.exp(mid)):
                hi, held_at = mid, last[True]
            else:
                lo = mid
        if held_at is None:  # never held inside the bracket: its upper end decides
            if not test(s.mu_max):
                return (math.inf, *share(last[False]))
            held_at = last[True]
        if lo == math.log(s.mu_min) and test(s.mu_min):  # held everywhere it was tried
            return (s.mu_min, *share(last[True]))
        return (math.exp(hi), *share(held_at))


def _process_context():
    """Forked workers where the platform has fork: spawned ones would re-run the caller's main
    script. The workers only run MuJoCo, so the parent's OpenMP state does not matter."""
    return get_context("fork" if "fork" in get_all_start_methods() else "spawn")


def _mujoco():
    try:
        import mujoco
    except ImportError:
        raise ImportError("fgrasp.sim needs MuJoCo: pip install 'fgrasp[sim]'") from None
    return mujoco


_WORKER: dict = {}


def _init_worker(xml: str, fingers: int, settings: SimSettings, length: float) -> None:
    _WORKER["scene"] = _Scene(xml, fingers, settings, length)


def _run_grasp(task: tuple[np.ndarray, np.ndarray]) -> tuple[float, float, float]:
    tips, directions = task
    return _WORKER["scene"].slip_friction(tips, directions)


# -- the public functions ------------------------------------------------------------------------
def _settings(settings: SimSettings | None, overrides: dict) -> SimSettings:
    if settings is not None and not isinstance(settings, SimSettings):
        raise v.fail("settings", "a SimSettings or None", type(settings).__name__)
    base = settings or SimSettings()
    known = {f.name for f in fields(SimSettings)}
    for name in overrides:
        if name not in known:
            raise ValueError(f"{name}: not a setting of fgrasp.sim.SimSettings")
    return replace(base, **overrides) if overrides else base


def slip_friction_details(
    obj,
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    settings: SimSettings | None = None,
    extra_directions: npt.ArrayLike | None = None,
    processes: int | None = None,
    **overrides,
) -> SlipResult:
    """`slip_friction` with what else the simulation measured (a `SlipResult`)."""
    s = _settings(settings, overrides)
    g = v.grasp_batch(contacts, normals)
    c, n = g.contacts, g.normals
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(n))):
        raise ValueError("contacts: expected finite values, got NaN or inf")
    norm = np.linalg.norm(n, axis=2, keepdims=True)
    if np.any(norm < 1.0 / MAX_MAGNITUDE):
        raise v.fail("normals", "non-zero normals", "a zero normal")
    n = n / norm
    count, fingers = c.shape[0], c.shape[1]
    extra = None
    if extra_directions is not None:
        e = v.real_array(extra_directions, "extra_directions", finite=True)
        if e.ndim == 1:
            e = e[None]
        if e.ndim == 2:
            e = np.broadcast_to(e, (count, *e.shape))
        if e.ndim != 3 or e.shape[0] != count or e.shape[2] != 6:
            raise v.fail("extra_directions", f"shape (6,), (E, 6) or ({count}, E, 6)", e)
        if np.any(np.linalg.norm(e, axis=2) == 0):
            raise v.fail("extra_directions", "non-zero wrenches", "a zero row")
        extra = e
    if processes is None:
        processes = os.cpu_count() or 1
    processes = v.integer(processes, "processes", 1, 4096)
    _mujoco()  # fail before any work without it
    body = sim_object(obj, tessellation=s.tessellation, convexity_tol=s.convexity_tol)
    scale = s.size / body.max_radius

    if count == 0:
        return SlipResult(*(np.zeros(0) for _ in range(4)))
    # Contacts must lie on the simulated surface, or the overlap would not be push_depth.
    flat = c.reshape(-1, 3)
    distance, facet = body.signed_distance(flat)
    limit = 0.25 * s.push_depth / scale
    worst = int(np.argmax(np.abs(distance)))
    if abs(distance[worst]) > limit:
        grasp, contact = divmod(worst, fingers)
        raise v.fail(
            "contacts",
            f"points on the surface of {body.name} (within {limit:.3g})",
            f"contact {contact} of grasp {grasp} {distance[worst]:.3g} off it",
        )
    inward = -body.planes[facet, :3]
    cosine = np.clip(np.einsum("ij,ij->i", inward, n.reshape(-1, 3)), -1.0, 1.0)
    normal_error = np.arccos(cosine).reshape(count, fingers).max(axis=1)
    # Fingertip centres: the sphere overlaps the hull by push_depth along the given normal,
    # measured from the hull (not the given point) so that a tessellation's sag does not count.
    on_hull = flat + n.reshape(-1, 3) * distance[:, None]
    tips = (on_hull - body.center) * scale - n.reshape(-1, 3) * (s.finger_radius - s.push_depth)
    tips = tips.reshape(count, fingers, 3)
    directions = disturbance_directions(
        count, s.random_directions, s.seed, extra, axes=s.axis_directions
    )
    if directions.shape[1] == 0:
        raise v.fail(
            "extra_directions",
            "some direction when axis_directions=False and random_directions=0",
            None,
        )

    xml = _mjcf(body, scale, fingers, s)
    tasks = list(zip(tips, directions))
    if processes == 1 or count == 1:
        _init_worker(xml, fingers, s, scale)
        rows = [_run_grasp(t) for t in tasks]
    else:
        with ProcessPoolExecutor(
            max_workers=min(processes, count),
            mp_context=_process_context(),
            initializer=_init_worker,
            initargs=(xml, fingers, s, scale),
        ) as pool:
            rows = list(pool.map(_run_grasp, tasks, chunksize=max(1, count // (8 * processes))))
    out = np.array(rows, dtype=float).reshape(count, 3)
    return SlipResult(out[:, 0], out[:, 1], out[:, 2], normal_error)


def slip_friction(
    obj,
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    settings: SimSettings | None = None,
    extra_directions: npt.ArrayLike | None = None,
    processes: int | None = None,
    **overrides,
) -> np.ndarray:
    """The smallest simulated friction coefficient at which each grasp holds ``obj``.

    Each grasp is simulated in MuJoCo with mocap fingertip spheres pushed ``push_depth`` into
    the object along the normals, settled, then disturbed from that settled state in every
    direction of `disturbance_directions` (the 12 signed axis directions of force and torque,
    ``random_directions`` seeded ones and ``extra_directions``) by a wrench of ``disturbance``
    times the mean normal force. It holds at ``mu`` if under every direction the centre of mass
    moves less than ``drift_distance`` and the object turns less than ``drift_angle`` over
    ``hold_time``. A geometric bisection on ``mu`` finds the threshold.

    Parameters
    ----------
    obj : fgrasp.Mesh or fgrasp.surfaces.Surface
        A convex object (ValueError otherwise: MuJoCo collides the convex hull). A surface is
        simulated as its ``tessellation``; `SlipResult.normal_error` says how far the facets'
        normals are from the given ones.
    contacts, normals : (m, 3) or (N, m, 3) float
        Contact points on the object and inward normals, in the object's coordinates, as for
        `fgrasp.quality`. The torque origin is the object's centre of mass.
    settings : SimSettings, optional
        The simulation settings; keywords (``contact="soft"``, ``torsion=...``,
        ``disturbance=...``, ...) override single fields.
    extra_directions : (6,), (E, 6) or (N, E, 6) float, optional
        More disturbance directions in fgrasp's wrench coordinates (force, torque times
        ``torque_scale``), e.g. `fgrasp.unresisted_wrench`.
    processes : int, optional
        Worker processes (default ``os.cpu_count()``). Results do not depend on it.

    Returns
    -------
    (N,) float, or a float for one grasp
        ``inf`` where the grasp does not hold at ``mu_max``; 0 where it holds without friction.
    """
    single = np.ndim(contacts) == 2
    r = slip_friction_details(
        obj,
        contacts,
        normals,
        settings=settings,
        extra_directions=extra_directions,
        processes=processes,
        **overrides,
    )
    return float(r.slip_friction[0]) if single else r.slip_friction
