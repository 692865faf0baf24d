"""Every analysis notebook executes, with its default parameters, on the committed samples."""

from pathlib import Path

import papermill
import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


@pytest.mark.parametrize("notebook", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.stem)
def test_notebook_executes_on_the_sample_results(notebook, tmp_path):
    papermill.execute_notebook(
        str(notebook),
        str(tmp_path / notebook.name),
        cwd=str(NOTEBOOKS),
        kernel_name="python3",
        progress_bar=False,
    )


def test_morphology_notebook_reads_a_single_run_folder(tmp_path):
    """Given one job of the sample multirun (not its parent), it reads exactly that job."""
    job = NOTEBOOKS.parent / "samples" / "morphology_search" / "0"
    with (job / "iterations.csv").open() as handle:
        rows = sum(1 for _ in handle) - 1
    executed = papermill.execute_notebook(
        str(NOTEBOOKS / "morphology_search.ipynb"),
        str(tmp_path / "out.ipynb"),
        parameters={"RUN_FOLDER": str(job)},
        cwd=str(NOTEBOOKS),
        kernel_name="python3",
        progress_bar=False,
    )
    (cell,) = [c for c in executed.cells if "load_jobs(Path(RUN_FOLDER))" in c.source]
    table = cell.outputs[0]["data"]["text/plain"].splitlines()
    assert [line.split()[1:] for line in table[2:]] == [["1", str(rows)]]  # seeds, rows
