"""Beyond the paper: does fgrasp's minimum friction predict the friction at which MuJoCo holds?

``physics_check`` samples grasps on three convex objects, simulates each (`fgrasp.sim`) for the
smallest friction at which it holds, and sets that against fgrasp's minimum friction and the
circular cone's bounds; then it asks the paper's question of the engine: under friction drawn
from a law, do high-Phi grasps keep the object more often than high-Q, low-Phi ones?
``docs/algorithms/physics-check.md`` describes the model and what is measured.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np

import fgrasp
from fgrasp import sim
from fgrasp import surfaces as fs
from fgrasp.experiments.base import Context, Experiment, Result
from fgrasp.experiments.data import cgal_mesh_file, surface_mesh, unit_mesh
from fgrasp.mesh import Mesh, MeshWarning

OBJECTS = {
    "box": "the paper's box (S5) tessellated 24 x 48",
    "ellipsoid": "an ellipsoid of semi-axes 1, 0.7, 0.5",
    "elephant_hull": "the convex hull of CGAL's elephant.off",
}
WELL_LOADED = 0.25
"""A grasp is well loaded when its least loaded finger carries at least this share of the mean
normal force in the settled simulation."""
SOFT_TORSION_PER_MU = 0.1
"""Soft contacts' torsional coefficient over the friction coefficient, in units of the object's
largest radius: gamma = 5 mm at mu = 1 on the scene's 5 cm object, the torsion of a uniformly
pressed patch of radius 7.5 mm (gamma = 2 mu a / 3)."""


def ellipsoid_mesh(axes=(1.0, 0.7, 0.5), rings: int = 24, segments: int = 48) -> Mesh:
    """A closed latitude-longitude mesh of the ellipsoid with semi-axes ``axes``."""
    lat = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    lon = np.arange(segments) * (2 * np.pi / segments)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    ring = np.stack([np.sin(la) * np.cos(lo), np.sin(la) * np.sin(lo), np.cos(la)], -1)
    vertices = np.concatenate([[[0, 0, 1]], ring.reshape(-1, 3), [[0, 0, -1]]]) * np.array(axes)
    south = len(vertices) - 1
    faces = []
    for j in range(segments):
        k = (j + 1) % segments
        faces.append([0, 1 + j, 1 + k])
        faces.append([south, 1 + (rings - 2) * segments + k, 1 + (rings - 2) * segments + j])
        for i in range(rings - 2):
            a, b = 1 + i * segments + j, 1 + i * segments + k
            faces += [[a, a + segments, b + segments], [a, b + segments, b]]
    return Mesh(vertices, np.array(faces), name="ellipsoid")


def hull_mesh(mesh: Mesh, name: str) -> Mesh:
    """The convex hull of ``mesh`` as a closed mesh (the repair orients it outward)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(mesh.vertices)
    used, faces = np.unique(hull.simplices, return_inverse=True)
    return Mesh(hull.points[used], faces.reshape(-1, 3), name=name)


