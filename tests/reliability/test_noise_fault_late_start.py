"""A noise fault that starts late (start_s > 0) adds its seeded sequence from its start (drop
into tests/reliability/): on [start_s + k T, start_s + (k + 1) T) the component reads
clean + σ z_k, z = numpy's default_rng(seed).standard_normal (the FaultInjector docstring: "a
seeded sequence sampled every noise_period_s"); before start_s and from end_s on it is clean.

The existing check (test_faults.py) starts the noise at t = 0, where the sequence index counted
from the start and the one counted from t = 0 coincide.
"""

import numpy as np
import pytest

from drake_coop.systems.fault_injector import FaultConfig, FaultInjector

#: The injected value is clean + σ z_k computed the same way: exact up to one rounding [N].
VALUE_TOL = 1e-12
CLEAN = np.array([1.0, -2.0, 3.0, 0.5])
SIGMA, SEED, PERIOD_S = 0.7, 11, 0.002
START_S, END_S, HORIZON_S = 0.3, 0.5, 1.0
N_SAMPLES = 40


def _sequence(n):
    return np.random.default_rng(SEED).standard_normal(n) * SIGMA


def _reader(faults):
    inj = FaultInjector(len(CLEAN), faults, horizon_s=HORIZON_S)
    ctx = inj.CreateDefaultContext()
    inj.get_input_port_clean().FixValue(ctx, CLEAN)

    def at(t):
        ctx.SetTime(t)
        return np.array(inj.get_output_port_faulty().Eval(ctx))

    return at


@pytest.mark.parametrize("start_s", [START_S, 0.0123])
def test_late_noise_follows_its_seeded_sequence_from_its_start(start_s):
    fault = FaultConfig(
        kind="noise", index=2, sigma=SIGMA, seed=SEED, start_s=start_s, noise_period_s=PERIOD_S
    )
    at = _reader([fault])
    z = _sequence(N_SAMPLES)
    for k in range(N_SAMPLES):
        y = at(start_s + (k + 0.5) * PERIOD_S)  # mid-sample: no rounding of the index
        assert y[2] == pytest.approx(CLEAN[2] + z[k], abs=VALUE_TOL), k
        np.testing.assert_array_equal(np.delete(y, 2), np.delete(CLEAN, 2))
    # held within a sample period
    assert at(start_s + 3.1 * PERIOD_S)[2] == at(start_s + 3.9 * PERIOD_S)[2]


def test_late_noise_is_clean_before_its_start_and_after_its_end():
    fault = FaultConfig(
        kind="noise",
        index=-1,
        sigma=SIGMA,
        seed=SEED,
        start_s=START_S,
        end_s=END_S,
        noise_period_s=PERIOD_S,
    )
    at = _reader([fault])
    for t in (0.0, 0.1, START_S - 0.5 * PERIOD_S):
        np.testing.assert_array_equal(at(t), CLEAN)
    z = _sequence(N_SAMPLES)
    np.testing.assert_allclose(at(START_S + 0.5 * PERIOD_S), CLEAN + z[0], rtol=0, atol=VALUE_TOL)
    last = int((END_S - START_S) / PERIOD_S) - 1
    np.testing.assert_allclose(
        at(END_S - 0.5 * PERIOD_S), CLEAN + _sequence(last + 1)[last], rtol=0, atol=VALUE_TOL
    )
    for t in (END_S, END_S + 0.1, HORIZON_S):
        np.testing.assert_array_equal(at(t), CLEAN)


def test_two_late_noise_faults_with_their_own_seeds_are_independent():
    a = FaultConfig(kind="noise", index=0, sigma=SIGMA, seed=SEED, start_s=START_S)
    b = FaultConfig(kind="noise", index=1, sigma=SIGMA, seed=SEED + 1, start_s=2 * START_S)
    at = _reader([a, b])
    period = a.noise_period_s
    y = at(2 * START_S + 0.5 * period)
    k_a = int(round(START_S / period))  # a has run START_S already
    za = np.random.default_rng(SEED).standard_normal(k_a + 1) * SIGMA
    zb = np.random.default_rng(SEED + 1).standard_normal(1) * SIGMA
    assert y[0] == pytest.approx(CLEAN[0] + za[k_a], abs=VALUE_TOL)
    assert y[1] == pytest.approx(CLEAN[1] + zb[0], abs=VALUE_TOL)
