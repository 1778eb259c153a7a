"""Fuzz the command line: every subcommand of ``linkage`` with drawn option values, in process.

Each case runs ``linkage.cli.main.main(argv)`` in a fresh temporary folder (holding a regular file
``afile`` and an empty folder ``adir`` that paths can point into) with stdout/stderr captured, and
must end in

- a success: exit 0, one JSON object on stdout with finite numbers, ``steps`` >= 1 where reported,
  the output files complete; or
- a clean refusal: exit 2, one line on stderr, ``linkage CMD: error: ...`` (argparse: its usage
  lines, then that line) naming an option given, no traceback, nothing left in the folder;

within a time budget. Valid draws are kept short (small --T, tiny videos, one sweep point); the
expensive subcommands (render, report, compare, sweep) draw at least one invalid value in the
default suite, so that they are refused before any work, and run for real only under ``slow``.
"""

from __future__ import annotations

import pytest
from fuzz_helpers import (
    FIXTURE_DIR,
    FIXTURE_FILE,
    SLOW,
    check_cli_case,
    examples,
    rel_output,
    run_cli,
)
from hypothesis import given, settings
from hypothesis import strategies as st

# --------------------------------------------------------------------------- value strategies (argv text)


def num(lo: float, hi: float):
    """Valid numbers in [lo, hi] as text."""
    return st.floats(lo, hi).map(lambda v: f"{v:.6g}")


def ints(lo: int, hi: int):
    return st.integers(lo, hi).map(str)


#: Texts no number option accepts, or extreme values that every run option must refuse or bound.
BAD_NUMBER_TEXT = ("nan", "inf", "-inf", "abc", "", "1e300", "-1e300", "-1", "0", "1e-300", "5e-324",
                   "1e309", "1,5", "0x10", " ", "--")
BAD_INT_TEXT = ("0", "-1", "1.5", "abc", "", "1e300", "nan", "99999999999999999999999", "-0")


def bad_num():
    return st.sampled_from(BAD_NUMBER_TEXT)


def bad_int():
    return st.sampled_from(BAD_INT_TEXT)


def choice(values, bad=("bogus", "", "NONE")):
    return st.sampled_from(tuple(values)), st.sampled_from(tuple(bad))


def paths(ext: str):
    """(valid, invalid) output paths with extension ``ext``.

    Invalid: under a file, under a missing folder, the wrong extension, an existing folder, empty.
    """
    valid = st.sampled_from([f"out{ext}", f"{FIXTURE_DIR}/out{ext}"])
    invalid = st.sampled_from([f"missing/out{ext}", f"{FIXTURE_FILE}/out{ext}", f"{FIXTURE_FILE}/deep/out{ext}",
                               "out.txt" if ext != ".txt" else "out.bin", FIXTURE_DIR, FIXTURE_FILE, "",
                               f"missing/deeper/out{ext}"])
    return valid, invalid


#: Physical parameters: valid ranges (the paper's, a little wider) and bad values.
PARAMS = {
    "--mu": (num(0.0, 0.8), bad_num()),
    "--nu": (num(0.5, 2.0), bad_num()),
    "--W": (num(0.05, 1.0), bad_num()),
    "--r": (num(0.05, 0.3), bad_num()),
    "--R": (num(0.95, 1.05), bad_num()),
    "--rod-mass": (num(0.005, 0.05), bad_num()),
    "--gamma": (num(0.0, 0.2), bad_num()),
    "--Omega": (num(15.0, 25.0), bad_num()),
}
SYSTEM_OPTS = {
    "--system": choice(["geodesic", "hinge", "exact", "potential", "circuit", "circuit-averaged", "twin"]),
    "--torque": choice(["none", "energy", "self"]),
    "--regularizer": choice(["mujoco", "calibrated"]),
    **PARAMS,
}
RUN_OPTS = {
    "--seed": (ints(0, 2**40), st.sampled_from(["-1", "1.5", "abc", "", "1e3", "-5"])),
    "--max-steps": (st.sampled_from(["1e9", "100000000", "5e8"]), st.sampled_from(["0", "-5", "1.5", "abc", "1", "nan"])),
}

