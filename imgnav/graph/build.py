"""Map builders, on-line: frames in one at a time, the graph grows as they come ([S08] II-C, [M07] III-B).

This module holds the builders; the same code serves a recorded session and a live robot: a
builder turns each panorama (a :class:`Stop`, the zero-tilt frames of one stop, which
:class:`StopAssembler` groups; both live in :mod:`imgnav.graph.stops` and are re-exported here) into
a node and edges.

* :class:`SequenceBuilder` ([S08] II-C): every stop is a node; an edge joins consecutive stops
  (the robot moved directly between them), and a loop-closure edge joins a new node to an old one
  nearby (by odometry, within ``loop_radius_m``) whose views strongly match (``loop_min_inliers``
  essential-matrix inliers).
* :class:`IncrementalBuilder` ([M07] III-B): a panorama with >= ``min_keypoints`` keypoints becomes
  a vertex unless it matches an existing vertex with >= ``match_min`` ratio-test correspondences;
  a new vertex is chained to the last one; a recognised vertex gets an edge from the last one and
  becomes the last. Edge weights start at ``weight_initial``. [M07] matches a view against every
  stored view; here every stored descriptor sits in one FLANN k-d tree index (rebuilt when a
  vertex is added, which stops happening once the vertices saturate), and each stored descriptor
  that is a query's ratio-test nearest neighbour votes for its vertex.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.features import SiftExtractor, descriptor_matrix, ratio_matches
from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, NodeFlag, PoseSource, RelativePose, View
from imgnav.graph.relpose import NodePose, node_pose
from imgnav.graph.station import sees_station
from imgnav.graph.stops import Stop, StopAssembler, _by_pan
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.session.calibration import CameraCalibration

JPEG_QUALITY = 90  # stored views ([S08] II-C keeps the images with their features)
FLANN_TREES = 4  # k-d trees of the incremental builder's index
FLANN_CHECKS = 64  # leaves visited per query: recall of the nearest neighbour vs speed
RECOGNISE_CANDIDATES = 5  # vertices with most index votes that are matched view to view


@dataclass(frozen=True, slots=True)
class BuildEvent:
    """What one stop did to the map (for progress output and [M07] Fig. 7)."""

    node: int | None  # the node added or recognised; None when the stop was skipped
    added: bool
    edges: tuple[tuple[int, int], ...]
    note: str = ""


class _Builder:
    def __init__(self, graph: MapGraph, params: Params, calibration: CameraCalibration | None = None,
                 body: RobotModel | None = None) -> None:  # fmt: skip
        self.graph = graph
        self.params = params
        self.station_marker_id = (body or RobotModel()).station_marker_id  # [M07] III-C: flags station nodes
        self.calibration = calibration
        self.extract = SiftExtractor(params.features)
        self.now_ns = 0  # the stop being added: the stamp of the edges it makes

    def make_node(self, stop: Stop) -> Node:
        views = []
        for frame in _by_pan(stop.frames):
            if self.calibration is None:
                self.calibration = frame.calibration
            _ok, jpeg = cv2.imencode(".jpg", frame.image, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
            pan = frame.head.pan_rad if frame.head is not None else 0.0
            views.append(View(frame.frame_id, pan, frame.stamp_ns, jpeg.tobytes(), self.extract(frame.image)))
        marker = self.station_marker_id
        flags = {NodeFlag.STATION} if any(sees_station(f.image, marker) for f in stop.frames) else set()
        return Node(len(self.graph.nodes), tuple(views), stop.odom, stop.frames[0].stamp_ns, stop.source, flags)

    def relate(self, a: Node, b: Node) -> NodePose | None:
        """``T_a_b`` by the five-point essential matrix with odometry's scale ([S08] II-C); with no camera
        calibration, odometry's alone; with neither, None (no metric relation: a retrieval-only map)."""
        prior = RelativePose.between(a.odom, b.odom) if a.odom is not None and b.odom is not None else None
        if self.calibration is None:
            return None if prior is None else NodePose(prior, PoseSource.ODOMETRY, 0, -1, -1, ())
        return node_pose(a, b, self.calibration, self.params.features, self.params.relpose, prior)

    def link(self, a: Node, b: Node, kind: EdgeKind, rel: NodePose | None = None) -> Edge | None:
        """The edge from ``a`` to ``b`` (added to the map), or None when nothing relates them metrically."""
        rel = rel or self.relate(a, b)
        if rel is None:
            return None
        g = self.params.graph
        weight = g.turn_s_per_rad * abs(rel.pose.yaw_rad) + g.drive_s_per_m * rel.pose.distance_m
        edge = Edge(a.node_id, b.node_id, rel.pose, rel.source, rel.inliers, rel.view_a, rel.view_b, kind,
                    self.now_ns, weight, g.weight_initial)  # fmt: skip
        self.graph.add_edge(edge)
        return edge


