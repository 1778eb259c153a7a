"""The command line refuses bad input cleanly (issue 12).

Exit status 2, one line on stderr that names the option and says how to fix it, before any work
is done, and no file left behind.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from linkage.cli.main import main

pytestmark = pytest.mark.timeout(120)


def _main(argv: list[str]) -> int:
    """``main(argv)`` in-process; an argparse error's SystemExit becomes its exit status."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code)


def refused(cap, argv: list[str], *needles: str) -> str:
    """Run ``argv``, assert that it is refused cleanly, and return its line on stderr.

    Asserts exit status 2, nothing on stdout and exactly one line on stderr that contains every
    needle.
    """
    rc = _main(argv)
    out = cap.readouterr()
    assert rc == 2, out.err
    assert out.out == "", out.out
    assert out.err.endswith("\n") and out.err.count("\n") == 1 and "\r" not in out.err, repr(out.err)
    line = out.err.rstrip("\n")
    assert line.startswith(f"linkage {argv[0]}: error: "), line
    for n in needles:
        assert n in line, f"{n!r} not in {line!r}"
    assert "Traceback" not in line
    return line


@pytest.fixture
def cwd(tmp_path, monkeypatch):
    """Run in an empty folder holding only a regular file ``f``; yields the folder."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f").write_text("a regular file\n")
    return tmp_path


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.fixture
def no_work(monkeypatch):
    """Make every computation fail loudly: a refusal must come before any of them starts."""
    import analysis.angles
    import analysis.lyapunov
    import analysis.orbit
    import linkage.compare.study
    import linkage.render.pipeline
    import linkage.report.build
    import linkage.sweep.runner

    def boom(*_a, **_k):
        raise AssertionError("the computation started before the input was checked")

    for mod, name in [(analysis.orbit, "sample_orbit"), (analysis.lyapunov, "lyapunov_spectrum"),
                      (analysis.angles, "hyperbolicity_angles"), (linkage.sweep.runner, "run_sweep"),
                      (linkage.render.pipeline, "render_video"), (linkage.report.build, "build_report"),
                      (linkage.compare.study, "run_comparison"),
                      (linkage.compare.study, "run_paper_study")]:
        monkeypatch.setattr(mod, name, boom)


# --------------------------------------------------------------------------- 1. runs that never end

@pytest.mark.parametrize("argv, needles", [
    (["simulate", "--T", "1", "--transient", "1e300", "--quiet"], ("--transient 1e+300", "--max-steps")),
    (["lyapunov", "--system", "circuit", "--Omega", "1e9", "--T", "1", "--transient", "0", "--quiet"],
     ("--T 1", "automatic step of circuit", "--max-steps")),
    (["angles", "--T", "1e9", "--quiet"], ("--T 1e+09", "--max-steps")),
    (["render", "--start", "1e6", "--quiet"], ("--start", "engine steps", "--max-steps")),
    (["sweep", "--param", "mu", "--values", "0.1,0.2", "--T", "1e9", "--out", "r.nc"],
     ("--T 1e+09", "--max-steps")),
    (["sweep", "--system", "circuit", "--param", "Omega", "--values", "1,1e9", "--out", "r.nc"],
     ("automatic step of circuit at Omega=1e+09", "--max-steps")),
])
def test_runs_beyond_max_steps_are_refused(capsys, cwd, no_work, argv, needles):
    refused(capsys, argv, *needles)
    assert _files(cwd) == ["f"]


def test_max_steps_raises_the_limit_and_the_bar_shows_the_estimate(capsys, cwd):
    argv = ["simulate", "--T", "1", "--dt", "0.02", "--json"]  # 50 steps
    refused(capsys, [*argv, "--max-steps", "49"], "50 steps", "--max-steps 49")
    assert _main([*argv, "--max-steps", "50"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["steps"] == 50
    assert "(50 steps)" in cap.err  # the progress bar's description
    refused(capsys, ["simulate", "--max-steps", "0"], "--max-steps")


# --------------------------------------------------------------------------- 2. zero-step runs

@pytest.mark.parametrize("extra", [
    ["--dt", "5"], ["--dt", "1e300"], ["--T", "1e-300"], ["--every", "1000000"],
    ["--system", "twin", "--dt", "5"],
])
def test_simulate_refuses_a_run_without_two_samples(capsys, cwd, no_work, extra):
    refused(capsys, ["simulate", "--T", "1", *extra, "--json"], "shorter than one sample interval",
            "2 or more", "lengthen --T")


# the registry refuses W outside 1e-12..1e12 (linkage.reduced.checks.W_RANGE) itself; either
# refusal says what is wrong
W_REFUSALS = ("W (kinetic energy) must be", "automatic step of geodesic")


@pytest.mark.parametrize("W, why", [("1e-300", "2 or more"), ("1e-12", "2 or more"),
                                    ("1e300", "--max-steps"), ("1e12", "--max-steps")])
def test_extreme_W_of_the_geodesic_flow_is_refused(capsys, cwd, no_work, W, why):
    line = refused(capsys, ["simulate", "--system", "geodesic", "--W", W, "--T", "1", "--json"])
    assert any(r in line for r in W_REFUSALS), line
    assert why in line or W_REFUSALS[0] in line, line


# --------------------------------------------------------------------------- 3. a file in the path

@pytest.mark.parametrize("argv, option", [
    (["simulate", "--T", "2", "--out", "f/a.npz"], "--out"),
    (["geometry", "--diagram", "f/a.png"], "--diagram"),
    (["geometry", "--range", "--out", "f/a.png"], "--out"),
    (["lyapunov", "--T", "5", "--plot", "f/a.png"], "--plot"),
    (["angles", "--T", "5", "--plot", "f/a.png"], "--plot"),
    (["sweep", "--param", "mu", "--values", "0.1,0.2", "--out", "f/a.nc"], "--out"),
    (["sweep", "--param", "mu", "--values", "0.1,0.2", "--out", "r.nc", "--plot", "f/a.png"], "--plot"),
    (["compare", "--out", "f/d"], "--out"),
    (["compare", "--cache", "f/d"], "--cache"),
    (["report", "--out", "f/d"], "--out"),
    (["render", "--out", "f/a.mp4"], "--out"),
])
def test_a_regular_file_in_an_output_path_is_refused(capsys, cwd, no_work, argv, option):
    refused(capsys, argv, f"{option} 'f/", "'f' is a file, not a folder")
    assert _files(cwd) == ["f"]


def test_output_folders_that_are_files_are_refused(capsys, cwd, no_work):
    refused(capsys, ["report", "--out", "f"], "--out 'f' is a file, not a folder")
    refused(capsys, ["compare", "--out", "f"], "--out 'f' is a file, not a folder")
    (cwd / "r.nc.parts").write_text("")
    refused(capsys, ["sweep", "--param", "mu", "--values", "0.1", "--out", "r.nc"],
            "r.nc.parts' is a file, not a folder")


# --------------------------------------------------------------------------- 4. partial videos

def test_a_failed_video_leaves_no_file(tmp_path):
    from linkage.render.video import VideoWriter, video_info

    frame = np.zeros((48, 64, 3), np.uint8)
    with pytest.raises(RuntimeError, match="engine"), VideoWriter(tmp_path / "v.mp4", 64, 48, fps=10) as w:
        w.add(frame)
        raise RuntimeError("the engine failed")
    assert _files(tmp_path) == []
    with VideoWriter(tmp_path / "v.mp4", 64, 48, fps=10) as w:
        w.add(frame)
        w.add(frame)
        assert not (tmp_path / "v.mp4").exists()  # written under a temporary name ...
    assert _files(tmp_path) == ["v.mp4"]  # ... renamed when complete
    assert video_info(tmp_path / "v.mp4")["frames"] == 2


@pytest.mark.render
def test_a_failed_render_leaves_no_video_and_no_mujoco_log(capfd, cwd):
    line = refused(capfd, ["render", "--start", "0", "--seconds", "0.2", "--size", "64x48", "--mu",
                           "1e4", "--out", "v.mp4", "--quiet"], "the engine reported", "MuJoCo warned")
    assert _files(cwd) == ["f"], line  # no v.mp4, no partial file, no MUJOCO_LOG.TXT


def test_mujoco_warnings_go_into_the_error_not_into_a_log_file(capfd, cwd):
    refused(capfd, ["simulate", "--system", "twin", "--mu", "1e4", "--T", "1", "--quiet"],
            "the engine reported", "MuJoCo warned: Nan, Inf or huge value")
    assert _files(cwd) == ["f"]  # no MUJOCO_LOG.TXT


# --------------------------------------------------------------------------- 5. messages

@pytest.mark.parametrize("argv, needles", [
    (["simulate", "--T", "1e300", "--quiet"], ("--T 1e+300", "--max-steps")),
    (["simulate", "--T", "1", "--dt", "1e-300", "--quiet"], ("--dt 1e-300", "raise --dt")),
    (["simulate", "--system", "circuit", "--Omega", "1e9", "--T", "1", "--quiet"],
     ("automatic step of circuit", "give a larger --dt")),
    (["simulate", "--T", "1", "--seed", "-1", "--quiet"], ("--seed", "integer >= 0")),
    (["lyapunov", "--seed", "x"], ("--seed", "integer >= 0")),
    (["sweep", "--param", "mu", "--values", "0.1,0.2", "--transient", "1e300", "--out", "r.nc"],
     ("--transient 1e+300", "--max-steps")),
    (["sweep", "--param", "mu", "--values", "0.1,0.2", "--T", "1", "--out", "r.nc"],
     ("point mu=0.1", "--blocks 10", "lengthen --T")),
    (["simulate", "--system", "twin", "--dt", "0.0015"], ("--dt 0.0015", "engine timesteps")),
])
def test_messages_say_what_is_wrong(capsys, cwd, no_work, argv, needles):
    line = refused(capsys, argv, *needles)
    assert "Maximum allowed dimension" not in line and "TypingError" not in line
    assert _files(cwd) == ["f"]


# --------------------------------------------------------------------------- 5, 6. damaged sweep files

@pytest.fixture(scope="module")
def scheduler():
    """The address of an in-process Dask cluster (one worker thread: fast to start)."""
    distributed = pytest.importorskip("distributed")
    import logging

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=":0", silence_logs=logging.CRITICAL) as cluster:
        yield cluster.scheduler_address


def _sweep(capsys, out: Path, scheduler: str) -> tuple[int, dict, str]:
    rc = _main(["sweep", "--param", "mu", "--values", "0.1,0.2", "--T", "20", "--transient", "0",
                "--out", str(out), "--scheduler", scheduler, "--json", "--quiet"])
    cap = capsys.readouterr()
    return rc, (json.loads(cap.out) if cap.out else {}), cap.err


def test_damaged_sweep_parts_are_named_and_recomputed(capsys, tmp_path, scheduler):
    from linkage.sweep.store import load_result

    out = tmp_path / "r.nc"
    rc, first, _ = _sweep(capsys, out, scheduler)
    assert rc == 0 and first["computed"] == 2
    part = out.with_name("r.nc.parts") / "mu=0.1.json"
    good = json.loads(part.read_text())
    ref = load_result(out)
    damages = {
        "no 'data'": {k: v for k, v in good.items() if k != "data"},  # was KeyError: 'data'
        "not numbers": {**good, "data": {**good["data"],  # was "could not convert string to float"
                                         "W_mean": {"dims": [], "values": "abc"}}},
        "unreadable": "{ truncated",
    }
    for what, bad in damages.items():
        part.write_text(bad if isinstance(bad, str) else json.dumps(bad))
        rc, res, err = _sweep(capsys, out, scheduler)
        assert rc == 0, err
        assert res["reused"] == 1 and res["computed_points"] == ["mu=0.1"], (what, res)
        notes = [ln for ln in err.splitlines() if "damaged" in ln]
        assert len(notes) == 1 and str(part) in notes[0] and what in notes[0], (what, err)
        assert load_result(out).identical(ref)  # the recomputed point is the same


def test_a_truncated_sweep_json_is_refused_with_its_path(capsys, tmp_path, scheduler):
    out = tmp_path / "r.nc"
    assert _sweep(capsys, out, scheduler)[0] == 0
    spec_file = out.with_name("r.nc.parts") / "sweep.json"
    spec_file.write_text(spec_file.read_text()[:30])
    out.unlink()
    rc = _main(["sweep", "--param", "mu", "--values", "0.1,0.2", "--T", "20", "--transient", "0",
                "--out", str(out), "--scheduler", scheduler, "--json", "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1, err
    assert str(spec_file) in err and "damaged" in err and "--fresh" in err
    assert not out.exists()


def test_assemble_refuses_a_damaged_record():
    from linkage.sweep.spec import SweepSpec
    from linkage.sweep.store import assemble

    spec = SweepSpec(system="hinge", quantity="energy", params=("mu",), values=((0.1,),))
    p = spec.points()[0]
    with pytest.raises(ValueError, match=r"point mu=0.1 is damaged \(no 'data'\)"):
        assemble(spec, {p.key: {"params": p.params, "seed": p.seed}})


# --------------------------------------------------------------------------- 6. damaged cache entries

def test_damaged_compare_cache_entry_is_named_and_recomputed(capsys, tmp_path):
    from linkage.compare.cache import _META, PartCache

    c = PartCache(tmp_path)
    c.compute("a", {"k": 1}, lambda: {"v": np.arange(3)})
    path = c.path("a", {"k": 1})
    meta = json.loads(str(np.load(path)[_META]))
    np.savez(path, **{_META: np.array(json.dumps({"key": meta["key"]}))})  # valid, without "value"
    c2 = PartCache(tmp_path)
    assert c2.compute("a", {"k": 1}, lambda: {"v": 2}) == {"v": 2}
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and "damaged" in err


def test_damaged_report_cache_entry_is_named_and_recomputed(capsys, tmp_path):
    from linkage.report.cache import ResultCache

    c = ResultCache(tmp_path)
    path = c.put("t", {"a": 1}, {"x": np.ones(3)})
    path.write_bytes(b"not an npz")
    assert c.compute("t", {"a": 1}, lambda: {"x": np.zeros(2)})["x"].tolist() == [0.0, 0.0]
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and "damaged" in err


# --------------------------------------------------------------------------- 7. paths checked first

@pytest.mark.parametrize("cmd", ["angles", "lyapunov"])
def test_plot_paths_are_checked_before_computing(capsys, cwd, no_work, cmd):
    refused(capsys, [cmd, "--T", "50", "--plot", "nodir/x.png"], "--plot 'nodir/x.png'",
            "folder 'nodir' does not exist", "mkdir")
    refused(capsys, [cmd, "--T", "50", "--plot", "x.txt"], "--plot", ".png")
    assert _files(cwd) == ["f"]


# --------------------------------------------------------------------------- 8. ignored options

@pytest.mark.parametrize("argv, needles", [
    (["geometry", "--out", "x.png"], ("--out applies only with --range", "--diagram")),
    (["geometry", "--n", "5"], ("--n applies only with --range",)),
    (["geometry", "--range", "--diagram", "x.png"], ("--diagram", "does not apply with --range")),
    (["geometry", "--range", "--theta", "0.1", "0.2"], ("--theta", "does not apply with --range")),
    (["render", "--crf", "500"], ("--crf", "0..51")),
])
def test_options_that_would_be_ignored_are_refused(capsys, cwd, no_work, argv, needles):
    refused(capsys, argv, *needles)
    assert _files(cwd) == ["f"]


# --------------------------------------------------------------------------- progress bars

def test_an_error_before_the_run_draws_no_bar(capsys, cwd):
    refused(capsys, ["lyapunov", "--T", "-5", "--json"], "--T must be a finite time > 0")


def test_an_error_during_the_run_starts_its_own_line(capsys, cwd, monkeypatch):
    import analysis.orbit

    def fail(*_a, progress=None, **_k):
        progress(1, 2)
        raise ValueError("the run failed")

    monkeypatch.setattr(analysis.orbit, "sample_orbit", fail)
    assert _main(["simulate", "--T", "1", "--json"]) == 2
    err = capsys.readouterr().err
    assert "simulate (50 steps)" in err  # the bar drew ...
    assert err.split("\n")[-2] == "linkage simulate: error: the run failed"  # ... then the error, alone


# --------------------------------------------------------------------------- 9. options defined once

@pytest.mark.parametrize("argv, needles", [
    (["render", "--workers", "0"], ("--workers", "1..64")),
    (["render", "--workers", "100000"], ("--workers", "1..64")),
    (["render", "--workers", "abc"], ("--workers", "not an integer")),
    (["sweep", "--out", "s.nc", "--workers", "0"], ("--workers", ">= 1")),
    (["sweep", "--out", "s.nc", "--threads", "-1"], ("--threads", ">= 0")),
    (["report", "--out", "rep", "--workers", "1.5"], ("--workers", "not an integer")),
    (["report", "--out", "rep", "--only", "bogus"], ("--only", "bogus", "trajectories")),
    (["report", "--out", "rep", "--only", ","], ("--only", "names no section")),
    (["report", "--out", "rep", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
     ("--workers", "--scheduler")),
    (["sweep", "--system", "hinge", "--param", "mu", "--values", "0.1", "--out", "s.nc", "--workers", "2",
      "--scheduler", "tcp://127.0.0.1:1"], ("--workers", "--scheduler")),
    (["geometry", "--range", "--n", "1"], ("--n", "2..2000")),
    (["compare", "--torque", "none"], ("--torque", "invalid choice")),
    (["compare", "--nu", "nan"], ("--nu", "not finite")),
])
def test_shared_options_have_checked_types(capsys, cwd, no_work, argv, needles):
    refused(capsys, argv, *needles)
    assert _files(cwd) == ["f"]


def _actions(argv0: str) -> dict[str, object]:
    from linkage.cli.main import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command").choices[argv0]
    return {opt: a for a in sub._actions for opt in a.option_strings}


def test_shared_options_are_defined_once():
    from linkage.catalog import PARAMETERS
    from linkage.cli import common

    for cmd in ("sweep", "report"):
        acts = _actions(cmd)
        assert acts["--workers"].type is common.positive_int, cmd
        assert acts["--scheduler"].metavar == "ADDRESS" and acts["--fresh"].nargs == 0, cmd
    for cmd in ("compare", "simulate", "lyapunov", "angles", "sweep", "render"):
        acts = _actions(cmd)
        for flag in ("--mu", "--nu"):
            a = acts[flag]
            assert a.type is common.finite_float and a.help.startswith(PARAMETERS[flag[2:]].help), (cmd, flag)
        assert acts["--torque"].help.startswith("torque law: "), cmd
    assert tuple(_actions("compare")["--torque"].choices) == ("energy", "self")
    for cmd in ("angles", "lyapunov", "sweep"):
        assert _actions(cmd)["--plot"].metavar == "FILE.png", cmd


# --------------------------------------------------------------------------- found by the fuzz suite

def test_negative_numbers_in_exponent_form_are_values_not_options(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "--mu", "-1e-3", "--T", "1", "--quiet", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["params"]["mu"] == -0.001
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--mu", "-inf", "--T", "1", "--quiet"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--mu" in err[0] and "not finite" in err[0]


def test_a_bare_separator_as_a_value_names_the_option(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--T=--", "--quiet"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--T" in err[0] and "expected a value" in err[0]