#: Per subcommand: baseline argv (bounds the work of valid draws; drawn options come after it, so
#: they override it), the drawn options {flag: (valid, invalid)} (None: a flag without value),
#: the output options {flag: path kind} and the JSON keys that must be finite on success.
SPECS = {
    "simulate": dict(
        base=["--T", "0.4", "--json", "--quiet"],
        opts={**SYSTEM_OPTS, **RUN_OPTS,
              "--dt": (num(0.005, 0.04), bad_num()),
              "--T": (num(0.02, 0.6), st.one_of(bad_num(), st.sampled_from(["1e-300", "1e300"]))),
              "--transient": (num(0.0, 0.3), bad_num()),
              "--every": (ints(1, 4), st.one_of(bad_int(), st.sampled_from(["1000000"]))),
              "--out": paths(".npz"),
              "--no-projection": None,
              "--drift-tol": (num(1e-9, 1e-6), bad_num())},
        outputs={"--out"}, required=("W_mean",)),
    "lyapunov": dict(
        base=["--T", "2", "--transient", "0.2", "--nseg", "2", "--json", "--quiet"],
        opts={**SYSTEM_OPTS, **RUN_OPTS,
              "--dt": (num(0.005, 0.04), bad_num()),
              "--T": (num(1.0, 3.0), bad_num()),
              "--transient": (num(0.0, 0.5), bad_num()),
              "--k": (ints(1, 4), st.one_of(bad_int(), st.just("100"))),
              "--ortho-every": (ints(1, 10), st.one_of(bad_int(), st.just("1000000000"))),
              "--nseg": (ints(1, 3), st.one_of(bad_int(), st.just("1000000"))),
              "--tangent-transient": (num(0.0, 0.3), bad_num()),
              "--full-space": None,
              "--plot": paths(".png")},
        outputs={"--plot"}, required=("exponents",)),
    "angles": dict(
        base=["--T", "2", "--transient", "0.2", "--json", "--quiet"],
        opts={**SYSTEM_OPTS, **RUN_OPTS,
              "--dt": (num(0.005, 0.04), bad_num()),
              "--T": (num(1.0, 3.0), bad_num()),
              "--transient": (num(0.0, 0.5), bad_num()),
              "--every": (ints(1, 10), st.one_of(bad_int(), st.just("1000000000"))),
              "--forward-transient": (num(0.0, 0.3), bad_num()),
              "--backward-transient": (num(0.0, 0.3), bad_num()),
              "--checkpoint": (ints(1, 8), bad_int()),
              "--full-space": None,
              "--bins": (ints(1, 200), st.one_of(bad_int(), st.just("100000000000"))),
              "--plot": paths(".png")},
        outputs={"--plot"}, required=("phi_min",)),
    "geometry": dict(
        base=["--json", "--quiet"],
        opts={"--r": (num(0.05, 0.95), bad_num()),
              "--R": (num(0.85, 1.15), bad_num()),
              "--theta": (st.lists(num(-4.0, 4.0), min_size=2, max_size=3),
                          st.one_of(st.lists(num(-4.0, 4.0), min_size=1, max_size=1),
                                    st.lists(num(-4.0, 4.0), min_size=4, max_size=5),
                                    st.lists(bad_num(), min_size=2, max_size=3))),
              "--omega": (st.lists(num(-2.0, 2.0), min_size=3, max_size=3),
                          st.one_of(st.lists(num(-2.0, 2.0), min_size=2, max_size=2),
                                    st.lists(st.sampled_from(["nan", "1e308", "abc"]), min_size=3, max_size=3))),
              "--seed": RUN_OPTS["--seed"],
              "--diagram": paths(".png"),
              "--range": None,
              "--out": paths(".png"),
              "--n": (ints(2, 4), st.one_of(bad_int(), st.sampled_from(["1", "1000000000"])))},
        outputs={"--diagram", "--out"}, required=()),
    "render": dict(
        base=["--seconds", "0.2", "--fps", "5", "--size", "64x48", "--start", "0", "--trace", "0",
              "--out", "v.mp4", "--json", "--quiet"],
        opts={"--torque": SYSTEM_OPTS["--torque"], "--mu": PARAMS["--mu"], "--nu": PARAMS["--nu"],
              "--r": PARAMS["--r"], "--rod-mass": PARAMS["--rod-mass"],
              "--regularizer": SYSTEM_OPTS["--regularizer"],
              "--out": paths(".mp4"),
              "--seconds": (num(0.1, 0.3), st.one_of(bad_num(), st.just("1e300"))),
              "--fps": (num(2.0, 8.0), bad_num()),
              "--size": (st.sampled_from(["64x48", "32x32"]),
                         st.sampled_from(["0x0", "65x48", "abc", "100000x100000", "64x", "-64x48", ""])),
              "--speed": (num(1.0, 20.0), bad_num()),
              "--start": (num(0.0, 1.0), bad_num()),
              "--camera": (st.sampled_from(["top", "tilted"]), st.sampled_from(["nope", "", "0"])),
              "--trace": (num(0.0, 2.0), bad_num()),
              "--quality": choice(["fast"]),
              "--aa": choice(["fxaa", "none"]),
              "--workers": (st.just("1"), st.sampled_from(["0", "-1", "abc", "100000"])),
              "--crf": (num(18.0, 30.0), st.one_of(bad_num(), st.sampled_from(["500", "52", "-1"]))),
              "--seed": RUN_OPTS["--seed"],
              "--max-steps": RUN_OPTS["--max-steps"]},
        outputs={"--out"}, required=("frames",), default_out="v.mp4"),
    "sweep": dict(
        base=["--system", "hinge", "--param", "mu", "--values", "0.1", "--T", "1", "--transient", "0",
              "--workers", "1", "--blocks", "2", "--out", "s.nc", "--json", "--quiet"],
        opts={"--system": SYSTEM_OPTS["--system"], "--torque": SYSTEM_OPTS["--torque"],
              "--mu": PARAMS["--mu"], "--nu": PARAMS["--nu"],
              "--param": choice(["mu", "nu"], bad=("bogus", "", "torque")),
              "--values": (st.sampled_from(["0.1", "0.1,0.2", "0.05:0.1:0.05"]),
                           st.sampled_from(["abc", "", "1:0:0.1", "0:1:0", "0:1e9:1e-9", "nan", "0.1,,0.2",
                                            "0:1:-0.1", "1e300:1e301:1", ","])),
              "--param2": choice(["nu"], bad=("bogus", "")),
              "--values2": (st.sampled_from(["1.5"]), st.sampled_from(["abc", "", "0:1:0"])),
              "--quantity": choice(["energy", "lyapunov"]),
              "--out": paths(".nc"),
              "--workers": (st.just("1"), st.sampled_from(["0", "-1", "abc"])),
              "--batch": (st.just("1"), st.sampled_from(["0", "-1", "abc"])),
              "--threads": (st.just("1"), st.sampled_from(["-1", "abc", "1.5"])),
              "--factory": (st.just("linkage.registry:make_system"),
                            st.sampled_from(["nope.nothing:make", "linkage.registry:nothing", "linkage.registry",
                                             "", ":"])),
              "--every": (ints(1, 10), bad_int()),
              "--blocks": (ints(1, 3), bad_int()),
              "--ortho-every": (ints(1, 10), bad_int()),
              "--bins": (ints(1, 50), bad_int()),
              "--dt": (num(0.01, 0.04), bad_num()),
              "--T": (num(0.5, 1.5), bad_num()),
              "--transient": (num(0.0, 0.5), bad_num()),
              "--seed": RUN_OPTS["--seed"],
              "--max-steps": RUN_OPTS["--max-steps"],
              "--plot": paths(".png")},
        outputs={"--out", "--plot"}, required=("points",), default_out="s.nc"),
    "report": dict(
        base=["--out", "rep", "--resolution", "tiny", "--no-video", "--only", "trajectories",
              "--json", "--quiet"],
        opts={"--out": (st.sampled_from(["rep", f"{FIXTURE_DIR}/rep"]),
                        st.sampled_from([f"{FIXTURE_FILE}/rep", FIXTURE_FILE, ""])),
              "--resolution": choice(["tiny"], bad=("bogus", "", "Tiny")),
              "--only": (st.sampled_from(["trajectories"]),
                         st.sampled_from(["bogus", ",", "trajectories,bogus", ""])),
              "--workers": (st.just("1"), st.sampled_from(["0", "-1", "abc", "1.5"]))},
        outputs=set(), required=(), out_dir={"--out": "index.md"}),
    "compare": dict(
        base=["--preset", "smoke", "--parts", "trajectory", "--no-cache", "--json", "--quiet"],
        opts={"--torque": choice(["self", "energy"], bad=("none", "bogus", "")),
              "--mu": (num(0.05, 0.4), st.sampled_from(["nan", "inf", "abc", "", "1e300"])),
              "--nu": (num(1.0, 2.0), st.sampled_from(["nan", "inf", "abc", "", "-1", "1e300"])),
              "--parts": (st.sampled_from(["trajectory"]), st.sampled_from(["bogus", "trajectory,bogus", ","])),
              "--preset": choice(["smoke"], bad=("bogus", "", "Smoke")),
              "--out": (st.sampled_from(["cmp", f"{FIXTURE_DIR}/cmp"]),
                        st.sampled_from([f"{FIXTURE_FILE}/cmp", FIXTURE_FILE])),
              "--cache": (st.sampled_from(["cache"]), st.sampled_from([f"{FIXTURE_FILE}/cache", FIXTURE_FILE]))},
        outputs=set(), required=(), out_dir={"--out": "summary.md"}),
}
#: Subcommands whose valid runs take seconds to minutes: at least one invalid value in the default suite.
HEAVY = ("render", "sweep", "report", "compare")
#: Time budget of one case (seconds): a valid draw of the light subcommands takes well under one.
BUDGET = {"simulate": 20.0, "lyapunov": 20.0, "angles": 20.0, "geometry": 20.0,
          "render": 60.0, "sweep": 60.0, "report": 120.0, "compare": 90.0}


