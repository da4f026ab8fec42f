"""The visual-texture paradox: seed-varying courses, disguised tiles, per-tile physics, and the
pure analysis of commands per look/feel surface (cart.eval.paradox)."""

from __future__ import annotations

import json
import math
import shlex
import subprocess
import sys
from collections import Counter

import mujoco
import numpy as np
import pytest
from conftest import ROOT, compose, compose_walk, load_benchmark
from omegaconf import OmegaConf, open_dict

from cart.config.schema import PhysicalClass
from cart.data.generation import dataset_spec, spec_hash
from cart.errors import ConfigError
from cart.eval import paradox
from cart.sim.terrain.course import build_course
from cart.tss import build_library


def _course(*overrides: str, difficulty: float = 0.3, seed: int = 0):
    cfg = compose_walk(*overrides)
    return build_course(OmegaConf.to_object(cfg.terrain), difficulty, seed)


def _surfaces(course) -> list[tuple[str, str]]:
    return [(t.visual, t.physical) for t in course.tiles[1:-1]]


@pytest.mark.parametrize("terrain", ["snow_grass", "ice_grass", "grass_ice", "grass_powder",
                                     "powder_grass", "grass_drift", "drift_grass"])
def test_paradox_courses_vary_with_the_seed_and_hold_every_surface_equally(terrain):
    a, b = _course(f"terrain={terrain}", seed=0), _course(f"terrain={terrain}", seed=1)
    for course in (a, b):
        assert set(Counter(_surfaces(course)).values()) == {2}  # shuffle: 6 tiles, 3 surfaces, twice each
        lengths = [t.x1 - t.x0 for t in course.tiles[1:-1]]
        assert all(1.5 - 0.04 <= x <= 2.5 + 0.04 for x in lengths) and len(set(lengths)) > 1
    assert _surfaces(a) != _surfaces(b) or [t.x1 for t in a.tiles] != [t.x1 for t in b.tiles]


def test_paradox_rate_disguises_tiles_and_enters_the_dataset_hash():
    always = _course("terrain=paradox_train", "terrain.paradox_rate=1.0")
    assert all(v != p for v, p in _surfaces(always))  # every tile under another look
    assert {p for _, p in _surfaces(always)} <= {"snow", "grass", "ice", "rubble"}
    never = _course("terrain=paradox_train", "terrain.paradox_rate=0.0")
    assert all(v == p for v, p in _surfaces(never))

    def spec(*overrides: str) -> dict:
        train = compose("train", *overrides)
        return dataset_spec(train, build_library(OmegaConf.to_object(train.tss)))

    assert spec_hash(spec("terrain=paradox_train")) != spec_hash(spec("terrain=paradox_train",
                                                                      "terrain.paradox_rate=0.1"))
    default = spec("terrain=rough")  # options at their defaults stay out: old datasets keep their hashes
    assert "paradox_rate" not in default["terrain"] and "terrain_aware" not in default["controller"]
    assert spec("terrain=stairs")["terrain"]["stairs_tile"] == 2  # the new stairs tile: new hashes


@pytest.mark.parametrize(("terrain", "feel"), [("grass_ice", "ice"), ("grass_powder", "powder"),
                                              ("grass_drift", "drift")])
def test_grass_looking_ice_powder_or_drift_renders_grass_and_has_its_feels_contact(sim_factory, terrain, feel):
    sim = sim_factory(f"terrain={terrain}")
    m, course, cfg = sim.model, sim.world.course, sim.cfg.surfaces
    for i, tile in enumerate(course.tiles):
        geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"tile{i}")
        assert m.geom_friction[geom][0] == pytest.approx(cfg.physical[tile.physical].friction)
        np.testing.assert_allclose(m.geom_solref[geom], cfg.physical[tile.physical].solref)  # softness
        np.testing.assert_allclose(m.geom_solimp[geom], cfg.physical[tile.physical].solimp)
        assert int(m.geom_matid[geom]) == mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, f"visual_{tile.visual}")
    assert ("grass", feel) in _surfaces(course)


def _row(surfaces: list[str], commands: list[tuple[float, float]], **metrics) -> dict:
    return {"surface_profile": surfaces, "alpha_profile": [c[0] for c in commands],
            "dh_profile": [c[1] for c in commands], **metrics}


