"""MCAP files of ROS 2 messages (CDR-encoded, ``ros2msg`` schemas): written without a ROS
install, read back decoded, with one-line errors for a missing file, a corrupt file or a
missing topic."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from cart.errors import ConfigError
from cart.logs.ros2_messages import stamp_ns
from cart.logs.ros2_types import schema_name, schema_text


class LogError(ConfigError):
    """A log that cannot be read as asked: the message names the file or the topic."""


class McapLog:
    """Writes messages to ``path`` (first as ``path.partial``, renamed when closed, so a trial
    that dies mid-way never leaves a file that looks complete)."""

    def __init__(self, path: Path) -> None:
        from mcap_ros2.writer import Writer

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._partial = self.path.with_name(self.path.name + ".partial")
        self._stream = open(self._partial, "wb")
        self._writer = Writer(self._stream)
        self._schemas: dict[str, Any] = {}

    def write(self, topic: str, msg_type: str, message: dict, t_ns: int) -> None:
        """``msg_type`` as ``pkg/Type`` (the schema is named ``pkg/msg/Type``)."""
        schema = self._schemas.get(msg_type)
        if schema is None:
            schema = self._schemas[msg_type] = self._writer.register_msgdef(schema_name(msg_type),
                                                                           schema_text(msg_type))
        self._writer.write_message(topic, schema, message, log_time=int(t_ns), publish_time=int(t_ns))

    def close(self) -> Path:
        self._writer.finish()
        self._stream.close()
        self._partial.replace(self.path)
        return self.path


def _open_error(path: Path, err: Exception) -> LogError:
    return LogError(f"log: {path} is not a readable MCAP file ({type(err).__name__}: {str(err)[:120]}); "
                    "it may be truncated or corrupt")


def log_topics(path: Path) -> dict[str, str]:
    """Topic -> schema name of every channel in the file."""
    from mcap.reader import make_reader

    path = Path(path)
    if not path.is_file():
        raise LogError(f"log: no file at {path}")
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None:
                raise ValueError("no summary section")
            return {ch.topic: summary.schemas[ch.schema_id].name if ch.schema_id in summary.schemas else ""
                    for ch in summary.channels.values()}
    except LogError:
        raise
    except Exception as err:  # the reader raises assorted types on bad bytes
        raise _open_error(path, err) from None


def read_messages(path: Path, topics: dict[str, str], optional: Iterable[str] = ()) -> dict[str, list]:
    """Decoded messages of each wanted topic as (t_ns, message) in time order.

    ``topics`` maps a role (the topic-map key, for the error) to its topic; a role in
    ``optional`` may be absent from the file (its list is then empty). The time of a
    message is its header stamp when it has one, else its log time.
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    present = log_topics(path)
    optional = set(optional)
    for role, topic in topics.items():
        if topic not in present and role not in optional:
            have = ", ".join(sorted(present)) or "none"
            raise LogError(f"topics.{role}: topic {topic!r} is not in {path} (it has: {have})")
    by_topic: dict[str, list] = {t: [] for t in topics.values()}
    wanted = [t for t in by_topic if t in present]
    try:
        with open(path, "rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for _, channel, message, decoded in reader.iter_decoded_messages(topics=wanted, log_time_order=True):
                head = getattr(decoded, "header", None)
                by_topic[channel.topic].append((message.log_time if head is None else stamp_ns(head), decoded))
    except Exception as err:
        raise _open_error(Path(path), err) from None
    for msgs in by_topic.values():
        msgs.sort(key=lambda m: m[0])
    return {role: by_topic[topic] for role, topic in topics.items()}