@st.composite
def argv_for(draw, cmd: str, *, min_invalid: int = 0, max_opts: int = 4):
    """(argv, outputs {flag: value}) for ``linkage CMD``: the baseline, then drawn options.

    Up to ``max_opts`` drawn options, each valid or invalid (at least ``min_invalid`` invalid).
    """
    spec = SPECS[cmd]
    valued = sorted(f for f, e in spec["opts"].items() if e is not None)
    bad = draw(st.lists(st.sampled_from(valued), min_size=min_invalid, max_size=max(min_invalid, 2),
                        unique=True), label="invalid")
    more = draw(st.lists(st.sampled_from(sorted(spec["opts"])), max_size=max_opts - len(bad), unique=True),
                label="valid")
    if not min_invalid:  # mixed: the invalid ones are some of the drawn
        bad = bad[: draw(st.integers(0, len(bad)), label="n_invalid")]
    flags = list(dict.fromkeys([*bad, *more]))
    bad = set(bad)
    argv = [cmd, *spec["base"]]
    chosen = {}
    for flag in flags:
        entry = spec["opts"][flag]
        if entry is None:
            argv.append(flag)
            chosen[flag] = None
            continue
        valid, invalid = entry
        value = draw(invalid if flag in bad else valid, label=flag)
        chosen[flag] = value
        if isinstance(value, list):  # nargs options (--theta, --omega)
            argv.append(flag)
            argv.extend(value)
        elif value.startswith("-") or draw(st.booleans(), label=f"{flag} with '='"):
            argv.append(f"{flag}={value}")
        else:
            argv.extend([flag, value])
    return argv, chosen


