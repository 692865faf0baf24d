"""What ``cpgquad-coopt`` prints: one line per outer iteration, and a summary at the end."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from cpgquad.morphology import MORPHOLOGY_FIELDS, XI_COLUMNS, Morphology


def _fmt_xi(values: Iterable[float]) -> str:
    return "(" + " ".join(f"{float(v):.2f}" for v in values) + ")"


def _fmt_time(seconds: float) -> str:
    minutes, sec = divmod(int(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{sec:02d}"


def progress_line(
    row: dict, rows: list[dict], xi_new: Morphology, total: int, elapsed: float, done_here: int
) -> str:
    """Iteration ``row`` (0-based, as ``iterations.csv`` and the checkpoint folders; then how
    many of ``total`` are done), the best fitness of ``rows`` so far, the next body, and the
    time: elapsed in the run and ETA from ``done_here`` iterations in ``elapsed`` s."""
    best = max(float(r["fitness"]) for r in rows)
    eta = elapsed / done_here * (total - len(rows))
    return (
        f"iteration {row['iteration']:>3} ({row['iteration'] + 1}/{total}) [{row['phase']:<6}] "
        f"xi={_fmt_xi(row[c] for c in XI_COLUMNS)} fitness={row['fitness']:8.2f} "
        f"best={best:8.2f} | next xi={_fmt_xi(xi_new.to_array())} | "
        f"elapsed {_fmt_time(float(row['wall_time']))} ETA {_fmt_time(eta)}"
    )


def summary_lines(rows: list[dict], run_dir: Path, cpg_choice: str | None) -> list[str]:
    """What ``cpgquad-coopt`` prints when it ends: the best body of ``rows`` with its fitness,
    the run folder, and the commands that take the result further.

    ``cpg_choice`` is the run's ``cpg`` config (``mg90s``, ``paper``, ...): only a gait
    recorded with ``cpg=mg90s`` passes ``cpgquad-export``'s servo-speed check by default.
    """
    best = max(rows, key=lambda r: float(r["fitness"]))
    body = " ".join(
        f"morphology.{name}={float(best[column]):.4g}"
        for name, column in zip(MORPHOLOGY_FIELDS, XI_COLUMNS, strict=True)
    )
    cpg = f"cpg={cpg_choice} " if cpg_choice else ""
    export_note = "" if cpg_choice == "mg90s" else "  (refused unless the run used cpg=mg90s)"
    commands = [
        ("gait study of the best body", f"cpgquad-gaits mode=pso {cpg}{body}"),
        ("Arduino sketch of its gait", f"cpgquad-export source={run_dir} out=arduino{export_note}"),
        (
            "analysis notebook",
            f"papermill notebooks/morphology_search.ipynb {run_dir / 'morphology_search.ipynb'} "
            f"-p RUN_FOLDER {run_dir}",
        ),
        ("searched bodies (dashboard)", f"optuna-dashboard {run_dir / 'optuna.journal'}"),
    ]
    if (run_dir / "tensorboard").is_dir():
        commands.append(("training curves", f"tensorboard --logdir {run_dir / 'tensorboard'}"))
    if (run_dir / "wandb").is_dir():
        commands.append(("W&B run (offline)", f"wandb sync {run_dir / 'wandb'}/offline-run-*"))
    return [
        f"done: {len(rows)} iterations in {_fmt_time(float(rows[-1]['wall_time']))}",
        f"best body: iteration {best['iteration']}, xi={_fmt_xi(best[c] for c in XI_COLUMNS)}, "
        f"fitness {float(best['fitness']):.2f}, distance {float(best['distance']):+.3f} m",
        f"run folder: {run_dir} (gait.json: the best body and its learned gait)",
        "next:",
        *(f"  {label + ':':<30}{command}" for label, command in commands),
    ]
