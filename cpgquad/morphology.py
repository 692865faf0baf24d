"""The body being optimised: six scale factors (xi1..xi6) and the nominal robot they scale."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields

import numpy as np

from cpgquad.errors import ConfigError, require_finite, require_whole

MORPHOLOGY_FIELDS: tuple[str, ...] = (
    "body_width",
    "body_length",
    "front_leg_length",
    "front_leg_radius",
    "hind_leg_length",
    "hind_leg_radius",
)
"""xi1..xi6 in the paper's order (§III-A)."""
XI_COLUMNS = tuple(f"xi{i}" for i in range(1, len(MORPHOLOGY_FIELDS) + 1))
"""The factors' column names in run tables (xi1..xi6, the order of :data:`MORPHOLOGY_FIELDS`)."""

LEG_NAMES = ("FL", "FR", "HL", "HR")
"""The legs in the paper's order i = 1..4 (front left, front right, hind left, hind right)."""

DEFAULT_SCALE_RANGE = (0.8, 1.2)
_N, _NAMES = len(MORPHOLOGY_FIELDS), ", ".join(MORPHOLOGY_FIELDS)


def _check_exact_fields(owner: str, mapping: Mapping) -> None:
    unknown = sorted(set(mapping) - set(MORPHOLOGY_FIELDS))
    missing = [n for n in MORPHOLOGY_FIELDS if n not in mapping]
    if unknown or missing:
        raise ConfigError(
            f"{owner}: unknown fields {unknown} / missing fields {missing}; "
            f"expected exactly: {', '.join(MORPHOLOGY_FIELDS)}"
        )


@dataclass(frozen=True)
class MorphologyBounds:
    """Allowed range of each scale factor; the search space of the morphology optimisers."""

    low: tuple[float, ...] = (DEFAULT_SCALE_RANGE[0],) * _N
    high: tuple[float, ...] = (DEFAULT_SCALE_RANGE[1],) * _N

    def __post_init__(self) -> None:
        for side in ("low", "high"):
            values = tuple(getattr(self, side))
            if len(values) != len(MORPHOLOGY_FIELDS):
                raise ConfigError(
                    f"MorphologyBounds: {side} has {len(values)} values, expected {_N} ({_NAMES})"
                )
            object.__setattr__(
                self,
                side,
                tuple(
                    require_finite(f"MorphologyBounds: {side}[{n}]", v)
                    for n, v in zip(MORPHOLOGY_FIELDS, values, strict=True)
                ),
            )
        for name, lo, hi in zip(MORPHOLOGY_FIELDS, self.low, self.high, strict=True):
            if lo <= 0:
                raise ConfigError(
                    f"MorphologyBounds: {name} lower bound {lo} must be > 0 (a scale factor)"
                )
            if lo > hi:
                raise ConfigError(
                    f"MorphologyBounds: {name} bounds are inverted: low {lo} > high {hi}"
                )

    @classmethod
    def from_mapping(cls, ranges: Mapping[str, Sequence[float]]) -> MorphologyBounds:
        """Bounds from ``{field: [low, high]}``; every field must be given, no others."""
        _check_exact_fields("MorphologyBounds", ranges)
        for name in MORPHOLOGY_FIELDS:
            if len(ranges[name]) != 2:
                raise ConfigError(
                    f"MorphologyBounds: {name} must be [low, high], got {list(ranges[name])}"
                )
        return cls(
            low=tuple(float(ranges[n][0]) for n in MORPHOLOGY_FIELDS),
            high=tuple(float(ranges[n][1]) for n in MORPHOLOGY_FIELDS),
        )

    def as_dict(self) -> dict[str, tuple[float, float]]:
        """``{field: (low, high)}``, e.g. the ``pbounds`` of ``bayes_opt``."""
        return {
            n: (lo, hi) for n, lo, hi in zip(MORPHOLOGY_FIELDS, self.low, self.high, strict=True)
        }

    def sample(self, rng: np.random.Generator) -> Morphology:
        """A morphology drawn uniformly within the bounds."""
        return Morphology.from_array(rng.uniform(self.low, self.high), bounds=self)


