"""Parameters of the simulated task: physics, contacts, the ideal servo's gains, reward, falls."""

from __future__ import annotations

from dataclasses import dataclass, fields

from cpgquad.errors import ConfigError, require_finite


@dataclass(frozen=True)
class SimParams:
    """Everything about the simulation that is not the robot's body or the CPG.

    Attributes:
        dt: the mini-step T in s: the CPG updates once per mini-step (eq 23), one RL step of the
            CPG env is N = 1/(f T) of them, one step of the vanilla env is one.
        substeps: physics steps per mini-step; PyBullet steps ``dt / substeps`` seconds.
        solver_iterations: PyBullet's constraint-solver iterations per physics step.
        gravity: gravitational acceleration along z in m/s^2.
        lateral_friction: the effective Coulomb coefficient between a foot (or the body) and
            the floor. Bullet multiplies the two bodies' coefficients, so the floor gets 1.0
            and the robot this value.
        spinning_friction: effective torsional friction (m) of a contact about its normal.
        rolling_friction: effective rolling resistance (m) of a contact.
        restitution: bounce of robot-floor impacts (Bullet multiplies both bodies' values:
            the floor gets 1.0, the robot this value).
        contact_erp: fraction of a contact's penetration the solver removes per physics step.
        global_cfm: constraint force mixing (softness) of every contact and joint; 0 is rigid.
        linear_damping: PyBullet's velocity damping of every robot link (its default is 0.04).
        angular_damping: likewise for angular velocity.
        position_gain: gain of the ideal servo (``robot.servo=ideal``): PyBullet's position
            motor, target speed ``position_gain / dt`` times the angle error.
        velocity_gain: PyBullet's velocity gain of the ideal servo.
        alpha1: forward-reward divisor of §V-A, in m; 1e-3 makes the term "mm per mini-step".
        alpha2: weight of the joint-angle cost alpha2 |theta|^2 of §V-A.
        alive_bonus: r_alive of §V-A, paid every mini-step the robot has not fallen.
        max_tilt: |roll| or |pitch| in rad beyond which the robot has fallen.
        min_height: base height in m below which the robot has fallen (lying on its belly).
        settle_steps: mini-steps at reset with the joints held at 0, to start at rest.
        spawn_clearance: gap in m between the longest leg and the floor when spawned.
    """

    dt: float = 1.0 / 240.0
    substeps: int = 20
    solver_iterations: int = 50
    gravity: float = -9.81
    lateral_friction: float = 0.5
    spinning_friction: float = 0.0
    rolling_friction: float = 0.0
    restitution: float = 0.0
    contact_erp: float = 0.2
    global_cfm: float = 0.0
    linear_damping: float = 0.0
    angular_damping: float = 0.0
    position_gain: float = 0.3
    velocity_gain: float = 1.0
    alpha1: float = 1e-3
    alpha2: float = 0.05
    alive_bonus: float = 0.05
    max_tilt: float = 1.0
    min_height: float = 0.02
    settle_steps: int = 24
    spawn_clearance: float = 0.002

    def __post_init__(self) -> None:
        positive = {"dt", "lateral_friction", "position_gain", "alpha1", "max_tilt"}
        positive |= {"substeps", "solver_iterations", "contact_erp"}
        non_negative = {"velocity_gain", "alpha2", "settle_steps", "spawn_clearance", "min_height"}
        non_negative |= {"spinning_friction", "rolling_friction", "restitution", "global_cfm"}
        non_negative |= {"linear_damping", "angular_damping"}
        for f in fields(self):
            value = getattr(self, f.name)
            require_finite(f"SimParams: {f.name}", value)
            if f.name in positive and value <= 0:
                raise ConfigError(f"SimParams: {f.name} = {value!r} must be > 0")
            if f.name in non_negative and value < 0:
                raise ConfigError(f"SimParams: {f.name} = {value!r} must be >= 0")
        for name in ("settle_steps", "substeps", "solver_iterations"):
            if not isinstance(getattr(self, name), int):
                raise ConfigError(
                    f"SimParams: {name} = {getattr(self, name)!r} must be a whole number"
                )
        if self.contact_erp > 1 or self.restitution > 1:
            raise ConfigError(
                f"SimParams: contact_erp = {self.contact_erp!r} and restitution = "
                f"{self.restitution!r} must be at most 1"
            )

    def fallen(self, roll: float, pitch: float, height: float) -> bool:
        """Whether a body at ``roll``/``pitch`` (rad) with its centre ``height`` (m) above the
        floor has fallen: tilted beyond ``max_tilt`` or lower than ``min_height``."""
        return abs(roll) > self.max_tilt or abs(pitch) > self.max_tilt or height < self.min_height

    @property
    def physics_dt(self) -> float:
        """The physics step PyBullet takes, s: ``dt / substeps``."""
        return self.dt / self.substeps
