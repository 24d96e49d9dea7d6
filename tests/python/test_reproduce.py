"""fgrasp reproduce: caching, resuming, invalidation, overrides and the CLI, at a tiny scale."""

import json
import subprocess
import sys
import warnings

import pytest

from fgrasp._files import CacheWarning
from fgrasp.reproduce import reproduce

TINY = {
    "fig2_stability": {"sets": 2, "per_set": 60, "mus": [0.0, 0.5, 1.0, 2.0, 5.0]},
    "fig3_sensitivity": {"count": 3000, "chunk": 1000},
}


def test_report_results_and_figures_are_written(tmp_path):
    report = reproduce(
        out=tmp_path, only=["fig2_stability", "fig3_sensitivity"], overrides=TINY, progress=False
    )
    text = report.read_text()
    assert "Fig. 2" in text and "29236" in text
    doc = json.loads((tmp_path / "results.json").read_text())
    fig2 = doc["experiments"]["fig2_stability"]["results"]
    assert len(fig2["uniform/tol/mean"]) == 5
    assert fig2["uniform/tol/mean"][0] == 0.0  # nothing is stable without friction here
    assert fig2["uniform/tol/mean"][-1] > fig2["uniform/tol/mean"][1]
    for line in text.splitlines():
        if line.startswith("!["):
            assert (tmp_path / line.split("(")[1].rstrip(")").split(")")[0]).exists()


def test_cache_is_reused_and_invalidated_by_parameter_changes(tmp_path):
    only = ["fig2_stability"]
    reproduce(out=tmp_path, only=only, overrides=TINY, progress=False)
    first = (tmp_path / "results.json").read_text()
    assert (
        "(from the cache)"
        in reproduce(out=tmp_path, only=only, overrides=TINY, progress=False).read_text()
    )
    assert (tmp_path / "results.json").read_text() == first
    changed = {"fig2_stability": {**TINY["fig2_stability"], "per_set": 61}}
    assert (
        "computed in"
        in reproduce(out=tmp_path, only=only, overrides=changed, progress=False).read_text()
    )


def test_an_interrupted_run_resumes_from_its_finished_steps(tmp_path, monkeypatch):
    import fgrasp

    calls = {"n": 0}
    real = fgrasp.first_stable_index

    def failing_after_two(*a, **k):
        calls["n"] += 1
        if calls["n"] > 4:  # two steps (two calls each) finish, then the run "is killed"
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(fgrasp, "first_stable_index", failing_after_two)
    with pytest.raises(KeyboardInterrupt):
        reproduce(out=tmp_path, only=["fig2_stability"], overrides=TINY, progress=False)
    steps = list((tmp_path / "cache").glob("fig2_stability-*/*.npz"))
    assert len(steps) == 2
    monkeypatch.setattr(fgrasp, "first_stable_index", real)
    calls["n"] = 0
    counted = {"n": 0}

    def counting(*a, **k):
        counted["n"] += 1
        return real(*a, **k)

    monkeypatch.setattr(fgrasp, "first_stable_index", counting)
    reproduce(out=tmp_path, only=["fig2_stability"], overrides=TINY, progress=False)
    assert counted["n"] == 2 * (2 * 2 - 2)  # only the two unfinished steps ran


def test_bad_arguments_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="^scale"):
        reproduce(out=tmp_path, scale="huge")
    with pytest.raises(ValueError, match="^only"):
        reproduce(out=tmp_path, only=["nope"])
    with pytest.raises(ValueError, match="^overrides"):
        reproduce(out=tmp_path, overrides={"fig2_stability": {"colour": 1}})


def test_cli_lists_experiments_and_rejects_bad_options(tmp_path):
    def run(*a):
        return subprocess.run([sys.executable, "-m", "fgrasp", *a], capture_output=True, text=True)

    listing = run("experiments")
    assert listing.returncode == 0 and "fig2_stability" in listing.stdout
    bad = run("reproduce", "--out", str(tmp_path), "--set", "fig2_stability.colour=1")
    assert bad.returncode == 2 and "colour" in bad.stderr
    assert run("reproduce", "--scale", "huge").returncode == 2