def test_command_table_and_switch_latency_on_a_hand_example():
    fast, slow = (1.0, 0.04), (0.6, 0.0)
    row = _row(["grass/grass", "grass/grass", "grass/ice", "grass/ice", "grass/ice", "ice/ice", "ice/ice",
                "grass/ice", "grass/ice"],
               [fast, fast, fast, fast, slow, slow, slow, fast, fast])
    table = paradox.command_table([row])
    assert table["grass/grass"]["command"] == [1.0, 0.04] and table["ice/ice"]["command"] == [0.6, 0.0]
    assert table["grass/ice"]["share"] == pytest.approx(4 / 5)
    assert table["ice/ice"]["mean_alpha"] == pytest.approx(0.6)
    reference = paradox.natural_commands(table)
    assert reference == {"grass": (1.0, 0.04), "ice": (0.6, 0.0)}
    latencies = paradox.follow_latencies([row], reference)
    assert latencies[0] == 2.0 and math.isnan(latencies[1])  # switched after 2; the second visit never
    assert paradox.switch_fraction(latencies) == 0.5
    same = {"grass": (1.0, 0.04), "ice": (1.0, 0.04)}  # one command on both classes: nothing to follow
    assert paradox.follow_latencies([row], same) == [] and math.isnan(paradox.switch_fraction([]))
    assert paradox.switch_fraction([3.0]) == 0.0
    # first visit (fast, fast, slow): its third decision holds the feel's; the second visit is too short
    assert paradox.held_shares([row], reference) == [(1.0, 0.0)]
    flicker = _row(["grass/ice"] * 6, [slow, fast, fast, slow, fast, fast])
    assert paradox.held_shares([flicker], reference) == [pytest.approx((0.25, 0.75))]
    assert paradox.follow_latencies([flicker], reference) == [0.0]  # the first hit alone says "switched"
    assert paradox.held_shares([row], same) == []
    # the same measures from the rows alone, as a study and the selection benchmark report them
    switching = paradox.feel_switching([row], dt=0.4)
    assert switching["switch_fraction"] == 0.5 and switching["switch_visits"] == 2
    assert switching["followed_visits"] == 1 and switching["switch_latency_s"] == pytest.approx(0.8)
    assert (switching["held_visits"], switching["feel_share"], switching["look_share"]) == (1, 1.0, 0.0)
    assert switching["natural_commands"] == {"grass": [1.0, 0.04], "ice": [0.6, 0.0]}
    blind = paradox.feel_switching([_row(["grass/grass", "grass/ice", "ice/ice"], [fast, fast, fast])], dt=0.4)
    assert math.isnan(blind["switch_fraction"]) and blind["switch_visits"] == 0 and blind["feel_share"] is None
    m = paradox.method_metrics([{**row, "time": 10.0, "slip": 2.0, "distance": 4.0, "fell": True, "success": False,
                                 "angular_rate_var": 0.3},
                                {**row, "time": 20.0, "slip": 2.0, "distance": 10.0, "fell": False, "success": True,
                                 "angular_rate_var": 0.1}])
    assert m == pytest.approx({"time": 15.0, "slip": 0.15, "slip_per_m": 4.0 / 14.0, "fell": 0.5, "success": 0.5,
                               "angular_rate_var": 0.2})


def test_paired_against_pairs_courses_by_seed_and_times_only_courses_both_crossed():
    def trial(seed, time, slip, success=True, fell=False):
        return {"seed": seed, "time": time, "slip": slip, "success": success, "fell": fell}

    by_method = {"cart": [trial(1, 10.0, 1.0), trial(2, 30.0, 3.0, success=False, fell=True), trial(3, 20.0, 2.0)],
                 "vision_only": [trial(3, 25.0, 4.0), trial(1, 15.0, 2.0), trial(2, 20.0, 2.0)]}
    out = paradox.paired_against(by_method, "cart", "vision_only", np.random.default_rng(0), n_boot=200)
    assert out["courses"] == 3 and out["time_courses"] == 2 and out["falls"] == [1, 0]
    assert out["fall_pairs"] == {"both": 0, "only_a": 1, "only_b": 0, "sign_p": 1.0}
    assert out["time_ratio"] == pytest.approx((10 + 20) / (15 + 25))  # course 2 not crossed by cart: left out
    assert out["slip_ratio"] == pytest.approx((1 + 3 + 2) / (2 + 2 + 4))
    lo, hi = out["time_ratio_ci95"]
    assert lo <= out["time_ratio"] <= hi


