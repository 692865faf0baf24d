"""Every analysis notebook executes, with its default parameters, on the committed samples."""

from pathlib import Path

import papermill
import pytest
from PIL import Image

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
FIGURES = {
    "gaits": ["gaits_contacts", "gaits_learning_curves"],
    "leg_length_table": ["leg_length_table_distance"],
    "morphology_search": ["morphology_search_curves", "morphology_search_bodies"],
    "sensitivity": ["sensitivity_block_means"],
}
"""The figures each notebook saves (``<FIGURE_DIR>/<name>.png``)."""


def test_every_notebook_lists_its_figures():
    assert sorted(p.stem for p in NOTEBOOKS.glob("*.ipynb")) == sorted(FIGURES)


@pytest.mark.parametrize("notebook", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.stem)
def test_notebook_executes_on_the_sample_results(notebook, tmp_path):
    """Run from elsewhere (papermill's cwd is not the notebooks/ folder), the default paths
    still find the samples, and the figures land in figures/ beside the executed notebook."""
    papermill.execute_notebook(
        str(notebook),
        str(tmp_path / notebook.name),
        cwd=str(tmp_path),
        kernel_name="python3",
        progress_bar=False,
    )
    for name in FIGURES[notebook.stem]:
        with Image.open(tmp_path / "figures" / f"{name}.png") as figure:
            assert figure.format == "PNG" and min(figure.size) > 100, name
    assert not (NOTEBOOKS / "figures").exists()


def test_morphology_notebook_reads_a_single_run_folder(tmp_path):
    """Given one job of the sample multirun (not its parent), it reads exactly that job; a given
    path is a shell path (relative to papermill's cwd), FIGURE_DIR where the figures go."""
    job = NOTEBOOKS.parent / "samples" / "morphology_search" / "0"
    with (job / "iterations.csv").open() as handle:
        rows = sum(1 for _ in handle) - 1
    executed = papermill.execute_notebook(
        str(NOTEBOOKS / "morphology_search.ipynb"),
        str(tmp_path / "out.ipynb"),
        parameters={"RUN_FOLDER": job.name, "FIGURE_DIR": str(tmp_path / "figs")},
        cwd=str(job.parent),
        kernel_name="python3",
        progress_bar=False,
    )
    (cell,) = [c for c in executed.cells if "load_jobs(Path(RUN_FOLDER))" in c.source]
    table = cell.outputs[0]["data"]["text/plain"].splitlines()
    assert [line.split()[1:] for line in table[2:]] == [["1", str(rows)]]  # seeds, rows
    assert sorted(p.stem for p in (tmp_path / "figs").iterdir()) == sorted(
        FIGURES["morphology_search"]
    )