def test_fig10_chains_resume_and_give_the_uninterrupted_result(tmp_path, monkeypatch):
    # Fig. 10 runs its stages as chains side by side (Context.run_chains): a stage that is
    # interrupted stops the run, the finished stages stay cached, and the resumed run computes
    # only the missing ones and ends where an uninterrupted run ends.
    from fgrasp import synthesis as sy

    tiny = {
        "fig10_algorithm1": {
            "runs": 2,
            "contacts": 6,
            "N": 6,
            "M": 2,
            "plain_steps": 4,
            "gradients": ["analytic"],
        }
    }
    fresh = reproduce(
        out=tmp_path / "fresh", only=["fig10_algorithm1"], overrides=tiny, progress=False
    )
    real, calls = sy.algorithm1, {"n": 0}

    def interrupted(*a, **k):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(sy, "algorithm1", interrupted)
    with pytest.raises(KeyboardInterrupt):
        reproduce(out=tmp_path / "run", only=["fig10_algorithm1"], overrides=tiny, progress=False)
    cached = len(list((tmp_path / "run" / "cache").glob("fig10_algorithm1-*/*-alg1-*.npz")))
    assert 1 <= cached < 4  # 2 surfaces x 2 stages of Algorithm 1 in all
    counted = {"n": 0}

    def counting(*a, **k):
        counted["n"] += 1
        return real(*a, **k)

    monkeypatch.setattr(sy, "algorithm1", counting)
    resumed = reproduce(
        out=tmp_path / "run", only=["fig10_algorithm1"], overrides=tiny, progress=False
    )
    assert counted["n"] == 4 - cached
    numbers = [json.loads((r.parent / "results.json").read_text()) for r in (fresh, resumed)]
    assert (
        numbers[0]["experiments"]["fig10_algorithm1"]
        == numbers[1]["experiments"]["fig10_algorithm1"]
    )


@pytest.mark.parametrize("damage", ["empty", "truncated", "garbage"])
def test_a_damaged_cache_entry_is_reported_and_recomputed(tmp_path, damage):
    only = ["fig2_stability"]
    reproduce(out=tmp_path, only=only, overrides=TINY, progress=False)
    first = (tmp_path / "results.json").read_text()
    entry = next((tmp_path / "cache").glob("fig2_stability-*.npz"))
    step = next((tmp_path / "cache").glob("fig2_stability-*/*.npz"))
    for path in (entry, step):
        data = path.read_bytes()
        path.write_bytes(
            {"empty": b"", "truncated": data[: len(data) // 2], "garbage": b"not an npz" * 10}[
                damage
            ]
        )
    with pytest.warns(CacheWarning) as caught:
        text = reproduce(out=tmp_path, only=only, overrides=TINY, progress=False).read_text()
    reported = {str(w.message).split()[2] for w in caught if w.category is CacheWarning}
    assert reported == {str(entry), str(step)}
    assert "computed in" in text
    assert (tmp_path / "results.json").read_text() == first
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)  # healed: the next run reads it silently
        assert (
            "(from the cache)"
            in reproduce(out=tmp_path, only=only, overrides=TINY, progress=False).read_text()
        )


def test_a_second_run_into_one_directory_waits_for_the_first(tmp_path):
    from fgrasp._files import OutputLock

    cmd = [
        sys.executable,
        "-m",
        "fgrasp",
        "reproduce",
        "--out",
        str(tmp_path),
        "--only",
        "fig2_stability",
        "--set",
        "fig2_stability.sets=2",
        "--set",
        "fig2_stability.per_set=60",
        "--set",
        "fig2_stability.mus=[0.0, 0.5, 1.0]",
    ]
    with OutputLock(tmp_path):  # a first run holds the directory
        second = subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        line = second.stderr.readline()
        assert "is in use by fgrasp reproduce (pid" in line and "waiting" in line
        assert second.poll() is None  # still waiting
    out, err = second.communicate(timeout=120)
    assert second.returncode == 0, err
    assert (tmp_path / "results.json").exists()


@pytest.mark.parametrize(
    "setting, key",
    [
        ("fig3_sensitivity.count=abc", "fig3_sensitivity.count"),
        ("fig3_sensitivity.count=2.5", "fig3_sensitivity.count"),
        ("fig3_sensitivity.count=NaN", "fig3_sensitivity.count"),
        ("fig3_sensitivity.count=1e300", "fig3_sensitivity.count"),
        ("fig3_sensitivity.count=0", "fig3_sensitivity.count"),
        ("fig3_sensitivity.count=true", "fig3_sensitivity.count"),
        ("fig3_sensitivity.mu=NaN", "fig3_sensitivity.mu"),
        ('fig3_sensitivity.mu="x"', "fig3_sensitivity.mu"),
        ("fig2_stability.mus=null", "fig2_stability.mus"),
        ('fig2_stability.mus=[0.5, "a"]', "fig2_stability.mus[1]"),
        ("fig2_stability.laws=uniform", "fig2_stability.laws"),
        ("fig3_sensitivity", "--set"),
    ],
)
def test_cli_rejects_a_malformed_setting_in_one_line(tmp_path, setting, key):
    done = subprocess.run(
        [sys.executable, "-m", "fgrasp", "reproduce", "--out", str(tmp_path), "--set", setting],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "expected" in lines[0], done.stderr
    assert not (tmp_path / "cache").exists()  # nothing ran