class SequenceBuilder(_Builder):
    """[S08] II-C: each stop a node, edges along the route, loop closures to strongly matching old nodes."""

    def __init__(self, graph: MapGraph, params: Params, calibration: CameraCalibration | None = None,
                 body: RobotModel | None = None) -> None:  # fmt: skip
        super().__init__(graph, params, calibration, body)
        self._last: dict[int, int] = {}  # source -> its last node

    def add(self, stop: Stop) -> list[BuildEvent]:
        node = self.make_node(stop)
        self.now_ns = node.stamp_ns
        self.graph.add_node(node)
        edges = []
        prev = self._last.get(stop.source)
        if prev is not None and (edge := self.link(self.graph.nodes[prev], node, EdgeKind.ROUTE)) is not None:
            edges.append(edge.key)
        self._last[stop.source] = node.node_id
        edges += [e.key for e in self._close_loops(node)]
        return [BuildEvent(node.node_id, True, tuple(edges))]

    def _close_loops(self, node: Node) -> list[Edge]:
        g = self.params.graph
        if node.odom is None:
            return []
        recent = node.node_id - g.loop_skip_nodes
        made = []
        for old in self.graph.nodes[: max(recent, 0)]:
            if old.source != node.source or old.odom is None or (old.node_id, node.node_id) in self.graph.edges:
                continue
            if math.hypot(old.odom.x_m - node.odom.x_m, old.odom.y_m - node.odom.y_m) > g.loop_radius_m:
                continue
            rel = self.relate(old, node)
            best = max((p.inliers for p in rel.pairs), default=0) if rel is not None else 0
            if best >= g.loop_min_inliers and (edge := self.link(old, node, EdgeKind.LOOP, rel)) is not None:
                made.append(edge)
        return made


def verified_count(pa: NDArray[np.float32], pb: NDArray[np.float32]) -> int:
    """Correspondences consistent with one fundamental matrix (USAC_MAGSAC inliers, 1 px)."""
    if len(pa) < 8:
        return 0
    try:
        f, mask = cv2.findFundamentalMat(pa, pb, cv2.USAC_MAGSAC, 1.0, 0.999)
    except cv2.error:  # USAC asserts on degenerate sets (all points on a line): no verified match
        return 0
    return 0 if f is None or mask is None else int(mask.sum())