def test_paired_replicates_pools_seeds_and_shares_a_seed_free_baseline():
    def trial(seed, time, success=True, fell=False):
        return {"seed": seed, "time": time, "slip": 1.0, "success": success, "fell": fell}

    nominal = [trial(1, 10.0, success=False, fell=True), trial(2, 10.0)]  # driven once, the same for both seeds
    seed0 = [trial(1, 20.0), trial(2, 20.0)]
    seed1 = [trial(1, 30.0, success=False, fell=True), trial(2, 40.0)]
    out = paradox.paired_replicates([(seed0, nominal), (seed1, nominal)], np.random.default_rng(0), n_boot=200)
    assert (out["replicates"], out["courses"], out["time_courses"]) == (2, 4, 2)  # course 2 crossed by all
    assert out["time_ratio"] == pytest.approx((20 + 40) / (10 + 10))
    assert out["falls"] == [1, 2] and out["fall_pairs"] == {"both": 1, "only_a": 0, "only_b": 1, "sign_p": 1.0}
    # course 1: 1 fall of cart's against nominal's 2 (its one run, once per replicate); course 2: none
    assert out["fall_courses"] == {"fewer": 1, "more": 0, "tied": 1, "sign_p": 1.0}
    assert out["fall_ratio"] == pytest.approx(0.5)
    lo, hi = out["fall_ratio_ci95"]
    assert lo <= 0.5 <= hi
    # one replicate is the study's own paired_against
    one = paradox.paired_replicates([(seed0, nominal)], np.random.default_rng(0), n_boot=200)
    alone = paradox.paired_against({"cart": seed0, "nominal": nominal}, "cart", "nominal",
                                   np.random.default_rng(0), n_boot=200)
    assert one == alone and one["replicates"] == 1


def test_course_fall_signs_count_a_course_once_however_many_replicates_pair_on_it():
    nan = float("nan")
    # [course, replicate]: a shared baseline fell on courses 0-2, the method on none of them in
    # either replicate: 6 discordant pairs, but 3 courses
    a = np.array([[0, 0], [0, 0], [0, 0], [1, 0], [1, 1], [0, nan]], dtype=float)
    b = np.array([[1, 1], [1, 1], [1, 1], [0, 0], [1, 1], [1, 0]], dtype=float)
    out = paradox.course_fall_signs(a, b)
    assert out == {"fewer": 4, "more": 1, "tied": 1, "sign_p": pytest.approx(paradox.sign_test(4, 1))}
    pairs = paradox.fall_discordance([bool(x) for x in a[np.isfinite(a)]], [bool(x) for x in b[np.isfinite(a)]])
    assert pairs["only_b"] == 7 and pairs["sign_p"] < out["sign_p"]  # the pairs' test counts shared courses again
    assert paradox.sign_test(4, 1) == pytest.approx(2 * (1 + 5) / 2 ** 5)
    one = paradox.course_fall_signs(a[:, :1], b[:, :1])  # one replicate: McNemar's exact test
    assert one["sign_p"] == paradox.fall_discordance(list(a[:, 0] > 0), list(b[:, 0] > 0))["sign_p"]


def test_tile_fall_pairs_pair_the_kth_visit_to_a_surface_and_keep_lone_visits_apart():
    def trial(seed, surfaces, fell):
        return {"seed": seed, "time": 10.0, "slip": 1.0, "success": not fell, "fell": fell,
                "surface_profile": surfaces}

    course = ["grass/grass", "grass/drift", "grass/drift", "drift/drift", "grass/drift"]
    assert paradox.surface_visits(trial(1, course, True)) == [
        ("grass/grass", 0, False), ("grass/drift", 0, False), ("drift/drift", 0, False), ("grass/drift", 1, True)]
    # course 1: both reach the second grass-looking drift, only cart falls there; course 2: the twin
    # falls on the first drift, so cart's fall on the second one is on a visit the twin never made
    cart = [trial(1, course, True), trial(2, course[:4], True)]
    twin = [trial(1, course, False), trial(2, course[:2], True)]
    by_method = {"cart": cart, "vision_only": twin}
    tiles = paradox.paired_against(by_method, "cart", "vision_only", np.random.default_rng(0), n_boot=50)["tile_falls"]
    assert tiles["drift"] == {"visits": 4, "both": 0, "only_a": 1, "only_b": 1, "sign_p": 1.0,
                              "unpaired_falls": [1, 0]}
    assert tiles["grass"] == {"visits": 2, "both": 0, "only_a": 0, "only_b": 0, "sign_p": 1.0,
                              "unpaired_falls": [0, 0]}
    # rows without profiles (as a trial store's summary) are paired by course alone
    bare = {m: [{k: v for k, v in r.items() if k != "surface_profile"} for r in rows] for m, rows in by_method.items()}
    assert "tile_falls" not in paradox.paired_against(bare, "cart", "vision_only", np.random.default_rng(0), n_boot=50)


