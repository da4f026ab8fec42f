"""Which topic of a log carries what CART needs (``python -m cart.replay topics=PATH.yaml``).

The YAML file (data only, read with ``yaml.safe_load``)::

    topics:                  # role: topic; roles left out keep CART's own names (TOPICS)
      camera_rgb: /front_camera/color/image_raw
      joint_states: /spot/joint_states
    joint_names: [...]       # the 12 joints in CART's order (legs FL FR HL HR, abad hip knee);
                             # empty: the message's own order
    foot_names: [FL, FR, HL, HR]  # the foot-contact names in CART's order; empty: the message's
    camera_frame: camera_optical  # the camera's optical frame in /tf_static (scan_from_depth)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from cart.logs.mcap_log import LogError
from cart.logs.trial_log import CAMERA_FRAME, TOPICS

_KEYS = ("topics", "joint_names", "foot_names", "camera_frame")


@dataclass
class TopicMap:
    topics: dict[str, str] = field(default_factory=lambda: dict(TOPICS))
    joint_names: list[str] = field(default_factory=list)
    foot_names: list[str] = field(default_factory=list)
    camera_frame: str = CAMERA_FRAME

    def topic(self, role: str) -> str:
        return self.topics[role]

    @classmethod
    def from_file(cls, path: str | Path | None) -> TopicMap:
        """CART's own topic names, with what the file at ``path`` changes (None: none)."""
        if path is None:
            return cls()
        path = Path(path)
        if not path.is_file():
            raise LogError(f"topics: no topic-map file at {path}")
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as err:
            raise LogError(f"topics: {path} is not valid YAML ({type(err).__name__})") from None
        if not isinstance(data, dict):
            raise LogError(f"topics: {path} must hold a mapping with keys {', '.join(_KEYS)}")
        unknown = sorted(set(data) - set(_KEYS))
        if unknown:
            raise LogError(f"topics: {path}: unknown key {unknown[0]!r}; allowed: {', '.join(_KEYS)}")
        out = cls()
        for role, topic in (data.get("topics") or {}).items():
            if role not in TOPICS:
                raise LogError(f"topics: {path}: topics.{role}: unknown role; allowed: {', '.join(TOPICS)}")
            if not isinstance(topic, str) or not topic.startswith("/"):
                raise LogError(f"topics: {path}: topics.{role}={topic!r} must be a topic name starting with /")
            out.topics[role] = topic
        for key in ("joint_names", "foot_names"):
            names = data.get(key) or []
            want = 12 if key == "joint_names" else 4
            if names and (not isinstance(names, list) or len(names) != want):
                raise LogError(f"topics: {path}: {key} must list {want} names (has {names!r})")
            setattr(out, key, [str(n) for n in names])
        if "camera_frame" in data:
            out.camera_frame = str(data["camera_frame"])
        return out
