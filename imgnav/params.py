"""Every tunable constant, grouped per stage; paper values are the defaults, cited on their line.

One frozen dataclass per stage, gathered in :class:`Params`. A TOML file loads it (unknown keys
are errors) and command-line flags override it; outputs record the resolved values. This module
holds every stage's dataclass but floor segmentation's, which lives in :mod:`imgnav.params_floor`
(owned by imgnav/perception/floor*.py) and is re-exported here with its enums.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from imgnav.params_floor import FloorMethod, FloorParams, SuperpixelAlgorithm


@dataclass(frozen=True, slots=True)
class RandomWalkParams:
    """[M07] III-A random exploration: mostly straight, sometimes turn, never into a wall."""

    straight_probability: float = 0.66  # [M07] III-A: 66% go straight
    straight_m: float = 0.50  # [M07] III-A: 50 cm forward
    turn_rad: float = math.radians(50.0)  # [M07] III-A: 33% turn 50 deg (either way)


@dataclass(frozen=True, slots=True)
class CaptureParams:
    """What the robot photographs at each stop ([S08] Fig. 3 and Sect. II-C)."""

    stop_spacing_m: float = 0.50  # [S08] Alg. 1: stop every 0.5 m to capture


# --- floor segmentation ([S08] Sect. II-A): FloorParams, in imgnav/params_floor.py (owned by perception/floor*.py)

# --- horizons and frontiers ([S08] Sect. II-B); owned by imgnav/perception/horizon.py, frontier.py ---
@dataclass(frozen=True, slots=True)
class HorizonParams:
    """How a floor mask becomes a polar range plot d(theta)."""

    bearing_step_rad: float = math.radians(0.5)  # resolution of the merged plot
    range_max_m: float = 10.0  # ranges beyond this are "free as far as seen"
    max_gap_fill_rad: float = math.radians(2.0)  # unseen seams between abutting pans this narrow are closed


@dataclass(frozen=True, slots=True)
class FrontierParams:
    """[S08] II-B: free intervals of the polar plot that the robot can drive into."""

    min_width_rad: float = math.radians(30.0)  # [S08] II-B: c = 30 deg, the robot's passable width
    min_range_m: float = 0.25  # [S08] II-B: D = 25 cm, the nearest floor a tilted camera sees
    split_width_rad: float = math.radians(60.0)  # [S08] II-B: wider than 60 deg splits in two


# --- features and the topological graph ([S08] Sect. II-C/D, [M07] III-B); owned by imgnav/graph/ ---
@dataclass(frozen=True, slots=True)
class FeatureParams:
    """SIFT per stored view ([S08] II-C, [M07] II) and how two views are matched."""

    max_features: int = 500  # SIFT nfeatures: the strongest keypoints kept per image (0 = all)
    contrast_threshold: float = 0.04  # SIFT contrastThreshold (Lowe's value; lower finds more in low texture)
    root_sift: bool = False  # RootSIFT (Arandjelovic & Zisserman 2012): L1-normalise, square root, at match time
    ratio: float = 0.8  # Lowe's ratio test, [M07] II: best / second-best distance


@dataclass(frozen=True, slots=True)
class RelposeParams:
    """Relative pose of two views from the five-point essential matrix ([S08] II-C)."""

    ransac_threshold_px: float = 1.0  # USAC_MAGSAC inlier threshold, pixels
    ransac_confidence: float = 0.999  # USAC_MAGSAC confidence
    min_inliers: int = 15  # a view pair with fewer essential-matrix inliers gives no pose
    min_baseline_m: float = 0.05  # closer than this (odometry) the translation direction is undefined
    max_prior_yaw_rad: float = math.radians(15.0)  # a view pair's yaw this far from odometry's is wrong


@dataclass(frozen=True, slots=True)
class GraphParams:
    """How nodes and edges are made: [S08] II-C sequence graph, [M07] III-B incremental view graph."""

    panorama_max_tilt_rad: float = math.radians(1.0)  # [S08] II-C: node views are zero-tilt
    loop_radius_m: float = 1.0  # a loop-closure candidate lies this near by odometry ([S08]: moved directly)
    loop_skip_nodes: int = 3  # the last nodes of the route are already linked; no loop edge to them
    loop_min_inliers: int = 60  # [S08] II-C "strongly match": verified inliers of the best view pair
    turn_s_per_rad: float = 1.0 / math.radians(60.0)  # [S08] II-D alpha: seconds per radian (60 deg/s turns)
    drive_s_per_m: float = 1.0 / 0.3  # [S08] II-D beta: seconds per metre (0.3 m/s, the simulator's speed)
    min_keypoints: int = 50  # [M07] IV: a view with fewer keypoints is not added
    match_min: int = 10  # [M07] IV: a view is recognised at >= 10 corresponding keypoints
    verify_matches: bool = True  # count only fundamental-matrix inliers ([M07] counts raw ratio-test matches)
    weight_initial: float = 100.0  # [M07] IV: initial edge weight
    weight_step: float = 10.0  # [M07] IV: -10 when an edge is used, +10 when it is not
    weight_remove: float = 150.0  # [M07] IV: an edge whose weight goes above this is removed


# --- localisation ([S08] II-D, [M07] Eq. 4); owned by imgnav/localise/ ---
@dataclass(frozen=True, slots=True)
class LocaliseParams:
    """Place recognition: a global-descriptor shortlist, then verified SIFT matches re-rank it."""

    vocabulary_size: int = 256  # the "sift" index's VLAD words (k-means centres of RootSIFT): at 128 lab-query
    # recall@1 fell from 0.92 to 0.84 at 100k stored views (benchmarks/run.py localise); the dense index has its own
    pca_dims: int = 192  # VLAD (words x 128) projected to this many dimensions, learned on the map
    train_max_descriptors: int = 50_000  # descriptors sampled to learn the vocabulary
    # The global descriptor (imgnav/localise/global_descriptors.py): "dense" grid RootSIFT of each image at one
    # working size, or "sift" (VLAD of the detected SIFT, the maps before issue 23). Settings chosen on the
    # validation variant of benchmarks/localise_hard.py (office world): localiser recall@1 0.866 against SIFT's
    # 0.425 (figures: docs/localise.md "Low-resolution and wide-angle cameras")
    descriptor: str = "dense"
    dense_width_px: int = 160  # working width (px): map views shrunk to it, 160x120 queries as they are
    dense_step_px: int = 4  # grid spacing at the working width (px): 4 px 0.823 whitened, 6 px 0.823, 8 px 0.796
    dense_size_px: float = 6.0  # keypoint diameter (px; 4 x 4 cells of 1.5x it): 6 beat 8-12 and 4+8+12
    dense_query_crop: float = 0.8  # a query's vector: the mean of its whole image's and its centre 0.8's (a wider
    # query lens sees more than the map): validation recall@1 0.887 against 0.790 whole only (0.9: 0.876 alone)
    dense_vocabularies: int = 1  # dense VLAD over this many k-means vocabularies, one whitened PCA over them:
    # validation 0.876 (1), 0.876 (2), 0.890 (3) for 1x, 2x, 3x the index's fixed bytes and VLAD time
    dense_vocabulary_size: int = 128  # dense VLAD words (its own k-means): 128 0.823, 64 0.801, 32 0.774
    verify_min_width_px: int = 320  # narrower queries are ranked by global similarity alone (verification at
    # 160x120 removed correct matches: validation localiser recall@1 0.866 by similarity, 0.828 re-ranked)
    shortlist: int = 5  # stored images the global search proposes for verification
    verify: str = "fundamental"  # "fundamental" (RANSAC inliers re-rank) or "none" (ratio-test matches)
    min_score: int = 15  # [M07] Eq. 4: below this many verified matches the answer is "not localised"
    similarity_weight: float = 0.5  # re-rank by score / best score + this x similarity / best similarity
    min_detect_width_px: int = 320  # smaller images are upsampled before SIFT (low-resolution cameras)
    sequence_hops: float = 1.5  # HMM transition scale: P(move k hops) ~ exp(-k / sequence_hops)
    sequence_floor: float = 1e-3  # HMM: probability of a jump anywhere (kidnapping, a missed stretch)
    # SeqSLAM (imgnav/localise/seqslam.py; with --sequence-method seqslam): ds 10 and R 10 as OpenSeqSLAM's
    # defaults (and the 10-frame sequence matching); speeds 0.5-2 places per query frame cover query
    # stops from half to twice the map's spacing, 0.25 apart (a speed between strays about a place over 10 frames)
    seqslam_frames: int = 10  # ds: query frames along each line (live: the latest ds, ending at the query)
    seqslam_window: int = 10  # R: reference places around each entry whose mean and std normalise it
    seqslam_min_speed: float = 0.5  # slowest line, reference places (nodes) per query frame
    seqslam_max_speed: float = 2.0  # fastest line
    seqslam_speeds: int = 7  # speeds searched, evenly from min to max (0.5, 0.75, ..., 2.0)


# --- look-and-move servoing ([S08] II-D) and homing ([M07] III-C); owned by imgnav/control/servo*.py, home*.py ---
@dataclass(frozen=True, slots=True)
class ServoParams:
    """[S08] II-D look-and-move: triangulate two stored views, P3P the current one, move, repeat."""

    tolerance_m: float = 0.15  # reached when the PnP position is this near the waypoint
    via_tolerance_m: float = 0.30  # looser tolerance at the route's intermediate waypoints
    max_attempts: int = 6  # look-and-move cycles before the servo gives up
    max_failures: int = 3  # consecutive looks without a pose before it gives up
    min_points: int = 12  # triangulated points a view needs to be looked at
    min_inliers: int = 20  # PnP RANSAC inliers a pose needs
    max_yaw_jump_rad: float = math.radians(35.0)  # a PnP heading this far from the guess is a wrong solution
    reprojection_px: float = 3.0  # PnP RANSAC inlier threshold (and the triangulation's check)
    max_step_m: float = 1.0  # longest drive of one cycle
    fallback_step_m: float = 0.25  # essential-matrix fallback: direction only, drive this far
    candidate_views: int = 5  # waypoint views tried per look (best triangulated first)
    fused_views: int = 3  # a look takes the median pose of this many views' PnP poses
    max_bumps: int = 1  # bumps (the drive stopped by contact) before the servo ends blocked
    back_off_m: float = 0.10  # after a bump, reverse this far (exploration backs off its clearance_m, also 0.10)


@dataclass(frozen=True, slots=True)
class HomeParams:
    """[M07] III-C homing: localise, plan to a station node, servo, approach the marker."""

    weights: str = "m07"  # route weights: "m07" (learned) or "s08" (travel time)
    stop_gap_m: float = 0.10  # final approach: stop with the body this far from the station's front face
    max_shortcut_m: float = 0.6  # loop/recognised edges longer than this are not driven (may cross obstacles)
    dock_range_m: float = 1.4  # station nodes whose views show the marker this near are the route's targets
    approach_tolerance_m: float = 0.06  # the approach point is reached this near
    approach_attempts: int = 8  # marker look-and-move cycles
    search_pans: int = 9  # pans scanned (over the head's range) when the marker is not in view
    max_replans: int = 3  # plans after the first one (each after a failed or blocked servo)
    rejoin_nodes: int = 3  # a blocked waypoint's neighbours tried (nearest first) to rejoin the map


@dataclass(frozen=True, slots=True)
class ExploreParams:
    """[S08] Alg. 1 frontier exploration (and the [M07] random-walk baseline's loop): safety and limits.

    [S08] gives the structure (frontiers nearest the heading first, a stop every 0.5 m, backtracking
    through the graph) but no numbers for these; they were chosen on the simulator's lab and corridor-t.
    """

    max_stops: int = 400  # the run ends after this many stops (nodes)
    max_distance_m: float = 400.0  # ...or after driving this far (the simulator's true distance, else odometry)
    clearance_m: float = 0.10  # kept beyond the radius from the measured range d(theta) along a drive; a bump
    # backs off this far (the body touched: back to the clearance the drive should have kept)
    reached_radius_m: float = 0.40  # a frontier whose target has a node this near is explored (the stops' 0.5 m
    # spacing less the odometry's drift over a step)
    seen_beyond_m: float = 0.50  # ...or whose target a later view sees free at least this far beyond it (a stop's
    # spacing: the next stop would see no more); a view free as far as it sees, this far inside its reach
    min_move_m: float = 0.10  # a displacement shorter than this is no move: a drive towards a frontier this short
    # means the frontier is blocked, and a stop this near a place is made at that place (a revisit)
    backtrack: str = "odometry"  # how a backtracking route is driven: "odometry" (go-to-pose) or "servo" ([S08] II-D)
    visual_heading: bool = False  # after a drive, the essential matrix's turn between the stops replaces the wheels'
    # (when the edge has graph.loop_min_inliers inliers, [S08]'s "strong match"); off: in the lab the narrow
    # view pairs' yaw is often worse than the wheels' (docs/exploration.md)


@dataclass(frozen=True, slots=True)
class GuardParams:
    """The guarded drive (:mod:`imgnav.control.drive_check`): every check a drive into the floor the robot
    believes free makes before and while it moves, besides the clearance and bump handling of
    :class:`ExploreParams`. Not from a paper: [S08] drives the measured range; these catch what the
    colours miss (an obstacle of the floor's colours, one too near the body for the floor views; the
    robot model's ``near_tilt_rad`` views see the body's own band)."""

    check: bool = True  # a drive creeps creep_m, looks again, and the two views' parallax finds obstacles
    creep_m: float = 0.10  # ...the check's baseline (half the drive when that is shorter): the shortest move that
    # counts as one (explore.min_move_m), so that the look's parallax is as large as a drive allows soonest
    back_within_rad: float = math.radians(60.0)  # ...the creep goes back along the move that brought the
    # robot there, over floor just driven, when the drive turned off it by back_from_rad to this (negative:
    # always forwards: after a turn towards a near wall, forwards may be unseen floor; back is driven floor)
    back_from_rad: float = math.radians(15.0)  # ...less: straight on, into the band the last check saw
    seen_obstacle_stops: int = 2  # a check's obstacle points bound later drives like felt bumps, for the decisions
    # of this many stops (the stop the drive that saw them led to, and the one it left); 0: off


@dataclass(frozen=True, slots=True)
class ParallaxParams:
    """Floor or not from motion: the ground plane's parallax between two stops' floor views.

    Used by exploration to learn a floor of a new material that the colour model rejects
    (:mod:`imgnav.perception.parallax`). Not from a paper; chosen on the simulator's lab (a rug) and
    corridor-t (vinyl after oak) at 320 x 240, where the pixel sizes below apply.
    """

    learn_new_floor: bool = True  # off: exploration uses the colour model alone ([S08] II-A)
    learn_from_checks: bool = True  # the drive checks' floor views (facing the drive) are partners too
    min_baseline_m: float = 0.25  # the earlier view must lie this far back at least (too little parallax below)...
    max_baseline_m: float = 0.80  # ...and no farther (too little overlap, too much odometry drift)
    max_view_turn_rad: float = math.radians(30.0)  # the two views' headings (robot yaw + pan) at most this apart
    heading_search_rad: float = math.radians(4.0)  # odometry heading error searched (+-) by aligning the known floor
    heading_step_rad: float = math.radians(0.5)  # ...in steps of this
    blur_sigma_px: float = 0.5  # both views blurred first
    window_px: int = 9  # local normalised cross-correlation window
    shift_px: int = 1  # each correlation is the best over the warp shifted this far along x or y (odometry slack)
    min_std: float = 2.0  # grey-level std a window needs to count as textured
    strong_std: float = 6.0  # ...and this to take part in the heading search, or to show a point off the ground
    min_epipolar_share: float = 0.15  # ...and whose gradient runs this much along its epipolar line (not texture all
    # hypotheses match alike: lines parallel to the motion)
    on_ncc: float = 0.7  # on the ground: the ground plane's correlation reaches this...
    on_margin: float = 0.2  # ...beating a wall at the boundary and the plane at infinity by this much
    off_ncc: float = 0.4  # off the ground: a window the ground plane explains worse than this...
    # ...with at least strong_std grey-level std (fainter texture's correlation is noise)
    off_sweep_m: tuple[float, ...] = (0.3, 0.45, 0.7, 1.1)  # ...that a vertical plane this far (or a rival) fits better
    region_gap_m: float = 0.15  # the region tested starts this far beyond each column's floor boundary...
    region_max_range_m: float = 1.6  # ...and ends at this ground range
    cell_px: int = 16  # evidence is counted in cells this size
    cell_min_pixels: int = 15  # a cell with this many on (off) pixels is an on (off) cell
    min_cells: int = 8  # a new floor needs this many on cells...
    max_off_cells_ratio: float = 1.0 / 3.0  # ...at most this share of them off cells
    max_off_ratio: float = 0.15  # ...and off pixels at most this share of the on pixels
    # a drive's check (GuardParams.check): off-the-ground pixels on the colour model's floor
    obstacle_column_px: int = 9  # an off pixel's column, this wide, is searched for ground beyond it...
    obstacle_beyond_on_ratio: float = 0.25  # ...and it counts when at most this many on-pixels per off-pixel lie there
    obstacle_cell_min_pixels: int = 8  # a cell (cell_px) with this many counted pixels is an obstacle cell...
    obstacle_min_cells: int = 2  # ...and an obstacle needs this many
    obstacle_min_textured_px: int = 300  # a band with fewer textured pixels is too bare to judge: blocked
    obstacle_height_m: float = 0.10  # an off pixel's point is taken this high: it stands (h - z) / h of its floor range


@dataclass(frozen=True, slots=True)
class Params:
    """All stage parameters."""

    random_walk: RandomWalkParams = field(default_factory=RandomWalkParams)
    capture: CaptureParams = field(default_factory=CaptureParams)
    floor: FloorParams = field(default_factory=FloorParams)
    horizon: HorizonParams = field(default_factory=HorizonParams)
    frontier: FrontierParams = field(default_factory=FrontierParams)
    features: FeatureParams = field(default_factory=FeatureParams)
    relpose: RelposeParams = field(default_factory=RelposeParams)
    graph: GraphParams = field(default_factory=GraphParams)
    localise: LocaliseParams = field(default_factory=LocaliseParams)
    servo: ServoParams = field(default_factory=ServoParams)
    home: HomeParams = field(default_factory=HomeParams)
    explore: ExploreParams = field(default_factory=ExploreParams)
    guard: GuardParams = field(default_factory=GuardParams)
    parallax: ParallaxParams = field(default_factory=ParallaxParams)


__all__ = ["CaptureParams", "ExploreParams", "FeatureParams", "FloorMethod", "FloorParams", "FrontierParams",
           "GraphParams", "GuardParams", "HomeParams", "HorizonParams", "LocaliseParams", "ParallaxParams", "Params",
           "RandomWalkParams", "RelposeParams", "ServoParams", "SuperpixelAlgorithm"]  # fmt: skip
