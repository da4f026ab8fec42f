"""Register the schemas with Hydra's ConfigStore, so config files can extend them.

Each file in ``conf/robot``, ``conf/terrain``, ... lists ``schema`` first in its defaults:
a misspelt key or a wrongly typed value then fails at compose time, naming the key.
"""

from __future__ import annotations

from hydra.core.config_store import ConfigStore

from cart.config.schema import (
    CostConfig,
    DataConfig,
    EvalConfig,
    PhysicsConfig,
    RobotConfig,
    SurfaceLibrary,
    TaskConfig,
    TerrainConfig,
    TrotConfig,
    TssConfig,
)

SCHEMAS = {
    "robot": RobotConfig,
    "terrain": TerrainConfig,
    "surfaces": SurfaceLibrary,
    "controller": TrotConfig,
    "task": TaskConfig,
    "physics": PhysicsConfig,
    "tss": TssConfig,
    "cost": CostConfig,
    "data": DataConfig,
    "eval": EvalConfig,
}


def register_schemas() -> None:
    cs = ConfigStore.instance()
    for group, node in SCHEMAS.items():
        cs.store(group=group, name="schema", node=node)


register_schemas()
