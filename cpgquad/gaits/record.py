"""The ``gait.json`` record: a body, the phases of its gait and the CPG that plays them."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from cpgquad.atomic import atomic_write
from cpgquad.cpg import CPG, CPGParams
from cpgquad.errors import ConfigError
from cpgquad.morphology import LEG_NAMES, Morphology

GAIT_FILE_FORMAT = "cpgquad-gait/1"


def steady_cycle(params: CPGParams, phases: Sequence[float], warmup_cycles: int = 20) -> np.ndarray:
    """One cycle of joint targets, shape (N, 4), after the CPG has settled on ``phases``.

    The CPG starts at rest (zero phases, amplitude and offset) and runs ``warmup_cycles``
    whole cycles first; with the paper's gains the transient is gone after about 0.3 s.
    """
    cpg = CPG.from_params(params)
    for _ in range(warmup_cycles):
        cpg.cycle(phases)
    return cpg.cycle(phases)


@dataclass(frozen=True)
class GaitRecord:
    """What ``gait.json`` holds: a body, the phases of its gait and the CPG that plays them.

    ``joint_targets`` is one steady cycle of the CPG output in radians (shape (N, 4), leg order
    FL, FR, HL, HR), in the simulator's sign convention: a positive angle swings the foot
    forward (+x) on every leg. The hardware export mirrors left and right servos itself.
    """

    morphology: Morphology
    phases: tuple[float, float, float, float]
    cpg: CPGParams = field(default_factory=CPGParams)
    name: str = "gait"
    joint_targets: tuple[tuple[float, ...], ...] = ()
    metrics: Mapping[str, float] = field(default_factory=dict)

    @classmethod
    def create(
        cls,
        morphology: Morphology,
        phases: Sequence[float],
        cpg: CPGParams | None = None,
        name: str = "gait",
        metrics: Mapping[str, float] | None = None,
    ) -> GaitRecord:
        """Build a record and compute its steady cycle of joint targets."""
        params = cpg or CPGParams()
        phase_tuple = tuple(float(p) for p in np.asarray(phases, dtype=float).reshape(-1))
        if len(phase_tuple) != 4 or not all(math.isfinite(p) for p in phase_tuple):
            raise ConfigError(
                f"gait phases must be 4 finite numbers (FL, FR, HL, HR); got {phases!r}"
            )
        targets = steady_cycle(params, phase_tuple)
        return cls(
            morphology=morphology,
            phases=phase_tuple,  # type: ignore[arg-type]
            cpg=params,
            name=name,
            joint_targets=tuple(tuple(float(v) for v in row) for row in targets),
            metrics=dict(metrics or {}),
        )

    def to_dict(self) -> dict:
        return {
            "format": GAIT_FILE_FORMAT,
            "name": self.name,
            "legs": list(LEG_NAMES),
            "morphology": self.morphology.to_dict(),
            "phases": list(self.phases),
            "cpg": asdict(self.cpg),
            "joint_targets": [list(row) for row in self.joint_targets],
            "metrics": dict(self.metrics),
        }

    def save(self, path: str | os.PathLike) -> Path:
        """Write the record as JSON atomically (temporary file, then rename)."""
        return atomic_write(path, json.dumps(self.to_dict(), indent=2))

    @classmethod
    def load(cls, path: str | os.PathLike) -> GaitRecord:
        """Read a ``gait.json``; a missing or malformed file raises ``ConfigError`` naming it.

        Checked: the ``format``, the morphology, 4 finite phases, the CPG constants, and that
        ``joint_targets`` is the cycle those phases and that CPG produce (a file without it
        gets it rebuilt), so a played table is never one the record does not describe.
        """
        path = Path(path)
        try:
            data = json.loads(path.read_text())
            if not isinstance(data, dict):
                raise TypeError("the file holds no JSON object")
            if data.get("format") != GAIT_FILE_FORMAT:
                raise ConfigError(
                    f"gait file {str(path)!r}: format = {data.get('format')!r}; "
                    f"allowed: {GAIT_FILE_FORMAT!r}"
                )
            phases = tuple(float(p) for p in data["phases"])
            if len(phases) != 4 or not all(math.isfinite(p) for p in phases):
                raise ConfigError(
                    f"gait file {str(path)!r}: 'phases' must hold 4 finite numbers, "
                    f"got {data['phases']!r}"
                )
            params = CPGParams(**data["cpg"])
            expected = steady_cycle(params, phases)
            table = data.get("joint_targets")
            if table is not None:
                given = np.asarray(table, dtype=float)
                if given.shape != expected.shape or not np.allclose(given, expected, atol=1e-9):
                    raise ConfigError(
                        f"gait file {str(path)!r}: 'joint_targets' is not the cycle its phases "
                        f"and CPG constants produce (shape {given.shape}, expected "
                        f"{expected.shape}); remove the key to have it rebuilt"
                    )
            record = cls(
                morphology=Morphology.from_dict(data["morphology"]),
                phases=phases,  # type: ignore[arg-type]
                cpg=params,
                name=str(data.get("name", path.stem)),
                joint_targets=tuple(tuple(float(v) for v in row) for row in expected),
                metrics=dict(data.get("metrics", {})),
            )
        except FileNotFoundError:
            raise ConfigError(f"gait file {str(path)!r} does not exist") from None
        except ConfigError as err:
            if str(path) in str(err):
                raise
            raise ConfigError(f"gait file {str(path)!r}: {err}") from None
        except (json.JSONDecodeError, KeyError, TypeError, ValueError, OSError) as err:
            raise ConfigError(
                f"gait file {str(path)!r} is not a valid {GAIT_FILE_FORMAT} file: {err}"
            ) from None
        return record