def test_fall_anatomy_and_same_run_on_hand_examples():
    def trial(surfaces, alphas, fell, speeds=None):
        row = {"fell": fell, "surface_profile": surfaces, "alpha_profile": alphas, "dh_profile": [0.0] * len(alphas)}
        return row if speeds is None else {**row, "speed_profile": speeds}

    course = ["grass/grass", "drift/drift", "grass/grass", "grass/grass", "grass/grass", "drift/drift", "drift/drift"]
    raised = trial(course, [0.4, 0.4, 0.4, 0.8, 0.6, 0.4, 0.4], True)
    assert paradox.fall_anatomy(raised, before=2) == {
        "surface": "drift/drift", "visit": 1, "into": 2, "alpha": 0.4, "visit_max_alpha": 0.4,
        "carried_max_alpha": 0.8}  # the two decisions before the second drift: 0.8 then 0.6
    assert paradox.fall_anatomy(raised, before=1)["carried_max_alpha"] == 0.6
    assert paradox.fall_anatomy(trial(course[:1], [1.0], True))["carried_max_alpha"] is None  # fell on the start
    assert paradox.fall_anatomy(trial(course, raised["alpha_profile"], False)) is None
    # the other direction of the same seed: the same run until its paradox tile, then not
    mirror = trial([*course[:5], "grass/drift", "grass/drift"], raised["alpha_profile"], True)
    assert not paradox.same_run(raised, mirror) and paradox.common_prefix(raised, mirror) == 5
    assert paradox.same_run(trial(course[:5], [0.4] * 5, True), trial(course[:5], [0.4] * 5, True))
    assert not paradox.same_run(trial(course[:5], [0.4] * 5, True), trial(course[:5], [0.4] * 5, False))
    fast, slow = trial(course[:2], [0.4] * 2, True, [0.1, 0.2]), trial(course[:2], [0.4] * 2, True, [0.1, 0.3])
    assert not paradox.same_run(fast, slow) and paradox.same_run(fast, trial(course[:2], [0.4] * 2, True))


