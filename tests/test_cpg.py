"""The CPG against eq 22 written out by hand, and against its analytic steady state."""

import math

import numpy as np
import pytest

from cpgquad.cpg import CPG, CPGParams
from cpgquad.gaits import CLASSICAL_GAITS

T = 1 / 240


def reference_eq22(phases, steps, phi0, R=0.4, X=0.04, a=20.0, mu=20.0, f=10.0):
    """Eq 22 oscillator by oscillator, exactly as printed in the paper."""
    phi, r, rd, x, xd = list(phi0), [0.0] * 4, [0.0] * 4, [0.0] * 4, [0.0] * 4
    out = []
    for _ in range(steps):
        new_phi = []
        for i in range(4):
            rd[i] = rd[i] + T * (a * a * (R - r[i]) - 2 * a * rd[i])
            r[i] = r[i] + T * rd[i]
            xd[i] = xd[i] + T * (a * a * (X - x[i]) - 2 * a * xd[i])
            x[i] = x[i] + T * xd[i]
            coupling = sum(
                mu * (phi[j] - phi[i] - (phases[j] - phases[i])) for j in range(4) if j != i
            )
            new_phi.append(phi[i] + T * (2 * math.pi * f + coupling))
        phi = new_phi
        out.append([x[i] + r[i] * math.cos(phi[i]) for i in range(4)])
    return np.array(out)


def test_paper_constants_and_cycle_length():
    cpg = CPG()
    assert (cpg.params.f, cpg.params.R, cpg.params.X) == (10.0, 0.4, 0.04)
    assert (cpg.params.a_r, cpg.params.a_x, cpg.params.mu, cpg.params.dt) == (20.0, 20.0, 20.0, T)
    assert cpg.steps_per_cycle == 24  # N = 1 / (f T), eq 23


@pytest.mark.parametrize("seed", [None, 7])
def test_step_and_cycle_equal_eq22(seed):
    phases = [0.3, -1.2, 2.5, 0.9]
    stepped, cycled = CPG(), CPG()
    stepped.reset(seed=seed)
    cycled.reset(seed=seed)
    phi0 = stepped.phase.copy()
    want = reference_eq22(phases, 24 * 10, phi0)
    got_steps = np.stack([stepped.step(phases) for _ in range(24 * 10)])
    got_cycles = np.concatenate([cycled.cycle(phases) for _ in range(10)])
    np.testing.assert_allclose(got_steps, want, atol=1e-10)
    np.testing.assert_allclose(got_cycles, want, atol=1e-10)


@pytest.mark.parametrize("gait", sorted(CLASSICAL_GAITS))
def test_steady_state_amplitude_offset_frequency_and_phase_lock(gait):
    """After 2 s the outputs are X + R cos(2 pi f t + varphi_i + c): read them off a DFT."""
    phases = CLASSICAL_GAITS[gait]
    cpg = CPG()
    cpg.reset(seed=3)
    for _ in range(20):
        cpg.cycle(phases)
    cycle = cpg.cycle(phases)  # (24, 4), exactly one period if the frequency is f
    n = np.arange(24)
    fundamental = (cycle * np.exp(-2j * np.pi * n / 24)[:, None]).sum(axis=0) * 2 / 24
    np.testing.assert_allclose(cycle.mean(axis=0), 0.04, atol=1e-9)  # offset X
    np.testing.assert_allclose(np.abs(fundamental), 0.4, atol=1e-9)  # amplitude R
    harmonics = np.fft.rfft(cycle, axis=0)[2:]
    assert np.abs(harmonics).max() < 1e-9  # a pure sinusoid at f: nothing at 2f, 3f, ...
    lag = np.angle(fundamental)
    measured = np.exp(1j * (lag - lag[0]))  # compared on the unit circle: -pi and pi agree
    wanted = np.exp(1j * (phases - phases[0]))
    np.testing.assert_allclose(measured, wanted, atol=1e-9)  # locked to varphi_j - varphi_i


def test_frequency_from_zero_crossings():
    cpg = CPG(X=0.0)
    outputs = np.concatenate([cpg.cycle([0, 0, 0, 0]) for _ in range(40)])[240:, 0]
    upward = np.flatnonzero((outputs[:-1] < 0) & (outputs[1:] >= 0))
    period = np.diff(upward).mean() * T
    assert period == pytest.approx(0.1, abs=T / 10)


def test_only_phase_differences_matter():
    a, b = CPG(), CPG()
    base = np.array([0.1, 1.0, -2.0, 0.5])
    np.testing.assert_allclose(a.cycle(base), b.cycle(base + 0.7), atol=0)
    for _ in range(20):
        ta, tb = a.cycle(base), b.cycle(base + 0.7)
    # shifted inputs move every phase by the same constant only during the transient
    np.testing.assert_allclose(ta, tb, atol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"f": 0.0}, "f = 0.0 is not allowed"),
        ({"dt": -1.0}, "dt = -1.0 is not allowed"),
        ({"R": math.nan}, "R = nan is not allowed"),
        ({"mu": -1.0}, "mu = -1.0 is not allowed"),
        ({"f": 7.0}, "is not a whole number of mini-steps"),
    ],
)
def test_bad_parameters(kwargs, fragment):
    with pytest.raises(ValueError) as err:
        CPGParams(**kwargs)
    assert fragment in str(err.value)