@dataclass(frozen=True)
class Morphology:
    """Scale factors xi1..xi6 applied to the nominal robot (:class:`RobotSpec`).

    Fields are in the paper's order; ``to_array`` and ``from_array`` use that order. Values
    are checked against ``bounds`` (0.8-1.2 for each factor unless given): a ``ValueError``
    names the field, the value and the allowed range.
    """

    body_width: float = 1.0
    body_length: float = 1.0
    front_leg_length: float = 1.0
    front_leg_radius: float = 1.0
    hind_leg_length: float = 1.0
    hind_leg_radius: float = 1.0
    bounds: MorphologyBounds = field(default_factory=MorphologyBounds, compare=False, repr=False)

    def __post_init__(self) -> None:
        for n, lo, hi in zip(MORPHOLOGY_FIELDS, self.bounds.low, self.bounds.high, strict=True):
            value = require_finite(f"Morphology: {n}", getattr(self, n))
            if not lo <= value <= hi:
                raise ConfigError(f"Morphology: {n} = {value!r} is outside its bounds [{lo}, {hi}]")
            object.__setattr__(self, n, value)

    @classmethod
    def nominal(cls) -> Morphology:
        """The unscaled robot: every factor 1."""
        return cls()

    @classmethod
    def from_array(
        cls, values: Iterable[float], bounds: MorphologyBounds | None = None
    ) -> Morphology:
        """A morphology from a flat sequence of 6 real numbers in the paper's order (xi1..xi6).

        Nested sequences, strings and booleans are refused (a ``ConfigError`` naming them),
        not flattened or parsed.
        """
        text = isinstance(values, str | bytes)
        items = list(values) if isinstance(values, Iterable) and not text else None
        reals = items is not None and all(
            isinstance(v, numbers.Real) and not isinstance(v, bool | np.bool_) for v in items
        )
        if not reals:
            raise ConfigError(
                f"Morphology: expected {_N} numbers, a flat sequence of reals ({_NAMES}), "
                f"got {values!r}"
            )
        array = np.asarray(items, dtype=np.float64)
        if array.shape[0] != len(MORPHOLOGY_FIELDS):
            raise ConfigError(
                f"Morphology: expected {_N} scale factors ({_NAMES}), "
                f"got {array.shape[0]}: {array.tolist()!r}"
            )
        kwargs = dict(zip(MORPHOLOGY_FIELDS, array.tolist(), strict=True))
        return cls(**kwargs, bounds=bounds or MorphologyBounds())

    @classmethod
    def from_dict(
        cls, values: Mapping[str, float], bounds: MorphologyBounds | None = None
    ) -> Morphology:
        """A morphology from ``{field: value}`` with exactly the six fields."""
        _check_exact_fields("Morphology", values)
        return cls(**{n: values[n] for n in MORPHOLOGY_FIELDS}, bounds=bounds or MorphologyBounds())

    @classmethod
    def coerce(
        cls,
        value: Morphology | Iterable[float] | Mapping[str, float] | None,
        bounds: MorphologyBounds | None = None,
    ) -> Morphology:
        """Accept a Morphology, 6 numbers, a ``{field: value}`` mapping or None (nominal)."""
        if value is None:
            return cls(bounds=bounds or MorphologyBounds())
        if isinstance(value, Morphology):
            return value
        if isinstance(value, Mapping):
            return cls.from_dict(value, bounds=bounds)
        return cls.from_array(value, bounds=bounds)

    def to_array(self) -> np.ndarray:
        """The 6 factors as a float64 array in the paper's order."""
        return np.array([getattr(self, n) for n in MORPHOLOGY_FIELDS], dtype=np.float64)

    def to_dict(self) -> dict[str, float]:
        return {n: float(getattr(self, n)) for n in MORPHOLOGY_FIELDS}