def test_constant_line_is_the_lower_hull_and_falls_above_it_are_read_at_each_methods_time():
    # (time, fall rate): the middle point above the chord is no vertex, a point below it is
    assert paradox.constant_line([(30, 0.0), (10, 1.0), (20, 0.9)]).tolist() == [[10, 1.0], [30, 0.0]]
    assert paradox.constant_line([(30, 0.0), (10, 1.0), (20, 0.2)]).tolist() == [[10, 1.0], [20, 0.2], [30, 0.0]]
    assert paradox.constant_line([(10, 1.0), (10, 0.5), (30, 0.0)]).tolist() == [[10, 0.5], [30, 0.0]]

    def rows(times, falls):
        return [{"seed": k, "time": t, "fell": f} for k, (t, f) in enumerate(zip(times, falls, strict=True))]

    fast = rows([10] * 4, [True] * 4)  # a constant that falls everywhere at 10 s
    slow = rows([30] * 4, [False] * 4)  # one that never falls, at 30 s
    below = rows([20] * 4, [True, False, False, False])  # line: 2 of 4 falls at 20 s; it has 1
    above = rows([20] * 4, [True, True, True, False])
    slowest = rows([40] * 4, [True, False, False, False])  # beyond the line: held to the slow constant's 0 falls
    out = paradox.falls_above_line({"cart": [below, above], "twin": [above], "slowest": [slowest]}, [fast, slow],
                                   np.random.default_rng(0), contrasts=(("cart", "twin"),), n_boot=200)
    assert out["courses"] == 4 and out["line"] == [[10.0, 4.0], [30.0, 0.0]]
    assert out["constants"] == [[10.0, 4], [30.0, 0]]  # each constant's (mean time, falls)
    cart = out["methods"]["cart"]
    assert cart["per_replicate"] == [-1.0, 1.0] and cart["value"] == 0.0 and cart["falls"] == [1, 3]
    assert out["methods"]["twin"]["value"] == 1.0 and out["contrasts"]["cart_minus_twin"]["value"] == -1.0
    assert out["contrasts"]["cart_minus_twin"]["per_replicate"] is None  # two models against one
    assert out["methods"]["slowest"]["value"] == 1.0 and out["methods"]["slowest"]["beyond_line"] == ["slower"]
    assert cart["beyond_line"] == [None, None] and out["methods"]["twin"]["beyond_line"] == [None]
    twins = paradox.falls_above_line({"cart": [below, above], "twin": [above, below]}, [fast, slow],
                                     np.random.default_rng(0), contrasts=(("cart", "twin"),), n_boot=20)
    assert twins["contrasts"]["cart_minus_twin"]["per_replicate"] == [-2.0, 2.0]
    lo, hi = out["methods"]["twin"]["ci95"]
    assert lo <= 1.0 <= hi and lo < hi  # resampling courses moves the twin's falls and the line's


def test_fall_hazard_counts_the_changes_of_command_before_falls_per_feel():
    fell = {"alpha_profile": [0.6, 0.6, 0.8, 0.6], "fell": True,
            "surface_profile": ["grass/grass", "grass/powder", "grass/powder", "grass/powder"]}
    crossed = {"alpha_profile": [0.8, 0.6, 0.6], "fell": False,
               "surface_profile": ["grass/grass", "grass/grass", "grass/powder"]}
    hazard = paradox.fall_hazard([fell, crossed])
    # on powder: 0.6->0.6 twice (once in the crossing, once 3 decisions before the fall: not counted),
    # 0.6->0.8 and 0.8->0.6 once each, both within the last 2 decisions of the fall
    assert hazard["powder"] == {"0.6->0.6": {"decisions": 2, "falls": 0, "rate": 0.0},
                                "0.6->0.8": {"decisions": 1, "falls": 1, "rate": 1.0},
                                "0.8->0.6": {"decisions": 1, "falls": 1, "rate": 1.0}}
    assert hazard["grass"] == {"0.8->0.6": {"decisions": 1, "falls": 0, "rate": 0.0}}  # the first has no change
    assert paradox.fall_hazard([fell], within=1)["powder"]["0.6->0.8"]["falls"] == 0


def test_fall_discordance_counts_courses_and_gives_the_exact_sign_test():
    a = [True] * 15 + [False] * 6 + [True] + [False] * 38  # 15 courses only a fell, 6 only b, 1 both
    b = [False] * 15 + [True] * 6 + [True] + [False] * 38
    out = paradox.fall_discordance(a, b)
    assert (out["both"], out["only_a"], out["only_b"]) == (1, 15, 6)
    # 2 * P(X <= 6), X ~ Binomial(21, 1/2): 2 * 82160 / 2**21 = 0.078
    assert out["sign_p"] == pytest.approx(2 * 82160 / 2 ** 21)
    assert paradox.fall_discordance([True, False], [True, False])["sign_p"] == 1.0  # no discordant course
    assert paradox.fall_discordance([True] * 3, [False] * 3)["sign_p"] == pytest.approx(0.25)


