"""``cpgquad-urdf``: write the URDF of one morphology, e.g.

cpgquad-urdf morphology.hind_leg_length=1.2 out=robots/
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from cpgquad.apps.errors import report_bad_input, report_bad_overrides
from cpgquad.config import register_all, urdf_from_config

register_all()


@report_bad_overrides("cpgquad-urdf")
@hydra.main(version_base="1.3", config_path="../conf", config_name="urdf")
@report_bad_input("cpgquad-urdf")
def main(cfg: DictConfig) -> Path:
    path = urdf_from_config(cfg)
    print(path)
    return path


if __name__ == "__main__":
    main()
