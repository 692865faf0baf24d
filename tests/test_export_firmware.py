"""The exported sketches, built with Debian's AVR toolchain and run in simavr.

Each sketch is built once (module fixtures) and run for a settling time plus two gait cycles in
``tests/avr/pin_trace.c``, a small harness on libsimavr that logs every change of the servo
port with the AVR's cycle count. The decoded pulses are checked against facts computed here
by hand: the 20 ms frame, the calibration formula applied to the gait's joint targets (the
recorded cycle, or ``cpgquad.cpg.CPG`` started from rest for the CPG mode), and the phase
offsets between legs that the gait asks for.

These tests need the packages in ``.ci/apt-packages.txt``; without them each fails with one line
saying what to install (``tests/conftest.py``).
"""

from __future__ import annotations

import math
import re
import subprocess
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from cpgquad.cpg import CPG, CPGParams
from cpgquad.export import (
    BoardSpec,
    ExportError,
    HardwareCalibration,
    LegCalibration,
    export_sketch,
)
from cpgquad.export.toolchain import BuildResult, build_sketch, check_fits
from cpgquad.gaits import GaitRecord
from cpgquad.morphology import Morphology

REPO = Path(__file__).resolve().parents[1]
HARNESS_SOURCE = REPO / "tests" / "avr" / "pin_trace.c"
EXAMPLE_GAIT = REPO / "arduino" / "trot_nominal.gait.json"
MG90S_YAML = REPO / "cpgquad" / "conf" / "hardware" / "mg90s.yaml"

pytestmark = pytest.mark.avr_toolchain

F_CPU = 16_000_000
CYCLES_PER_US = F_CPU / 1e6
FRAME_US = 20_000.0
LED_MASK = 1 << 5  # Arduino pin 13 = PB5
SETTLE_S = 0.75  # the CPG's amplitude transient (1 + 20 t) e^(-20 t) is below 1e-5 by then
# An edge comes when the interrupt is entered, after the instruction it interrupts: up to 4
# cycles (0.25 us) late. A width is two edges apart (0.5 us) and rounded to the timer's 0.5 us
# tick (0.25 us).
EDGE_JITTER_US = 0.5
WIDTH_TOLERANCE_US = 0.75

# A learned-looking gait (no two legs in phase or in anti-phase) on a calibration unlike the
# default one: other pins and port, trims on every leg, the mirrored servos on the left.
TEST_PHASES = (0.3, 2.4, -1.7, 1.1)
TEST_CPG = CPGParams(f=4.0, R=0.35, X=0.05)
TEST_PINS = {"FL": 8, "FR": 9, "HL": 10, "HR": 11}
TEST_DIRECTIONS = {"FL": -1, "FR": 1, "HL": -1, "HR": 1}
TEST_TRIMS_US = {"FL": 12.0, "FR": -8.0, "HL": 5.5, "HR": -20.0}
TEST_CENTRE_US = 1480.0
TEST_US_PER_RAD = 600.0
LEGS = ("FL", "FR", "HL", "HR")


@dataclass(frozen=True)
class Calibration:
    """The calibration numbers as the test knows them, independent of the code under test."""

    port: str
    pins: dict[str, int]
    centre_us: float
    us_per_rad: float
    directions: dict[str, int]
    trims_us: dict[str, float]

    def pulse_us(self, leg: str, theta: float) -> float:
        return self.centre_us + self.trims_us[leg] + self.directions[leg] * self.us_per_rad * theta

    def theta(self, leg: str, pulse_us: np.ndarray) -> np.ndarray:
        gain = self.directions[leg] * self.us_per_rad
        return (pulse_us - self.centre_us - self.trims_us[leg]) / gain

    def mask(self, leg: str) -> int:
        bit = {"D": self.pins[leg], "B": self.pins[leg] - 8}[self.port]
        return 1 << bit


def _default_calibration() -> Calibration:
    data = OmegaConf.to_container(OmegaConf.load(MG90S_YAML))
    legs = data["legs"]
    return Calibration(
        port="D",
        pins={leg: legs[leg]["pin"] for leg in LEGS},
        centre_us=data["centre_pulse_us"],
        us_per_rad=data["us_per_rad"],
        directions={leg: legs[leg]["direction"] for leg in LEGS},
        trims_us={leg: legs[leg]["trim_us"] for leg in LEGS},
    )


TEST_CALIBRATION = Calibration(
    "B", TEST_PINS, TEST_CENTRE_US, TEST_US_PER_RAD, TEST_DIRECTIONS, TEST_TRIMS_US
)