def test_expected_cost_table_and_contrasts_on_a_hand_example():
    library = build_library(OmegaConf.to_object(compose("train").tss))
    constants = paradox.constant_commands(library.sequences)
    assert len(constants) == 12 and (1.0, 0.04) in constants and (0.6, 0.0) in constants
    fast, slow = constants[(1.0, 0.04)], constants[(0.6, 0.0)]

    def costs(cheap: int, gap: float) -> list[float]:
        c = np.full(library.size, 1.0)
        c[fast], c[slow] = 0.5, 0.5
        c[cheap] -= gap
        return c.tolist()

    # fast is a little better most of the time on grass-looking rubble, slow saves a fall once
    trials = [{"surface_profile": ["grass/grass", "grass/rubble", "grass/rubble", "grass/rubble"],
               "candidate_costs": [costs(fast, 0.1), costs(fast, 0.01), costs(fast, 0.01), costs(slow, 2.0 + i)]}
              for i in range(4)]
    trials.append({"surface_profile": ["grass/rubble"], "candidate_costs": [costs(slow, 2.0)]})  # never on grass
    table = paradox.expected_cost_table(trials, library.sequences)
    assert table["grass/grass"]["command"] == [1.0, 0.04] and table["grass/rubble"]["command"] == [0.6, 0.0]
    assert table["grass/rubble"]["decisions"] == 13 and len(table["grass/rubble"]["costs"]) == 12
    assert paradox.command_table([{**t, "alpha_profile": [1.0, 1.0, 1.0, 0.6], "dh_profile": [0.04, 0.04, 0.04, 0.0]}
                                  for t in trials[:4]])["grass/rubble"]["command"] == [1.0, 0.04]  # the mode misses it
    (contrast,) = paradox.best_command_contrasts(trials, library.sequences, table, np.random.default_rng(0))
    assert contrast["surfaces"] == ["grass/grass", "grass/rubble"]
    lo, hi = contrast["ci95"]["grass/rubble"]
    assert hi < 0  # slow beats fast there beyond the trials' spread
    assert contrast["ci95"]["grass/grass"] == pytest.approx([-0.1, -0.1])


def test_hidden_relief_is_felt_but_not_seen(sim_factory):
    sim = sim_factory("terrain=grass_rubble")
    m, course = sim.model, sim.world.course
    kinds = {(t.visual, t.physical) for t in course.tiles[1:-1]}
    assert kinds == {("grass", "grass"), ("rubble", "rubble"), ("grass", "rubble")}
    relief = sim.cfg.surfaces.physical.rubble.relief
    for i, tile in enumerate(course.tiles):
        cols = slice(tile.col0, tile.col1 + 1)
        seen, felt = np.ptp(course.heights[:, cols]), np.ptp(course.ground[:, cols])
        geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"tile{i}")
        look = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"tile{i}_look")
        field = m.geom_dataid[geom]
        hfield = m.hfield_data[m.hfield_adr[field]:m.hfield_adr[field] + m.hfield_nrow[field] * m.hfield_ncol[field]]
        assert m.geom_conaffinity[geom] == 1  # the touched ground of every tile is in contact
        if tile.physical == "rubble":
            assert relief <= felt <= 2 * relief and np.ptp(hfield) > 0.5  # the stones are in the touched ground
        if (tile.visual, tile.physical) == ("grass", "rubble"):
            assert seen == 0 and look >= 0  # flat to the camera and the height scan
            assert m.geom_group[geom] == 3 and m.geom_contype[look] == m.geom_conaffinity[look] == 0
            assert int(m.geom_matid[look]) == mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, "visual_grass")
            x = 0.5 * (tile.x0 + tile.x1)
            ys = np.linspace(-0.3, 0.3, 7)
            assert np.ptp(course.height_at(np.full(7, x), ys)) == 0 and np.ptp(course.ground_at(np.full(7, x), ys)) > 0
        else:
            assert look == -1 and m.geom_group[geom] == 0 and seen == pytest.approx(felt)  # true rubble shows it


def test_hidden_relief_renders_like_flat_ground(sim_factory):
    """Over grass-looking rubble the camera sees the same depth as over the same course without
    stones; over true rubble, where the stones are shown, it does not."""
    def depth(relief: float, surface: tuple[str, str]) -> np.ndarray:
        sim = sim_factory("terrain=grass_rubble", f"surfaces.physical.rubble.relief={relief}")
        tile = next(t for t in sim.world.course.tiles if (t.visual, t.physical) == surface)
        with mujoco.Renderer(sim.model, 48, 64) as renderer:
            cam = mujoco.MjvCamera()
            cam.lookat[:] = [0.5 * (tile.x0 + tile.x1), 0.0, 0.0]
            cam.distance, cam.elevation, cam.azimuth = 0.6, -89.0, 90.0
            renderer.enable_depth_rendering()
            renderer.update_scene(sim.data, camera=cam)
            return renderer.render().copy()

    np.testing.assert_allclose(depth(0.1, ("grass", "rubble")), depth(0.0, ("grass", "rubble")), atol=1e-5)
    assert np.abs(depth(0.1, ("rubble", "rubble")) - depth(0.0, ("rubble", "rubble"))).max() > 0.02


