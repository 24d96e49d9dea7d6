"""Beyond the paper: parallel-jaw grasps with physics labels (the ACRONYM sample).

For each grasp of an ACRONYM object file, the gripper's pads are closed on the mesh
(`fgrasp.gripper.ParallelJaw`), and soft-contact metrics of the two contacts (minimum friction,
Q at the file's friction, S, Phi) are set against the simulator's ``object_in_gripper`` label,
beside two baselines that need no wrench space: graspnetAPI's antipodal test and the width of
what is grasped. The data is not part of fgrasp (CC BY-NC); without it the section says so.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

import fgrasp
from fgrasp.experiments.base import Context, Experiment, Result
from fgrasp.gripper import CONTACT_RULES, ParallelJaw
from fgrasp.io import read_acronym
from fgrasp.stats.roc import auroc, auroc_interval, roc_curve

DATA_ENV = "FGRASP_ACRONYM"
"""Environment variable naming the directory of the ACRONYM sample (its ``.h5`` files and
``meshes/``); the default is ``../shared/data/acronym`` from the working directory."""

PAD_RADIUS = 0.005
"""Radius of a pad's contact patch (Dex-Net's soft-finger radius, 5 mm). Under uniform pressure
a disc of radius a resists a torque about its normal of up to (2/3) a mu f_n, so the soft
contacts take ``torsion_per_mu = 2 a / 3``."""

GRASPNET_MU = (0.2, 0.4, 0.6, 0.8, 1.0, 1.2)
"""graspnetAPI's friction grid: a grasp scores the smallest value at which it is antipodal."""

METRICS = {
    "min_friction": "soft min friction (lower is better)",
    "quality": "soft Q at the file's friction",
    "sensitivity": "soft S (higher is better)",
    "phi": "soft Phi = Q / S",
    "antipodal": "graspnetAPI antipodal mu (lower is better)",
    "width": "width between the contacts (narrower is better)",
}
"""Each metric with the direction fixed before looking at the labels."""


def _data_dir() -> Path:
    return Path(os.environ.get(DATA_ENV, Path("..") / "shared" / "data" / "acronym"))


def _params(scale: str) -> dict:
    return {
        "data": str(_data_dir()),
        "rules": list(CONTACT_RULES),
        "torsion_per_mu": 2 * PAD_RADIUS / 3,
        "sensitivity": {"a": 0.2, "b": 1.2, "n": 20},
        "mu_max": 10.0,
        "resamples": 2000 if scale == "paper" else 300,
    }


