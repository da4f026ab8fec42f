from __future__ import annotations

import pytest
from conftest import CONF, compose, compose_walk
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

from cart.config.schema import RobotConfig, TerrainConfig

ROBOTS = sorted(p.stem for p in (CONF / "robot").glob("*.yaml"))
TERRAINS = sorted(p.stem for p in (CONF / "terrain").glob("*.yaml"))


def test_expected_groups_exist():
    assert {"anymal", "go2", "spot", "go2_mjcf", "spot_mjcf"} <= set(ROBOTS)
    assert {"flat", "rough", "boxes", "slope_up", "slope_down", "stairs", "mixed", "snow_grass"} <= set(TERRAINS)


@pytest.mark.parametrize("robot", ROBOTS)
def test_every_robot_composes_to_a_standing_quadruped(robot):
    cfg = compose_walk(f"robot={robot}")
    r = OmegaConf.to_object(cfg.robot)
    assert isinstance(r, RobotConfig) and r.name == robot
    assert 0 < r.h0 < r.thigh_length + r.shank_length  # the nominal stance is reachable with bent knees
    assert r.kp > 0 and r.kv > 0 and r.torque_limit > 0
    assert set(r.knee_sign) == {"FL", "FR", "HL", "HR"} and set(r.knee_sign.values()) <= {-1, 1}


@pytest.mark.parametrize("terrain", TERRAINS)
def test_every_terrain_composes_to_its_schema(terrain):
    cfg = compose_walk(f"terrain={terrain}")
    t = OmegaConf.to_object(cfg.terrain)
    assert isinstance(t, TerrainConfig) and t.name == terrain and t.kinds and t.surfaces


def test_misspelt_key_fails_at_compose_time_naming_it():
    with pytest.raises(ConfigCompositionException, match="kpp"):
        compose_walk("robot.kpp=1")


def test_wrongly_typed_value_fails_at_compose_time():
    with pytest.raises(ConfigCompositionException, match="kp"):
        compose_walk("robot.kp=soft")


def _leaves(node, prefix: str = ""):
    for key, value in node.items():
        if key == "defaults":
            continue
        if isinstance(value, dict) and value:
            yield from _leaves(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


def _schema_default(defaults: dict, dotted: str):
    node = defaults
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return KeyError
        node = node[part]
    return node


def test_yaml_states_only_what_differs_from_its_schema():
    """One source of defaults: the dataclass schemas. A YAML value equal to its schema's
    default is a second copy that would drift."""
    import yaml

    from cart.config.store import NAMED_SCHEMAS, SCHEMAS

    schemas = {**{(group, "schema"): node for group, node in SCHEMAS.items()}, **NAMED_SCHEMAS}
    repeats, checked = [], set()
    for group in SCHEMAS:
        for path in sorted((CONF / group).glob("*.yaml")):
            text = yaml.safe_load(path.read_text()) or {}
            # the schema a file extends is the first entry of its defaults list (else the group's own)
            named = [d for d in text.get("defaults", []) if isinstance(d, str) and (group, d) in schemas]
            key = (group, named[0] if named else "schema")
            checked.add(key)
            defaults = OmegaConf.to_container(OmegaConf.structured(schemas[key]))
            for dotted, value in _leaves(text):
                if _schema_default(defaults, dotted) == value:
                    repeats.append(f"{path.relative_to(CONF)}: {dotted}")
    assert not repeats, "repeats the schema default: " + ", ".join(repeats)
    assert ("controller", "onnx_policy_schema") in checked


def test_a_robot_file_overrides_the_schema_and_merges_the_rest():
    cfg = compose_walk("robot=anymal")
    assert dict(cfg.robot.knee_sign) == {"FL": -1, "FR": -1, "HL": 1, "HR": 1}  # X stance: file + schema
    go2 = compose_walk("robot=go2")
    assert go2.robot.kp == 80.0 and go2.robot.camera.pos == [0.22, 0.0, 0.03]
    assert go2.robot.camera.depth_max == RobotConfig(name="x").camera.depth_max  # from the schema


@pytest.mark.parametrize("entry", ["train", "evaluate", "generate", "walk", "study"])
def test_entry_configs_leave_no_value_missing(entry):
    cfg = compose(entry)
    OmegaConf.to_container(cfg, resolve=False, throw_on_missing=True)  # raises on a ??? value


def test_model_input_widths_follow_the_observation_spec():
    from cart.config.observation_spec import PROPRIO_DIM

    cfg = compose("train", "task.scan_rows=6", "task.scan_cols=5")
    assert cfg.model.mesh.in_dim == 30 and cfg.model.proprio.in_dim == PROPRIO_DIM
    assert cfg.model.visual.in_channels == 4


@pytest.mark.parametrize("name", ["seq_len", "cost_weights"])
def test_wandb_sweeps_match_the_hydra_sweeps(name):
    """sweeps/wandb_NAME.yaml and conf/sweep/NAME.yaml define the same grid."""
    import yaml

    hydra_params = yaml.safe_load((CONF / "sweep" / f"{name}.yaml").read_text())["hydra"]["sweeper"]["params"]
    wandb = yaml.safe_load((CONF.parent / "sweeps" / f"wandb_{name}.yaml").read_text())
    grid = {k: [float(x) for x in str(v).split(",")] for k, v in hydra_params.items()}
    assert {k: [float(x) for x in v["values"]] for k, v in wandb["parameters"].items()} == grid
    assert wandb["program"] == "train.py" and wandb["metric"] == {"name": "val/regret", "goal": "minimize"}
