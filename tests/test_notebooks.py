"""Every analysis notebook executes, with its default parameters, on the committed samples."""

import csv
import statistics
from pathlib import Path

import papermill
import pytest
import scipy.stats
import yaml
from PIL import Image

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
FIGURES = {
    "gaits": ["gaits_contacts", "gaits_learning_curves"],
    "leg_length_table": ["leg_length_table_distance"],
    "morphology_search": ["morphology_search_curves", "morphology_search_bodies"],
    "sensitivity": ["sensitivity_block_means"],
}
"""The figures each notebook saves (``<FIGURE_DIR>/<name>.png``)."""
KEPT_GAITS_SAMPLE = NOTEBOOKS.parent / "samples" / "morphology_search_kept_gaits"
"""The morphology notebook's default input: a multirun whose jobs kept each body's gait."""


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
    job = KEPT_GAITS_SAMPLE / "bo_s0"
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


def _execute_on_its_sample(notebook: str, folder: Path):
    """``notebook`` executed in ``folder`` on its default sample, its figures in folder/figs."""
    return papermill.execute_notebook(
        str(NOTEBOOKS / f"{notebook}.ipynb"),
        str(folder / "out.ipynb"),
        parameters={"FIGURE_DIR": str(folder / "figs")},
        cwd=str(folder),
        kernel_name="python3",
        progress_bar=False,
    )


@pytest.fixture(scope="module")
def morphology_notebook(tmp_path_factory):
    """The morphology notebook executed once on its default sample (the kept-gaits multirun)."""
    return _execute_on_its_sample("morphology_search", tmp_path_factory.mktemp("morphology"))


def test_morphology_notebook_tests_the_kept_gaits_of_the_search_phase(morphology_notebook):
    """On runs that kept gaits, BO's kept-gait distance is t-tested against each baseline: the
    means in the table are those of the search-phase rows of iterations.csv, computed here."""
    (cell,) = [c for c in morphology_notebook.cells if c.source.startswith("def t_tests")]
    rows = [line.split() for line in cell.outputs[-1]["data"]["text/plain"].splitlines()[1:]]
    kept = {row[2]: (float(row[5]), float(row[6])) for row in rows if row[1] == "gait_distance"}
    searched: dict[str, list[float]] = {}
    for config in KEPT_GAITS_SAMPLE.glob("*/.hydra/config.yaml"):
        optimizer = yaml.safe_load(config.read_text())["optimizer"]["name"]
        with (config.parents[1] / "iterations.csv").open() as handle:
            for row in csv.DictReader(handle):
                if row["phase"] == "search":
                    searched.setdefault(optimizer, []).append(float(row["gait_distance"]))
    assert set(kept) == set(searched) - {"bo"} and kept
    for baseline, (mean_bo, mean_baseline) in kept.items():
        assert mean_bo == pytest.approx(statistics.fmean(searched["bo"]), rel=1e-5)
        assert mean_baseline == pytest.approx(statistics.fmean(searched[baseline]), rel=1e-5)


def test_morphology_notebook_pairs_the_optimizers_by_seed(morphology_notebook):
    """The per-seed table's paired p is the two-sided paired t-test of BO's per-seed mean
    search-phase fitness against each baseline's, computed here from iterations.csv by hand."""
    (cell,) = [c for c in morphology_notebook.cells if c.source.startswith("per_seed = ")]
    lines = cell.outputs[-1]["data"]["text/plain"].splitlines()
    header, rows = lines[0].split(), [line.split()[1:] for line in lines[1:]]
    paired = {row[0]: float(row[header.index("p_paired")]) for row in rows}
    means: dict[str, dict[int, float]] = {}
    for config_file in KEPT_GAITS_SAMPLE.glob("*/.hydra/config.yaml"):
        config = yaml.safe_load(config_file.read_text())
        with (config_file.parents[1] / "iterations.csv").open() as handle:
            searched = [r for r in csv.DictReader(handle) if r["phase"] == "search"]
        seed_mean = statistics.fmean(float(r["fitness"]) for r in searched)
        means.setdefault(config["optimizer"]["name"], {})[config["seed"]] = seed_mean
    assert set(paired) == set(means) - {"bo"}
    for baseline, p in paired.items():
        differences = [means["bo"][seed] - means[baseline][seed] for seed in means["bo"]]
        n = len(differences)
        t = statistics.fmean(differences) / (statistics.stdev(differences) / n**0.5)
        assert p == pytest.approx(2 * scipy.stats.t.sf(abs(t), n - 1), rel=1e-3)


def test_morphology_notebook_counts_each_hand_set_body_once_per_seed(morphology_notebook):
    """The probe-budget table: a seed's hand-set bodies are the same in all its jobs, so each
    counts once per seed, a searched body once per job; and each body kept exactly one probe."""
    (cell,) = [c for c in morphology_notebook.cells if c.source.startswith("def load_probes")]
    bodies: dict[str, list[int]] = {}
    kept: dict[str, int] = {}
    for line in cell.outputs[-1]["data"]["text/plain"].splitlines()[2:]:
        fields = line.split()
        if fields[0] in ("first", "later"):
            body, fields = fields[0], fields[1:]
        bodies.setdefault(body, []).append(int(fields[1]))
        kept[body] = kept.get(body, 0) + int(fields[-1])
    configs = [
        yaml.safe_load(path.read_text()) for path in KEPT_GAITS_SAMPLE.glob("*/.hydra/config.yaml")
    ]
    seeds = {config["seed"] for config in configs}
    (hand_set,) = {len(config["initial_morphologies"]) for config in configs}
    later = (hand_set - 1) * len(seeds) + sum(config["iterations"] for config in configs)
    assert {body: set(counts) for body, counts in bodies.items()} == {
        "first": {len(seeds)},
        "later": {later},
    }
    assert kept == {"first": len(seeds), "later": later}


def test_gaits_table_iii_is_the_mean_over_run_folders_not_the_best(tmp_path):
    """Each column of the gaits notebook's Table III is the mean distance over its run folders
    (one per seed), computed here from the sample's gaits.csv files; pi_ind and pi_pop runs
    (told apart by their Hydra override) are separate columns."""
    sample = NOTEBOOKS.parent / "samples" / "gaits"
    expected: dict[str, list[float]] = {}
    for path in sorted(sample.glob("learned_*_s*/gaits.csv")):
        overrides = (path.parent / ".hydra" / "overrides.yaml").read_text()
        network = "pi_pop" if "policy.network=population" in overrides else "pi_ind"
        with path.open() as handle:
            expected.setdefault(f"Ours ({network})", []).extend(
                float(row["distance"]) for row in csv.DictReader(handle)
            )
    assert sorted(expected) == ["Ours (pi_ind)", "Ours (pi_pop)"]
    executed = _execute_on_its_sample("gaits", tmp_path)
    (cell,) = [c for c in executed.cells if c.source.rstrip().endswith("TABLE_III.round(3)")]
    lines = cell.outputs[-1]["data"]["text/plain"].splitlines()
    header = lines[0].replace("Ours (", "Ours_(").split()[1:]
    table = {line.split()[0]: [float(v) for v in line.split()[1:]] for line in lines[1:]}
    for name, distances in expected.items():
        column = header.index(name.replace(" ", "_", 1))
        assert table["distance"][column] == pytest.approx(statistics.mean(distances), abs=1e-3)
        assert table["runs"][column] == len(distances) > 1
