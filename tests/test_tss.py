from __future__ import annotations

import numpy as np
import pytest

from cart.config.schema import TssConfig
from cart.errors import ConfigError
from cart.tss import build_library, command_key


def test_default_library_shape_order_and_hash_are_stable():
    a, b = build_library(TssConfig()), build_library(TssConfig())
    assert a.sequences.shape == (a.size, 2, 2) and a.size > 12
    np.testing.assert_array_equal(a.sequences, b.sequences)
    assert a.content_hash == b.content_hash
    assert a.patterns[:12] == ("constant",) * 12
    np.testing.assert_allclose(a.sequences[a.nominal_index], [[1.0, 0.0], [1.0, 0.0]])
    assert build_library(TssConfig(alphas=[0.6, 0.8, 1.0])).content_hash != a.content_hash


def test_single_step_library_has_only_constants():
    lib = build_library(TssConfig(seq_len=1, patterns=["constant", "ramp", "step"]))
    assert lib.size == 12 and set(lib.patterns) == {"constant"}


def test_step_profiles_hold_then_switch():
    lib = build_library(TssConfig(seq_len=4, patterns=["step"], step_at=2))
    seq = lib.sequences[0]
    np.testing.assert_array_equal(seq[0], seq[1])
    assert not np.array_equal(seq[1], seq[2])
    np.testing.assert_array_equal(seq[2], seq[3])


def test_brake_profiles_start_at_every_faster_command_and_fall_back_to_the_slowest():
    cfg = TssConfig(alphas=[0.8, 0.4, 1.0], dhs=[0.0, 0.04], seq_len=4, patterns=["constant", "brake"], step_at=1)
    lib = build_library(cfg)
    brakes = lib.sequences[[p == "brake" for p in lib.patterns]]
    assert len(brakes) == 4  # alphas 0.8 and 1.0 at each of the two heights
    np.testing.assert_allclose(brakes[:, 1:, 0], 0.4)
    np.testing.assert_array_equal(brakes[:, :, 1], brakes[:, :1, 1].repeat(4, axis=1))  # dh kept
    np.testing.assert_allclose(sorted(set(brakes[:, 0, 0].tolist())), [0.8, 1.0])
    assert lib.content_hash != build_library(TssConfig(alphas=[0.8, 0.4, 1.0], dhs=[0.0, 0.04], seq_len=4,
                                                       patterns=["constant"])).content_hash


def test_a_float32_library_command_keys_like_the_grid_it_came_from():
    lib = build_library(TssConfig(alphas=[0.4, 0.6, 0.8, 1.0], dhs=[-0.04, 0.0, 0.04]))
    keys = {command_key(*s[0].tolist()) for s in lib.sequences.astype(np.float32)}
    assert keys == {(a, d) for a in (0.4, 0.6, 0.8, 1.0) for d in (-0.04, 0.0, 0.04)}
    assert command_key(0.6, 0.0) != command_key(0.61, 0.0)


@pytest.mark.parametrize(("kwargs", "key"), [
    ({"seq_len": 0}, "tss.seq_len"),
    ({"alphas": []}, "tss.alphas"),
    ({"alphas": [0.5, -1.0]}, "tss.alphas"),
    ({"patterns": ["zigzag"]}, "tss.patterns"),
])
def test_bad_library_config_names_the_key(kwargs, key):
    with pytest.raises(ConfigError, match=key):
        build_library(TssConfig(**kwargs))
