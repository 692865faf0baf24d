"""Can the servos and the board play this gait? Each check refuses with the value and the limit.

What is checked is exactly what the board will command: in playback mode the recorded steady
cycle, looped; in CPG mode the oscillators integrated from rest (as the board starts them),
through the start-up transient and into the steady cycle.
"""

from __future__ import annotations

import numpy as np

from cpgquad.cpg import CPG
from cpgquad.export.calibration import HardwareCalibration
from cpgquad.export.errors import ExportError
from cpgquad.gaits import LEG_NAMES, GaitRecord
from cpgquad.morphology import RobotSpec

PLAYBACK_BYTES_PER_ROW = 4 * 2  # four int16 angles
STEP_CYCLES = {"playback": 4_000, "cpg": 32_000}
"""CPU cycles the board needs to compute and queue one gait step, servo interrupts included.
Measured in simavr over 20 s (ATmega328P, avr-gcc 5.4 -Os): at most 3 591 (playback) and
28 556 (cpg: four cosf and the oscillator updates in float), rounded up."""
CPG_SETTLE_CYCLES = 20  # as gaits.steady_cycle: the transient is long gone after 20 cycles


def playback_targets(record: GaitRecord) -> np.ndarray:
    """The recorded cycle (N, 4) in rad; refused unless it is one whole CPG cycle of 4 legs."""
    table = np.asarray(record.joint_targets, dtype=np.float64)
    rows = record.cpg.steps_per_cycle
    if table.shape != (rows, len(LEG_NAMES)) or not np.isfinite(table).all():
        raise ExportError(
            f"gait {record.name!r}: joint_targets has shape {table.shape}, expected one whole "
            f"cycle of finite targets, ({rows}, 4) for f = {record.cpg.f} Hz and dt = "
            f"{record.cpg.dt} s"
        )
    return table


def cpg_targets_from_rest(record: GaitRecord) -> np.ndarray:
    """The board's CPG output from rest through the transient into the steady cycle, (K, 4)."""
    cpg = CPG.from_params(record.cpg)
    return np.concatenate([cpg.cycle(record.phases) for _ in range(CPG_SETTLE_CYCLES + 1)])


def check_servo_limits(
    targets: np.ndarray,
    start: np.ndarray,
    dt: float,
    robot: RobotSpec,
    calibration: HardwareCalibration,
    what: str,
) -> None:
    """Refuse targets (K, 4) beyond the joint range, the pulse range or the servo speed.

    ``start`` is the target before the first row (the last row for a looped table, rest for
    the CPG), so that the speed of every step the board takes is checked.
    """
    _check_range(
        targets, robot.joint_lower, robot.joint_upper, "rad", what, "robot.joint_lower/joint_upper"
    )
    _check_range(
        calibration.pulse_us(targets),
        calibration.min_pulse_us,
        calibration.max_pulse_us,
        "us pulse",
        what,
        "hardware.min_pulse_us/max_pulse_us, after trim and direction",
    )
    speed = np.abs(np.diff(np.vstack([start, targets]), axis=0)) / dt
    step, leg = np.unravel_index(np.argmax(speed), speed.shape)
    if speed[step, leg] > robot.servo_max_velocity:
        raise ExportError(
            f"{what} asks leg {LEG_NAMES[leg]} for {speed[step, leg]:.4g} rad/s at step {step}, "
            f"beyond the servo's {robot.servo_max_velocity} rad/s (robot.servo_max_velocity); "
            f"record the gait with cpg=mg90s (f = 4 Hz, within the servo), e.g. cpgquad-coopt "
            f"experiment=quick or cpgquad-gaits cpg=mg90s, or lower cpg.f or cpg.R"
        )


def _check_range(
    values: np.ndarray, low: float, high: float, unit: str, what: str, keys: str
) -> None:
    worst = np.unravel_index(np.argmax(np.maximum(low - values, values - high)), values.shape)
    value = values[worst]
    if not low <= value <= high:
        raise ExportError(
            f"{what} asks leg {LEG_NAMES[worst[1]]} for {value:.4g} {unit} at step {worst[0]}, "
            f"outside [{low:.4g}, {high:.4g}] ({keys})"
        )


def check_playback_fits(rows: int, calibration: HardwareCalibration) -> None:
    """Refuse a table that leaves the code less flash than ``board.code_reserve_bytes``.

    RAM does not grow with the gait: the table stays in flash (PROGMEM).
    """
    board = calibration.board
    room = board.flash_bytes - board.code_reserve_bytes
    need = rows * PLAYBACK_BYTES_PER_ROW
    if need > room:
        raise ExportError(
            f"the playback table of {rows} steps needs {need} bytes of flash; {board.fqbn} has "
            f"{room} left for it (hardware.board.flash_bytes {board.flash_bytes} less "
            f"code_reserve_bytes {board.code_reserve_bytes}); use mode=cpg, which needs no "
            f"table, or a larger CPG dt"
        )


def check_keeps_time(mode: str, dt: float, calibration: HardwareCalibration) -> None:
    """Refuse a gait step ``dt`` shorter than the board needs to compute one step in ``mode``."""
    need = STEP_CYCLES[mode] / calibration.board.f_cpu
    if dt < need:
        other = " or mode=playback" if mode == "cpg" else ""
        raise ExportError(
            f"mode={mode}: the board needs {need * 1e3:.2g} ms per step at "
            f"{calibration.board.f_cpu / 1e6:g} MHz but cpg.dt = {dt:.4g} s; use a larger "
            f"dt{other}"
        )
