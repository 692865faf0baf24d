"""``cpgquad-calibrate``: fit uncertain model parameters to a real robot's gait speeds, e.g.

cpgquad-calibrate
cpgquad-calibrate target=my_robot.yaml trials=100

What the run folder receives: :mod:`cpgquad.calibration.fit`. The fit is then a robot config:
``cpgquad-gaits --config-dir <run folder> calibrated=fit``.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from cpgquad.apps import output_dir
from cpgquad.apps.errors import report_bad_input, report_bad_overrides
from cpgquad.calibration import CALIBRATED
from cpgquad.config import make_calibration, register_all

register_all()


@report_bad_overrides("cpgquad-calibrate")
@hydra.main(version_base="1.3", config_path="../conf", config_name="calibrate")
@report_bad_input("cpgquad-calibrate")
def main(cfg: DictConfig) -> Path:
    run_dir = output_dir()
    calibration = make_calibration(cfg)
    result = calibration.run(run_dir)
    for m, a, b in zip(
        calibration.target.measurements, result.start_simulated, result.simulated, strict=True
    ):
        print(
            f"{m.label:>32}: measured {m.speed:6.2f}, start {a.speed:6.2f}, fit {b.speed:6.2f} cm/s"
        )
    fitted = ", ".join(f"{k} = {v:.4g}" for k, v in result.values.items())
    print(f"loss {result.start_loss:.4g} -> {result.loss:.4g}: {fitted}")
    print(f"use it: --config-dir {run_dir} calibrated=fit  ({run_dir / CALIBRATED})")
    return run_dir


if __name__ == "__main__":
    main()