class IncrementalBuilder(_Builder):
    """[M07] III-B: on-line view graph; vertices saturate once the place is known, edges keep coming.

    A vertex is one view, as in [M07] (the AIBO's head looks in five directions from a spot): a
    node here holds a single zero-tilt image. A whole 360 deg panorama would be recognised from
    anywhere in a small arena, and the graph would never grow.
    """

    def __init__(self, graph: MapGraph, params: Params, calibration: CameraCalibration | None = None,
                 body: RobotModel | None = None) -> None:  # fmt: skip
        super().__init__(graph, params, calibration, body)
        self._last: int | None = None
        self._index: cv2.FlannBasedMatcher | None = None
        self._owner = np.zeros(0, np.int64)  # vertex of each indexed descriptor

    def add(self, stop: Stop) -> list[BuildEvent]:
        """Each view of the stop, in pan order, is added or recognised."""
        return [self._add_view(Stop([frame], stop.source)) for frame in _by_pan(stop.frames)]

    def _add_view(self, stop: Stop) -> BuildEvent:
        g = self.params.graph
        node = self.make_node(stop)
        self.now_ns = node.stamp_ns
        if node.keypoint_count < g.min_keypoints:
            return BuildEvent(None, False, (), f"{node.keypoint_count} keypoints < {g.min_keypoints}")
        best, matches = self.recognise(node)
        if best >= 0 and matches >= g.match_min:
            edges: tuple[tuple[int, int], ...] = ()
            if self._last is not None and self._last != best:
                key = (min(self._last, best), max(self._last, best))
                if key not in self.graph.edges:
                    last, known = self.graph.nodes[self._last], self.graph.nodes[best]
                    # the pose from the last vertex to the recognised one, seen through this view
                    stand_in = Node(best, node.views, node.odom, node.stamp_ns, node.source)
                    edge = self.link(last, known, EdgeKind.RECOGNISED, self.relate(last, stand_in))
                    edges = () if edge is None else (edge.key,)
            self._last = best
            return BuildEvent(best, False, edges, f"recognised with {matches} matches")
        self.graph.add_node(node)
        edges = ()
        if self._last is not None and (edge := self.link(self.graph.nodes[self._last], node, EdgeKind.ROUTE)):
            edges = (edge.key,)
        self._last = node.node_id
        self._reindex()
        return BuildEvent(node.node_id, True, edges)

    def recognise(self, node: Node) -> tuple[int, int]:
        """(vertex, correspondences) of the best-matching vertex ([M07] Eq. 4), or (-1, 0).

        The index's votes shortlist ``RECOGNISE_CANDIDATES`` vertices; each is matched view to
        view with the ratio test, and the one with most correspondences wins.
        """
        votes = self.votes(node)
        if not votes.size:
            return -1, 0
        f = self.params.features
        query = descriptor_matrix(node.views[0].features, f.root_sift)
        best, most = -1, 0
        for vertex in np.argsort(-votes, kind="stable")[:RECOGNISE_CANDIDATES]:
            if votes[vertex] < self.params.graph.match_min:
                break
            stored = descriptor_matrix(self.graph.nodes[int(vertex)].views[0].features, f.root_sift)
            pairs = ratio_matches(query, stored, f.ratio)
            count = len(pairs)
            if self.params.graph.verify_matches:
                count = verified_count(node.views[0].features.points[pairs[:, 0]],
                                       self.graph.nodes[int(vertex)].views[0].features.points[pairs[:, 1]])  # fmt: skip
            if count > most:
                best, most = int(vertex), count
        return best, most

    def votes(self, node: Node) -> NDArray[np.int64]:
        """Ratio-test correspondences of ``node``'s descriptors per existing vertex."""
        if self._index is None or not len(self._owner):
            return np.zeros(len(self.graph.nodes), np.int64)
        f = self.params.features
        query = np.vstack([descriptor_matrix(v.features, f.root_sift) for v in node.views])
        knn = self._index.knnMatch(query, k=2)
        hits = [m[0].trainIdx for m in knn if len(m) == 2 and m[0].distance < f.ratio * m[1].distance]
        owners = self._owner[np.unique(np.asarray(hits, np.int64))] if hits else np.zeros(0, np.int64)
        return np.bincount(owners, minlength=len(self.graph.nodes)).astype(np.int64)

    def _reindex(self) -> None:
        f = self.params.features
        mats = [descriptor_matrix(v.features, f.root_sift) for n in self.graph.nodes for v in n.views]
        owners = [np.full(len(v.features), n.node_id, np.int64) for n in self.graph.nodes for v in n.views]
        if not mats or sum(len(m) for m in mats) < 2:
            return
        cv2.setRNGSeed(0)  # FLANN's randomised trees: the same map from the same frames
        index = cv2.FlannBasedMatcher({"algorithm": 1, "trees": FLANN_TREES}, {"checks": FLANN_CHECKS})
        index.add([np.vstack(mats)])
        index.train()
        self._index, self._owner = index, np.concatenate(owners)


BUILDERS: dict[str, Callable[[MapGraph, Params, CameraCalibration | None, RobotModel | None],
                             SequenceBuilder | IncrementalBuilder]] = {
    "sequence": SequenceBuilder,
    "incremental": IncrementalBuilder,
}

__all__ = ["BUILDERS", "BuildEvent", "IncrementalBuilder", "SequenceBuilder", "Stop", "StopAssembler"]