#: Options whose defaults take part in every run: a refusal may name them though not given.
RUN_DEFAULTS = {"--T", "--dt", "--transient", "--max-steps"}


def _names(argv) -> set[str]:
    names = set(RUN_DEFAULTS) if argv[0] in ("simulate", "lyapunov", "angles", "sweep") else set()
    for tok in argv:
        if tok.startswith("--"):
            names.add(tok.split("=", 1)[0])
    return names


def _outputs(cmd: str, argv, chosen) -> tuple[list[str], dict[str, str]]:
    """The output files a success must have written, and the output folders with their files.

    Files relative to the run's folder; each folder with the file it must hold.
    """
    spec = SPECS[cmd]
    files = []
    for flag in spec["outputs"]:
        value = chosen.get(flag)
        if value is None:
            value = _last_value(argv, flag)
        if value:
            files.append(rel_output(value))
    dirs = {}
    for flag, inside in spec.get("out_dir", {}).items():
        value = _last_value(argv, flag)
        if value:
            dirs[rel_output(value)] = inside
    return files, dirs


def _last_value(argv, flag):
    value = None
    for i, tok in enumerate(argv):
        if tok == flag and i + 1 < len(argv):
            value = argv[i + 1]
        elif tok.startswith(flag + "="):
            value = tok.split("=", 1)[1]
    return value


