"""The two passes of reading a session: small streams first, then images with them attached."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from imgnav.adapters.mcap import messages, result_messages, topics
from imgnav.adapters.mcap.decoding import ChannelDecoders
from imgnav.adapters.mcap.scan import McapScan
from imgnav.errors import SessionError
from imgnav.session import CameraCalibration, Frame, GroundTruth, HeadAngles, PolarRange, Pose2D
from imgnav.session.sync import latest_at_or_before, nearest_within

if TYPE_CHECKING:
    from imgnav.adapters.mcap.reader import TopicSelection

_BASE_FRAMES = frozenset({"base_link", "base_footprint"})


@dataclass
class Stamped:
    """A time series of one kind of value, sorted by stamp once complete."""

    stamps: list[int] = field(default_factory=list)
    values: list[Any] = field(default_factory=list)

    def add(self, stamp_ns: int, value: Any) -> None:
        self.stamps.append(stamp_ns)
        self.values.append(value)

    def sorted(self) -> Stamped:
        order = np.argsort(np.asarray(self.stamps, dtype=np.int64), kind="stable")
        return Stamped([self.stamps[i] for i in order], [self.values[i] for i in order])

    def __bool__(self) -> bool:
        return bool(self.stamps)

    def array(self) -> np.ndarray[Any, np.dtype[np.int64]]:
        return np.asarray(self.stamps, dtype=np.int64)


@dataclass
class AuxStreams:
    """Everything but the images, chosen per the topic selection."""

    counts: dict[int, int] = field(default_factory=dict)
    image_counts: dict[str, int] = field(default_factory=dict)
    first_image: dict[str, tuple[str, Any]] = field(default_factory=dict)
    first_ns: int | None = None
    last_ns: int | None = None
    calibrations: Stamped = field(default_factory=Stamped)
    odom: Stamped = field(default_factory=Stamped)
    head: Stamped = field(default_factory=Stamped)
    truth_pose: Stamped = field(default_factory=Stamped)
    truth_ranges: Stamped = field(default_factory=Stamped)
    frame_ids: dict[int, str] = field(default_factory=dict)
    undecodable: int = 0


def _pick(by_topic: dict[str, Stamped], wanted: str | None, preferred: str) -> Stamped:
    if wanted is not None:
        return by_topic.get(wanted, Stamped()).sorted()
    if preferred in by_topic:
        return by_topic[preferred].sorted()
    for topic in sorted(by_topic):
        return by_topic[topic].sorted()
    return Stamped()


def _small_stream(schema_name: str, topic: str) -> bool:
    """Streams decoded in pass 1: everything but images (and ground-truth masks)."""
    if schema_name in topics.CALIBRATION_TYPES | topics.ODOM_TYPES | topics.JOINT_TYPES | topics.TF_TYPES:
        return True
    return (
        (schema_name in topics.STRING_TYPES and topic == topics.FRAME_ID_TOPIC)
        or (schema_name in topics.POSE_STAMPED_TYPES and topic == topics.TRUTH_POSE_TOPIC)
        or (schema_name in topics.LASER_SCAN_TYPES and topic == topics.TRUTH_RANGE_TOPIC)
    )


def is_truth_topic(topic: str) -> bool:
    return topic.startswith("/ground_truth/")


@dataclass
class _ByTopic:
    """Candidate small streams per topic, before the topic selection picks one of each."""

    calib: dict[str, Stamped] = field(default_factory=lambda: defaultdict(Stamped))
    odom: dict[str, Stamped] = field(default_factory=lambda: defaultdict(Stamped))
    tf_odom: dict[str, Stamped] = field(default_factory=lambda: defaultdict(Stamped))
    head: dict[str, Stamped] = field(default_factory=lambda: defaultdict(Stamped))
    truth: dict[str, Stamped] = field(default_factory=lambda: defaultdict(Stamped))


def _take(aux: AuxStreams, found: _ByTopic, name: str, topic: str, msg: Any, t: int, sel: TopicSelection) -> None:
    """File one decoded small-stream message under its kind."""
    stamp = messages.stamp_ns_of(msg, t)
    if name in topics.IMAGE_TYPES:
        aux.first_image[topic] = (name, msg)
    elif name in topics.CALIBRATION_TYPES:
        value = messages.calibration_from_msg(msg)
        if value is not None:
            found.calib[topic].add(stamp, value)
    elif name in topics.ODOM_TYPES:
        found.odom[topic].add(stamp, messages.pose_from_odometry(msg))
    elif name in topics.JOINT_TYPES:
        angles = messages.head_from_joint_state(msg, sel.pan_joint, sel.tilt_joint)
        if angles is not None:
            found.head[topic].add(stamp, angles)
    elif name in topics.TF_TYPES:
        for s, pose in messages.base_poses_from_tf(msg, _BASE_FRAMES):
            found.tf_odom[topic].add(s or t, pose)
    elif name in topics.STRING_TYPES:
        aux.frame_ids[t] = messages.string_from_msg(msg)
    elif name in topics.LASER_SCAN_TYPES:
        aux.truth_ranges.add(stamp, result_messages.polar_from_laser_scan(msg))
    else:
        found.truth[topic].add(stamp, messages.pose_from_pose_stamped(msg))


def collect_aux(scan: McapScan, decoders: ChannelDecoders, sel: TopicSelection) -> AuxStreams:
    """Pass 1: count every channel, decode calibration, odometry, head, frame ids, truth."""
    aux = AuxStreams()
    found = _ByTopic()
    for schema, channel, message in scan:
        aux.counts[channel.id] = aux.counts.get(channel.id, 0) + 1
        t = message.log_time
        aux.first_ns = t if aux.first_ns is None else min(aux.first_ns, t)
        aux.last_ns = t if aux.last_ns is None else max(aux.last_ns, t)
        name = schema.name if schema is not None else ""
        topic = channel.topic
        if name in topics.IMAGE_TYPES and not is_truth_topic(topic):
            aux.image_counts[topic] = aux.image_counts.get(topic, 0) + 1
            if topic in aux.first_image:
                continue
        elif not _small_stream(name, topic):
            continue
        decoder = decoders.for_channel(schema, channel)
        if decoder is None:
            continue
        try:
            _take(aux, found, name, topic, decoder(message.data), t, sel)
        except (SessionError, ValueError, TypeError, AttributeError, KeyError, IndexError, UnicodeError):
            aux.undecodable += 1  # a malformed message is counted, not fatal
    aux.calibrations = _pick(found.calib, sel.calibration, topics.CAMERA_INFO_TOPIC)
    aux.odom = _pick(found.odom, sel.odometry, topics.ODOM_TOPIC) or _pick(found.tf_odom, None, topics.TF_TOPIC)
    aux.head = _pick(found.head, sel.head, topics.HEAD_TOPIC)
    aux.truth_pose = _pick(found.truth, None, topics.TRUTH_POSE_TOPIC)
    aux.truth_ranges = aux.truth_ranges.sorted()
    return aux


def _nearest(series: Stamped, stamp_ns: int, tolerance_ns: int) -> Any:
    if not series:
        return None
    idx = int(nearest_within(np.array([stamp_ns], dtype=np.int64), series.array(), tolerance_ns)[0])
    return series.values[idx] if idx >= 0 else None


def _calibration(series: Stamped, stamp_ns: int) -> CameraCalibration | None:
    if not series:
        return None
    idx = int(latest_at_or_before(np.array([stamp_ns], dtype=np.int64), series.array())[0])
    value: CameraCalibration = series.values[idx]
    return value


def _truth(pose: Pose2D | None, mask: Any, ranges: PolarRange | None) -> GroundTruth | None:
    if pose is None and mask is None and ranges is None:
        return None
    return GroundTruth(pose=pose, floor_mask=mask, ranges=ranges)


def frames_from_images(
    scan: McapScan, decoders: ChannelDecoders, image_topic: str, aux: AuxStreams, sel: TopicSelection
) -> Iterator[Frame]:
    """Pass 2: decode each image of ``image_topic`` and attach the small streams to it."""
    index = 0
    masks: dict[int, Any] = {}  # ground-truth floor masks, by stamp, until their image comes
    for schema, channel, message in scan:
        if schema is None:
            continue
        if channel.topic == topics.TRUTH_MASK_TOPIC:
            mask_decoder = decoders.for_channel(schema, channel)
            if mask_decoder is not None:
                masks[message.log_time] = mask_decoder(message.data)
            continue
        if channel.topic != image_topic:
            continue
        decoder = decoders.for_channel(schema, channel)
        if decoder is None:
            msg = f"cannot decode {schema.name} ({channel.message_encoding}) on {image_topic}"
            raise SessionError(msg)
        decoded = decoder(message.data)
        image, _fmt = messages.image_from_msg(schema.name, decoded)
        stamp = messages.stamp_ns_of(decoded, message.log_time)
        odom: Pose2D | None = _nearest(aux.odom, stamp, sel.sync_tolerance_ns)
        head: HeadAngles | None = _nearest(aux.head, stamp, sel.sync_tolerance_ns)
        truth_pose: Pose2D | None = _nearest(aux.truth_pose, stamp, sel.sync_tolerance_ns)
        truth_ranges: PolarRange | None = _nearest(aux.truth_ranges, stamp, 0)
        mask_msg = masks.pop(message.log_time, None)
        mask = result_messages.mask_from_msg(mask_msg) if mask_msg is not None else None
        yield Frame(
            frame_id=aux.frame_ids.get(message.log_time, f"{index:06d}"),
            stamp_ns=stamp,
            image=image,
            calibration=_calibration(aux.calibrations, stamp),
            head=head,
            odom=odom,
            truth=_truth(truth_pose, mask, truth_ranges),
        )
        index += 1
