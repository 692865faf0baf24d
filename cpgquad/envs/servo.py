"""The four leg servos: joint targets in, one PyBullet velocity-motor command per physics step.

Both models drive PyBullet's joint velocity motors (``VELOCITY_CONTROL``: a constraint that
reaches a target joint speed with at most a given torque, solved implicitly, so stable at any
gain), all four joints in one call: a physics step costs one ``setJointMotorControlArray`` and
one ``getJointStates`` whatever the model.

``ideal`` (``robot.servo=ideal``, the paper's simulator): the target reaches the motor every
physics step, and the motor is PyBullet's position motor written out: speed
``position_gain / dt * (target - q) + (1 - velocity_gain) * qd``, capped at the no-load speed,
torque up to the stall torque.

``hobby`` (``robot.servo=hobby``, an MG90S on the exported firmware): the firmware sends one
pulse per servo every ``robot.servo_frame_period_us`` (the same field ``cpgquad-export``
writes into the sketch), and the servo holds the last pulse's angle until the next one. Its
control loop turns the error ``e = setpoint - q`` into the speed ``e / servo_lag`` (a first-
order lag), capped at the no-load speed, and does nothing while ``|e|`` is inside the
deadband (the gear train holds the horn there). Its DC motor gives at most
``stall * (1 - |qd| / no_load_speed)`` while it speeds up in the direction it turns (torque
falling linearly with speed, zero at no-load speed) and the stall torque while it brakes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from cpgquad.morphology import RobotSpec


class ServoBank:
    """The four servos of one robot; :meth:`command` once per physics step.

    Args:
        robot: servo model, limits and frame period.
        dt: the CPG mini-step (s); the ideal motor's gain is ``position_gain / dt`` so that the
            servo does not change with the number of physics sub-steps.
        physics_dt: the physics step (s); the frame clock counts these.
        position_gain: the ideal motor's position gain (PyBullet's ``positionGain``).
        velocity_gain: the ideal motor's velocity gain (PyBullet's ``velocityGain``).
    """

    def __init__(
        self,
        robot: RobotSpec,
        dt: float,
        physics_dt: float,
        position_gain: float,
        velocity_gain: float,
    ) -> None:
        self.hobby = robot.servo == "hobby"
        self.stall_torque = robot.servo_max_torque
        self.no_load_speed = robot.servo_max_velocity
        self.deadband = robot.servo_deadband
        self.rate = 1.0 / robot.servo_lag  # the position loop's speed per rad of error
        self.frame_period = robot.servo_frame_period_us * 1e-6
        self.physics_dt = physics_dt
        self.gain = position_gain / dt
        self.damping = 1.0 - velocity_gain
        self.reset()

    def reset(self) -> None:
        """Power-on: no pulse received yet (the setpoint is 0, the leg hanging down)."""
        self.setpoint: list[float] = [0.0] * 4
        self._steps = 0
        self._frame = -1

    def command(
        self, targets: Sequence[float], q: Sequence[float], qd: Sequence[float]
    ) -> tuple[list[float], list[float]]:
        """Target joint speeds and torque limits (4 each) for the next physics step.

        ``targets`` are this mini-step's joint targets (rad), ``q``/``qd`` the joint angles and
        speeds now. The hobby servo takes ``targets`` as its setpoint only when a new frame
        starts (at physics step 0 after :meth:`reset` and every frame period after that).
        """
        # Plain floats, not numpy: for 4 values numpy's per-call overhead is ~8x the work,
        # and this runs at every physics step.
        if not self.hobby:
            limit, gain, damping = self.no_load_speed, self.gain, self.damping
            speeds = [
                max(-limit, min(limit, gain * (t - a) + damping * v))
                for t, a, v in zip(targets, q, qd, strict=True)
            ]
            return speeds, [self.stall_torque] * 4
        frame = math.floor(self._steps * self.physics_dt / self.frame_period + 1e-9)
        self._steps += 1
        if frame != self._frame:
            self._frame = frame
            self.setpoint = [float(t) for t in targets]
        setpoint, joint = self.setpoint, self._hobby_joint
        # one call per joint, unrolled: a loop with appends cost twice the arithmetic
        s0, t0 = joint(setpoint[0] - q[0], qd[0])
        s1, t1 = joint(setpoint[1] - q[1], qd[1])
        s2, t2 = joint(setpoint[2] - q[2], qd[2])
        s3, t3 = joint(setpoint[3] - q[3], qd[3])
        return [s0, s1, s2, s3], [t0, t1, t2, t3]

    def _hobby_joint(self, error: float, velocity: float) -> tuple[float, float]:
        """The hobby servo's speed and torque limit for one joint at angle error ``error``."""
        if -self.deadband <= error <= self.deadband:  # inside the deadband the gears hold
            return 0.0, self.stall_torque
        limit = self.no_load_speed
        speed = error * self.rate
        if speed > limit:
            speed = limit
        elif speed < -limit:
            speed = -limit
        if speed * velocity > 0.0 and abs(speed) > abs(velocity):  # speeding up
            available = 1.0 - abs(velocity) / limit
            return speed, (self.stall_torque * available if available > 0.0 else 0.0)
        return speed, self.stall_torque