def _test_hardware() -> HardwareCalibration:
    return HardwareCalibration(
        legs={
            leg: LegCalibration(
                pin=TEST_PINS[leg], direction=TEST_DIRECTIONS[leg], trim_us=TEST_TRIMS_US[leg]
            )
            for leg in LEGS
        },
        centre_pulse_us=TEST_CENTRE_US,
        us_per_rad=TEST_US_PER_RAD,
    )


@dataclass(frozen=True)
class Case:
    name: str
    mode: str
    source: str  # "test" gait on the test calibration, or the committed "example"


CASES = [
    Case("test_playback", "playback", "test"),
    Case("test_cpg", "cpg", "test"),
    Case("example_playback", "playback", "example"),
    Case("example_cpg", "cpg", "example"),
]
CPG_CASES = [case for case in CASES if case.mode == "cpg"]


@dataclass(frozen=True)
class Pulse:
    leg: str
    start_us: float  # since the first frame started
    width_us: float


@dataclass(frozen=True)
class Run:
    case: Case
    record: GaitRecord
    calibration: Calibration
    build: BuildResult
    pulses: list[Pulse]
    led_lit: bool
    seconds: float


@pytest.fixture(scope="module")
def harness(tmp_path_factory) -> Path:
    """``pin_trace`` compiled against libsimavr."""
    executable = tmp_path_factory.mktemp("harness") / "pin_trace"
    flags = subprocess.run(
        ["pkg-config", "--cflags", "--libs", "simavr"], capture_output=True, text=True, check=True
    ).stdout.split()
    subprocess.run(
        [
            "cc",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-o",
            str(executable),
            str(HARNESS_SOURCE),
            *flags,
        ],
        check=True,
    )
    return executable