def physics_object(name: str, ctx: Context) -> Mesh:
    """The experiment's objects, each centred and scaled to a largest radius of 1."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)  # the box's ends are open by design
        if name == "box":
            return unit_mesh(surface_mesh(fs.SURFACES["box"], 24, 48))
        if name == "ellipsoid":
            return unit_mesh(ellipsoid_mesh())
        if name == "elephant_hull":
            return unit_mesh(hull_mesh(Mesh.load(cgal_mesh_file("elephant.off", ctx.cache)), name))
    raise ValueError(f"object: expected one of {', '.join(OBJECTS)}, got {name!r}")


def sample_grasps(mesh: Mesh, count: int, fingers: int, mu_range, seed: int, edges: int):
    """``count`` grasps of ``fingers`` area-uniform contacts with face normals (the facets the
    engine collides) whose minimum friction lies in ``mu_range``: contacts, normals, min
    friction."""
    rng = np.random.default_rng(seed)
    points, normals = mesh.sample(4000, seed=int(rng.integers(2**31)), smooth=False)
    kept_c, kept_n, kept_mf = [], [], []
    while sum(len(c) for c in kept_c) < count:
        pick = np.stack([rng.choice(len(points), fingers, replace=False) for _ in range(400)])
        c, n = points[pick], normals[pick]
        mf = fgrasp.min_friction(c, n, center=mesh.center_of_mass, edges=edges, mu_max=2.0)
        ok = (mf >= mu_range[0]) & (mf <= mu_range[1])
        kept_c.append(c[ok])
        kept_n.append(n[ok])
        kept_mf.append(mf[ok])
    return (
        np.concatenate(kept_c)[:count],
        np.concatenate(kept_n)[:count],
        np.concatenate(kept_mf)[:count],
    )


# -- the experiment ----------------------------------------------------------------------------
def _params(scale: str) -> dict:
    paper = scale == "paper"
    return {
        "objects": list(OBJECTS),
        "fingers": [3, 4],
        "per_object": 80 if paper else 8,  # split evenly between the finger counts
        "mu_range": [0.05, 1.2],
        "edges": 8,
        "reference_edges": 64,
        "soft_reference_edges": 16,
        "contacts": ["point", "soft"],
        # MuJoCo's condim-4 elliptic cone is fgrasp's elliptic soft model; the torsional
        # coefficient grows with mu like a contact patch's (docs/algorithms/physics-check.md).
        "soft": {"soft_model": "elliptic", "torsion_per_mu": SOFT_TORSION_PER_MU},
        "disturbances": [0.003, 0.03],
        "settings": {"mu_min": 0.02, "mu_max": 2.5, "bisection_steps": 8},
        "early_stop_check": 6 if paper else 0,
        "unresisted_direction": True,
        "mu": 0.6,
        "law": [0.2, 1.0],  # friction drawn uniformly from [a, b] of the sensitivity
        "bootstrap": 2000,
    }


def _grasps(mesh: Mesh, fingers: int, count: int, p: dict, seed: int) -> dict:
    c, n, mf = sample_grasps(mesh, count, fingers, p["mu_range"], seed, p["edges"])
    com = mesh.center_of_mass
    return {
        "contacts": c,
        "normals": n,
        "min_friction": mf,
        "min_friction_ref": fgrasp.min_friction(
            c, n, center=com, edges=p["reference_edges"], mu_max=4.0
        ),
        "q": fgrasp.quality(c, n, p["mu"], center=com, edges=p["edges"]),
        "phi": fgrasp.phi(c, n, p["mu"], center=com, edges=p["edges"]),
        # The wrench the certificate names as resisted least at the threshold: one more
        # disturbance direction per grasp.
        "unresisted": fgrasp.unresisted_wrench(c, n, mf, center=com, edges=p["edges"]),
    }


def _soft_model(mesh: Mesh, g: dict, p: dict) -> dict:
    """fgrasp's answers for the same grasps with soft contacts (``p["soft"]``)."""
    c, n, com, soft = g["contacts"], g["normals"], mesh.center_of_mass, p["soft"]
    return {
        "min_friction": fgrasp.min_friction(
            c, n, center=com, edges=p["edges"], mu_max=4.0, contact="soft", **soft
        ),
        "min_friction_ref": fgrasp.min_friction(
            c, n, center=com, edges=p["soft_reference_edges"], mu_max=4.0, contact="soft", **soft
        ),
        "q": fgrasp.quality(c, n, p["mu"], center=com, edges=p["edges"], contact="soft", **soft),
        "phi": fgrasp.phi(c, n, p["mu"], center=com, edges=p["edges"], contact="soft", **soft),
    }


def elliptic_inradius(edges: int) -> float:
    """The inradius of the elliptic soft model's unit section polytope at ``edges``
    (docs/algorithms/contacts.md): its scaled copy by ``1 / inradius`` contains the unit sphere.
    """
    from scipy.spatial import ConvexHull

    rings = math.ceil(edges / 4)
    phi = 2 * np.pi * np.arange(edges) / edges
    points = [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]
    for k in range(rings):
        theta = k * np.pi / (2 * rings)
        for sign in (1.0, -1.0) if k else (0.0,):
            ring = np.stack(
                [
                    math.cos(theta) * np.cos(phi),
                    math.cos(theta) * np.sin(phi),
                    np.full(edges, sign * math.sin(theta)),
                ],
                1,
            )
            points.extend(ring)
    return float(-ConvexHull(np.array(points)).equations[:, 3].max())