SERVO_MODELS = ("hobby", "ideal")
"""The values of ``RobotSpec.servo``: an MG90S on the firmware, or the paper's ideal motor."""
FOOT_SHAPES = ("flat", "round")
"""The values of ``RobotSpec.foot``: the leg's flat printed end, or a hemispherical cap."""
SERVO_FRAME_PERIOD_US = 20_000
"""50 Hz: the pulse frame analogue hobby servos such as the MG90S expect."""


@dataclass(frozen=True)
class RobotSpec:
    """The nominal robot (ξ = 1) in SI units, and its four MG90S servos.

    Defaults describe a ~130 g robot like the paper's (§III-B): a 110 x 70 x 35 mm body whose
    density is set so body plus board, servos and batteries weigh ~110 g, and four 3D-printed
    PLA legs of 50 mm x 5 mm radius. ``conf/robot/mg90s_pla.yaml`` gives the reasons per value.

    The servo: ``servo`` is the model (:data:`SERVO_MODELS`, see :mod:`cpgquad.envs.servo`),
    ``servo_max_torque`` its stall torque (N m), ``servo_max_velocity`` its no-load speed
    (rad/s), ``servo_lag`` the time constant (s) of its position loop, ``servo_deadband`` the
    error (rad) it ignores, ``servo_frame_period_us`` the period of the firmware's pulses, the
    one number both the simulator and the exported sketch use.

    ``foot`` (:data:`FOOT_SHAPES`) is what touches the floor: ``flat``, the rim of the leg
    cylinder's flat end, or ``round``, a sphere of the leg's radius ending where the flat end
    does (a collision shape only: the leg's mass and inertia are the cylinder's either way).
    """

    body_length: float = 0.110
    body_width: float = 0.070
    body_height: float = 0.035
    body_density: float = 408.0
    leg_length: float = 0.050
    leg_radius: float = 0.005
    leg_density: float = 1240.0
    edge_offset: float = 0.010
    foot: str = "flat"
    servo: str = "hobby"
    servo_max_torque: float = 0.176
    servo_max_velocity: float = 10.47
    servo_lag: float = 0.01
    servo_deadband: float = 0.0079
    servo_frame_period_us: int = SERVO_FRAME_PERIOD_US
    joint_lower: float = -math.pi / 2
    joint_upper: float = math.pi / 2

    def __post_init__(self) -> None:
        for key, allowed in (("servo", SERVO_MODELS), ("foot", FOOT_SHAPES)):
            if getattr(self, key) not in allowed:
                raise ConfigError(
                    f"RobotSpec: {key} = {getattr(self, key)!r}; allowed: {', '.join(allowed)}"
                )
        require_whole("RobotSpec: servo_frame_period_us", self.servo_frame_period_us)
        for f in fields(self):
            if f.name in ("foot", "servo", "servo_frame_period_us"):
                continue
            value = require_finite(f"RobotSpec: {f.name}", getattr(self, f.name))
            if f.name == "servo_deadband" and value < 0:
                raise ConfigError(f"RobotSpec: servo_deadband = {value!r} must be >= 0")
            if f.name not in ("joint_lower", "joint_upper", "servo_deadband") and value <= 0:
                raise ConfigError(
                    f"RobotSpec: {f.name} = {value!r} must be > 0 (a physical size or limit)"
                )
            object.__setattr__(self, f.name, value)
        if self.joint_lower >= self.joint_upper:
            raise ConfigError(
                f"RobotSpec: joint limits are inverted: joint_lower {self.joint_lower} >= "
                f"joint_upper {self.joint_upper}"
            )
        half = min(self.body_length, self.body_width) / 2
        if self.edge_offset >= half:
            raise ConfigError(
                f"RobotSpec: edge_offset = {self.edge_offset} must be smaller than half the "
                "smaller "
                f"body side ({half}) so that the joints sit inside the body"
            )
