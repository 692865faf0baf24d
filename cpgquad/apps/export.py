"""``cpgquad-export``: write a gait as an Arduino sketch, e.g.

cpgquad-export source=runs/best mode=cpg out=arduino
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from cpgquad.apps.errors import report_bad_input, report_bad_overrides
from cpgquad.config import export_from_config, register_all

register_all()


@report_bad_overrides("cpgquad-export")
@hydra.main(version_base="1.3", config_path="../conf", config_name="export")
@report_bad_input("cpgquad-export")
def main(cfg: DictConfig) -> Path:
    sketch = export_from_config(cfg)
    print(sketch)
    return sketch


if __name__ == "__main__":
    main()
