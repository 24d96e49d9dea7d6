"""The `fgrasp` command line."""

from __future__ import annotations

import argparse
import json
import sys
import warnings

from fgrasp.experiments import EXPERIMENTS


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
        choices=[e.name for e in EXPERIMENTS],
        help="run only these experiments (and what they need): "
        + ", ".join(e.name for e in EXPERIMENTS),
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
    args = parser.parse_args(argv)

    if args.command == "experiments":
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


def _error(message: str) -> int:
    """One line on stderr and the exit status of a usage error."""
    print(f"fgrasp reproduce: error: {message}", file=sys.stderr)
    return 2


def _notice(message: str) -> None:
    print(f"fgrasp reproduce: {message}", file=sys.stderr)


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    _notice(f"warning: {message}")


if __name__ == "__main__":
    sys.exit(main())