def bracket_factor(contact: str, p: dict) -> float:
    """The true cone's threshold lies in ``[factor mu_l, mu_l]`` for fgrasp's l-edge answer
    ``mu_l``: the l-edge section at ``mu`` contains the true one at ``factor mu``."""
    if contact == "point":
        return math.cos(math.pi / p["edges"])
    # With torsion_per_mu the whole elliptic section scales with mu; a fixed torsion does not.
    if "torsion_per_mu" not in p["soft"] or p["soft"]["soft_model"] != "elliptic":
        raise ValueError("soft: expected the elliptic model with torsion_per_mu, got " + str(p))
    return elliptic_inradius(p["edges"])


def _run(p: dict, ctx: Context) -> Result:
    processes = ctx.workers()
    base = sim.SimSettings(**p["settings"], seed=ctx.subseed("physics", "directions"))
    columns: dict[str, list[np.ndarray]] = {}
    per = p["per_object"] // len(p["fingers"])
    jobs = [
        (name, fingers, contact, disturbance)
        for name in p["objects"]
        for fingers in p["fingers"]
        for contact in p["contacts"]
        for disturbance in p["disturbances"]
    ]
    meshes = {name: physics_object(name, ctx) for name in p["objects"]}
    grasps = {}
    for name, fingers, contact, disturbance in ctx.progress(jobs, desc="physics check: sweeps"):
        mesh = meshes[name]
        g = ctx.step(
            f"{name}-{fingers}-grasps",
            lambda mesh=mesh, fingers=fingers, name=name: _grasps(
                mesh, fingers, per, p, ctx.subseed("physics", name, fingers)
            ),
        )
        model = g
        if contact == "soft":
            model = ctx.step(
                f"{name}-{fingers}-soft-model", lambda mesh=mesh, g=g: _soft_model(mesh, g, p)
            )
        settings = replace(base, disturbance=disturbance, **_sim_contact(contact, p))

        def simulate(mesh=mesh, g=g, settings=settings):
            r = sim.slip_friction_details(
                mesh,
                g["contacts"],
                g["normals"],
                settings=settings,
                extra_directions=_extra(g, p),
                processes=processes,
            )
            return {
                "slip": r.slip_friction,
                "load_share": r.load_share,
                "normal_error": r.normal_error,
            }

        grasps[name, fingers] = g
        r = ctx.step(f"{name}-{fingers}-{contact}-{disturbance:g}", simulate)
        add = {
            "object": np.full(per, p["objects"].index(name)),
            "fingers": np.full(per, fingers),
            "contact": np.full(per, p["contacts"].index(contact)),
            "disturbance": np.full(per, disturbance),
            **{k: model[k] for k in ("min_friction", "min_friction_ref", "q", "phi")},
            **r,
        }
        for key, value in add.items():
            columns.setdefault(key, []).append(np.asarray(value, dtype=float))
    arrays = {key: np.concatenate(value) for key, value in columns.items()}
    numbers = {"groups": _summaries(arrays, p, ctx)}
    if p["early_stop_check"]:
        numbers["early_stop"] = _early_stop_check(meshes, grasps, p, base, ctx, processes)
    return Result(numbers, arrays)


def _sim_contact(contact: str, p: dict) -> dict:
    """The contact keywords of `fgrasp.sim.SimSettings` for ``contact``: the same torsion
    convention as fgrasp's (MuJoCo's torsional coefficient is a length, like gamma)."""
    if contact == "point":
        return {"contact": "point"}
    soft = p["soft"]
    return {"contact": "soft", **{k: soft[k] for k in ("torsion", "torsion_per_mu") if k in soft}}


def _extra(g: dict, p: dict, k: int | None = None) -> np.ndarray | None:
    """The unresisted wrench of each grasp as its extra disturbance direction ``(N, 1, 6)``."""
    if not p["unresisted_direction"]:
        return None
    return g["unresisted"][:k, None, :]


def _early_stop_check(meshes, grasps, p, base, ctx, processes) -> dict:
    """The first grasps of each object simulated again without early stopping: same answers?"""
    k = p["early_stop_check"]

    def compute():
        fast, full = [], []
        for name in p["objects"]:
            g = grasps[name, p["fingers"][0]]
            c, n = g["contacts"][:k], g["normals"][:k]
            settings = replace(base, disturbance=p["disturbances"][0])
            kw = dict(settings=settings, extra_directions=_extra(g, p, k), processes=processes)
            fast.append(sim.slip_friction(meshes[name], c, n, **kw))
            full.append(sim.slip_friction(meshes[name], c, n, early_stop=False, **kw))
        return {"fast": np.concatenate(fast), "full": np.concatenate(full)}

    r = ctx.step("early-stop-check", compute)
    same = r["fast"] == r["full"]
    ratio = r["fast"] / r["full"]
    return {
        "grasps": int(len(same)),
        "identical": int(same.sum()),
        "max_ratio_dev": float(np.nanmax(np.abs(ratio - 1.0))),
    }


