"""Beyond the paper: fgrasp on triangle meshes.

``mesh_consistency`` tessellates the paper's four surfaces into meshes at several resolutions
and checks that they reproduce the parametric Fig. 6 statistics and Fig. 10 shares;
``mesh_objects`` runs the paper's analyses on real objects from CGAL's data meshes (renders,
the (Q, S) cloud, ascent on Phi, Algorithm 1 against plain ascent and random triples).
"""

from __future__ import annotations

import math

import numpy as np

import fgrasp
from fgrasp import surfaces as fs
from fgrasp import synthesis as sy
from fgrasp.experiments.base import Context, Experiment, Result
from fgrasp.experiments.data import (
    cgal_mesh_file,
    length_scale,
    surface_mesh,
    unit_mesh,
)
from fgrasp.mesh import Mesh

OBJECTS = {
    "elephant.off": "elephant (animal)",
    "fandisk.off": "fandisk (CAD part)",
    "blobby.off": "blobby (blob)",
    "knot1.off": "knot (thin tube, genus 1)",
}
STAT_KEYS = ("fc_pct", "q_mean", "s_mean")
STAT_LABEL = {
    "fc_pct": "force-closed at mu = 0.6 (%)",
    "q_mean": "mean Q_0.6 (force-closed)",
    "s_mean": "mean S (force-closed)",
}


def _jackknife_ratio(num: np.ndarray, den: np.ndarray, triples: np.ndarray, count: int):
    """sum(num) / sum(den) over all triples, and its jackknife standard error over contacts.

    Leaving contact i out drops every triple that holds it; the spread of the leave-one-out
    ratios estimates the statistic's sampling error from one sample of contacts.
    """
    a, b = float(num.sum()), float(den.sum())
    ai, bi = np.zeros(count), np.zeros(count)
    for k in range(3):
        ai += np.bincount(triples[:, k], weights=num, minlength=count)
        bi += np.bincount(triples[:, k], weights=den, minlength=count)
    with np.errstate(invalid="ignore", divide="ignore"):
        loo = (a - ai) / (b - bi)
    loo = loo[np.isfinite(loo)]
    if len(loo) < 2:
        return (a / b if b else 0.0), 0.0
    spread = (len(loo) - 1) / len(loo) * float(np.sum((loo - loo.mean()) ** 2))
    return (a / b if b else 0.0), math.sqrt(spread)


def _statistics(q: np.ndarray, s: np.ndarray, triples: np.ndarray, count: int) -> dict:
    """The Fig. 6 statistics of all triples, each as (value, jackknife standard error)."""
    fc = (q > 0).astype(float)
    share, share_se = _jackknife_ratio(fc, np.ones_like(fc), triples, count)
    return {
        "fc_pct": (100.0 * share, 100.0 * share_se),
        "q_mean": _jackknife_ratio(q * fc, fc, triples, count),
        "s_mean": _jackknife_ratio(s * fc, fc, triples, count),
    }


def _stable_shares(surface, start, p, delta, ctx) -> dict[str, list[float]]:
    """% of each run's 120 triples stable at mu_end: random, plain ascent, Algorithm 1."""
    common = dict(delta=delta, threads=ctx.threads)
    plain = sy.ascend(surface, start, p["mu_end"], steps=p["plain_steps"], **common).coords
    alg1 = sy.algorithm1(
        surface, start, mu_start=p["mu_start"], mu_end=p["mu_end"], N=p["N"], M=p["M"], **common
    ).coords
    out = {}
    for key, x in (("random", start), ("plain", plain), ("alg1", alg1)):
        c, n, t = surface.contact_frame(x)
        fc = fgrasp.force_closure(
            c, n, p["mu_end"], center=surface.center_of_mass, tangents=t, threads=ctx.threads
        )
        out[key] = [100.0 * float(r.mean()) for r in fc.reshape(p["runs"], -1)]
    return out


# -- the paper's surfaces as meshes ----------------------------------------------------------
def _consistency_params(scale: str) -> dict:
    paper = scale == "paper"
    return {
        "surfaces": list(fs.SURFACES),
        "count": 100 if paper else 40,
        "seeds": 1 if paper else 2,
        "resolutions": [[12, 24], [24, 48], [48, 96]] if paper else [[12, 24], [36, 72]],
        "mu": 0.6,
        "fig10": {
            "surfaces": ["bottle", "box"],
            "runs": 2,
            "contacts": 10,
            "mu_start": 1.0,
            "mu_end": 0.2,
            "N": 20 if paper else 6,
            "M": 20 if paper else 6,
            "plain_steps": 100 if paper else 24,
            "delta": 0.05,
        },
    }


