"""The layout: the library works without Hydra, and imports only go down the pipeline."""

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import cpgquad

PACKAGE = Path(cpgquad.__file__).parent

LAYERS = [
    {"errors", "atomic", "json_data", "notebook"},
    {"morphology", "folder_lock"},
    {"urdf", "cpg", "observation"},
    {"envs"},
    {"agents", "rollouts", "optim"},
    {"search"},
    {"gaits"},
    {"coopt", "training", "export", "calibration"},
    {"config"},
    {"apps"},
]
"""The pipeline, bottom up: a unit may import units of lower layers only (and ``cpgquad``,
whose ``__init__`` registers the envs, none)."""
LIBRARY = set().union(*LAYERS[:-2])

PLAIN_PYTHON = textwrap.dedent(
    """
    import importlib.abc, sys

    class Refuse(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in ("hydra", "omegaconf"):
                raise ImportError(f"{name} is blocked: the library must not need it")
            return None

    sys.meta_path.insert(0, Refuse())

    import gymnasium as gym
    import numpy as np

    import cpgquad
    import cpgquad.agents, cpgquad.calibration, cpgquad.coopt, cpgquad.envs, cpgquad.export
    import cpgquad.gaits.experiment
    import cpgquad.rollouts, cpgquad.search, cpgquad.training
    from cpgquad.agents import DualSACConfig
    from cpgquad.search import create_searcher, searchers

    env = gym.make(cpgquad.CPG_ENV_ID, morphology=cpgquad.Morphology(hind_leg_length=1.1),
                   max_episode_steps=4)
    obs, _ = env.reset(seed=0)
    agent = DualSACConfig(net_arch=[8, 8], buffer_size=100, pop_buffer_size=100,
                          learning_starts=2, batch_size=4).build(env, seed=0)
    agent.start_morphology(cpgquad.Morphology())
    agent.learn(6)
    action = agent.predict(obs, deterministic=True, network="population")[0]
    searcher = create_searcher("bo", cpgquad.MorphologyBounds(), seed=0, random_steps=2)
    searcher.begin(0)
    assert len(searcher.ask()) == 2 and action.shape == (4,)
    assert {"bo", "coadapt", "pso", "uniform"} <= set(searchers())
    loaded = [m for m in sys.modules if m.split(".")[0] in ("hydra", "omegaconf")]
    assert not loaded, loaded
    print("plain python ok")
    """
)


def test_library_runs_from_plain_python_with_hydra_and_omegaconf_blocked():
    result = subprocess.run(
        [sys.executable, "-c", PLAIN_PYTHON], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert "plain python ok" in result.stdout


def unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "cpgquad"


def import_edges() -> set[tuple[str, str, str]]:
    """``(unit, imported unit, file)`` for every cpgquad import in the package, at any level."""
    edges = set()
    for path in PACKAGE.rglob("*.py"):
        module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        source = unit(module.removesuffix(".__init__"))
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                if name.split(".")[0] == "cpgquad" and unit(name) != source:
                    edges.add((source, unit(name), str(path.relative_to(PACKAGE))))
    return edges


def test_every_unit_has_a_layer():
    units = {p.stem for p in PACKAGE.glob("*.py")} | {
        p.parent.name for p in PACKAGE.glob("*/__init__.py")
    }
    assert units - {"__init__", "conf"} == set().union(*LAYERS)


def test_imports_only_go_down_the_pipeline():
    layer = {name: depth for depth, names in enumerate(LAYERS) for name in names}
    upward = sorted(
        f"{path}: {source} imports {target}"
        for source, target, path in import_edges()
        if source != "cpgquad" and (target == "cpgquad" or layer[target] >= layer[source])
    )
    assert not upward, upward


def test_only_the_config_layer_and_the_apps_import_hydra():
    users = set()
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            modules = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module]
                if isinstance(node, ast.ImportFrom) and node.module
                else []
            )
            if any(m.split(".")[0] in ("hydra", "omegaconf") for m in modules):
                users.add(path.relative_to(PACKAGE).parts[0])
    assert users == {"config", "apps"}, users
    assert not users & LIBRARY