@pytest.fixture(scope="module", params=CASES, ids=lambda case: case.name)
def run(request, harness, tmp_path_factory) -> Run:
    case: Case = request.param
    if case.source == "test":
        record = GaitRecord.create(Morphology.nominal(), TEST_PHASES, TEST_CPG, name="asym")
        hardware, calibration = _test_hardware(), TEST_CALIBRATION
    else:
        record = GaitRecord.load(EXAMPLE_GAIT)
        hardware, calibration = HardwareCalibration.load(MG90S_YAML), _default_calibration()
    folder = tmp_path_factory.mktemp(case.name)
    sketch = export_sketch(
        record, case.mode, folder / "sketch", name=case.name, calibration=hardware
    )
    build = build_sketch(sketch, folder / "build", hardware)
    seconds = SETTLE_S + 2.0 / record.cpg.f + 2 * FRAME_US * 1e-6
    trace = subprocess.run(
        [str(harness), str(build.elf), str(seconds), calibration.port, "B"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    pulses, led_lit = _decode(trace, calibration)
    return Run(case, record, calibration, build, pulses, led_lit, seconds)


def _decode(trace: str, calibration: Calibration) -> tuple[list[Pulse], bool]:
    """Pulses of the four servo pins, in order, with times relative to the first pulse."""
    masks = {leg: calibration.mask(leg) for leg in LEGS}
    rising: dict[str, float] = {}
    pulses: list[Pulse] = []
    previous = 0
    led_lit = False
    for cycle, port, value in re.findall(r"^(\d+) ([A-Z]) ([0-9a-f]{2})$", trace, re.M):
        value = int(value, 16)
        if port == "B":
            led_lit |= bool(value & LED_MASK)
        if port != calibration.port:
            continue
        time_us = int(cycle) / CYCLES_PER_US
        for leg, mask in masks.items():
            if value & mask and not previous & mask:
                rising[leg] = time_us
            elif previous & mask and not value & mask and leg in rising:
                start = rising.pop(leg)
                pulses.append(Pulse(leg, start, time_us - start))
        previous = value
    origin = pulses[0].start_us
    return [Pulse(p.leg, p.start_us - origin, p.width_us) for p in pulses], led_lit


def _expected_targets(run: Run, steps: int) -> np.ndarray:
    """Joint targets (steps, 4) the board should command at gait steps 0, 1, ..."""
    if run.case.mode == "playback":
        table = np.array(run.record.joint_targets)
        return table[np.arange(steps) % len(table)]
    cpg = CPG(**vars(run.record.cpg))
    return np.array([cpg.step(run.record.phases) for _ in range(steps)])


def _step_candidates(start_us: float, dt: float) -> set[int]:
    """The gait step due at a pulse start; both neighbours when it falls on a step boundary."""
    steps = start_us * 1e-6 / dt
    return {math.floor(steps + s * EDGE_JITTER_US * 1e-6 / dt) for s in (-1, 1)}


def test_covers_two_gait_cycles_in_whole_frames(run: Run):
    starts = [p.start_us for p in run.pulses if p.leg == "FL"]
    assert len(starts) * FRAME_US * 1e-6 >= SETTLE_S + 2.0 / run.record.cpg.f
    assert [p.leg for p in run.pulses] == list(LEGS) * len(starts)


def test_frame_period_is_20_ms(run: Run):
    starts = np.array([p.start_us for p in run.pulses if p.leg == "FL"])
    assert np.abs(np.diff(starts) - FRAME_US).max() <= EDGE_JITTER_US


def test_every_pulse_width_follows_the_gait_through_the_calibration(run: Run):
    dt = run.record.cpg.dt
    steps = math.ceil(run.seconds / dt) + 2
    targets = _expected_targets(run, steps)
    worst = 0.0
    for pulse in run.pulses:
        leg = LEGS.index(pulse.leg)
        errors = [
            abs(pulse.width_us - run.calibration.pulse_us(pulse.leg, targets[s, leg]))
            for s in _step_candidates(pulse.start_us, dt)
        ]
        worst = max(worst, min(errors))
    print(f"{run.case.name}: largest pulse-width error {worst:.3f} us, {len(run.pulses)} pulses")
    assert worst <= WIDTH_TOLERANCE_US


@pytest.mark.parametrize("run", CPG_CASES, indirect=True, ids=lambda case: case.name)
def test_settled_cpg_plays_the_recorded_cycle(run: Run):
    """After the start-up transient the board's CPG repeats the gait.json cycle exactly."""
    table = np.array(run.record.joint_targets)
    dt = run.record.cpg.dt
    settled = [p for p in run.pulses if p.start_us * 1e-6 >= SETTLE_S]
    assert (settled[-1].start_us - settled[0].start_us) * 1e-6 >= 2.0 / run.record.cpg.f - 0.02
    for pulse in settled:
        leg = LEGS.index(pulse.leg)
        wanted = [
            run.calibration.pulse_us(pulse.leg, table[s % len(table), leg])
            for s in _step_candidates(pulse.start_us, dt)
        ]
        assert min(abs(pulse.width_us - w) for w in wanted) <= WIDTH_TOLERANCE_US, pulse


def test_phase_offsets_between_legs_are_the_gaits(run: Run):
    """Fit theta = a + b cos(wt) + c sin(wt) to each leg over the last two cycles."""
    f, dt = run.record.cpg.f, run.record.cpg.dt
    omega = 2 * math.pi * f
    window_start = run.pulses[-1].start_us * 1e-6 - 2.0 / f
    phase = {}
    for leg in LEGS:
        pulses = [p for p in run.pulses if p.leg == leg and p.start_us * 1e-6 >= window_start]
        t = np.array([p.start_us * 1e-6 for p in pulses])
        theta = run.calibration.theta(leg, np.array([p.width_us for p in pulses]))
        basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
        _, b, c = np.linalg.lstsq(basis, theta, rcond=None)[0]
        phase[leg] = math.atan2(-c, b)
    # A servo sees each target for one step (sample and hold): its fitted phase runs ahead by
    # the mean hold, between 0 and one step, so two legs differ by less than omega dt.
    tolerance = omega * dt
    for i, leg in enumerate(LEGS[1:], start=1):
        wanted = run.record.phases[i] - run.record.phases[0]
        got = phase[leg] - phase["FL"]
        assert abs(math.remainder(got - wanted, 2 * math.pi)) <= tolerance, (leg, got, wanted)


def test_board_keeps_time(run: Run):
    """No gait step was ever late: the late-step LED (pin 13) never lit."""
    assert not run.led_lit


def test_sketch_fits_the_uno_and_reports_its_size(run: Run):
    print(
        f"{run.case.name}: flash {run.build.flash_bytes} of 32256 bytes, "
        f"RAM {run.build.ram_bytes} of 2048 bytes"
    )
    assert run.build.flash_bytes <= 32256
    assert run.build.ram_bytes <= 2048 - 256  # leave the stack room


def test_sketch_compiles_without_warnings(run: Run):
    """``-warnings all``; the Arduino core's own warnings (from the hardware copy) are not ours."""
    ours = [
        line
        for line in run.build.log.splitlines()
        if "warning:" in line and "/hardware/arduino/" not in line
    ]
    assert ours == []


@pytest.mark.parametrize("run", CASES[:1], indirect=True, ids=lambda case: case.name)
@pytest.mark.parametrize(
    ("board", "what"),
    [
        (BoardSpec(flash_bytes=2048), "flash"),
        (BoardSpec(ram_bytes=64), "RAM"),
    ],
)
def test_a_build_too_big_for_the_board_is_refused(run: Run, board: BoardSpec, what: str):
    used = run.build.flash_bytes if what == "flash" else run.build.ram_bytes
    with pytest.raises(ExportError, match=rf"needs {used} bytes of {what}"):
        check_fits(run.build, replace(_test_hardware(), board=board))