def _consistency_run(p: dict, ctx: Context) -> Result:
    numbers: dict = {}
    finest = p["resolutions"][-1]
    for name in p["surfaces"]:
        surface = fs.SURFACES[name]
        meshes = {f"{nu}x{nt}": surface_mesh(surface, nu, nt) for nu, nt in p["resolutions"]}
        finest_mesh = meshes[f"{finest[0]}x{finest[1]}"]

        def compute(surface=surface, meshes=meshes, finest_mesh=finest_mesh, name=name):
            out: dict[str, list] = {}

            def add(label, r):
                for key, value in _statistics(r.q, r.s, r.triples, len(r.coords)).items():
                    out.setdefault(f"{label}/{key}", []).append(list(value))

            for k in range(p["seeds"]):
                seed = ctx.subseed("mc", name, k)
                uv = surface.sample_coordinates(p["count"], seed)
                add(
                    "parametric", fs.evaluate_contacts(surface, uv, mu=p["mu"], threads=ctx.threads)
                )
                for label, mesh in meshes.items():  # the same contacts, projected
                    on_mesh = mesh.closest(surface.point(uv))[0]
                    add(label, fs.evaluate_contacts(mesh, on_mesh, mu=p["mu"], threads=ctx.threads))
                add(
                    "own",
                    fs.evaluate_triples(
                        finest_mesh, p["count"], seed=seed, mu=p["mu"], threads=ctx.threads
                    ),
                )
            return {key: np.array(values) for key, values in out.items()}

        numbers[name] = {key: value.tolist() for key, value in ctx.step(name, compute).items()}
    f = p["fig10"]
    for name in f["surfaces"]:
        surface = fs.SURFACES[name]
        mesh = surface_mesh(surface, *finest)
        shares = {}
        for label, obj in (("parametric", surface), ("mesh", mesh)):

            def compute(obj=obj, label=label, name=name, surface=surface):
                start = np.concatenate(
                    [
                        obj.sample_coordinates(f["contacts"], ctx.subseed("mc10", name, run))[
                            fs.all_triples(f["contacts"])
                        ]
                        for run in range(f["runs"])
                    ]
                )
                delta = f["delta"] * (1.0 if label == "parametric" else length_scale(surface))
                out = _stable_shares(obj, start, f, delta, ctx)
                return {k: np.array(v) for k, v in out.items()}

            shares[label] = {
                k: v.tolist() for k, v in ctx.step(f"fig10-{name}-{label}", compute).items()
            }
        numbers[f"fig10/{name}"] = shares
    return Result(numbers, {})