def antipodal_mu(contacts: np.ndarray, normals: np.ndarray, grid=GRASPNET_MU) -> np.ndarray:
    """graspnetAPI's (Dex-Net's ``force_closure``) test of two point contacts: antipodal at mu
    when the line between the contacts lies in both friction cones, i.e. each inward normal makes
    an angle of at most ``atan(mu)`` with the line towards the other contact. The smallest value
    of ``grid`` at which it holds, inf where none does or the contacts are missing."""
    line = contacts[:, 1] - contacts[:, 0]
    length = np.linalg.norm(line, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = line / length[:, None]
        cos0 = np.einsum("nd,nd->n", normals[:, 0], u)  # inward at contact 0: towards contact 1
        cos1 = np.einsum("nd,nd->n", normals[:, 1], -u)
        angle = np.arccos(np.clip(np.minimum(cos0, cos1), -1, 1))
    out = np.full(len(contacts), np.inf)
    for mu in sorted(grid, reverse=True):
        out = np.where(angle <= np.arctan(mu), mu, out)
    return np.where(np.isfinite(angle), out, np.inf)


def _run(p: dict, ctx: Context) -> Result:
    files = sorted(Path(p["data"]).glob("*.h5"))
    if not files:
        return Result({"missing": p["data"]}, {})
    obj = read_acronym(files[0], mesh_root=p["data"])
    mesh = obj.mesh
    soft = dict(
        contact="soft",
        torsion_per_mu=p["torsion_per_mu"],
        center=obj.center_of_mass,
        torque_scale=1.0 / mesh.max_radius,
        threads=ctx.threads,
    )
    numbers: dict = {
        "object": mesh.name,
        "grasps": len(obj.poses),
        "success_rate": float(obj.success.mean()),
        "friction": obj.friction,
        "rules": {},
    }
    arrays: dict = {"success": obj.success}
    centre_line = None
    for rule in p["rules"]:

        def compute(rule=rule):
            pc = ParallelJaw.panda(rule=rule).contacts(mesh, obj.poses, threads=ctx.threads)
            c, n, ok = pc.contacts[pc.valid], pc.normals[pc.valid], pc.valid
            s = p["sensitivity"]
            out = {name: np.full(len(ok), np.nan) for name in METRICS}
            out["min_friction"][ok] = fgrasp.min_friction(c, n, mu_max=p["mu_max"], **soft)
            out["quality"][ok] = fgrasp.quality(c, n, obj.friction, **soft)
            out["sensitivity"][ok] = fgrasp.sensitivity(c, n, s["a"], s["b"], s["n"], **soft)
            out["phi"][ok] = fgrasp.phi(c, n, 0.6, s["a"], s["b"], s["n"], **soft)
            out["width"] = pc.width
            return {
                "valid": ok,
                "contacts": pc.contacts,
                "surface_normals": pc.surface_normals,
                **out,
            }

        r = ctx.step(f"{mesh.name}-{rule}", compute)
        if rule == "center":
            centre_line = r
        arrays.update({f"{rule}/{k}": v for k, v in r.items()})
    if centre_line is not None:
        arrays["antipodal"] = antipodal_mu(centre_line["contacts"], centre_line["surface_normals"])
    y = obj.success
    for rule in p["rules"]:
        valid = arrays[f"{rule}/valid"]
        entry = {"valid_pct": 100.0 * float(valid.mean())}
        if (~valid).any():
            entry["success_of_invalid_pct"] = 100.0 * float(y[~valid].mean())
        for name in METRICS:
            if name == "antipodal":
                values = arrays.get("antipodal")
                if values is None:
                    continue
            else:
                values = arrays[f"{rule}/{name}"]
            score = _oriented(name, values)
            entry[name] = {
                "auroc": auroc(y, score),
                "ci": list(auroc_interval(y, score, resamples=p["resamples"], seed=ctx.seed)),
            }
        numbers["rules"][rule] = entry
    numbers["by_width"] = _by_width(y, arrays, p["rules"][0])
    return Result(numbers, arrays)


def _by_width(y: np.ndarray, arrays: dict, rule: str) -> list[dict]:
    """Success rate and the friction metrics' AUROC within each third of the grasps by width
    (rule ``rule``): whether a metric ranks grasps of one width, apart from what width says."""
    width = arrays[f"{rule}/width"]
    ok = np.isfinite(width)
    edges = np.quantile(width[ok], [0, 1 / 3, 2 / 3, 1])
    out = []
    for k in range(3):
        m = (
            ok
            & (width >= edges[k])
            & ((width <= edges[k + 1]) if k == 2 else (width < edges[k + 1]))
        )
        entry = {"width": [float(edges[k]), float(edges[k + 1])], "grasps": int(m.sum())}
        entry["success_pct"] = 100.0 * float(y[m].mean()) if m.any() else float("nan")
        for name in ("min_friction", "quality", "phi"):
            values = _oriented(name, arrays[f"{rule}/{name}"][m])
            both = y[m].any() and not y[m].all()
            entry[name] = auroc(y[m], values) if both else None
            median = np.median(arrays[f"{rule}/{name}"][m]) if m.any() else float("nan")
            entry[f"{name}_median"] = float(median)
        out.append(entry)
    return out


def _oriented(name: str, values: np.ndarray) -> np.ndarray:
    """``values`` as a score where higher predicts success (the directions of `METRICS`); a grasp
    without a value (its pads missed) gets the worst score."""
    lower_is_better = name in ("min_friction", "antipodal", "width")
    score = -values if lower_is_better else values.astype(float)
    return np.where(np.isnan(score), -np.inf, score)


def _report(p: dict, r: Result, ctx: Context) -> str:
    x = r.numbers
    if "missing" in x:
        return (
            f"No ACRONYM object file (`*.h5`) in `{x['missing']}`; set `{DATA_ENV}` to the "
            "directory holding one and its `meshes/` to run this section."
        )
    from fgrasp.plotting.acronym import plot_roc

    rules = p["rules"]
    y = r.arrays["success"]
    curves = {}
    for name in ("min_friction", "quality", "phi", "width"):
        curves[METRICS[name]] = roc_curve(y, _oriented(name, r.arrays[f"flush/{name}"]))
    if "antipodal" in r.arrays:
        curves[METRICS["antipodal"]] = roc_curve(y, _oriented("antipodal", r.arrays["antipodal"]))
    fig = plot_roc(curves, ctx.figure("acronym_roc"), title=f"{x['object']}, rule flush")
    head = "| metric | " + " | ".join(f"AUROC, rule {rule} (95 % CI)" for rule in rules) + " |"
    rows = [head, "|---|" + "---|" * len(rules)]
    for name, label in METRICS.items():
        cells = []
        for rule in rules:
            e = x["rules"][rule].get(name)
            cells.append(
                "" if e is None else f"{e['auroc']:.3f} ({e['ci'][0]:.3f}-{e['ci'][1]:.3f})"
            )
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    valid = ", ".join(
        f"{rule} {x['rules'][rule]['valid_pct']:.1f} %"
        + (
            f" (of the rest, {x['rules'][rule]['success_of_invalid_pct']:.0f} % succeeded)"
            if "success_of_invalid_pct" in x["rules"][rule]
            else ""
        )
        for rule in rules
    )
    bands = [
        f"| {b['width'][0] * 1000:.1f}-{b['width'][1] * 1000:.1f} mm | {b['grasps']} | "
        f"{b['success_pct']:.0f} % | {b['min_friction_median']:.3g} | "
        + " | ".join(
            "" if b[k] is None else f"{b[k]:.3f}" for k in ("min_friction", "quality", "phi")
        )
        + " |"
        for b in x["by_width"]
    ]
    best = max(
        (
            (x["rules"][rule][name]["auroc"], name, rule)
            for rule in rules
            for name in METRICS
            if name in x["rules"][rule]
        ),
    )
    return "\n".join(
        [
            f"The ACRONYM sample {x['object']}: {x['grasps']} Franka grasps, "
            f"{100 * x['success_rate']:.1f} % kept in the gripper by the FleX simulator "
            f"(`object_in_gripper`), object friction {x['friction']:g}. The pads "
            "(`ParallelJaw.panda()`) are closed on the mesh with each contact rule of "
            "`fgrasp.gripper.CONTACT_RULES`; the two contacts are soft fingers (decoupled model) "
            f"with torsion_per_mu = {p['torsion_per_mu']:.4g} (a 5 mm patch under uniform "
            "pressure), torques about the file's centre of mass scaled by 1 / max radius. "
            f"S and Phi on [{p['sensitivity']['a']}, {p['sensitivity']['b']}] with "
            f"n = {p['sensitivity']['n']} (Phi at mu = 0.6). Grasps whose pads miss get the worst "
            "score of every metric. The baselines: graspnetAPI's antipodal test on the contacts of "
            "the pads' centre line (the smallest mu of its grid 0.2-1.2 at which the line between "
            "the contacts lies in both cones) and the width between the contacts. AUROC 0.5 is "
            f"chance; intervals from {p['resamples']} bootstrap resamples of the grasps. "
            "Each metric's direction was fixed before looking at the labels; an AUROC below 0.5 "
            "means the opposite direction predicts.",
            "",
            f"Grasps whose pads both touch the object: {valid}.",
            "",
            f"![ROC](figures/{fig.name})",
            "",
            *rows,
            "",
            f"The highest AUROC here is {best[0]:.3f} ({METRICS[best[1]]}, rule {best[2]}).",
            "",
            f"Within each third of the grasps by width (rule {rules[0]}): the success rate, the "
            "median soft minimum friction, and the AUROC of the friction metrics among grasps "
            "of about one width.",
            "",
            "| width | grasps | succeeded | median min friction | AUROC min friction | "
            "AUROC Q | AUROC Phi |",
            "|---|---|---|---|---|---|---|",
            *bands,
        ]
    )


ACRONYM_LABELS = Experiment(
    name="acronym_labels",
    title="Beyond the paper: soft-contact metrics against ACRONYM's physics labels",
    params=_params,
    run=_run,
    report=_report,
)
