"""The `fgrasp` command line.

Each subcommand imports what it needs when it runs: `fgrasp score` never loads the experiments
of `fgrasp reproduce` (and their plotting and statistics modules), so its start-up costs only
the import of `fgrasp` itself.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="fgrasp", description="Grasp quality under uncertain friction."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser(
        "reproduce",
        help="run the paper's experiments and write a report",
        description="Run the experiments of Hang, Pokorny, Kragic (IROS 2013); results are "
        "cached in OUT/cache, so an interrupted run resumes where it stopped.",
    )
    rep.add_argument(
        "--scale",
        choices=["quick", "paper"],
        default="quick",
        help="quick: about a minute, every figure; paper: the paper's sample sizes",
    )
    rep.add_argument("--out", default="fgrasp-out", help="output directory (default: fgrasp-out)")
    rep.add_argument(
        "--only",
        nargs="+",
        metavar="NAME",
        help="run only these experiments (and what they need); `fgrasp experiments` lists them",
    )
    rep.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    rep.add_argument(
        "--threads", type=int, default=None, help="OpenMP threads (default: all cores)"
    )
    rep.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME.KEY=VALUE",
        help="override one experiment parameter (a JSON value), e.g. "
        "--set fig3_sensitivity.count=50000; repeatable",
    )
    sub.add_parser("experiments", help="list the experiments")
    _add_score_parser(sub)
    args = parser.parse_args(argv)
    if args.command == "score":
        return _score(args)

    if args.command == "experiments":
        from fgrasp.experiments import EXPERIMENTS

        for e in EXPERIMENTS:
            print(f"{e.name:24s} {e.title}")
        return 0
    from fgrasp.reproduce import reproduce

    overrides: dict[str, dict] = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        name, dot, param = key.partition(".")
        if not (sep and dot and name and param):
            return _error(f"--set: expected NAME.KEY=VALUE, got {item!r}")
        try:
            overrides.setdefault(name, {})[param] = json.loads(value)
        except json.JSONDecodeError:
            overrides.setdefault(name, {})[param] = value  # a string, checked against the default
    if args.threads is not None and args.threads < 1:
        return _error(f"--threads: expected an integer >= 1, got {args.threads}")
    warnings.showwarning = _one_line_warning
    try:
        report = reproduce(
            scale=args.scale,
            out=args.out,
            only=args.only,
            seed=args.seed,
            threads=args.threads,
            overrides=overrides,
            log=_notice,
        )
    except ValueError as e:
        return _error(str(e))
    except KeyboardInterrupt:
        print(
            "\nfgrasp reproduce: interrupted; finished steps are cached, run again to resume",
            file=sys.stderr,
        )
        return 130
    print(f"fgrasp reproduce: wrote {report} and {report.parent / 'results.json'}")
    return 0


def _error(message: str, command: str = "reproduce") -> int:
    """One line on stderr and the exit status of a usage error."""
    print(f"fgrasp {command}: error: {message}", file=sys.stderr)
    return 2


def _notice(message: str, command: str = "reproduce") -> None:
    print(f"fgrasp {command}: {message}", file=sys.stderr)


def _add_score_parser(sub) -> None:
    from fgrasp.scoring.pipeline import CHUNK, COLUMN_GROUPS

    sc = sub.add_parser(
        "score",
        help="score the grasps of a file",
        description="Score every grasp of INPUT: Q, Q^, Phi at each mu, S, the minimum "
        "friction, friction-robust metrics and validity. A killed run resumes from OUT.parts/.",
    )
    sc.add_argument("input", metavar="INPUT", help=".npz, .npy, .csv, .json or ACRONYM .h5")
    sc.add_argument("--out", help="output .parquet, .csv or .npz (default: print the summary)")
    sc.add_argument("--surface", help="the built-in surface the contact coordinates lie on")
    sc.add_argument("--mesh", help="the mesh the points or gripper poses refer to")
    sc.add_argument("--gripper", help="the gripper of the poses: panda or graspnet")
    sc.add_argument("--mesh-root", help="directory holding ACRONYM's meshes/")
    sc.add_argument("--mu", default="0.6", help="friction values, comma-separated (default 0.6)")
    sc.add_argument("--friction", help='friction law of the robust metrics, e.g. "norm(0.5, 0.1)"')
    sc.add_argument(
        "--columns",
        help="column groups, comma-separated, of: " + ", ".join(COLUMN_GROUPS) + " (default all)",
    )
    sc.add_argument("--levels", default="0.05,0.5", help="quantile levels of the robust columns")
    sc.add_argument("--sensitivity", default=None, metavar="A,B,N", help="S's interval and grid")
    sc.add_argument("--edges", type=int, default=None, help="friction cone edges")
    sc.add_argument("--torque-scale", type=float, default=None, help="torque multiplier")
    sc.add_argument("--method", default=None, help="quality algorithm: auto, qhull or fast")
    sc.add_argument(
        "--contact",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a contact-model keyword of the quality functions (e.g. contact=soft); repeatable",
    )
    sc.add_argument("--chunk", type=int, default=CHUNK, help=f"grasps per chunk ({CHUNK})")
    sc.add_argument("--threads", type=int, default=None, help="OpenMP threads per chunk")
    sc.add_argument("--scheduler", help='a Dask scheduler address, or "local:N" worker processes')
    sc.add_argument("--no-progress", action="store_true", help="no progress bar")


def _numbers(text: str, name: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{name}: expected comma-separated numbers, got {text!r}") from None


def _score(args) -> int:
    from fgrasp.scoring.pipeline import score

    warnings.showwarning = _one_line_score_warning
    kwargs: dict = {}
    try:
        if args.sensitivity is not None:
            a, b, n = _numbers(args.sensitivity, "--sensitivity")
            kwargs.update(a=a, b=b, n=int(n))
        for name in ("edges", "torque_scale", "method"):
            if getattr(args, name) is not None:
                kwargs[name] = getattr(args, name)
        for item in args.contact:
            key, sep, value = item.partition("=")
            if not (sep and key):
                raise ValueError(f"--contact: expected KEY=VALUE, got {item!r}")
            try:
                kwargs[key] = json.loads(value)
            except json.JSONDecodeError:
                kwargs[key] = value
        columns = None if args.columns is None else [c.strip() for c in args.columns.split(",")]
        result = score(
            args.input,
            args.out,
            surface=args.surface,
            mesh=args.mesh,
            gripper=args.gripper,
            mesh_root=args.mesh_root,
            mu=_numbers(args.mu, "--mu"),
            friction=args.friction,
            columns=columns,
            levels=_numbers(args.levels, "--levels"),
            chunk=args.chunk,
            threads=args.threads,
            scheduler=args.scheduler,
            progress=not args.no_progress,
            log=lambda m: _notice(m, "score"),
            **kwargs,
        )
    except (ValueError, ImportError) as e:
        return _error(str(e).splitlines()[0], "score")
    except KeyboardInterrupt:
        print(
            "\nfgrasp score: interrupted; scored chunks are kept, run again to resume",
            file=sys.stderr,
        )
        return 130
    print(result.summary.table())
    if result.path is not None:
        print(f"fgrasp score: wrote {result.path}")
    return 0


def _one_line_score_warning(message, category, filename, lineno, file=None, line=None) -> None:
    _notice(f"warning: {message}", "score")


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    _notice(f"warning: {message}")


if __name__ == "__main__":
    sys.exit(main())