def check_case(cmd: str, argv, chosen) -> None:
    run = run_cli(argv, BUDGET[cmd])
    files, dirs = _outputs(cmd, argv, chosen)
    if cmd == "geometry":  # --out is the range map's (with --range), --diagram the placement's
        drop = "--diagram" if "--range" in argv else "--out"
        files = [f for f in files if f != rel_output(_last_value(argv, drop) or "\0")]
    obj = check_cli_case(run, cmd, _names(argv), outputs=files, required=SPECS[cmd]["required"])
    if obj is not None:
        for folder, inside in dirs.items():
            assert f"{folder}/{inside}" in run.files, f"{folder}/{inside} missing\n{run.describe()}"


# --------------------------------------------------------------------------- the default suite


@pytest.fixture(scope="module", autouse=True)
def _warm_kernels(tmp_path_factory):
    """Compile (or load) the kernels the commands run, once, outside the cases' time budgets.

    In a fresh checkout numba's cache is empty and the first Lyapunov or angle run compiles for
    tens of seconds, which is set-up, not the case's own time.
    """
    import os

    import analysis
    from linkage.registry import make_system

    old = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("fuzz-warm"))
    try:
        for name in ("geodesic", "hinge", "exact", "massive", "potential", "circuit", "circuit-averaged"):
            s = make_system(name)
            dt = s.default_dt
            analysis.lyapunov_spectrum(s, dt=dt, T=20 * dt, transient=0.0, nseg=2)
            analysis.hyperbolicity_angles(s, dt=dt, T=20 * dt, every=10, transient=0.0)
    finally:
        os.chdir(old)



@pytest.mark.parametrize("cmd", ["simulate", "lyapunov", "angles", "geometry"])
@examples(25)
@given(data=st.data())
def test_cli_light(cmd, data):
    """Light subcommands: valid and invalid values mixed, valid runs short."""
    argv, chosen = data.draw(argv_for(cmd), label="argv")
    check_case(cmd, argv, chosen)


@pytest.mark.parametrize("cmd", HEAVY)
@examples(12)
@given(data=st.data())
def test_cli_heavy_refusals(cmd, data):
    """Expensive subcommands with at least one invalid value: refused before any work."""
    argv, chosen = data.draw(argv_for(cmd, min_invalid=1, max_opts=3), label="argv")
    check_case(cmd, argv, chosen)