def _agreement(sim_mu: np.ndarray, model_mu: np.ndarray) -> dict:
    """Spearman's rho, the median relative error and the shares within 10 % and 25 %."""
    from scipy.stats import spearmanr

    finite = np.isfinite(sim_mu) & np.isfinite(model_mu)
    s, m = sim_mu[finite], model_mu[finite]
    rel = np.abs(s - m) / m
    rho = float(spearmanr(s, m).statistic) if len(s) > 2 else math.nan
    return {
        "n": int(finite.sum()),
        "inf": int((~np.isfinite(sim_mu)).sum()),
        "spearman": rho,
        "median_rel_err": float(np.median(rel)) if len(rel) else math.nan,
        "median_signed_rel": float(np.median((s - m) / m)) if len(rel) else math.nan,
        "within10": float(np.mean(rel <= 0.10)) if len(rel) else math.nan,
        "within25": float(np.mean(rel <= 0.25)) if len(rel) else math.nan,
    }


def _bracket(sim_mu: np.ndarray, upper: np.ndarray, factor: float) -> dict:
    """Where the simulated value falls against the true cone's bracket ``[factor mu_l, mu_l]``
    (`bracket_factor`)."""
    lower = upper * factor
    finite = np.isfinite(sim_mu)
    s, lo, hi = sim_mu[finite], lower[finite], upper[finite]
    return {
        "below": float(np.mean(s < lo)),
        "inside": float(np.mean((s >= lo) & (s <= hi))),
        "above": float(np.mean(s > hi)),
    }


def keep_probability(slip: np.ndarray, law) -> np.ndarray:
    """P(mu >= slip) for mu uniform on ``law = [a, b]``: the chance the grasp keeps the object
    (holding is monotone in mu, so it holds exactly when the drawn mu reaches its slip value)."""
    a, b = law
    return np.clip((b - np.asarray(slip, dtype=float)) / (b - a), 0.0, 1.0)


def _phi_claim(x: dict, idx: np.ndarray, p: dict, rng) -> dict:
    """High-Phi against high-Q, low-Phi grasps (among those force-closed at mu): how often does
    each keep the object under the friction law, in the engine and by fgrasp's own answer?"""
    q, phi = x["q"][idx], x["phi"][idx]
    closed = q > 0
    q, phi = q[closed], phi[closed]
    slip, mf = x["slip"][idx][closed], x["min_friction"][idx][closed]
    if len(q) < 6:
        return {"closed": int(len(q))}
    high_phi = phi >= np.quantile(phi, 2.0 / 3.0)
    high_q_low_phi = (q >= np.median(q)) & (phi <= np.median(phi))
    keep, keep_model = keep_probability(slip, p["law"]), keep_probability(mf, p["law"])
    out = {
        "closed": int(len(q)),
        "high_phi": int(high_phi.sum()),
        "high_q_low_phi": int(high_q_low_phi.sum()),
    }
    for label, values in (("sim", keep), ("model", keep_model)):
        a, b = values[high_phi], values[high_q_low_phi]
        if len(a) == 0 or len(b) == 0:
            continue
        boot = [
            rng.choice(a, len(a)).mean() - rng.choice(b, len(b)).mean()
            for _ in range(p["bootstrap"])
        ]
        out[label] = {
            "high_phi": float(a.mean()),
            "high_q_low_phi": float(b.mean()),
            "diff_ci": [float(np.quantile(boot, 0.025)), float(np.quantile(boot, 0.975))],
        }
    return out


