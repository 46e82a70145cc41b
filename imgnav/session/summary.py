"""What ``imgnav session info`` reports about a log, and what damage a scan found."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class TopicInfo:
    """One channel of a log: its topic, message type, count and mean rate."""

    topic: str
    message_type: str  # schema name, e.g. sensor_msgs/msg/CompressedImage
    message_encoding: str  # cdr, protobuf, json, ...
    count: int
    rate_hz: float  # count / duration; 0.0 for a single message


@dataclass(frozen=True, slots=True)
class DamageReport:
    """What is wrong with a damaged MCAP file and how much of it could be read.

    Attributes:
        file_size_bytes: size of the file on disk.
        readable_until_byte: offset after the last record that was read intact.
        truncated: the file ends inside a record (no footer / trailing magic).
        bad_chunks: (byte offset, reason) of every chunk that failed its CRC or decompression.
        messages_read: messages recovered from intact records.
        messages_lost: messages known to be lost; ``None`` when the file does not say how many
            it held (its summary is gone) and no lower bound could be found.
        lost_is_exact: ``messages_lost`` is an exact count (a surviving index or statistics
            record said how many messages the file held), not a lower bound.
    """

    file_size_bytes: int
    readable_until_byte: int
    truncated: bool
    bad_chunks: tuple[tuple[int, str], ...] = ()
    messages_read: int = 0
    messages_lost: int | None = None
    lost_is_exact: bool = False

    @property
    def anything_lost(self) -> bool:
        """True unless the file proves that no message is missing (e.g. only its summary was cut)."""
        return not self.lost_is_exact or bool(self.messages_lost)

    def describe(self) -> str:
        """One line saying what is damaged."""
        parts: list[str] = []
        if self.truncated:
            parts.append(f"truncated: readable up to byte {self.readable_until_byte} of {self.file_size_bytes}")
        for offset, reason in self.bad_chunks:
            parts.append(f"corrupt chunk at byte {offset} ({reason})")
        if self.lost_is_exact:
            parts.append(f"{self.messages_read} messages readable, {self.messages_lost} lost")
        else:
            parts.append(
                f"{self.messages_read} messages readable, at least {self.messages_lost or 0} lost "
                "(the exact number went with the file's cut-off summary)"
            )
        return "; ".join(parts)


@dataclass(frozen=True, slots=True)
class SessionInfo:
    """A summary of one log, like ``ros2 bag info`` or ``mcap info``."""

    path: str
    profile: str
    library: str
    start_ns: int | None
    end_ns: int | None
    message_count: int
    topics: tuple[TopicInfo, ...]
    chunk_count: int
    compression: tuple[str, ...]  # distinct chunk compressions; "" means uncompressed chunks
    image_topic: str | None = None
    image_size: tuple[int, int] | None = None  # (width, height) px of the first image
    image_encoding: str | None = None  # jpeg, png, bgr8, mono8, ...
    has_calibration: bool = False
    has_odometry: bool = False
    has_head_angles: bool = False
    has_ground_truth: bool = False
    damage: DamageReport | None = None
    attachments: int = 0
    metadata: tuple[str, ...] = field(default=())

    @property
    def duration_s(self) -> float:
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) / 1e9
