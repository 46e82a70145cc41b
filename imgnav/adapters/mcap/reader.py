"""Read an MCAP log (ROS 2 or Foxglove schemas) as a stream of imgnav frames."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imgnav.adapters.mcap import messages, topics
from imgnav.adapters.mcap.decoding import ChannelDecoders
from imgnav.adapters.mcap.scan import McapScan, ScanState
from imgnav.adapters.mcap.streams import AuxStreams, collect_aux, frames_from_images, is_truth_topic
from imgnav.errors import DamagedSessionError, SessionError
from imgnav.session import Frame, Pose2D, SessionInfo, TopicInfo
from imgnav.session.sync import nearest_within

Progress = Callable[[int, int], None]  # (done, total)


@dataclass(frozen=True, slots=True)
class TopicSelection:
    """Which topics hold what; None means find it by message type.

    Attributes:
        image: image topic (CompressedImage, Image, foxglove.CompressedImage / RawImage).
        calibration: CameraInfo / foxglove.CameraCalibration topic.
        odometry: nav_msgs/msg/Odometry topic (else odom -> base_link from /tf).
        head: JointState topic with the pan and tilt joints.
        pan_joint, tilt_joint: joint names in the JointState.
        sync_tolerance_ns: largest time difference when pairing odometry/head with an image.
    """

    image: str | None = None
    calibration: str | None = None
    odometry: str | None = None
    head: str | None = None
    pan_joint: str = topics.PAN_JOINT
    tilt_joint: str = topics.TILT_JOINT
    sync_tolerance_ns: int = 50_000_000


class McapSession:
    """An opened MCAP log: ``info()`` summarises it, ``frames()`` streams its images.

    Opening scans the file once (checking every chunk) and decodes only the small streams
    (calibration, odometry, head angles, frame ids); images are decoded lazily by ``frames()``.
    """

    def __init__(
        self, path: Path, selection: TopicSelection | None = None, on_progress: Progress | None = None
    ) -> None:
        self.path = Path(path)
        self.selection = selection or TopicSelection()
        self._decoders = ChannelDecoders()
        scan = McapScan(self.path, on_progress)
        self.aux: AuxStreams = collect_aux(scan, self._decoders, self.selection)
        self._state: ScanState = scan.state
        self._check_requested_topics()

    @property
    def topic_types(self) -> dict[str, str]:
        st = self._state
        return {
            ch.topic: (st.schemas[ch.schema_id].name if ch.schema_id in st.schemas else "")
            for ch in st.channels.values()
        }

    def _check_requested_topics(self) -> None:
        available = self.topic_types
        for flag, topic in (
            ("--image-topic", self.selection.image),
            ("--calib-topic", self.selection.calibration),
            ("--odom-topic", self.selection.odometry),
            ("--head-topic", self.selection.head),
        ):
            if topic is not None and topic not in available:
                listing = ", ".join(sorted(available)) or "none"
                msg = f"topic '{topic}' not in {self.path.name}; available: {listing}; pass {flag}"
                raise SessionError(msg)

    @property
    def image_topic(self) -> str | None:
        """The image topic in use: the one asked for, the only one, or the convention's."""
        if self.selection.image is not None:
            return self.selection.image
        types = self.topic_types.items()
        images = sorted(t for t, ty in types if ty in topics.IMAGE_TYPES and not is_truth_topic(t))
        if len(images) == 1:
            return images[0]
        if topics.IMAGE_TOPIC in images:
            return topics.IMAGE_TOPIC
        if images:
            msg = f"{self.path.name} has {len(images)} image topics ({', '.join(images)}); pass --image-topic"
            raise SessionError(msg)
        return None

    def info(self) -> SessionInfo:
        """Summarise the log, like ``ros2 bag info``; damage is reported, not raised."""
        st = self._state
        counts = self.aux.counts
        start, end = self.aux.first_ns, self.aux.last_ns
        duration_s = (end - start) / 1e9 if start is not None and end is not None else 0.0
        topic_rows = []
        for ch in sorted(st.channels.values(), key=lambda c: c.topic):
            n = counts.get(ch.id, 0)
            name = st.schemas[ch.schema_id].name if ch.schema_id in st.schemas else ""
            rate = (n - 1) / duration_s if n > 1 and duration_s > 0 else 0.0
            topic_rows.append(TopicInfo(ch.topic, name, ch.message_encoding, n, rate))
        try:
            image_topic = self.image_topic
        except SessionError:
            image_topic = None
        first = self.aux.first_image.get(image_topic or "")
        size: tuple[int, int] | None = None
        encoding: str | None = None
        if first is not None:
            try:
                w, h, encoding = messages.image_size_from_msg(first[0], first[1])
                size = (w, h)
            except SessionError:
                encoding = "undecodable"
        header = st.header
        return SessionInfo(
            path=str(self.path),
            profile=header.profile if header else "",
            library=header.library if header else "",
            start_ns=start,
            end_ns=end,
            message_count=st.messages_read,
            topics=tuple(topic_rows),
            chunk_count=st.chunk_count,
            compression=tuple(sorted(st.compressions)),
            image_topic=image_topic,
            image_size=size,
            image_encoding=encoding,
            has_calibration=bool(self.aux.calibrations),
            has_odometry=bool(self.aux.odom),
            has_head_angles=bool(self.aux.head),
            has_ground_truth=bool(self.aux.truth_pose),
            damage=st.damage(),
            attachments=st.attachments,
            metadata=tuple(sorted(st.metadata)),
        )

    def trajectories(self) -> tuple[list[Pose2D], list[Pose2D]]:
        """(true poses, odometry poses) in stamp order, without decoding any image."""
        return list(self.aux.truth_pose.values), list(self.aux.odom.values)

    def truth_at(self, stamps_ns: list[int]) -> list[Pose2D | None]:
        """The ground-truth pose nearest each stamp (within the sync tolerance), without decoding images."""
        series = self.aux.truth_pose
        if not series or not stamps_ns:
            return [None] * len(stamps_ns)
        idx = nearest_within(np.asarray(stamps_ns, dtype=np.int64), series.array(), self.selection.sync_tolerance_ns)
        return [series.values[int(i)] if i >= 0 else None for i in idx]

    @property
    def metadata(self) -> dict[str, dict[str, str]]:
        return dict(self._state.metadata)

    def frames(self) -> Iterator[Frame]:
        """Stream the frames in file order, each with what the log knew at its stamp.

        Raises:
            DamagedSessionError: the file is truncated or has corrupt chunks.
        """
        damage = self._state.damage()
        if damage is not None:
            msg = (
                f"{self.path.name} is damaged ({damage.describe()}); "
                f"run 'imgnav session recover {self.path.name} -o FIXED.mcap'"
            )
            raise DamagedSessionError(msg)
        topic = self.image_topic
        if topic is None:
            return iter(())
        return frames_from_images(McapScan(self.path), self._decoders, topic, self.aux, self.selection)

    def __len__(self) -> int:
        topic = self.image_topic
        return self.aux.image_counts.get(topic, 0) if topic else 0


def open_session(
    path: Path, selection: TopicSelection | None = None, on_progress: Progress | None = None
) -> McapSession:
    """Open an MCAP log; raises SessionError when it is missing or not MCAP.

    Args:
        path: the log.
        selection: which topics hold what (default: found by message type).
        on_progress: called with (bytes scanned, file size) while the file is checked.
    """
    return McapSession(path, selection, on_progress)


def message_counts(path: Path) -> Counter[str]:
    """Messages per topic, counted by a plain scan (for tests and tools)."""
    counts: Counter[str] = Counter()
    for _schema, channel, _message in McapScan(path):
        counts[channel.topic] += 1
    return counts


__all__ = ["McapSession", "TopicSelection", "message_counts", "open_session"]
