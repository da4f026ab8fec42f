"""Where the Hydra configs live: ``conf/`` at the repository root (an editable install)."""

from pathlib import Path

CONF_DIR = str(Path(__file__).resolve().parents[2] / "conf")