def _summaries(x: dict, p: dict, ctx: Context) -> list[dict]:
    rng = np.random.default_rng(ctx.subseed("physics", "bootstrap"))
    out = []
    for ci, contact in enumerate(p["contacts"]):
        factor = bracket_factor(contact, p)
        for disturbance in p["disturbances"]:
            sel = (x["contact"] == ci) & (x["disturbance"] == disturbance)
            well = sel & (x["load_share"] >= WELL_LOADED)
            row = {"contact": contact, "disturbance": disturbance}
            for label, mask in (("all", sel), ("well_loaded", well)):
                row[label] = {
                    "vs_l_edge": _agreement(x["slip"][mask], x["min_friction"][mask]),
                    "vs_circular": _agreement(x["slip"][mask], x["min_friction_ref"][mask]),
                    "bracket": _bracket(x["slip"][mask], x["min_friction"][mask], factor),
                }
            for oi, name in enumerate(p["objects"]):
                mask = sel & (x["object"] == oi)
                row[name] = _agreement(x["slip"][mask], x["min_friction"][mask])
            row["phi_claim"] = _phi_claim(x, np.flatnonzero(sel), p, rng)
            row["max_normal_error"] = float(x["normal_error"][sel].max())
            out.append(row)
    return out


# -- the report --------------------------------------------------------------------------------
def _pct(x: float) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{100 * x:.0f} %"


