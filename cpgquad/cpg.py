"""Central pattern generator: four coupled phase oscillators (paper eqs 11-15, 22, 23).

Each oscillator i has a phase ``phi_i``, an amplitude ``r_i`` and an offset ``x_i``. Amplitude
and offset follow critically damped second-order dynamics towards ``R`` and ``X`` (eqs 12, 13);
the phases are pulled towards the commanded phase biases ``varphi_ij = varphi_j - varphi_i``
(eqs 11, 15). The output ``theta_i = x_i + r_i cos(phi_i)`` (eq 14) is the joint target.

The discretisation is the paper's semi-implicit Euler scheme (eq 22): velocities first, then
positions with the new velocities. All updates are vectorised over the four oscillators.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cpgquad.errors import ConfigError, require_finite

NUM_OSCILLATORS = 4


@dataclass(frozen=True)
class CPGParams:
    """Constants of the CPG (paper §IV-A; defaults are the paper's values).

    Attributes:
        f: oscillation frequency in Hz, the same for every oscillator.
        R: target amplitude in rad.
        X: target offset in rad.
        a_r: gain of the amplitude dynamics (eq 12).
        a_x: gain of the offset dynamics (eq 13).
        mu: coupling weight between two different oscillators (mu_ii = 0).
        dt: update interval T in seconds; equal to the simulation step.
    """

    f: float = 10.0
    R: float = 0.4
    X: float = 0.04
    a_r: float = 20.0
    a_x: float = 20.0
    mu: float = 20.0
    dt: float = 1.0 / 240.0

    def __post_init__(self) -> None:
        for name in ("f", "a_r", "a_x", "dt"):
            _require(name, getattr(self, name), lambda v: v > 0, "a finite number > 0")
        _require("mu", self.mu, lambda v: v >= 0, "a finite number >= 0")
        # joint angles: no servo turns beyond half a turn either way
        _require("R", self.R, lambda v: 0 <= v <= math.pi, "a finite number in [0, pi]")
        _require("X", self.X, lambda v: abs(v) <= math.pi, "a finite number in [-pi, pi]")
        n = 1.0 / (self.f * self.dt)
        if abs(n - round(n)) > 1e-6:
            raise ConfigError(
                f"CPG: 1/(f*dt) = {n:.6g} is not a whole number of mini-steps (eq 23); "
                f"choose f (= {self.f}) and dt (= {self.dt}) so that one cycle is N whole steps"
            )

    @property
    def steps_per_cycle(self) -> int:
        """N = 1 / (f T), the number of mini-steps in one oscillation cycle (eq 23)."""
        return round(1.0 / (self.f * self.dt))


def _require(name: str, value: float, ok, allowed: str) -> None:
    try:
        allowed_value = ok(require_finite(name, value))
    except ConfigError:  # not a finite number: the message below also says what range is
        allowed_value = False
    if not allowed_value:
        raise ConfigError(f"CPG: {name} = {value!r} is not allowed; expected {allowed}")


_PAPER = CPGParams()
"""The defaults of :class:`CPGParams` (the paper's constants), also :class:`CPG`'s."""


class CPG:
    """Four coupled oscillators driving the FL, FR, HL, HR joints (leg order of the paper).

    With the phase biases held constant, eq 22 is an affine map ``s' = A s + B u`` of the state
    ``s = (phi, r, r', x, x')`` (20 numbers) and the input ``u = (varphi, R, X, 1)``. ``step``
    applies it once; ``cycle`` computes the N states of a whole cycle at once from precomputed
    powers of ``A`` (the same numbers as N calls of ``step``, up to rounding), which is what
    makes the CPG cheap next to the physics.

    Example:
        >>> cpg = CPG()
        >>> theta = cpg.step([0.0, math.pi, math.pi, 0.0])  # trot, one mini-step
        >>> cpg.cycle([0.0, math.pi, math.pi, 0.0]).shape
        (24, 4)
    """

    def __init__(
        self,
        f: float = _PAPER.f,
        R: float = _PAPER.R,
        X: float = _PAPER.X,
        a_r: float = _PAPER.a_r,
        a_x: float = _PAPER.a_x,
        mu: float = _PAPER.mu,
        dt: float = _PAPER.dt,
    ) -> None:
        """The CPG of :class:`CPGParams` ``(f, R, X, a_r, a_x, mu, dt)``; defaults are its own."""
        self.params = CPGParams(f=f, R=R, X=X, a_r=a_r, a_x=a_x, mu=mu, dt=dt)
        self._a, self._b = _transition_matrices(self.params)
        n = self.params.steps_per_cycle
        # G_k = [A^k | sum_{j<k} A^j B] for k = 1..N, stacked to one (N*20, 27) matrix.
        powers, sums = [], []
        power, total = np.eye(_STATE), np.zeros_like(self._b)
        for _ in range(n):
            total = total + power @ self._b
            power = self._a @ power
            powers.append(power)
            sums.append(total)
        self._cycle_map = np.concatenate([np.stack(powers), np.stack(sums)], axis=2).reshape(
            n * _STATE, _STATE + _INPUT
        )
        self._input = np.array([0.0] * NUM_OSCILLATORS + [R, X, 1.0])
        self.state = np.zeros(_STATE)
        self.reset()

    @classmethod
    def from_params(cls, params: CPGParams) -> CPG:
        """Build a CPG from a :class:`CPGParams`."""
        return cls(**vars(params))

    @property
    def steps_per_cycle(self) -> int:
        """N of eq 23: mini-steps per oscillation cycle (24 with the paper's f and T)."""
        return self.params.steps_per_cycle

    @property
    def phase(self) -> np.ndarray:
        """phi_i, rad (unwrapped: the coupling acts on plain differences, eq 11)."""
        return self.state[_PHI]

    @property
    def amplitude(self) -> np.ndarray:
        """r_i, rad."""
        return self.state[_R]

    @property
    def offset(self) -> np.ndarray:
        """x_i, rad."""
        return self.state[_X]

    def output(self) -> np.ndarray:
        """theta_i = x_i + r_i cos(phi_i) of the current state (eq 14)."""
        return self.offset + self.amplitude * np.cos(self.phase)

    def reset(self, seed: int | None = None) -> None:
        """Start from rest: zero amplitude and offset, phases random with ``seed`` or zero.

        The phases only matter through their differences, which the coupling pulls to the
        commanded biases within a fraction of a cycle; a seed gives varied start-up transients.
        """
        self.state[:] = 0.0
        if seed is not None:
            self.state[_PHI] = np.random.default_rng(seed).uniform(
                -math.pi, math.pi, NUM_OSCILLATORS
            )

    def _set_input(self, phases) -> np.ndarray:
        self._input[:NUM_OSCILLATORS] = phases
        return self._input

    def step(self, phases: np.ndarray | list[float]) -> np.ndarray:
        """Advance one mini-step (eq 22) with leg phases ``varphi_i``; return the 4 targets.

        ``phases`` are the learned per-leg phases; the pairwise biases are
        ``varphi_ij = varphi_j - varphi_i`` (eq 15), so adding a constant changes nothing.
        Returns theta_i(k+1) in rad.
        """
        self.state = self._a @ self.state + self._b @ self._set_input(phases)
        return self.output()

    def cycle(self, phases: np.ndarray | list[float]) -> np.ndarray:
        """Run one cycle (N mini-steps) with fixed ``phases``; return the targets, shape (N, 4)."""
        stacked = np.concatenate([self.state, self._set_input(phases)])
        states = (self._cycle_map @ stacked).reshape(-1, _STATE)
        self.state = states[-1].copy()
        return states[:, _X] + states[:, _R] * np.cos(states[:, _PHI])


_STATE, _INPUT = 5 * NUM_OSCILLATORS, NUM_OSCILLATORS + 3
_PHI, _R, _RDOT, _X, _XDOT = (
    slice(k * NUM_OSCILLATORS, (k + 1) * NUM_OSCILLATORS) for k in range(5)
)


def _transition_matrices(p: CPGParams) -> tuple[np.ndarray, np.ndarray]:
    """A (20 x 20) and B (20 x 7) of the semi-implicit Euler step of eq 22."""
    t, eye = p.dt, np.eye(NUM_OSCILLATORS)
    coupling = p.mu * (1.0 - eye)  # mu_ij = mu for i != j, mu_ii = 0
    m = coupling - np.diag(coupling.sum(axis=1))  # sum_j mu_ij (e_j - e_i) = (M e)_i
    a = np.zeros((_STATE, _STATE))
    b = np.zeros((_STATE, _INPUT))
    r_col, x_col, one_col = NUM_OSCILLATORS, NUM_OSCILLATORS + 1, NUM_OSCILLATORS + 2
    # phi' = phi + T (2 pi f + M (phi - varphi))
    a[_PHI, _PHI] = eye + t * m
    b[_PHI, :NUM_OSCILLATORS] = -t * m
    b[_PHI, one_col] = 2.0 * math.pi * p.f * t
    # v' = v + T (g^2 (target - y) - 2 g v);  y' = y + T v'   (for r with a_r, x with a_x)
    for pos, vel, gain, col in ((_R, _RDOT, p.a_r, r_col), (_X, _XDOT, p.a_x, x_col)):
        a[vel, vel] = (1.0 - 2.0 * gain * t) * eye
        a[vel, pos] = -(gain**2) * t * eye
        b[vel, col] = gain**2 * t
        a[pos, pos] = (1.0 - gain**2 * t**2) * eye
        a[pos, vel] = t * (1.0 - 2.0 * gain * t) * eye
        b[pos, col] = gain**2 * t**2
    return a, b