def test_relief_out_of_range_is_one_clear_error(sim_factory):
    with pytest.raises(Exception, match=r"surfaces.physical.rubble.relief=0.5: must be in \[0, 0.2\]"):
        sim_factory("terrain=grass_rubble", "surfaces.physical.rubble.relief=0.5")


def test_dataset_hash_holds_only_the_surfaces_the_course_uses():
    def spec(*overrides: str) -> dict:
        train = compose("train", *overrides)
        return dataset_spec(train, build_library(OmegaConf.to_object(train.tss)))

    rough = spec("terrain=rough")
    assert set(rough["surfaces"]["physical"]) == {"concrete"} | {p.physical for p in compose("train").terrain.surfaces}
    assert all("relief" not in v for v in rough["surfaces"]["physical"].values())  # unset: out of the hash
    more = compose("train", "terrain=rough")
    with open_dict(more):
        more.surfaces.physical["lava"] = PhysicalClass(friction=0.3)  # a class the course does not use
    assert spec_hash(dataset_spec(more, build_library(OmegaConf.to_object(more.tss)))) == spec_hash(rough)
    assert spec("terrain=grass_rubble")["surfaces"]["physical"]["rubble"]["relief"] == 0.1
    assert spec_hash(spec("terrain=grass_rubble")) != spec_hash(spec("terrain=grass_rubble",
                                                                      "surfaces.physical.rubble.relief=0.12"))


def test_feel_following_places_the_paradox_mean_between_the_look_and_the_feel():
    def row(alpha: float, dh: float) -> dict:
        return {"mean_alpha": alpha, "mean_dh": dh}

    table = {"grass/grass": row(1.0, 0.04), "rubble/rubble": row(0.8, 0.0), "grass/rubble": row(0.85, 0.01),
             "snow/snow": row(1.0, 0.04), "snow/grass": row(0.7, 0.0)}
    following = paradox.feel_following(table, alpha_span=0.6, dh_span=0.08)
    assert following["grass/rubble"] == pytest.approx(0.75, abs=0.01)  # most of the way to rubble's command
    assert following["snow/grass"] is None  # true snow and true grass commanded alike: nothing to follow
    # a velocity-only library (the Go2's tss.dhs=[0.0]): the dh axis has no span and counts for nothing
    velocity_only = {"grass/grass": row(0.68, 0.0), "powder/powder": row(0.61, 0.0), "grass/powder": row(0.61, 0.0)}
    assert paradox.feel_following(velocity_only, alpha_span=0.6, dh_span=0.0)["grass/powder"] == pytest.approx(1.0)


def test_paradox_benchmark_pools_the_courses():
    bench = load_benchmark("paradox")

    def course(grass_decisions: int, best: list, fraction: float | None, visits: int, following: float) -> dict:
        row = {"command": best, "decisions": grass_decisions}
        return {"oracle_table": {"grass/grass": row}, "oracle_expected_cost_table": {"grass/grass": row},
                "best_command_contrasts": [{"surfaces": ["grass/grass", "grass/rubble"]}],
                "switch_fraction": fraction, "switch_visits": visits, "feel_following": {"cart": {"x/y": following}},
                "feel_share": following, "held_visits": visits,
                "methods": {"cart": {"time": 10.0 * visits, "fell": 0.5}},
                "applied_rules": {"cart": {"max_alpha_step": 0.2}},
                "fall_hazard": {"cart": {"grass": {"1->1": {"decisions": visits, "falls": 0, "rate": 0.0}}}}}

    pooled = bench.pooled({"a": course(10, [1.0, 0.04], 1.0, 1, 0.2), "b": course(30, [0.6, 0.0], 0.5, 3, 0.9)})
    assert pooled["oracle_best_commands"] == {"grass/grass": [0.6, 0.0]}  # the course with more decisions there
    assert pooled["switch_fraction"] == pytest.approx((1.0 * 1 + 0.5 * 3) / 4)  # weighted by visits
    assert pooled["feel_share"] == pytest.approx((0.2 * 1 + 0.9 * 3) / 4) and pooled["look_share"] is None
    assert len(pooled["best_command_contrasts"]) == 2 and pooled["feel_following"]["cart"] == {"x/y": 0.9}
    assert pooled["methods"]["cart"] == {"time": 20.0, "fell": 0.5}
    assert pooled["applied_rules"] == {"cart": {"max_alpha_step": 0.2}}  # every course runs the same rules
    assert pooled["fall_hazard"]["b"]["cart"]["grass"]["1->1"]["decisions"] == 3  # per course, as it was driven


