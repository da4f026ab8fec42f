"""Register the schemas with Hydra's ConfigStore, so config files can extend them, and the
resolvers config files use (``${cart.input_width:mesh}``: the model's input widths).

Each file in ``conf/robot``, ``conf/terrain``, ... lists ``schema`` first in its defaults:
a misspelt key or a wrongly typed value then fails at compose time, naming the key.
"""

from __future__ import annotations

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from cart.config.observation_spec import input_width
from cart.config.schema import (
    CostConfig,
    DataConfig,
    EvalConfig,
    OnnxPolicyConfig,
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
# Further schemas of a group, each extended by the files that list its name first in their
# defaults (conf/controller/onnx_policy.yaml lists onnx_policy_schema).
NAMED_SCHEMAS = {
    ("controller", "onnx_policy_schema"): OnnxPolicyConfig,
}


def register_schemas() -> None:
    cs = ConfigStore.instance()
    for group, node in SCHEMAS.items():
        cs.store(group=group, name="schema", node=node)
    for (group, name), node in NAMED_SCHEMAS.items():
        cs.store(group=group, name=name, node=node)


def register_resolvers() -> None:
    if not OmegaConf.has_resolver("cart.input_width"):
        OmegaConf.register_new_resolver("cart.input_width", input_width)


register_schemas()
register_resolvers()