#: Cases of issue 12 and those the fuzz suite found, held explicitly (the derandomized draws need
#: not hit each), with the outcome they must have: "refused" (exit 2, clean) or "ok" (exit 0).
ISSUE_CASES = [
    # runs that never ended
    (["simulate", "--transient", "1e300"], "refused"),
    (["lyapunov", "--system", "circuit", "--Omega", "1e9"], "refused"),
    # zero-step runs reported as success
    (["simulate", "--dt", "5", "--T", "1"], "refused"),
    (["simulate", "--dt", "1e300"], "refused"),
    (["simulate", "--T", "1e-300"], "refused"),
    (["simulate", "--T", "1", "--every", "1000000"], "refused"),
    # unclear messages
    (["simulate", "--T", "1e300"], "refused"),
    (["simulate", "--dt", "1e-300"], "refused"),
    (["simulate", "--seed", "-1"], "refused"),
    # output paths under a regular file, or in a missing folder
    (["simulate", "--T", "0.1", "--out", f"{FIXTURE_FILE}/x.npz"], "refused"),
    (["simulate", "--T", "0.1", "--out", "missing/x.nc"], "refused"),
    (["lyapunov", "--T", "2", "--transient", "0", "--nseg", "2", "--plot", f"{FIXTURE_FILE}/p.png"], "refused"),
    (["angles", "--T", "2", "--transient", "0", "--plot", f"{FIXTURE_FILE}/p.png"], "refused"),
    (["geometry", "--diagram", f"{FIXTURE_FILE}/d.png"], "refused"),
    (["geometry", "--range", "--n", "2", "--out", f"{FIXTURE_FILE}/m.png"], "refused"),
    (["sweep", "--param", "mu", "--values", "0.1", "--T", "1", "--transient", "0", "--out",
      f"{FIXTURE_FILE}/s.nc"], "refused"),
    (["render", "--seconds", "0.2", "--out", f"{FIXTURE_FILE}/v.mp4"], "refused"),
    (["report", "--out", f"{FIXTURE_FILE}/rep", "--resolution", "tiny", "--no-video"], "refused"),
    (["compare", "--preset", "smoke", "--out", f"{FIXTURE_FILE}/cmp"], "refused"),
    # options that do not apply, out of range
    (["geometry", "--out", "m.png"], "refused"),
    (["render", "--seconds", "0.2", "--crf", "500"], "refused"),
    # found by this suite
    (["simulate", "--T", "0.1", "--mu", "-1e-3"], "ok"),         # a negative number in e-notation
    (["geometry", "--theta", "1", "-1e-3", "2"], "ok"),          # ... among the values of --theta
    (["simulate", "--T=--"], "refused"),                          # argparse hands --T an empty list
    (["report", "--out", "rep", "--resolution", "tiny", "--no-video", "--only", "bogus"], "refused"),
    (["sweep", "--param", "mu", "--values", "0.1", "--torque", "none", "--T", "1", "--transient", "0",
      "--workers", "1", "--out", "s.nc"], "refused"),            # no point can build: refuse up front
    (["angles", "--T", "2", "--transient", "0", "--bins", "100000000000"], "refused"),  # MemoryError
    (["angles", "--T", "2", "--transient", "0.2", "--dt", "5e-324"], "refused"),  # OverflowError
    (["simulate", "--system", "circuit", "--no-projection", "--T", "0.1"], "refused"),  # names project=
    (["geometry", "--theta", "1", "-inf"], "refused"),           # "linkage: error: unrecognized ..."
    (["lyapunov", "--T", "2", "--nseg", "2", "--dt", "0.005", "--full-space"], "any"),  # T 0, null
    (["simulate", "--system", "twin", "--rod-mass", "1e-300", "--T", "0.1"], "refused"),  # MuJoCo's words
]


@pytest.mark.parametrize(("argv", "outcome"), ISSUE_CASES, ids=lambda a: " ".join(a)[:60] if isinstance(a, list) else a)
def test_cli_issue_cases(argv, outcome):
    """Each case ends in the outcome given, and as every fuzz case must."""
    cmd = argv[0]
    argv = [*argv, "--json", "--quiet"]
    files, _dirs = _outputs(cmd, argv, {})
    if cmd == "geometry":
        drop = "--diagram" if "--range" in argv else "--out"
        files = [f for f in files if f != rel_output(_last_value(argv, drop) or "\0")]
    run = run_cli(argv, BUDGET[cmd])
    check_cli_case(run, cmd, _names(argv), outputs=files, required=SPECS[cmd]["required"])
    if outcome != "any":
        assert run.rc == (0 if outcome == "ok" else 2), f"expected {outcome}\n{run.describe()}"


def test_cli_no_subcommand_and_unknown():
    run = run_cli([], 10.0)
    assert run.rc == 0 and "usage:" in run.out and not run.left
    run = run_cli(["bogus"], 10.0)
    assert run.rc == 2 and "Traceback" not in run.err and not run.left


# --------------------------------------------------------------------------- slow: many examples, real runs


@pytest.mark.slow
@pytest.mark.parametrize("cmd", ["simulate", "lyapunov", "angles", "geometry"])
@settings(SLOW, max_examples=300)
@given(data=st.data())
def test_slow_cli_light(cmd, data):
    argv, chosen = data.draw(argv_for(cmd, max_opts=8), label="argv")
    check_case(cmd, argv, chosen)


@pytest.mark.slow
@pytest.mark.parametrize("cmd", HEAVY)
@settings(SLOW, max_examples=25)
@given(data=st.data())
def test_slow_cli_heavy(cmd, data):
    """Heavy subcommands, valid tiny runs included (seconds to a minute each)."""
    argv, chosen = data.draw(argv_for(cmd, max_opts=4), label="argv")
    check_case(cmd, argv, chosen)