def test_paradox_benchmark_reads_look_onlys_table_from_a_result_file(tmp_path, monkeypatch):
    bench = load_benchmark("paradox")
    monkeypatch.setattr(bench, "RESULTS", tmp_path)
    best = {"grass/grass": [0.8, 0.0], "ice/ice": [0.6, 0.0], "grass/ice": [0.6, 0.0], "concrete/concrete": [1.0, 0.04]}
    (tmp_path / "validation.json").write_text(json.dumps({"oracle_best_commands": best}))
    # natural surfaces only (a paradox surface's best is what look_only must not know)
    assert bench.look_table("validation") == "eval.look_commands={concrete:[1.0,0.04],grass:[0.8,0.0],ice:[0.6,0.0]}"
    (tmp_path / "no_oracle.json").write_text(json.dumps({"oracle_best_commands": {"grass/ice": [0.6, 0.0]}}))
    for stem, message in (("missing", "no file"), ("no_oracle", "no oracle_best_commands on a natural surface"),
                          ("a/b", "a file stem")):
        with pytest.raises(ConfigError, match=message):
            bench.look_table(stem)


def test_paradox_benchmark_refuses_a_result_path_or_an_unknown_course_in_one_line():
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "paradox.py"), "result=../elsewhere"],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode != 0
    assert run.stderr.strip().splitlines()[-1].startswith("error: result='../elsewhere'")
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "paradox.py"), "courses=grass_ice,rough"],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode != 0 and "error: courses: 'rough' is not a paradox course" in run.stderr
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "paradox.py"), "courses=grass_ice,snow_grass",
                          "hydra.run.dir=/nonexistent/study"], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode != 0 and "error: hydra.run.dir: one directory per course" in run.stderr


def test_constant_commands_benchmark_refuses_a_malformed_scenario_in_one_line():
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "constant_commands.py"), "--scenarios",
                          "grass_ice:grass"], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode != 0
    assert run.stderr.strip().splitlines()[-1] == ("error: --scenarios: 'grass_ice:grass' is not course:look/feel "
                                                   "(e.g. grass_ice:grass/ice)")


def test_each_paradox_study_gets_a_run_directory_of_its_own(tmp_path):
    bench = load_benchmark("paradox")
    first = bench.study_command("paradox_a", "grass_powder", ["study.compare_trials=1"], tmp_path / "a.json")
    second = bench.study_command("paradox_b", "grass_powder", ["study.compare_trials=1"], tmp_path / "b.json")
    dirs = [next(a for a in cmd if a.startswith("hydra.run.dir=")) for cmd in (first, second)]
    assert dirs[0] != dirs[1] and dirs[0].endswith("_paradox_a_grass_powder")  # same second, other directory
    assert "terrain=grass_powder" in first and first[-1] == f"study.results_json={tmp_path / 'a.json'}"
    mine = bench.study_command("p", "powder_grass", ["hydra.run.dir=/x"], tmp_path / "c.json")
    assert [a for a in mine if a.startswith("hydra.run.dir=")] == ["hydra.run.dir=/x"]  # the user's wins


def test_paradox_benchmark_writes_a_command_a_shell_runs_as_given():
    """A look table's braces and commas must reach Hydra as one word, not be expanded by the shell."""
    command_line = load_benchmark("command_line")
    argv = ["courses=grass_drift", "eval.look_commands={grass:[1.0,0.0],drift:[0.4,0.0]}", "study.methods=[cart]"]
    line = command_line.rerun_command(str(load_benchmark("paradox").__file__), argv)
    assert shlex.split(line) == ["python", "benchmarks/paradox.py", *argv]
    assert "'eval.look_commands={grass:[1.0,0.0],drift:[0.4,0.0]}'" in line
