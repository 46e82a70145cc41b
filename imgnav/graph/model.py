"""The topological map: nodes holding zero-tilt panoramas, edges holding relative poses ([S08] II-C, [M07] III-B).

Frames: a node's robot frame is x forward, y left, z up; an edge ``a -> b`` stores the pose of
node ``b`` in node ``a``'s robot frame (``T_a_b``); the reverse edge is its inverse. Odometry
poses are kept for drawing (and as the scale prior of an edge), never for navigation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import MappingError
from imgnav.session.model import Pose2D

KEYPOINT_COLUMNS = ("x_px", "y_px", "size_px", "angle_deg", "response", "octave")


@dataclass(frozen=True, slots=True, eq=False)
class Features:
    """SIFT keypoints and descriptors of one image.

    Attributes:
        keypoints: (K, 6) float32, columns :data:`KEYPOINT_COLUMNS` (cv2.KeyPoint's fields).
        descriptors: (K, 128) uint8, OpenCV's SIFT descriptors (integers 0..255); RootSIFT is
            applied at match time so the map stores one form.
    """

    keypoints: NDArray[np.float32]
    descriptors: NDArray[np.uint8]

    def __post_init__(self) -> None:
        k = self.keypoints.shape[0]
        if self.keypoints.shape != (k, 6) or self.descriptors.shape != (k, 128) or self.descriptors.dtype != np.uint8:
            msg = (f"Features: keypoints (K, 6) and uint8 descriptors (K, 128), got {self.keypoints.shape} and "
                   f"{self.descriptors.shape} {self.descriptors.dtype}")  # fmt: skip
            raise MappingError(msg)

    def __len__(self) -> int:
        return int(self.keypoints.shape[0])

    @property
    def points(self) -> NDArray[np.float32]:
        """(K, 2) pixel positions."""
        return self.keypoints[:, :2]


@dataclass(frozen=True, slots=True, eq=False)
class View:
    """One stored image of a node: a zero-tilt pan image with its features.

    Attributes:
        frame_id: the source frame's id (every result names the frame it came from).
        pan_rad: head pan when it was taken (left positive).
        stamp_ns: capture time.
        jpeg: the image, JPEG-encoded (what the map file stores).
        features: its SIFT features.
    """

    frame_id: str
    pan_rad: float
    stamp_ns: int
    jpeg: bytes
    features: Features


class NodeFlag(StrEnum):
    """Flags on a node; ``station`` is [M07] III-C's "the charging station is visible here"."""

    STATION = "station"


@dataclass(slots=True, eq=False)
class Node:
    """A robot position and its panorama ([S08] II-C); [M07]'s vertex.

    Attributes:
        node_id: dense index, 0..N-1, in the order nodes were added.
        views: the panorama's images.
        odom: the odometry pose when the panorama was taken (drawing and scale prior only).
        stamp_ns: when the node was added (time of its first view).
        source: index into :attr:`MapGraph.sources` of the session it came from.
        flags: e.g. ``{NodeFlag.STATION}``.
    """

    node_id: int
    views: tuple[View, ...]
    odom: Pose2D | None
    stamp_ns: int
    source: int = 0
    flags: set[NodeFlag] = field(default_factory=set)

    @property
    def keypoint_count(self) -> int:
        return sum(len(v.features) for v in self.views)


class EdgeKind(StrEnum):
    """Why an edge exists."""

    ROUTE = "route"  # [S08] II-C: the robot moved directly from a to b
    LOOP = "loop"  # [S08]: a new node's views strongly match an old, nearby node's
    RECOGNISED = "recognised"  # [M07] III-B: the new view matched an existing vertex


class PoseSource(StrEnum):
    """Where an edge's relative pose came from."""

    ESSENTIAL = "essential"  # five-point essential matrix, odometry scale ([S08] II-C)
    ODOMETRY = "odometry"  # too few inliers or too short a baseline: odometry alone


@dataclass(frozen=True, slots=True)
class RelativePose:
    """``T_a_b``: node b's robot pose in node a's robot frame, planar.

    Attributes:
        yaw_rad: rotation theta_ab of b relative to a.
        direction_rad: bearing of b's position seen from a (the translation direction).
        distance_m: ||T_ab||, from odometry ([S08] II-C: odometry resolves the scale).
    """

    yaw_rad: float
    direction_rad: float
    distance_m: float

    @property
    def translation(self) -> tuple[float, float]:
        return (self.distance_m * math.cos(self.direction_rad), self.distance_m * math.sin(self.direction_rad))

    def inverse(self) -> RelativePose:
        """``T_b_a``."""
        tx, ty = self.translation
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        bx, by = -(c * tx + s * ty), -(-s * tx + c * ty)
        return RelativePose(_wrap(-self.yaw_rad), math.atan2(by, bx), self.distance_m)

    @staticmethod
    def between(a: Pose2D, b: Pose2D) -> RelativePose:
        """The relative pose of two planar poses in one frame (odometry or ground truth)."""
        local = b.relative_to(a)
        distance = math.hypot(b.x_m - a.x_m, b.y_m - a.y_m)
        return RelativePose(_wrap(b.yaw_rad - a.yaw_rad), math.atan2(local.y_m, local.x_m), distance)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(slots=True)
class Edge:
    """A bidirectional link ``a - b`` with the relative pose ``T_a_b`` ([S08] II-C) and both weights.

    Attributes:
        a, b: node ids (the pose is stated from a to b).
        pose: ``T_a_b``.
        source: essential matrix or odometry alone.
        inliers: essential-matrix inliers of the view pairs used (0 for odometry).
        view_a, view_b: indices of the best-matching views in each node (-1 when none).
        kind: route, loop or recognised.
        stamp_ns: when the edge was made.
        weight_s08: [S08] II-D ``w = alpha |theta| + beta ||T||``, seconds of travel.
        weight_m07: [M07] III-C's learned weight (starts at 100, -10 on use, +10 on disuse).
    """

    a: int
    b: int
    pose: RelativePose
    source: PoseSource
    inliers: int
    view_a: int
    view_b: int
    kind: EdgeKind
    stamp_ns: int
    weight_s08: float
    weight_m07: float

    @property
    def key(self) -> tuple[int, int]:
        return (min(self.a, self.b), max(self.a, self.b))

    def pose_from(self, node: int) -> RelativePose:
        """The relative pose leaving ``node`` (``T_a_b`` from a, its inverse from b)."""
        if node == self.a:
            return self.pose
        if node == self.b:
            return self.pose.inverse()
        msg = f"edge {self.a}-{self.b} does not touch node {node}"
        raise MappingError(msg)


@dataclass(slots=True)
class MapGraph:
    """The topological map: nodes, undirected edges, and where it came from.

    Attributes:
        nodes: by id, ids dense from 0.
        edges: by ``(min id, max id)``.
        builder: ``sequence`` or ``incremental``.
        sources: the session files the nodes came from.
        params_json: the resolved params, as JSON (recorded in the map file).
    """

    nodes: list[Node] = field(default_factory=list)
    edges: dict[tuple[int, int], Edge] = field(default_factory=dict)
    builder: str = "sequence"
    sources: list[str] = field(default_factory=list)
    params_json: str = "{}"

    def add_node(self, node: Node) -> None:
        if node.node_id != len(self.nodes):
            msg = f"node ids must be dense: expected {len(self.nodes)}, got {node.node_id}"
            raise MappingError(msg)
        self.nodes.append(node)

    def add_edge(self, edge: Edge) -> None:
        for n in (edge.a, edge.b):
            if not 0 <= n < len(self.nodes):
                msg = f"edge {edge.a}-{edge.b} names node {n}, which the map does not have"
                raise MappingError(msg)
        if edge.a == edge.b:
            msg = f"edge {edge.a}-{edge.b} is a self-loop"
            raise MappingError(msg)
        self.edges[edge.key] = edge

    def neighbours(self, node: int) -> list[int]:
        return sorted({e.b if e.a == node else e.a for e in self.edges.values() if node in (e.a, e.b)})

    def degrees(self) -> NDArray[np.int64]:
        deg = np.zeros(len(self.nodes), dtype=np.int64)
        for a, b in self.edges:
            deg[a] += 1
            deg[b] += 1
        return deg

    @property
    def view_count(self) -> int:
        return sum(len(n.views) for n in self.nodes)

    def find_frame(self, frame_id: str) -> tuple[int, int] | None:
        """(node id, view index) of a stored frame id, or None."""
        for node in self.nodes:
            for i, view in enumerate(node.views):
                if view.frame_id == frame_id:
                    return node.node_id, i
        return None


__all__ = [
    "KEYPOINT_COLUMNS", "Edge", "EdgeKind", "Features", "MapGraph", "Node", "NodeFlag", "PoseSource", "RelativePose",
    "View",
]  # fmt: skip
