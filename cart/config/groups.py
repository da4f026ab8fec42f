"""Load one option of a config group (``conf/<group>/<name>.yaml``) outside composition.

Evaluation switches terrain per scenario inside one run; the option is merged onto its
typed schema exactly as Hydra would, so a bad file fails the same way.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from cart.config.paths import CONF_DIR
from cart.config.store import SCHEMAS
from cart.errors import ConfigError


def group_options(group: str) -> list[str]:
    return sorted(p.stem for p in (Path(CONF_DIR) / group).glob("*.yaml"))


def load_option(group: str, name: str, key: str) -> DictConfig:
    """The composed ``group/name`` node; ``key`` names the setting that asked for it in errors."""
    path = Path(CONF_DIR) / group / f"{name}.yaml"
    if not path.is_file():
        raise ConfigError(f"{key}: unknown {group} {name!r}; allowed: {', '.join(group_options(group))}")
    node = OmegaConf.load(path)
    node.pop("defaults", None)
    return OmegaConf.merge(OmegaConf.structured(SCHEMAS[group]), node)
