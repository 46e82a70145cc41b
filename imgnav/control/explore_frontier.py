"""What an exploring robot knows: each stop's polar plot and the frontiers, in odometry coordinates.

[S08] Sect. II-B and Alg. 1: every stop's frontiers join one open list; the robot picks the one
nearest its heading, and a frontier leaves the list when it has been visited. Here a frontier is
kept as a *target point* in the odometry frame (on its median bearing, at d(theta') less the
robot's clearance, or as far as the camera sees floor when d is "free as far as seen"), and it is
explored once a node lies near that point, or once a later stop sees the floor around and beyond it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from imgnav.params import ExploreParams
from imgnav.perception.frontier import Frontier, wrap_angle
from imgnav.perception.horizon import distance_from_phi, phi_from_row
from imgnav.session import CameraCalibration, Pose2D
from imgnav.session.polar import PolarRange

Point = tuple[float, float]
Boundary = tuple[Point, float]  # a point where the floor ends, and its distance from the stop that measured it


def _farther(pose: Pose2D, boundary: Boundary) -> bool:
    """``pose`` lies farther from the boundary point than the stop that measured it."""
    (x, y), measured_m = boundary
    return math.hypot(x - pose.x_m, y - pose.y_m) > measured_m + 1e-9


def seen_range_m(calib: CameraCalibration, tilt_rad: float, camera_height_m: float) -> float:
    """The farthest floor a floor view sees straight ahead: the top image edge's ray, [S08] II-B d = h cot(beta + phi).

    A polar range of inf ("free as far as seen") means free up to about this distance.

    Args:
        calib: the camera's intrinsics.
        tilt_rad: the floor view's tilt beta, radians, down positive.
        camera_height_m: h, metres.

    Returns:
        Metres; inf when the top edge looks at or above the horizon.
    """
    phi = phi_from_row(-0.5, calib.cy, calib.fy)
    return float(distance_from_phi(phi, tilt_rad, camera_height_m))


def near_range_m(calib: CameraCalibration, tilt_rad: float, camera_height_m: float) -> float:
    """The nearest floor a floor view sees straight ahead: the bottom image edge's ray (d = h cot(beta + phi)).

    A polar range of 0 ("blocked in front": the column's bottom pixel is not floor) means an
    obstacle nearer than about this distance.
    """
    phi = phi_from_row(calib.height_px - 0.5, calib.cy, calib.fy)
    return float(distance_from_phi(phi, tilt_rad, camera_height_m))


def range_at(polar: PolarRange, bearing_rad: float) -> float:
    """d(theta) of the plot bin nearest ``bearing_rad`` (robot frame); NaN outside the plot or unseen."""
    n = polar.ranges_m.size
    if n == 0:
        return math.nan
    step = polar.angle_increment_rad
    index = round(((bearing_rad - polar.angle_min_rad) % (2.0 * math.pi)) / step)
    if n * step >= 2.0 * math.pi - step / 2.0:  # a full circle: the last bin is followed by the first
        index %= n
    return float(polar.ranges_m[index]) if 0 <= index < n else math.nan


def free_distance_m(polar: PolarRange, heading_rad: float, half_width_m: float, seen_m: float,
                    near_m: float = 0.0) -> float:  # fmt: skip
    """How far a body ``2 half_width_m`` wide can drive along ``heading_rad`` before the plot's boundary.

    Every seen bin whose boundary point lies ahead and within ``half_width_m`` of the drive's line
    stops it at that point's distance along the line; inf ranges count as ``seen_m`` (free only as
    far as seen), blocked ones (0) as ``near_m`` (an obstacle nearer than the view sees: left at 0,
    one beside the drive's start would lie on no point ahead and be ignored). Unseen (NaN) bins are ignored.

    Args:
        polar: the stop's merged plot, robot frame.
        heading_rad: drive direction, robot frame.
        half_width_m: the body's radius (plus clearance), metres.
        seen_m: the floor views' reach (:func:`seen_range_m`), metres.
        near_m: the nearest floor they see (:func:`near_range_m`), metres.

    Returns:
        Metres along the heading to the first boundary point in the swept band (``seen_m`` if none).
    """
    ranges = np.minimum(polar.ranges_m.astype(np.float64), seen_m)
    ranges[ranges <= 0.0] = near_m
    relative = polar.angles_rad - heading_rad
    along, across = ranges * np.cos(relative), np.abs(ranges * np.sin(relative))
    with np.errstate(invalid="ignore"):
        hit = (across <= half_width_m) & (along > 0.0) & ~np.isnan(ranges)
    return float(min(float(along[hit].min()), seen_m)) if hit.any() else seen_m


def contact_distance_m(contacts: list[Point], pose: Pose2D, heading_rad: float, half_width_m: float,
                       keep_m: float | None = None) -> float:  # fmt: skip
    """How far along ``heading_rad`` (robot frame at ``pose``) the body drives before a felt obstacle.

    ``contacts`` are odometry-frame points where the bump sensor fired; like a plot's boundary
    point, each one ahead and within ``half_width_m`` of the drive's line stops the drive at its
    distance along the line. The bump sensor stands in where the floor views were wrong (an
    obstacle segmented as floor) or blind (too close to see). With ``keep_m``, a point the body already
    stands nearer than ``half_width_m`` to (a stop made in a pocket, the point inside every way out's
    band) stops only a drive that would bring it nearer than now less ``CLOSER_M``, and never nearer
    than ``keep_m``: a way out past it is not blocked.

    Returns:
        Metres along the heading to the nearest such point (with ``keep_m``, for a point the body stands
        that near, where it would come nearer than allowed, plus ``half_width_m``); inf if none.
    """
    best = math.inf
    direction = pose.yaw_rad + heading_rad
    cos_h, sin_h = math.cos(direction), math.sin(direction)
    for x, y in contacts:
        dx, dy = x - pose.x_m, y - pose.y_m
        along, across = dx * cos_h + dy * sin_h, abs(-dx * sin_h + dy * cos_h)
        if along <= 0.0 or across > half_width_m:
            continue
        near = math.hypot(dx, dy)
        if keep_m is None or near >= half_width_m:
            best = min(best, along)
            continue
        kept = max(near - CLOSER_M, keep_m)  # inside its clearance already: no nearer than now (less a little)
        if across < kept:
            best = min(best, along - math.sqrt(kept * kept - across * across) + half_width_m)
    return best


CLOSER_M = 0.02  # a point the body stands inside the clearance of may come this much nearer (contact_distance_m)


@dataclass(slots=True)
class TrackedFrontier:
    """One frontier of the open list, [S08] Alg. 1 ``frontiers``.

    Attributes:
        node: the node (stop) it was detected at.
        target_xy: the point to drive to, odometry frame, metres.
        open: still unexplored.
        blocked_at: nodes a drive towards it was blocked at (the straight line was not free there).
        boundary: where its stop measured the floor ending along it, odometry frame, and how far from
            that stop (None: free as far as seen).
    """

    node: int
    target_xy: Point
    open: bool = True
    blocked_at: set[int] = field(default_factory=set)
    boundary: Boundary | None = None


@dataclass(slots=True)
class FrontierBook:
    """The open list of frontiers and the stops' plots, in the odometry frame.

    Attributes:
        params: clearance and the "explored" radii.
        radius_m: the robot's footprint radius (the robot model's), metres.
        seen_m: the floor views' reach, metres (:func:`seen_range_m`).
        near_m: the nearest floor they see, metres (:func:`near_range_m`).
        poses: each node's odometry pose, by node id.
        polars: each node's merged plot (robot frame at that pose).
        frontiers: every frontier so far, open or not.
    """

    params: ExploreParams
    radius_m: float
    seen_m: float
    near_m: float = 0.0
    poses: list[Pose2D] = field(default_factory=list)
    polars: list[PolarRange] = field(default_factory=list)
    frontiers: list[TrackedFrontier] = field(default_factory=list)

    def add_stop(self, pose: Pose2D, polar: PolarRange, found: list[Frontier]) -> int:
        """Record a stop (node id = its index), close what it explores, open its new frontiers.

        Returns:
            How many new frontiers were opened.
        """
        self.poses.append(pose)
        self.polars.append(polar)
        node = len(self.poses) - 1
        for frontier in self.frontiers:
            if frontier.open and self.explored(frontier.target_xy, node, frontier.boundary):
                frontier.open = False
        opened = 0
        for f in found:
            target, boundary = self.target_from(pose, f), self.boundary_from(pose, f)
            if not self.explored(target, None, boundary) and not self.blocked_here(pose, target):
                self.frontiers.append(TrackedFrontier(node, target, boundary=boundary))
                opened += 1
        return opened

    def boundary_from(self, pose: Pose2D, frontier: Frontier) -> Boundary | None:
        """Where the floor ends along a frontier, odometry frame, with its distance (None: free as far as seen)."""
        d = frontier.distance_m
        if math.isinf(d):
            return None
        heading = pose.yaw_rad + frontier.bearing_rad
        return (pose.x_m + d * math.cos(heading), pose.y_m + d * math.sin(heading)), d

    def target_from(self, pose: Pose2D, frontier: Frontier) -> Point:
        """The odometry-frame point a frontier leads to (clearance short of a measured boundary)."""
        reach = self.seen_m if math.isinf(frontier.distance_m) else frontier.distance_m - self.clearance_m
        reach = max(reach, 0.0)
        heading = pose.yaw_rad + frontier.bearing_rad
        return (pose.x_m + reach * math.cos(heading), pose.y_m + reach * math.sin(heading))

    @property
    def clearance_m(self) -> float:
        return self.radius_m + self.params.clearance_m

    def explored(self, target: Point, only: int | None, boundary: Boundary | None = None) -> bool:
        """A node lies within ``reached_radius_m`` of ``target``, or a stop (all, or just ``only``) sees past it.

        Seeing past means a boundary ``seen_beyond_m`` beyond the target; a view free as far as it sees
        (inf) shows only its reach beyond, and counts when the target lies ``seen_beyond_m`` inside it
        (a corridor's mouth seen from 1.5 m back does not explore the cross corridor beyond it).
        A frontier whose stop measured the floor ending at ``boundary`` (the point, and its distance
        from that stop) is seen past only from a stop at least as near that point: the nearer view
        decides where the floor ends (a floor of a new material, not yet learnt, ends the floor early
        in a far view; a nearer view that sees floor going on must not be overruled by it).
        """
        nodes = range(len(self.poses)) if only is None else (only,)
        for i in nodes:
            pose = self.poses[i]
            dx, dy = target[0] - pose.x_m, target[1] - pose.y_m
            dist = math.hypot(dx, dy)
            if dist <= self.params.reached_radius_m:
                return True
            if boundary is not None and _farther(pose, boundary):
                continue
            if dist + self.params.seen_beyond_m <= self.seen_m:
                r = range_at(self.polars[i], math.atan2(dy, dx) - pose.yaw_rad)
                if r >= self.seen_m:  # free as far as the view sees: only the view's reach lies beyond
                    if dist + self.params.seen_beyond_m <= self.seen_m:
                        return True
                elif r >= dist + self.params.seen_beyond_m:  # NaN (unseen) compares False
                    return True
        return False

    def blocked_here(self, pose: Pose2D, target: Point) -> bool:
        """A frontier to about ``target`` was already blocked from about here (a revisit re-detects it)."""
        near = self.params.reached_radius_m
        for f in self.frontiers:
            if f.blocked_at and math.hypot(f.target_xy[0] - target[0], f.target_xy[1] - target[1]) <= near:
                for n in f.blocked_at:
                    if math.hypot(self.poses[n].x_m - pose.x_m, self.poses[n].y_m - pose.y_m) <= near:
                        return True
        return False

    def open_at(self, node: int) -> list[TrackedFrontier]:
        """Open frontiers that ``node``'s view leads to directly: its own, and older ones it sees free
        (not those a drive from ``node`` was blocked towards)."""
        return [f for f in self.frontiers if f.open and node not in f.blocked_at and self.leads_to(node, f)]

    def leads_to(self, node: int, frontier: TrackedFrontier) -> bool:
        """The frontier is ``node``'s own, or ``node``'s plot sees the way to its target free."""
        if frontier.node == node:
            return True
        pose, polar = self.poses[node], self.polars[node]
        dx, dy = frontier.target_xy[0] - pose.x_m, frontier.target_xy[1] - pose.y_m
        dist = math.hypot(dx, dy)
        return dist <= self.seen_m and min(range_at(polar, math.atan2(dy, dx) - pose.yaw_rad), self.seen_m) >= dist

    def open_nodes(self) -> list[int]:
        """Nodes an open frontier can be driven to from, ascending: its own node, or, once a drive from
        there was blocked, the other nodes that see the way to it free. A frontier left without any
        such node is closed: nothing seen leads there."""
        nodes: set[int] = set()
        for f in self.frontiers:
            if not f.open:
                continue
            if f.node not in f.blocked_at:
                nodes.add(f.node)
                continue
            via = {n for n in range(len(self.poses)) if n not in f.blocked_at and self.leads_to(n, f)}
            f.open = bool(via)
            nodes |= via
        return sorted(nodes)

    def bearing_to(self, pose: Pose2D, frontier: TrackedFrontier) -> float:
        """The frontier target's bearing from ``pose``, robot frame, wrapped to [-pi, pi)."""
        dx, dy = frontier.target_xy[0] - pose.x_m, frontier.target_xy[1] - pose.y_m
        return wrap_angle(math.atan2(dy, dx) - pose.yaw_rad)


__all__ = ["FrontierBook", "TrackedFrontier", "contact_distance_m", "free_distance_m", "near_range_m", "range_at",
           "seen_range_m"]
