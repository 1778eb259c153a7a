"""The electronic twin as an analysis.System: interface, runs, errors, temporary folders."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from spice_helpers import requires_ngspice

import analysis
from linkage.electronic import (
    STATE_NAMES,
    Generator,
    NgspiceError,
    NoTangentMap,
    TimestepTooSmall,
    make_circuit_spice,
)
from linkage.electronic.ngspice import run_ngspice

pytestmark = requires_ngspice


@pytest.fixture(scope="module")
def spice():
    return make_circuit_spice()


def _leftovers() -> set[str]:
    return {p.name for p in Path(tempfile.gettempdir()).glob("linkage-ngspice-*")}


def test_it_is_a_system_with_the_circuits_parameters(spice):
    analysis.check_system(spice)
    assert spice.name == "circuit-spice" and spice.dim == 13 and not spice.autonomous
    assert spice.state_names == STATE_NAMES
    p = spice.params
    assert p["mu"] == pytest.approx(0.07497, abs=5e-6) and p["Omega"] == pytest.approx(20.1062, abs=5e-5)
    assert (p["opamp"], p["nle"], p["tmax"], p["reltol"]) == ("ideal", "pair", 1e-6, 1e-3)
    x = spice.initial_state(3)
    assert x.shape == (13,) and np.array_equal(x, spice.initial_state(3))
    assert 0.01 < spice.observe(x)["W"][0] < 0.2  # on the attractor, W ~ 0.04


def test_the_mu_keyword_sets_r1(spice):
    s = make_circuit_spice(mu=0.4544)
    assert s.params["elements"]["R1"] == pytest.approx(2500.0, rel=1e-5)
    assert make_circuit_spice(R1=2500, R4=2500, R7=2500).params["mu"] == pytest.approx(0.4544, abs=5e-5)
    with pytest.raises(TypeError, match="give one or the other"):
        make_circuit_spice(mu=0.3, R1=2500)
    with pytest.raises(TypeError, match="unknown parameter"):
        make_circuit_spice(RX=0.1)
    for key in ("r", "torque", "W", "regularizer"):  # the other systems' keywords, by name
        with pytest.raises(TypeError, match=f"does not take {key}"):
            make_circuit_spice(**{key: 0.1})
    with pytest.raises(ValueError, match="opamp"):
        make_circuit_spice(opamp="741")
    with pytest.raises(ValueError, match="tmax"):
        make_circuit_spice(tmax=5e-6)


def test_trajectory_advance_and_observe(spice):
    before = _leftovers()
    x = spice.initial_state(0)
    X = spice.trajectory(x, 10.0, spice.default_dt, 40, 2)  # 4 tau
    assert X.shape == (40, 13) and np.all(np.isfinite(X))
    y = spice.advance(x, 10.0, spice.default_dt, 80)
    # the same end point (one run each; the integration restarts: equal to the solver's accuracy,
    # 2e-5 over 5 tau at the default setting)
    assert np.abs(y[:7] - X[-1, :7]).max() < 3e-5
    obs = spice.observe(X)
    for key in ("W", "G", "cos_theta1", "theta_dot1", "u1", "w", "G_demod", "theta_demod1", "demod_radius1"):
        assert obs[key].shape == (40,)
    assert np.allclose(obs["W"], 0.5 * (X[:, 3:6] ** 2).sum(axis=1))
    # the demodulator's phase is the VCO's, lagging by about RC = 0.5 tau
    dphi = np.angle(np.exp(1j * (obs["theta_demod1"] - (X[:, 0] - 0.5 * X[:, 3]))))
    assert np.abs(dphi).max() < 0.2  # rms 0.035 rad over 200 tau: the 40 kHz ripple and the lag
    assert np.all(np.abs(obs["demod_radius1"] - 0.5) < 0.05)
    # a state of (27) (7 entries) is accepted and completed
    assert spice.advance(x[:7], 10.0, 0.5, 1).shape == (13,)
    assert spice.last_run["timepoints"] >= 80
    assert _leftovers() == before  # every run's folder is removed


def test_runs_are_independent_processes(spice):
    from linkage.electronic import run_many

    x = spice.initial_state(1)
    a = run_many(spice.generator, [x, x], 0.0, 0.5, 4)
    b = spice.generator.run(x, 0.0, 0.5, 4)
    assert np.array_equal(a[0].X, b.X) and np.array_equal(a[1].X, b.X)


def test_the_tangent_methods_say_where_the_exponent_comes_from(spice):
    x = spice.initial_state(0)
    for call in (lambda: spice.advance_tangent(x, 0.0, 0.05, 1, np.eye(13)), lambda: spice.tangent_basis(x)):
        with pytest.raises(ValueError, match="largest_exponent") as exc:
            call()
        assert isinstance(exc.value, NoTangentMap) and isinstance(exc.value, NotImplementedError)


def test_bad_states_and_steps_are_refused(spice):
    with pytest.raises(ValueError, match="shape"):
        spice.advance(np.zeros(5), 0.0, 0.05, 1)
    with pytest.raises(ValueError, match="finite"):
        spice.advance(np.full(13, np.nan), 0.0, 0.05, 1)
    with pytest.raises(ValueError, match="dt"):
        spice.advance(spice.initial_state(0), 0.0, -1.0, 1)
    # a run too long for one process is refused before it starts (it used to overflow the timeout)
    x = spice.initial_state(0)
    for dt, n in ((1e6, 1), (0.05, 10**12), (1e300, 1)):
        with pytest.raises(ValueError, match="split the run"):
            spice.advance(x, 0.0, dt, n)
    with pytest.raises(ValueError, match="nsamples"):
        spice.trajectory(x, 0.0, 1e-6, 10**6, 1)
    with pytest.raises(ValueError, match=r"\bt\b"):
        spice.advance(x, float("nan"), 0.05, 1)


def test_a_rejected_netlist_is_a_clear_error():
    with pytest.raises(NgspiceError, match="did not complete") as exc:
        run_ngspice("broken\nR1 a 0 {NOPE}\n.control\ntran 1u 1m\nwrdata out.dat v(a)\nquit\n.endc\n.end\n",
                    hint=" (hint)")
    assert "hint" in str(exc.value)


def test_timestep_too_small_names_the_setting():
    """An op-amp gain of 1e25 makes the NIC's equations singular in double precision."""
    gen = Generator(overrides={"A0": 1e25})
    with pytest.raises(TimestepTooSmall, match="raise reltol") as exc:
        gen.run(make_circuit_spice().initial_state(0), 0.0, 1.0, 1)
    assert "A0" in str(exc.value)


def test_a_run_that_crawls_is_stopped_by_its_timeout():
    gen = Generator(overrides={"KM": 1e4}, timeout=1.5)  # coupling 1e8 times too strong
    x = np.zeros(13)
    x[3], x[6] = 0.2, 0.3
    with pytest.raises(TimeoutError, match="timeout"):
        gen.run(x, 0.0, 1.0, 1)