def _num(x: float, digits: int = 2) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def _report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.physics import plot_slip_friction

    x = r.arrays
    fig = plot_slip_friction(
        x,
        p["objects"],
        p["contacts"],
        p["disturbances"],
        WELL_LOADED,
        ctx.figure("physics_check"),
        edges=p["edges"],
        bracket_factors=[bracket_factor(contact, p) for contact in p["contacts"]],
    )
    s = p["settings"]
    defaults = sim.SimSettings()
    resolution = (s["mu_max"] / s["mu_min"]) ** (2.0 ** -s["bisection_steps"]) - 1
    head = (
        "| contact, disturbance | grasps | set | inf | Spearman | median rel. error | "
        "median signed | within 10 % | within 25 % | true-cone bracket below / inside / above |"
    )
    lines = [head, "|---|---|---|---|---|---|---|---|---|---|"]
    objects = ["| contact, disturbance | " + " | ".join(p["objects"]) + " |"]
    objects.append("|---|" + "---|" * len(p["objects"]))
    claims = [
        "| contact, disturbance | force-closed at mu | high Phi: n, P(keep) sim / fgrasp | "
        "high Q, low Phi: n, P(keep) sim / fgrasp | difference (sim), 95 % CI |",
        "|---|---|---|---|---|",
    ]
    for row in r.numbers["groups"]:
        label = f"{row['contact']}, {row['disturbance']:g}"
        for group in ("all", "well_loaded"):
            true_cone = "circular" if row["contact"] == "point" else "elliptic"
            refs = (("vs_l_edge", f"l = {p['edges']}"), ("vs_circular", true_cone))
            for ref, name in refs:
                a = row[group][ref]
                b = row[group]["bracket"]
                bracket = (
                    f"{_pct(b['below'])} / {_pct(b['inside'])} / {_pct(b['above'])}"
                    if ref == "vs_l_edge"
                    else ""
                )
                lines.append(
                    f"| {label} | {a['n']} ({group.replace('_', '-')}) | {name} | {a['inf']} | "
                    f"{_num(a['spearman'], 3)} | {_pct(a['median_rel_err'])} | "
                    f"{_pct(a['median_signed_rel'])} | {_pct(a['within10'])} | "
                    f"{_pct(a['within25'])} | {bracket} |"
                )
        cells = [
            f"rho {_num(row[n]['spearman'], 3)}, {_pct(row[n]['within10'])} within 10 %"
            for n in p["objects"]
        ]
        objects.append(f"| {label} | " + " | ".join(cells) + " |")
        c = row["phi_claim"]
        if "sim" in c:
            claims.append(
                f"| {label} | {c['closed']} | {c['high_phi']}, {_num(c['sim']['high_phi'])} / "
                f"{_num(c['model']['high_phi'])} | {c['high_q_low_phi']}, "
                f"{_num(c['sim']['high_q_low_phi'])} / {_num(c['model']['high_q_low_phi'])} | "
                f"{c['sim']['high_phi'] - c['sim']['high_q_low_phi']:+.2f} "
                f"[{c['sim']['diff_ci'][0]:+.2f}, {c['sim']['diff_ci'][1]:+.2f}] |"
            )
        else:
            claims.append(f"| {label} | {c['closed']} | too few grasps | | |")
    early = r.numbers.get("early_stop")
    early_text = (
        f"Early stopping was checked against full-length disturbances on {early['grasps']} "
        f"grasps: {early['identical']} identical answers, the largest ratio off by "
        f"{100 * early['max_ratio_dev']:.1f} %."
        if early
        else "Early stopping was not re-checked at this scale."
    )
    error = max(row["max_normal_error"] for row in r.numbers["groups"])
    soft_text = ""
    if "soft" in p["contacts"]:
        soft = p["soft"]
        gamma = (
            f"gamma = {soft['torsion_per_mu']:g} mu"
            if "torsion_per_mu" in soft
            else f"gamma = {soft['torsion']:g}"
        )
        soft_text = (
            " Soft contacts: MuJoCo's condim 4 with elliptic cones, whose torsional coefficient "
            f"({gamma}, in units of the object's largest radius, scaled with it) multiplies the "
            "normal force like fgrasp's gamma; fgrasp's side is its elliptic soft model "
            f'(`soft_model="{soft["soft_model"]}"`, the same cone), at l = {p["edges"]}, '
            f"whose true-cone bracket is [{bracket_factor('soft', p):.4f} mu, mu]; 'elliptic' is "
            f"the {p['soft_reference_edges']}-edge value, within "
            f"{100 * (1 / elliptic_inradius(p['soft_reference_edges']) - 1):.2f} % of the true "
            "cone's. The disturbance directions are the same for both contact models."
        )
    return "\n".join(
        [
            f"{p['per_object']} grasps on each of {len(p['objects'])} convex objects ("
            + "; ".join(OBJECTS[n] for n in p["objects"])
            + f"), half with {p['fingers'][0]} and half with {p['fingers'][1]} fingertips: "
            "area-uniform contacts with the facets' normals (the shape MuJoCo collides; largest "
            f"angle between a contact's normal and the engine's {error:.1e} rad), kept when "
            f"fgrasp's minimum friction (l = {p['edges']}) lies in [{p['mu_range'][0]}, "
            f"{p['mu_range'][1]}]. Each grasp simulated with `fgrasp.sim.slip_friction` "
            f"(impratio {defaults.impratio:g}, {defaults.noslip_iterations} no-slip iterations, "
            f"timestep {defaults.timestep:g} s, mocap fingertip spheres of "
            f"{1000 * defaults.finger_radius:g} mm pushed {1000 * defaults.push_depth:g} mm in, "
            f"object scaled to a {100 * defaults.size:g} cm radius; holds = drift under "
            f"{1000 * defaults.drift_distance:g} mm and {defaults.drift_angle:g} deg over "
            f"{defaults.hold_time:g} s under each of 12 axis and "
            f"{defaults.random_directions} random disturbances"
            + (
                " and the wrench fgrasp's certificate names as resisted least at the grasp's "
                "minimum friction (`fgrasp.unresisted_wrench`)"
                if p["unresisted_direction"]
                else ""
            )
            + "; geometric bisection on "
            f"[{s['mu_min']}, {s['mu_max']}] in {s['bisection_steps']} steps, so the answer is "
            f"within {100 * resolution:.1f}"
            " % above the engine's threshold), at two disturbance sizes (fractions of the mean "
            "normal force). fgrasp's side: the minimum friction with the paper's "
            f"{p['edges']}-edge cone, which bounds the circular (elliptic, in MuJoCo) cone's "
            f"from above, with mu cos(pi / {p['edges']}) below it; 'circular' is the "
            f"{p['reference_edges']}-edge value, within "
            f"{100 * (1 / math.cos(math.pi / p['reference_edges']) - 1):.2f} % of the circular "
            f"cone's. Well-loaded: the least loaded finger carries at least {WELL_LOADED:g} of "
            "the mean normal force in the settled simulation." + soft_text,
            "",
            f"![physics check](figures/{fig.name})",
            "",
            *lines,
            "",
            "Per object (all grasps, against the l-edge value):",
            "",
            *objects,
            "",
            f"The paper's claim in the engine: among grasps force-closed at mu = {p['mu']}, the "
            "top third by Phi against those in the upper half by Q and the lower half by Phi; "
            f"P(keep) is the chance that friction drawn uniformly from {p['law']} reaches the "
            "grasp's simulated slip friction (sim) or fgrasp's minimum friction (fgrasp); the "
            f"interval is a bootstrap ({p['bootstrap']} resamples) of the difference high Phi "
            "minus high Q, low Phi in the simulation.",
            "",
            *claims,
            "",
            early_text,
        ]
    )


PHYSICS_CHECK = Experiment(
    name="physics_check",
    title="Beyond the paper: does the metric predict physics? A MuJoCo friction sweep",
    params=_params,
    run=_run,
    report=_report,
)
