"""Experiment tracking of a co-optimisation run: nothing, TensorBoard, or Weights & Biases.

Chosen by the ``logger`` config group. Per outer iteration the tracker gets the iteration row
(xi, fitness, distance, energy, training return, ...) and the best fitness so far. SB3's own
training metrics (``train/pop/*``, ``train/ind/*``) go to ``<run>/tensorboard`` whenever a
tracker wants TensorBoard; W&B syncs them from there. :class:`WandbRun` is also the W&B run of
the other apps (``cpgquad-train``, ...), which upload their results through it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cpgquad.coopt.run_folder import RunFolder
from cpgquad.errors import ConfigError
from cpgquad.morphology import Morphology

LOGGER_KINDS = ("none", "tensorboard", "wandb")


@dataclass
class LoggerConfig:
    """``logger`` group: ``kind`` is none, tensorboard or wandb."""

    kind: str = "none"
    project: str = "cpgquad"  # W&B project
    entity: str | None = None  # W&B entity (team or user); null: the default
    group: str | None = None  # W&B group, e.g. the multirun's name
    mode: str | None = None  # W&B mode; null: $WANDB_MODE, else "offline"

    def __post_init__(self) -> None:
        if self.kind not in LOGGER_KINDS:
            raise ConfigError(
                f"logger.kind = {self.kind!r} is not allowed; choose none, tensorboard or wandb"
            )


def _numbers(row: dict) -> dict[str, float]:
    out = {}
    for key, value in row.items():
        if isinstance(value, bool):
            out[key] = float(value)
        elif isinstance(value, (int, float)) and math.isfinite(value):
            out[key] = value
    return out


class NullTracker:
    """Tracks nothing (``logger=none``)."""

    wants_tensorboard = False

    def __init__(self) -> None:
        self.best = -math.inf

    def log_iteration(self, row: dict, xi_new: Morphology) -> None:
        self.best = max(self.best, float(row["fitness"]))
        self._log(
            {
                **_numbers(row),
                "best_fitness": self.best,
                **{f"next_xi{i + 1}": v for i, v in enumerate(xi_new.to_array())},
            },
            int(row["iteration"]),
        )

    def _log(self, metrics: dict[str, float], step: int) -> None:
        """Send one iteration's metrics; nothing here."""

    def close(self) -> None:
        """Flush and finish."""


class TensorBoardTracker(NullTracker):
    """Per-iteration metrics under ``coopt/*`` in ``<run>/tensorboard/coopt``."""

    wants_tensorboard = True

    def __init__(self, run_dir: Path) -> None:
        super().__init__()
        from torch.utils.tensorboard import SummaryWriter

        self.writer = SummaryWriter(log_dir=str(run_dir / "tensorboard" / "coopt"))

    def _log(self, metrics: dict[str, float], step: int) -> None:
        for key, value in metrics.items():
            self.writer.add_scalar(f"coopt/{key}", value, step)
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()


class WandbRun:
    """One W&B run of one job, in ``<run_dir>/wandb``, syncing ``<run_dir>/tensorboard``.

    Offline unless ``logger.mode`` (else ``$WANDB_MODE``) says otherwise; ``config`` is the job's
    resolved config. ``name`` defaults to the run folder's name, ``group`` to ``logger.group``
    (which wins over the one passed); ``job_type`` (``coopt``, ``train``, ...) names the run's
    artifacts. Start it before any TensorBoard writer opens, so the sync sees every writer.
    """

    def __init__(
        self,
        run_dir: Path,
        config: dict[str, Any],
        logger: LoggerConfig,
        name: str | None = None,
        group: str | None = None,
        job_type: str = "coopt",
    ) -> None:
        import wandb

        self.wandb = wandb
        self.job_type = job_type
        mode = logger.mode or os.environ.get("WANDB_MODE") or "offline"
        self.run = wandb.init(
            project=logger.project,
            entity=logger.entity,
            group=logger.group or group,
            name=name or run_dir.name,
            job_type=job_type,
            dir=str(run_dir),
            mode=mode,
            config=config,
            sync_tensorboard=True,
            reinit="finish_previous",
        )

    def log_files(self, files: Iterable[Path], kind: str = "model") -> None:
        """Upload those of ``files`` that exist as one artifact ``<job_type>-<run id>`` of type
        ``kind`` (nothing if none exists)."""
        present = [path for path in files if path.is_file()]
        if present:
            artifact = self.wandb.Artifact(f"{self.job_type}-{self.run.id}", type=kind)
            for path in present:
                artifact.add_file(str(path))
            self.run.log_artifact(artifact)

    def log_videos(self, files: Iterable[Path]) -> None:
        """Show each video file (GIF) in the run's media panel as ``video/<file stem>``."""
        videos = {f"video/{path.stem}": self.wandb.Video(str(path)) for path in files}
        if videos:
            self.run.log(videos)

    def finish(self) -> None:
        """End the run (without it, the next job of a multirun would reuse this run)."""
        self.run.finish()


class WandbTracker(NullTracker):
    """A co-optimisation's :class:`WandbRun`.

    ``coopt/*`` is plotted against ``coopt/iteration`` (``define_metric``: with TensorBoard
    syncing on, W&B ignores ``step=``); the apps pass the job's overrides as ``name`` and the
    multirun as ``group``. When the run ends, the last checkpoint's model and ``gait.json`` go
    up as one artifact.
    """

    wants_tensorboard = True

    def __init__(
        self,
        run_dir: Path,
        config: dict[str, Any],
        logger: LoggerConfig,
        name: str | None = None,
        group: str | None = None,
    ) -> None:
        super().__init__()
        self.run_dir = run_dir
        self.wandb_run = WandbRun(run_dir, config, logger, name, group, job_type="coopt")
        self.wandb_run.run.define_metric("coopt/iteration")
        self.wandb_run.run.define_metric("coopt/*", step_metric="coopt/iteration")

    def _log(self, metrics: dict[str, float], step: int) -> None:
        self.wandb_run.run.log({f"coopt/{k}": v for k, v in metrics.items()})  # has the iteration

    def close(self) -> None:
        folder = RunFolder(self.run_dir)
        latest = folder.latest_checkpoint()
        self.wandb_run.log_files([folder.gait_json, *([latest[0] / "model.zip"] if latest else [])])
        self.wandb_run.finish()