def _consistency_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.meshes import plot_convergence

    x = r.numbers
    resolutions = [f"{nu}x{nt}" for nu, nt in p["resolutions"]]
    head = ["parametric ± s.e."] + [f"{res}, same contacts: difference" for res in resolutions]
    head.append(f"{resolutions[-1]}, own samples ± s.e.")
    lines, panels, worst = [], {}, []
    for name in p["surfaces"]:
        d = x[name]
        lines += [f"**{name}**", "", "| | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
        panels[name] = {}
        for key in STAT_KEYS:
            ref, ref_se = (np.array(a) for a in zip(*d[f"parametric/{key}"]))
            mean, se = float(ref.mean()), float(np.sqrt(np.mean(ref_se**2) / len(ref_se)))
            cells = [f"{mean:.4g} ± {se:.2g}"]
            panels[name][key] = [(mean, se)]
            for res in resolutions:
                diff = float(np.mean(np.array([value for value, _ in d[f"{res}/{key}"]]) - ref))
                cells.append(f"{diff:+.2g} ({diff / max(se, 1e-300):+.2f} s.e.)")
                panels[name][key].append((mean + diff, 0.0))
            worst.append((abs(diff) / max(se, 1e-300), name, key))
            own, own_se = (np.array(a) for a in zip(*d[f"own/{key}"]))
            own_mean, own_err = float(own.mean()), float(np.sqrt(np.mean(own_se**2) / len(own)))
            z = (own_mean - mean) / max(math.hypot(se, own_err), 1e-300)
            cells.append(f"{own_mean:.4g} ± {own_err:.2g} ({z:+.1f} s.e.)")
            lines.append(f"| {STAT_LABEL[key]} | " + " | ".join(cells) + " |")
        lines.append("")
    fig = plot_convergence(
        panels,
        ["parametric", *resolutions],
        {k: STAT_LABEL[k] for k in STAT_KEYS},
        ctx.figure("mesh_consistency"),
    )
    ratio, wname, wkey = max(worst)
    f = p["fig10"]
    rows = ["| surface | method | parametric, per run | mesh, per run |", "|---|---|---|---|"]
    for name in f["surfaces"]:
        s = x[f"fig10/{name}"]
        for k, label in (
            ("random", "random triples"),
            ("plain", "plain ascent"),
            ("alg1", "Algorithm 1"),
        ):
            rows.append(
                f"| {name} | {label} | "
                + ", ".join(f"{v:.0f}" for v in s["parametric"][k])
                + " | "
                + ", ".join(f"{v:.0f}" for v in s["mesh"][k])
                + " |"
            )
    return "\n".join(
        [
            "Each surface tessellated into an open grid mesh (`Surface.tessellate`: (nu + 1) x "
            f"ntheta vertices) at {len(resolutions)} resolutions. Statistics of Fig. 6 "
            f"(Q_{p['mu']} and S^20_{{0.2,1}} of all C({p['count']}, 3) triples of {p['count']} "
            f"contacts), averaged over {p['seeds']} sample(s) of contacts, with their sampling "
            "error: the jackknife standard error over contacts (leaving one contact out drops "
            "every triple that holds it). The paired columns evaluate the parametric sample's "
            "contacts, projected onto each mesh, with the mesh's own normals, cone tangents and "
            "centre of mass: their difference to the parametric values is the error of the "
            "tessellation alone, and should shrink with the resolution to a small fraction of "
            "the sampling error. The last column samples the finest mesh itself (area-uniform "
            "triangles instead of Arvo's strata) and should agree within sampling error.",
            "",
            f"![consistency](figures/{fig.name})",
            "",
            *lines,
            "The largest paired difference at the finest resolution is "
            f"{ratio:.2f} standard errors ({wname}, {STAT_LABEL[wkey]}).",
            "",
            f"Fig. 10 on the finest meshes: {f['runs']} runs of the 120 triples of {f['contacts']} "
            f"contacts, Algorithm 1 with N = {f['N']}, M = {f['M']}, plain ascent of "
            f"{f['plain_steps']} steps, % stable at mu = {f['mu_end']}. On a mesh the step is a "
            f"length "
            f"walked on the surface, delta x sqrt(area / 2 pi) with delta = {f['delta']}; on the "
            "parametric surface it is delta in (u, theta), whose length on the surface varies with "
            "the "
            "metric (on the box a step in u crosses the narrow rim bands in a fraction of the "
            "length "
            "it covers on the faces). The two ascents therefore follow different paths, and their "
            "shares need not agree; what both must show is the paper's ordering, random << plain < "
            "Algorithm 1.",
            "",
            *rows,
        ]
    )


MESH_CONSISTENCY = Experiment(
    name="mesh_consistency",
    title="Beyond the paper: the four surfaces as meshes reproduce Figs. 6 and 10",
    params=_consistency_params,
    run=_consistency_run,
    report=_consistency_report,
)


# -- real objects ------------------------------------------------------------------------------
def _objects_params(scale: str) -> dict:
    paper = scale == "paper"
    return {
        "objects": list(OBJECTS),
        "count": 100 if paper else 40,
        "mu": 0.6,
        "phi": {
            "steps": 100 if paper else 30,
            "delta": 0.002,
            "box": 0.025,
            "region": [[0.01, 0.285], [0.01, 0.385]],
            "max_seeds": 24,
        },
        "fig10": {
            "runs": 2 if paper else 1,
            "contacts": 10,
            "mu_start": 1.0,
            "mu_end": 0.2,
            "N": 20 if paper else 6,
            "M": 20 if paper else 6,
            "plain_steps": 100 if paper else 24,
            "delta": 0.05,
        },
    }


def _object(name: str, ctx: Context) -> Mesh:
    return unit_mesh(Mesh.load(cgal_mesh_file(name, ctx.cache)))


def _objects_run(p: dict, ctx: Context) -> Result:
    from fgrasp.experiments.synthesis import select_seeds

    numbers: dict = {}
    arrays: dict = {}
    ph, f = p["phi"], p["fig10"]
    for name in p["objects"]:
        mesh = _object(name, ctx)
        scale = length_scale(mesh)

        def cloud(mesh=mesh, name=name):
            r = fs.evaluate_triples(
                mesh, p["count"], seed=ctx.subseed("objects", name), mu=p["mu"], threads=ctx.threads
            )
            return {"coords": r.coords, "q": r.q, "s": r.s}

        c = ctx.step(f"{name}-cloud", cloud)
        q, s = c["q"], c["s"]
        triples = fs.all_triples(len(c["coords"]))
        picks = select_seeds(
            q, s, ph["region"], ph["box"], np.random.default_rng(ctx.subseed("objects-phi", name))
        )
        picks = picks[: ph["max_seeds"]]

        def ascent(mesh=mesh, picks=picks, c=c, triples=triples, scale=scale):
            if len(picks) == 0:
                return {"end": np.zeros((0, 3, 3))}
            res = sy.ascend_phi(
                mesh,
                c["coords"][triples[picks]],
                steps=ph["steps"],
                delta=ph["delta"] * scale,
                threads=ctx.threads,
            )
            return {"end": res.coords}

        end = ctx.step(f"{name}-phi", ascent)["end"]
        if len(picks):
            pts, nn, tt = mesh.contact_frame(end)
            kw = dict(center=mesh.center_of_mass, tangents=tt, threads=ctx.threads)
            q1 = fgrasp.quality(pts, nn, p["mu"], **kw)
            s1 = fgrasp.sensitivity(pts, nn, **kw)
        else:
            q1 = s1 = np.zeros(0)
        phi0, phi1 = fgrasp.phi_from(q[picks], s[picks]), fgrasp.phi_from(q1, s1)

        def fig10(mesh=mesh, name=name, scale=scale):
            start = np.concatenate(
                [
                    mesh.sample_coordinates(f["contacts"], ctx.subseed("objects10", name, run))[
                        fs.all_triples(f["contacts"])
                    ]
                    for run in range(f["runs"])
                ]
            )
            return {
                k: np.array(v)
                for k, v in _stable_shares(mesh, start, f, f["delta"] * scale, ctx).items()
            }

        shares = ctx.step(f"{name}-fig10", fig10)
        fc = q > 0
        best = int(np.argmax(fgrasp.phi_from(q, s) * fc)) if fc.any() else 0
        numbers[name] = {
            "faces": int(len(mesh.faces)),
            "triples": int(len(q)),
            **{k: list(v) for k, v in _statistics(q, s, triples, len(c["coords"])).items()},
            "seeds": int(len(picks)),
            "phi_before_median": float(np.median(phi0)) if len(picks) else None,
            "phi_after_median": float(np.median(phi1)) if len(picks) else None,
            "phi_improved": int(np.count_nonzero(phi1 > phi0)),
            "fig10": {k: v.tolist() for k, v in shares.items()},
            "example": best,
        }
        arrays.update(
            {
                f"{name}_coords": c["coords"],
                f"{name}_q": q,
                f"{name}_s": s,
                f"{name}_q0": q[picks],
                f"{name}_s0": s[picks],
                f"{name}_q1": q1,
                f"{name}_s1": s1,
                f"{name}_grasp": c["coords"][triples[best]],
            }
        )
    return Result(numbers, arrays)


def _objects_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.surfaces import plot_surface_statistics, plot_surfaces_grid
    from fgrasp.plotting.synthesis import plot_phi_bars, plot_stable_runs

    x = r.numbers
    names = p["objects"]
    meshes = {OBJECTS[n]: _object(n, ctx) for n in names}
    renders = plot_surfaces_grid(
        meshes,
        ctx.figure("mesh_objects"),
        contacts={OBJECTS[n]: r.arrays[f"{n}_coords"] for n in names},
        grasps={OBJECTS[n]: r.arrays[f"{n}_grasp"] for n in names},
        mu=p["mu"],
    )
    cloud = plot_surface_statistics(
        {OBJECTS[n]: (r.arrays[f"{n}_q"], r.arrays[f"{n}_s"]) for n in names},
        ctx.figure("mesh_objects_statistics"),
        highlight={
            OBJECTS[n]: [[r.arrays[f"{n}_q"][x[n]["example"]], r.arrays[f"{n}_s"][x[n]["example"]]]]
            for n in names
        },
        xlim=(0.0, 0.2),
        ylim=(0.0, 0.5),
        title=r"Real objects: $(Q_{0.6}, S^{20}_{0.2,1})$ of all contact triples",
    )
    bars = plot_phi_bars(
        {
            OBJECTS[n]: (
                fgrasp.phi_from(r.arrays[f"{n}_q0"], r.arrays[f"{n}_s0"]),
                fgrasp.phi_from(r.arrays[f"{n}_q1"], r.arrays[f"{n}_s1"]),
            )
            for n in names
            if x[n]["seeds"]
        },
        ctx.figure("mesh_objects_phi"),
    )
    f = p["fig10"]
    runs = plot_stable_runs(
        {
            f"{OBJECTS[n]}: % of 120 triples stable at mu = {f['mu_end']}": x[n]["fig10"]
            for n in names
        },
        ctx.figure("mesh_objects_algorithm1"),
    )

    def fmt(v):
        return "-" if v is None else f"{v:.3f}"

    rows = ["| | " + " | ".join(OBJECTS[n] for n in names) + " |", "|---|" + "---|" * len(names)]
    table = [
        ("faces", lambda d: str(d["faces"])),
        (
            f"force-closed at mu = {p['mu']} (of {x[names[0]]['triples']} triples)",
            lambda d: f"{d['fc_pct'][0]:.1f} ± {d['fc_pct'][1]:.1f} %",
        ),
        (
            "mean Q_0.6, mean S (force-closed), ± jackknife s.e.",
            lambda d: (
                f"{d['q_mean'][0]:.4f} ± {d['q_mean'][1]:.4f}, "
                f"{d['s_mean'][0]:.4f} ± {d['s_mean'][1]:.4f}"
            ),
        ),
        (
            "ascent on Phi: seeds, raised, median Phi before -> after",
            lambda d: (
                f"{d['seeds']}, {d['phi_improved']}, {fmt(d['phi_before_median'])} -> "
                f"{fmt(d['phi_after_median'])}"
            ),
        ),
    ]
    for k, label in (
        ("random", "random triples"),
        ("plain", "plain ascent"),
        ("alg1", "Algorithm 1"),
    ):
        table.append(
            (
                f"Fig. 10 style, {label}: % stable at mu = {f['mu_end']}",
                lambda d, k=k: ", ".join(f"{v:.0f}" for v in d["fig10"][k]),
            )
        )
    for label, cell in table:
        rows.append(f"| {label} | " + " | ".join(cell(x[n]) for n in names) + " |")
    return "\n".join(
        [
            f"Four closed meshes of CGAL's data (Debian's libcgal-demo), each scaled about its "
            "centre of mass (the solid's, at uniform density) to a largest radius of 1, as the "
            f"paper's surfaces fit in the unit ball. {p['count']} area-uniform contacts per object "
            f"and "
            f"all their triples; cone tangents from the mesh's principal axis; steps of the "
            f"paper's "
            "(u, theta) sizes scaled by sqrt(area / 2 pi) into lengths walked on the surface "
            f"(ascent on Phi: {p['phi']['steps']} steps of {p['phi']['delta']}; Algorithm 1: "
            f"N = {f['N']}, M = {f['M']}, {f['runs']} run(s) of the 120 triples of 10 contacts).",
            "",
            f"![objects](figures/{renders.name})",
            "",
            f"![(Q, S)](figures/{cloud.name})",
            "",
            f"![Phi ascent](figures/{bars.name}) ![Algorithm 1](figures/{runs.name})",
            "",
            *rows,
            "",
            "The red grasp of each render is the force-closed triple of largest Phi. What the "
            "paper "
            "claims on its surfaces is checked here on objects it never saw: ascent on Phi raises "
            "Phi, and Algorithm 1 leaves more triples stable at low friction than plain ascent, "
            "which leaves more than random triples; the numbers above say how far that holds.",
        ]
    )


MESH_OBJECTS = Experiment(
    name="mesh_objects",
    title="Beyond the paper: real objects (CGAL data meshes)",
    params=_objects_params,
    run=_objects_run,
    report=_objects_report,
)

MESH_EXPERIMENTS = (MESH_CONSISTENCY, MESH_OBJECTS)
