from __future__ import annotations

import pytest
from conftest import CONF, compose_walk
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

from cart.config.schema import RobotConfig, TerrainConfig

ROBOTS = sorted(p.stem for p in (CONF / "robot").glob("*.yaml"))
TERRAINS = sorted(p.stem for p in (CONF / "terrain").glob("*.yaml"))


def test_expected_groups_exist():
    assert {"anymal", "go2", "spot", "go2_mjcf", "spot_mjcf"} <= set(ROBOTS)
    assert {"flat", "rough", "boxes", "slope_up", "slope_down", "stairs", "mixed", "snow_grass"} <= set(TERRAINS)


@pytest.mark.parametrize("robot", ROBOTS)
def test_every_robot_composes_to_its_schema(robot):
    cfg = compose_walk(f"robot={robot}")
    assert isinstance(OmegaConf.to_object(cfg.robot), RobotConfig)


@pytest.mark.parametrize("terrain", TERRAINS)
def test_every_terrain_composes_to_its_schema(terrain):
    cfg = compose_walk(f"terrain={terrain}")
    assert isinstance(OmegaConf.to_object(cfg.terrain), TerrainConfig)


def test_misspelt_key_fails_at_compose_time_naming_it():
    with pytest.raises(ConfigCompositionException, match="kpp"):
        compose_walk("robot.kpp=1")


def test_wrongly_typed_value_fails_at_compose_time():
    with pytest.raises(ConfigCompositionException, match="kp"):
        compose_walk("robot.kp=soft")
