"""Robotics logs: trials recorded to MCAP (ROS 2) and Rerun, reopened with each library's own
reader; CART replayed over a recorded log makes the live run's decisions; bad logs are one line."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, SMALL, compose, last_json, load_benchmark
from omegaconf import OmegaConf

from cart.config.observation_spec import scan_grid
from cart.errors import ConfigError
from cart.eval import paradox
from cart.eval.checkpoints import load_checkpoint
from cart.eval.closed_loop import run_trial
from cart.eval.eval_config import course_seeds
from cart.eval.policies import CartPolicy, FixedCommand
from cart.eval.replay import ScanGeometry, load_streams, matches_live, replay
from cart.logs import check_record
from cart.logs import ros2_messages as ros
from cart.logs.log_observations import base_pose, depth_points_world, scan_from_cloud, scan_from_depth
from cart.logs.mcap_log import LogError, log_topics, read_messages
from cart.logs.motion_trace import motion_stats, read_motion
from cart.logs.topic_map import TopicMap
from cart.logs.trial_log import TOPICS
from cart.tss import build_library

pytest.importorskip("mcap_ros2")
pytest.importorskip("rerun")

DECISIONS = 4
WARMUP = 1
TICKS = 20  # per 0.4 s decision at 50 Hz
METRICS = ("fell", "success", "time", "distance", "angular_rate_var", "slip", "cost", "alpha_profile", "dh_profile")


def world(ckpt: Path, *extra: str):
    # flat tiles: the depth-scan test compares cells seen by the camera with the true scan
    return compose("evaluate", *SMALL[:3], "robot=anymal", "terrain=snow_grass", "terrain.kinds=[flat]",
                   f"ckpt={ckpt}", *extra)


def cart_trial(cfg, record_to: Path | None = None, seed: int = 5) -> dict:
    library = build_library(OmegaConf.to_object(cfg.tss))
    policy = CartPolicy(load_checkpoint(cfg.ckpt, cfg))
    return run_trial(cfg, library, policy, course_seeds(seed, 0.3), DECISIONS, warmup=WARMUP, record_to=record_to)


@pytest.fixture(scope="module")
def recorded(trained_checkpoint, tmp_path_factory) -> dict:
    """One CART trial three times: unrecorded, to MCAP and to Rerun."""
    tmp = tmp_path_factory.mktemp("recorded")
    cfg = world(trained_checkpoint)
    return {"cfg": cfg, "plain": cart_trial(cfg), "mcap": cart_trial(cfg, tmp / "trial.mcap"),
            "rerun": cart_trial(cfg, tmp / "trial.rrd")}


def test_recording_never_changes_a_trial(recorded):
    for kind in ("mcap", "rerun"):
        assert {k: recorded[kind][k] for k in METRICS} == {k: recorded["plain"][k] for k in METRICS}, kind
        assert Path(recorded[kind]["recording"]).is_file()
        assert not list(Path(recorded[kind]["recording"]).parent.glob("*.partial"))


def test_the_mcap_log_holds_ros2_topics_and_counts(recorded):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    row, path = recorded["mcap"], Path(recorded["mcap"]["recording"])
    ticks = (WARMUP + row["decisions"]) * TICKS
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {ch.topic: summary.schemas[ch.schema_id].name for ch in summary.channels.values()}
        counts = {summary.channels[c].topic: n for c, n in summary.statistics.channel_message_counts.items()}
        decoded = {}
        for _, channel, _, msg in reader.iter_decoded_messages():
            decoded.setdefault(channel.topic, []).append(msg)
    assert schemas[TOPICS["camera_rgb"]] == "sensor_msgs/msg/Image"
    assert schemas[TOPICS["camera_info"]] == "sensor_msgs/msg/CameraInfo"
    assert schemas[TOPICS["joint_states"]] == "sensor_msgs/msg/JointState"
    assert schemas[TOPICS["imu"]] == "sensor_msgs/msg/Imu"
    assert schemas[TOPICS["odometry"]] == "nav_msgs/msg/Odometry"
    assert schemas[TOPICS["command"]] == "geometry_msgs/msg/TwistStamped"
    assert schemas[TOPICS["height_scan"]] == "sensor_msgs/msg/PointCloud2"
    assert schemas[TOPICS["tf_static"]] == "tf2_msgs/msg/TFMessage"
    assert schemas[TOPICS["decision"]] == "cart_msgs/msg/Decision"
    for role in ("joint_states", "imu", "odometry", "command", "body_height", "foot_contacts", "tf"):
        assert counts[TOPICS[role]] == ticks, role
    for role in ("camera_rgb", "camera_depth", "camera_info", "height_scan", "decision", "decision_cost", "surface"):
        assert counts[TOPICS[role]] == row["decisions"], role
    rgb, depth = decoded[TOPICS["camera_rgb"]][0], decoded[TOPICS["camera_depth"]][0]
    assert (rgb.encoding, rgb.height, rgb.width, len(rgb.data)) == ("rgb8", 24, 32, 24 * 32 * 3)
    assert (depth.encoding, len(depth.data)) == ("32FC1", 24 * 32 * 4)
    assert len(decoded[TOPICS["joint_states"]][0].name) == 12
    assert len(decoded[TOPICS["height_scan"]][0].data) == 128 * 24
    # the decisions are the trial's own commands, stamped in sim time at 0.4 s steps
    decisions = decoded[TOPICS["decision"]]
    assert [d.alpha for d in decisions] == pytest.approx(row["alpha_profile"])
    stamps = [ros.stamp_ns(d.header) * 1e-9 for d in decisions]
    assert stamps == pytest.approx([0.4 * (WARMUP + i) for i in range(len(decisions))], abs=1e-6)
    assert all(len(d.scores) == len(d.candidate_alpha) for d in decisions)


def test_the_rerun_recording_holds_its_entities(recorded):
    from rerun.chunk import RrdReader

    row = recorded["rerun"]
    rows: dict[str, int] = {}
    for chunk in RrdReader(row["recording"]).store().stream().to_chunks():
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    ticks = (WARMUP + row["decisions"]) * TICKS
    for entity in ("/decision/scores", "/decision/chosen", "/world/robot/camera/rgb", "/camera/depth",
                   "/world/scan", "/decision/log", "/plots/decision_cost/cost"):
        assert rows[entity] == row["decisions"], entity
    for entity in ("/world/robot", "/world/robot/feet", "/plots/angular_rate/roll", "/plots/foot_slip"):
        assert rows[entity] == ticks, entity
    assert rows["/world/terrain"] == 1 and rows["/world/tiles"] == 1


def test_replay_of_a_recorded_trial_makes_the_live_decisions(recorded, trained_checkpoint, tmp_path):
    row = recorded["mcap"]
    out = last_json(subprocess.run(
        [sys.executable, "-m", "cart.replay", f"log={row['recording']}", f"ckpt={trained_checkpoint}", *SMALL[:3],
         "robot=anymal", "terrain=snow_grass", f"hydra.run.dir={tmp_path / 'replay'}"],
        cwd=ROOT, capture_output=True, text=True, timeout=600))
    assert out["matches_live"] == 1.0
    assert out["max_score_difference"] < 1e-5
    assert out["decisions"] >= row["decisions"]
    assert (tmp_path / "replay" / "decisions.csv").is_file()
    contexts = np.load(tmp_path / "replay" / "contexts.npy")
    assert contexts.shape == (out["decisions"], 512)


def test_replay_with_a_scan_from_depth_is_close_to_the_recorded_scan(recorded):
    """On the flat snow/grass course the camera sees the ground ahead: seen cells within 2 cm."""
    cfg = recorded["cfg"]
    t = cfg.task
    grid = scan_grid(t.scan_rows, t.scan_cols, t.scan_length, t.scan_width, t.scan_behind)
    streams = load_streams(Path(recorded["mcap"]["recording"]), TopicMap(), scan_from_depth=True)
    cloud_streams = load_streams(Path(recorded["mcap"]["recording"]), TopicMap(), scan_from_depth=False)
    tf = streams["tf_static"].messages[0].transforms[0].transform
    cam_t = np.array([tf.translation.x, tf.translation.y, tf.translation.z])
    cam_r = ros.quat_to_matrix(ros.quat_wxyz(tf.rotation))
    for i, time in enumerate(streams["camera_depth"].times):
        position, rotation = base_pose(streams["odometry"].latest(time))
        depth = ros.image_array(streams["camera_depth"].messages[i], "depth")
        points = depth_points_world(depth, list(streams["camera_info"].messages[i].k), position + rotation @ cam_t,
                                    rotation @ cam_r, float(cfg.robot.camera.depth_max))
        from_depth, seen = scan_from_depth(points, position, rotation, grid, 0.1, position[2] - cfg.robot.h0)
        truth = scan_from_cloud(ros.point_cloud_array(cloud_streams["height_scan"].messages[i], "scan"), position,
                                rotation, grid)
        assert seen.sum() >= 32  # the camera sees a good part of the scan
        assert np.abs(from_depth[seen] - truth[seen]).max() < 0.02


def test_replay_function_over_a_nominal_log_reports_no_live_match(trained_checkpoint, tmp_path):
    cfg = world(trained_checkpoint)
    library = build_library(OmegaConf.to_object(cfg.tss))
    row = run_trial(cfg, library, FixedCommand("nominal", 1.0, 0.0), course_seeds(2, 0.3), 2, warmup=WARMUP,
                    record_to=tmp_path / "nominal.mcap")
    t = cfg.task
    geometry = ScanGeometry.from_config(t, cfg.robot)
    decisions = replay(Path(row["recording"]), load_checkpoint(cfg.ckpt, cfg), TopicMap(), geometry, 0.4, (24, 32),
                       int(t.proprio_window))
    assert len(decisions) == row["decisions"] + 1  # the warm-up's end is a decision for replay too
    assert matches_live(decisions) == (None, None)  # the nominal run recorded no CART decisions
    assert all(d.physical and d.visual for d in decisions)  # the log names the ground under each decision


def test_a_log_missing_a_mapped_topic_is_one_line(recorded, trained_checkpoint, tmp_path):
    topic_map = tmp_path / "robot.yaml"
    topic_map.write_text("topics:\n  imu: /spot/imu\n")
    result = subprocess.run(
        [sys.executable, "-m", "cart.replay", f"log={recorded['mcap']['recording']}", f"ckpt={trained_checkpoint}",
         *SMALL[:3], "robot=anymal", "terrain=snow_grass", f"topics={topic_map}",
         f"hydra.run.dir={tmp_path / 'replay'}"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "topics.imu: topic '/spot/imu' is not in" in lines[0], result.stderr
    assert not (tmp_path / "replay" / "decisions.csv").exists()


def test_a_corrupt_or_missing_mcap_is_one_line(recorded, tmp_path):
    good = Path(recorded["mcap"]["recording"]).read_bytes()
    truncated = tmp_path / "truncated.mcap"
    truncated.write_bytes(good[: len(good) // 2])
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"not an mcap file at all" * 10)
    for bad in (truncated, garbage):
        with pytest.raises(LogError, match=r"is not a readable MCAP file") as err:
            read_messages(bad, {"imu": TOPICS["imu"]})
        assert "\n" not in str(err.value)
    with pytest.raises(LogError, match="no file at"):
        log_topics(tmp_path / "absent.mcap")


@pytest.mark.parametrize(("text", "message"), [
    ("topics:\n  lidar: /points\n", "topics.lidar: unknown role; allowed: camera_rgb"),
    ("topic: {}\n", "unknown key 'topic'"),
    ("joint_names: [a, b]\n", "joint_names must list 12 names"),
    ("topics:\n  imu: spot_imu\n", "must be a topic name starting with /"),
])
def test_a_bad_topic_map_is_one_line(tmp_path, text, message):
    path = tmp_path / "map.yaml"
    path.write_text(text)
    with pytest.raises(LogError, match=message) as err:
        TopicMap.from_file(path)
    assert "\n" not in str(err.value)


def test_topic_maps_and_record_kinds_are_checked(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("topics:\n  imu: /spot/imu\nfoot_names: [FL, FR, HL, HR]\n")
    mapped = TopicMap.from_file(good)
    assert mapped.topic("imu") == "/spot/imu" and mapped.topic("odometry") == TOPICS["odometry"]
    with pytest.raises(ConfigError, match="record='ros': allowed: none, mcap, rerun"):
        check_record("ros")


def test_quaternions_round_trip():
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q *= np.sign(q[0])
        r = ros.quat_to_matrix(q)
        assert np.allclose(r @ r.T, np.eye(3)) and np.allclose(ros.matrix_to_quat(r), q)


def test_evaluate_and_walk_record_one_file_per_trial(tmp_path):
    evaluated = last_json(subprocess.run(
        [sys.executable, "-m", "cart.evaluate", *SMALL[:3], "eval.workers=1", "terrain=flat", "eval.methods=[nominal]",
         "eval.trials=2", "eval.max_decisions=2", "record=mcap", "video=true", f"hydra.run.dir={tmp_path / 'eval'}"],
        cwd=ROOT, capture_output=True, text=True, timeout=600))
    assert evaluated
    files = sorted(p.name for p in (tmp_path / "eval" / "recordings").iterdir())
    assert files == ["flat-d0.30-nominal-000.mcap", "flat-d0.30-nominal-001.mcap"]
    videos = sorted((tmp_path / "eval" / "videos").iterdir())
    assert [p.name for p in videos] == ["flat-d0.30-nominal-000.mp4", "flat-d0.30-nominal-001.mp4"]
    assert all(p.stat().st_size > 0 for p in videos)
    walked = last_json(subprocess.run(
        [sys.executable, "-m", "cart.sim.walk", "terrain=boxes", "duration=1.0", "record=rerun", "video=true",
         f"hydra.run.dir={tmp_path / 'walk'}"], cwd=ROOT, capture_output=True, text=True, timeout=600))
    assert Path(walked["recording"]).name == "walk.rrd" and Path(walked["video"]).stat().st_size > 0
    refused = subprocess.run([sys.executable, "-m", "cart.sim.walk", "record=bag", f"hydra.run.dir={tmp_path / 'x'}"],
                             cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert refused.returncode != 0 and refused.stderr.strip() == "error: record='bag': allowed: none, mcap, rerun"


def test_the_motion_trace_reads_the_trial_back(recorded, tmp_path):
    row = recorded["mcap"]
    trace = read_motion(Path(row["recording"]))
    assert list(trace.surfaces) == row["surface_profile"] and trace.fell == row["fell"]
    assert len(trace.t) == len(trace.contact) == len(trace.slip) == len(trace.roll) >= DECISIONS * TICKS
    # each decision's mean forward speed, as the trial row has it (the row's is in the yaw frame, the
    # trace's in the base frame: the same on a level trot up to the trunk's small pitch)
    ends = [*trace.decision_t[1:], trace.t[-1] + 1e-9]
    for t0, t1, speed in zip(trace.decision_t, ends, row["speed_profile"], strict=True):
        assert motion_stats(trace, t0, t1)["forward_speed"] == pytest.approx(speed, abs=0.02)
    whole = motion_stats(trace, trace.t[0], trace.t[-1] + 1e-9)
    assert 0.0 <= whole["feet_down"] <= 4.0 and whole["min_height"] < trace.position[0, 2] + 0.05
    assert motion_stats(trace, trace.t[-1] + 1.0, trace.t[-1] + 2.0) is None
    with pytest.raises(LogError, match="no file"):
        read_motion(tmp_path / "missing.mcap")


def test_fall_traces_put_each_method_at_the_same_time_into_the_visit(recorded, tmp_path):
    bench = load_benchmark("paradox_falls")
    row = recorded["mcap"]
    visits = bench.visit_times(read_motion(Path(row["recording"])))  # each visit's span, back to back
    spans = sorted(visits.values())
    assert len(visits) == len(paradox.surface_runs(row["surface_profile"])) and spans[0][0] > 0
    assert all(a[1] == b[0] for a, b in zip(spans, spans[1:], strict=False)) and spans[-1][1] > spans[-1][0]
    (tmp_path / "recordings").mkdir()
    for method in ("cart", "nominal"):  # one run twice: the two methods' numbers must agree
        shutil.copy(row["recording"], tmp_path / "recordings" / f"compare-{method}-seed5.mcap")
    last = row["surface_profile"][-1]
    k = sum(1 for i, s in enumerate(row["surface_profile"]) if s == last and (i == 0 or row["surface_profile"][i - 1]
                                                                             != last)) - 1
    curves: list = []
    traces = bench.fall_traces(tmp_path, {"cart": [{"seed": 5, "surface": last, "visit": k}], "nominal": []}, 0.4,
                               curves)
    assert len(curves) == 1 and set(curves[0][2]) == {"cart", "nominal"} and len(curves[0][2]["cart"][0]) > 0
    bench.plot(tmp_path / "falls.png", curves)
    assert (tmp_path / "falls.png").stat().st_size > 0
    assert len(traces) == 1 and traces[0]["surface"] == last and traces[0]["fall_s_into_visit"] > 0
    onset = traces[0]["onset"]
    assert set(onset) == {"cart", "nominal"} and onset["cart"] == onset["nominal"] and onset["cart"]["feet_down"] >= 0
