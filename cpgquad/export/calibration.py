"""Servo calibration of the real robot: pins, pulse widths and the board they run on.

A joint target ``theta`` (rad, simulator convention: positive swings the foot forward on every
leg) becomes a servo pulse of ``centre_pulse_us + trim_us + direction * us_per_rad * theta``
microseconds. ``direction`` is -1 on the legs whose servo is mounted mirrored (the right side
of the robot), ``trim_us`` puts each leg exactly vertical at ``theta = 0``.

The dataclasses double as the ``hardware`` group's schema (``conf/hardware/*.yaml`` extends
them), so they are plain, mutable dataclasses; values are checked when an instance is built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from cpgquad.export.errors import ExportError
from cpgquad.gaits import LEG_NAMES

TIMER1_PRESCALER = 8
"""Timer1 counts F_CPU / 8: 0.5 us per tick at 16 MHz, and 20 ms frames fit its 16 bits."""

# ATmega328P (Uno, Nano): Arduino digital pin -> (AVR port, bit). Not offered: pins 0/1 (the
# USB serial used for uploading), 13 (the LED that signals late gait steps), A6/A7 of the Nano
# (analogue inputs only).
_AVR_PINS: dict[int, tuple[str, int]] = {
    **{pin: ("D", pin) for pin in range(2, 8)},
    **{pin: ("B", pin - 8) for pin in range(8, 13)},
    **{pin: ("C", pin - 14) for pin in range(14, 20)},
}

DEFAULT_HARDWARE = Path(__file__).resolve().parent.parent / "conf" / "hardware" / "mg90s.yaml"


@dataclass
class BoardSpec:
    """The microcontroller board: what the sketch is built for and how much room it has."""

    fqbn: str = "arduino:avr:uno"
    f_cpu: int = 16_000_000
    flash_bytes: int = 32_256
    ram_bytes: int = 2_048
    code_reserve_bytes: int = 4_096


@dataclass
class LegCalibration:
    """One servo: its Arduino pin, its mounting direction (+1 or -1) and its trim in us."""

    pin: int
    direction: int = 1
    trim_us: float = 0.0


@dataclass
class HardwareCalibration:
    """Servo pins, pulse calibration and limits of the four servos (leg order FL, FR, HL, HR).

    Raises :class:`ExportError` naming the key and what is allowed when a value is unusable.
    """

    legs: dict[str, LegCalibration]
    board: BoardSpec = field(default_factory=BoardSpec)
    centre_pulse_us: float = 1_500.0
    us_per_rad: float = 636.6
    min_pulse_us: float = 500.0
    max_pulse_us: float = 2_500.0

    def __post_init__(self) -> None:
        if not isinstance(self.board, BoardSpec):
            self.board = BoardSpec(**self.board)
        self.legs = {
            name: leg if isinstance(leg, LegCalibration) else LegCalibration(**leg)
            for name, leg in self.legs.items()
        }
        if sorted(self.legs) != sorted(LEG_NAMES):
            raise ExportError(
                f"hardware.legs has {sorted(self.legs)}; expected exactly {list(LEG_NAMES)}"
            )
        self._check_legs()
        self._check_pulses()

    def _check_legs(self) -> None:
        for name, leg in self.legs.items():
            if leg.pin not in _AVR_PINS:
                raise ExportError(
                    f"hardware.legs.{name}.pin = {leg.pin!r} is not usable; allowed: Arduino "
                    f"pins 2-12 and 14-19 (A0-A5) of an Uno/Nano"
                )
            if leg.direction not in (-1, 1):
                raise ExportError(
                    f"hardware.legs.{name}.direction = {leg.direction!r}; allowed: 1 or -1"
                )
        pins = [leg.pin for leg in self.legs.values()]
        if len(set(pins)) != len(pins):
            raise ExportError(f"hardware.legs: two legs share a pin ({pins})")
        ports = {_AVR_PINS[pin][0] for pin in pins}
        if len(ports) != 1:
            raise ExportError(
                f"hardware.legs: pins {pins} lie on AVR ports {sorted(ports)}; put all four on "
                f"one port (2-7, 8-12 or A0-A5) so one register write switches them together"
            )

    def _check_pulses(self) -> None:
        if not 0 < self.min_pulse_us < self.max_pulse_us:
            raise ExportError(
                f"hardware: need 0 < min_pulse_us < max_pulse_us, got {self.min_pulse_us}, "
                f"{self.max_pulse_us}"
            )
        if not math.isfinite(self.us_per_rad) or self.us_per_rad <= 0:
            raise ExportError(f"hardware.us_per_rad = {self.us_per_rad!r} must be > 0")

    def check_frame_period(self, frame_period_us: int) -> None:
        """Raise :class:`ExportError` unless four pulses and 1 ms fit the servo frame, and the
        frame fits Timer1's 16 bits (the period is ``robot.servo_frame_period_us``, which the
        simulated servos use too)."""
        if (
            frame_period_us * self.ticks_per_us > 0xFFFF
            or frame_period_us < 4 * self.max_pulse_us + 1_000
        ):
            raise ExportError(
                f"robot.servo_frame_period_us = {frame_period_us} must leave room for four "
                f"{self.max_pulse_us} us pulses (hardware.max_pulse_us) plus 1 ms, and be at "
                f"most {0xFFFF / self.ticks_per_us:.0f} us (16-bit Timer1)"
            )

    @classmethod
    def load(cls, path: str | Path = DEFAULT_HARDWARE) -> HardwareCalibration:
        """Read a ``conf/hardware/*.yaml`` file (the packaged MG90S one by default)."""
        data = yaml.safe_load(Path(path).read_text())
        data.pop("defaults", None)
        try:
            return cls(**data)
        except TypeError as err:
            raise ExportError(
                f"hardware file {str(path)!r} does not fit the schema: {err}"
            ) from None

    @property
    def ticks_per_us(self) -> float:
        """Timer1 ticks per microsecond."""
        return self.board.f_cpu / TIMER1_PRESCALER / 1e6

    @property
    def port(self) -> str:
        """The AVR port letter all four servo pins are on."""
        return _AVR_PINS[self.legs[LEG_NAMES[0]].pin][0]

    def pin_masks(self) -> list[int]:
        """Bit mask of each leg's pin in :attr:`port`, leg order FL, FR, HL, HR."""
        return [1 << _AVR_PINS[self.legs[name].pin][1] for name in LEG_NAMES]

    def pulse_us(self, theta: np.ndarray) -> np.ndarray:
        """Pulse widths in us for joint targets ``theta`` (..., 4) in rad."""
        centre = np.array([self.centre_pulse_us + self.legs[n].trim_us for n in LEG_NAMES])
        gain = np.array([self.legs[n].direction * self.us_per_rad for n in LEG_NAMES])
        return centre + gain * np.asarray(theta, dtype=np.float64)
