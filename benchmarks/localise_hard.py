"""A hard place-recognition benchmark, all simulated: low-resolution fisheye queries on another day (issue 23, item 5).

``python benchmarks/run.py localise-hard`` (also part of ``make bench``) or ``python
benchmarks/localise_hard.py`` for the wide table. It measures what a real low-resolution robot
camera does to localisation, without data from outside the repository. The full size: 45
reference stops x 8 pans = 360 stored views, 120 queries; about 1.5 minutes on 2 cores with one BLAS
thread (``make bench`` exports ``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1``; set them when running
this file directly, or BLAS threads fighting over small matrices make the times 2-4x longer).

What it renders (fixed seeds: the same images every run):

- Reference pass (the map): the simulated robot (:class:`imgnav.sim.sim_robot.SimRobot`, encoder
  noise and all) drives ``sample_runs/routes/lab-teach.csv`` through the ``lab`` world, stopping
  every 0.5 m ([S08] Alg. 1), and photographs the zero-tilt panorama of 8 x 45 deg at 320x240 with
  the robot's 50 deg camera and the sample runs' JPEG 85. :class:`imgnav.graph.build.SequenceBuilder`
  turns the stops into the map and :func:`imgnav.localise.index_train.train_index` trains its retrieval
  index, as ``graph build`` does.
- Query pass, built to fail the way a real low-resolution robot camera does:
  - 160x120 (``QUERY_SIZE``): a quarter of the pixels; SIFT finds few and small keypoints.
  - a strong barrel ("fisheye-like") lens: radial distortion ``k1 = QUERY_K1`` (plumb_bob, as
    ``imgnav sim render --k1`` renders it) on a wider ``QUERY_HFOV_DEG`` camera: straight edges
    bend, scale changes towards the corners and the field of view differs from the map's (about
    61 deg across and 79 diagonally against the map's 50 and 61); -0.3 is near the strongest k1
    that the OpenCV model keeps one-to-one over the whole frame at that field of view (-0.33).
  - another day's light: lamps dimmed or brighter one by one and more ambient light
    (:func:`imgnav.sim.world_variants.relight`) under a lower exposure gain, so shading changes
    across the room and not by one factor; colours washed out towards grey (``SATURATION``), as
    cheap cameras' are.
  - motion blur: a directional blur of ``BLUR_PX`` pixels, mostly horizontal (the head pans, the
    body turns), then sensor noise and a JPEG ``QUERY_JPEG`` round trip (a low-rate stream).
  - poses off the route: each query stop lies between two reference stops, ``OFFSET_M`` to the
    left or right of the reference path (the side alternates), the body turned a little
    (``YAW_JITTER_DEG``); the pans are not the map's (``PAN_JITTER_DEG`` off its 45 deg grid),
    ``QUERY_PANS`` per stop.
  - another day's furniture: the chairs, the bench and a cabinet moved
    (:func:`imgnav.sim.world_variants.move_obstacles`, ``MOVES``), so some of what the map saw is
    no longer where it was.

Ground truth (as ``benchmarks/localise_lowres.py`` and ``imgnav eval localise``): an answer is correct
when the stored view's true camera position is within 1 m of the query's and its heading (robot
yaw + head pan) within 45 deg. Every query has at least one correct stored view (the table says
how many are answerable).

Measures, per method: recall@1 and recall@5 (a correct view among the first 1 or 5 answers);
PR AUC, the average precision of the top-1 answers ranked by the method's confidence (precision
= correct / answered and recall = correct / all queries as the confidence threshold falls; the area
is the step sum of precision times each correct answer's 1 / N of recall, tied confidences taken
together, so a method that knows when it is wrong scores near its recall and one that does not
scores lower); ms per query, the method's time given the query's SIFT (extracted once, timed
separately: per 160x120 frame natively and upsampled as the localiser does, and per 320x240 frame).

The methods (:data:`METHODS`, name -> factory): a factory gets the :class:`Reference` (map, index,
stored views with their images and SIFT) and returns a function from the queries, in route order,
to one :class:`Answer` each (stored views best first, and a confidence). A new descriptor (dense
VLAD, colour histogram, CNN GeM, a fusion, SeqSLAM) is one more entry; :func:`single_image` wraps
a per-query function, and a method that needs other features extracts them from ``Query.image``
(inside its timed call) and from ``StoredView.image`` (in its factory, not timed).

- ``localiser``: the product's :class:`imgnav.localise.localiser.Localiser` with default
  :class:`imgnav.params.Params`: the dense VLAD index (:mod:`imgnav.localise.global_descriptors`),
  and at 160x120 (below ``verify_min_width_px``) the shortlist in similarity order, each
  candidate still verified; confidence: the best candidate's verified score, which ``min_score``
  thresholds.
- ``localiser (SIFT VLAD, before)``: ``localise.descriptor = "sift"`` (VLAD of the detected SIFT,
  its own index trained in the factory) with the verified re-rank at every size: the localiser
  before issue 23, item 2.
- ``localiser, verified re-rank``: the dense index with the verified re-rank at every size.
- ``thumbnail (patch-normalised)`` and ``colour histogram``: one global descriptor each
  (:func:`~imgnav.localise.global_descriptors.thumbnail_descriptor`,
  :func:`~imgnav.localise.global_descriptors.colour_descriptor`), cosine ranking.
- ``fusion: ...``: the dense index's cosines fused with those cues', each z-scored over the
  stored views per query (weights ``THUMB``/``COLOUR`` from the validation sweep).
- ``brute force``: every stored view matched to the query by Lowe's ratio test ([M07] Eq. 4
  without verification), most matches wins; confidence: that count. The baseline.
- ``sequence HMM`` and ``sequence HMM (causal)``: the localiser's candidates re-decided by
  :func:`imgnav.localise.sequence.hmm_nodes` over the queries in route order (``imgnav localise
  --sequence``, smoothed or forward only), the answer the chosen node's best-matching view, as
  :mod:`imgnav.api.localise_run` does; confidence: that view's verified score.

Validation (``python benchmarks/localise_hard.py --validation``, :data:`VALIDATION`): the same
recipe in the office world along ``sample_runs/routes/office.csv``, its own furniture moved and
other seeds (94 stops, 752 views, 186 queries). Every setting of the dense descriptor (working
size, grid step and size, vocabulary, whitening, the query's centre crop, the ranking rule at
160x120) and the fusion weights were chosen on it, never on the reported lab set; the figures
are in ``docs/localise.md`` ("Low-resolution and wide-angle cameras").

Nothing here is a test; ``tests/benchmarks/test_localise_hard.py`` runs it at a toy size.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from itertools import groupby
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

sys.path.insert(0, str(Path(__file__).resolve().parent))
from localise_bench import Place  # the correct-answer rule: 1 m and 45 deg, as the lab-query benchmark

from imgnav.adapters.pose_table import read_waypoints
from imgnav.adapters.world_files import load_world
from imgnav.errors import LocalisationError
from imgnav.graph.build import SequenceBuilder, Stop
from imgnav.graph.features import SiftExtractor, descriptor_matrix
from imgnav.graph.model import Features, MapGraph
from imgnav.localise.global_descriptors import colour_descriptor, thumbnail_descriptor, working_grey
from imgnav.localise.index import RetrievalIndex
from imgnav.localise.index_train import train_index
from imgnav.localise.localiser import Candidate, Localisation, Localiser, verified_score
from imgnav.localise.seqslam import difference_matrix, frame_columns, seqslam_nodes
from imgnav.localise.sequence import hmm_nodes
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.session import CameraCalibration, DistortionModel, Frame, HeadAngles, Pose2D
from imgnav.sim.camera import DEFAULT_HFOV_RAD, Camera
from imgnav.sim.collision import collides
from imgnav.sim.render import SensorEffects, render_view
from imgnav.sim.route import CommandKind, route_commands
from imgnav.sim.scene import Scene
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.world import World
from imgnav.sim.world_variants import Move, move_obstacles, relight

Row = tuple[str, str, float, float]
Key = tuple[int, int]  # (node id, view index) of a stored view
F32 = NDArray[np.float32]

WORLD = "lab"
ROUTE = Path(__file__).resolve().parents[1] / "sample_runs" / "routes" / "lab-teach.csv"
SEED = 23
TOP_K = 5

# the reference pass: the sample runs' camera and recording
REF_SIZE = (320, 240)
REF_EFFECTS = SensorEffects(jpeg_quality=85)

# the query pass
QUERY_SIZE = (160, 120)
QUERY_HFOV_DEG = 56.0  # nominal (pinhole) field of view; the lens widens it to 61 deg across, 79 diagonally
QUERY_K1 = -0.30  # plumb_bob k1: at 56 deg the corners sit just inside where r (1 + k1 r^2) folds back (-0.33)
EXPOSURE = 0.7  # exposure gain of the query camera
LAMP_GAINS = (0.35, 1.3, 1.1, 0.5)  # the lab's four lamps on the query day
AMBIENT_GAIN = 1.25
SATURATION = 0.45  # colour kept (0 grey, 1 as rendered)
BLUR_PX = (2.0, 4.0)  # motion-blur length range, pixels
BLUR_ANGLE_DEG = 20.0  # the blur's direction: horizontal +- this
NOISE_STD = 3.0  # 8-bit units
QUERY_JPEG = 60
OFFSET_M = (0.2, 0.5)  # lateral offset range off the reference path
YAW_JITTER_DEG = 10.0
PAN_JITTER_DEG = 15.0
QUERY_PANS = 3  # views per query stop, 120 deg apart
MOVES = {  # another day's furniture (lab obstacle names)
    "chair 1": Move(0.45, -0.15, math.radians(35.0)),
    "chair 2": Move(-0.5, 0.05, math.radians(-50.0)),
    "chair 3": Move(0.3, -0.25, math.radians(80.0)),
    "bench": Move(0.45, -0.1, 0.0),
    "cabinet 3": Move(-0.7, 0.0, 0.0),
}


@dataclass(frozen=True, slots=True)
class Variant:
    """Where the benchmark is rendered: a world, its teach route, the query day's moved furniture, a seed."""

    name: str
    world: str
    route: Path
    moves: dict[str, Move]
    seed: int


LAB = Variant("lab", WORLD, ROUTE, MOVES, SEED)
# The validation variant, on which every setting of the new descriptors was chosen (never on ``LAB``):
# the same recipe in another world (the open-plan office, its sample route), its own furniture moved
# and other seeds. ``python benchmarks/localise_hard.py --validation`` prints its table.
VALIDATION = Variant("office (validation)", "office", ROUTE.parent / "office.csv", {
    "chair w1": Move(0.4, -0.2, math.radians(40.0)),
    "chair n1": Move(-0.45, 0.1, math.radians(-60.0)),
    "meeting chair 1": Move(0.3, 0.25, math.radians(70.0)),
    "coffee table": Move(0.35, -0.1, 0.0),
    "planter 2": Move(-0.5, 0.0, 0.0),
}, 71)  # fmt: skip


@dataclass(frozen=True, slots=True, eq=False)
class StoredView:
    """One view of the map with its ground truth and image (for methods with their own descriptors)."""

    key: Key
    frame_id: str
    place: Place
    image: NDArray[np.uint8]
    features: Features


@dataclass(slots=True, eq=False)
class Reference:
    """The map, its index and its stored views (``views`` in the map's node and view order)."""

    graph: MapGraph
    index: RetrievalIndex
    params: Params
    views: list[StoredView]
    stop_poses: list[Pose2D]  # the reference robot's true pose at each stop
    build_s: float
    train_s: float
    sift_ms: float  # SIFT per 320x240 frame
    variant: Variant = LAB


@dataclass(frozen=True, slots=True, eq=False)
class Query:
    """A query view: its image, ground truth and the SIFT the localiser extracts (upsampled first)."""

    frame_id: str
    stop: int
    offset_m: float  # signed lateral offset off the reference path (left positive)
    place: Place
    image: NDArray[np.uint8]
    features: Features


@dataclass(frozen=True, slots=True)
class Answer:
    """A method's answer for one query: stored views best first (up to ``TOP_K``) and its confidence."""

    ranked: tuple[Key, ...]
    confidence: float


Run = Callable[[Sequence[Query]], list[Answer]]
Method = Callable[[Reference], Run]


@dataclass(frozen=True, slots=True)
class Result:
    name: str
    recall_1: float
    recall_5: float
    pr_auc: float
    ms_per_query: float


@dataclass(frozen=True, slots=True)
class Bench:
    reference: Reference
    queries: list[Query]
    answerable: int
    query_native_ms: float  # SIFT per 160x120 frame as it is
    query_upsampled_ms: float  # the localiser's features(): upsampled to min_detect_width_px, then SIFT
    results: list[Result]
    seconds: float


# --- the two passes ---------------------------------------------------------------------------------


def query_world(world: World, moves: dict[str, Move] | None = None) -> World:
    """The query day's world: furniture moved (``moves``, default ``MOVES``), lamps and ambient light changed."""
    return relight(move_obstacles(world, MOVES if moves is None else moves), LAMP_GAINS, AMBIENT_GAIN)


def query_camera() -> Camera:
    w, h = QUERY_SIZE
    pinhole = CameraCalibration.from_fov(w, h, math.radians(QUERY_HFOV_DEG))
    distorted = CameraCalibration(w, h, pinhole.K, np.array([QUERY_K1, 0.0, 0.0, 0.0, 0.0]),
                                  DistortionModel.PLUMB_BOB)  # fmt: skip
    return Camera.from_calibration(distorted)


def reference_pass(stops: int | None = None, pans: int | None = None, params: Params | None = None,
                   variant: Variant = LAB) -> Reference:  # fmt: skip
    """Drive the route, photograph each stop's panorama at 320x240, build the map and train the index.

    Args:
        stops: photograph only the first this many stops (None: the whole route).
        pans: panorama views per stop (None: the robot model's 8).
        params: the map's params (default ``Params()``).
        variant: the world and route (default ``LAB``, the reported benchmark).
    """
    params = params or Params()
    world = load_world(variant.world)
    model = RobotModel() if pans is None else replace(RobotModel(), panorama_pans=pans)
    robot = SimRobot(world, seed=variant.seed, camera=Camera.default(*REF_SIZE, DEFAULT_HFOV_RAD), model=model,
                     effects=REF_EFFECTS)  # fmt: skip
    start = Pose2D(*world.start)
    graph = MapGraph(builder="sequence", sources=[f"sim:{variant.world}:{variant.route.name}"])
    builder = SequenceBuilder(graph, params)
    places: dict[str, Place] = {}
    images: dict[str, NDArray[np.uint8]] = {}
    stop_poses: list[Pose2D] = []
    build_s = 0.0

    def photograph() -> None:
        nonlocal build_s
        frames: list[Frame] = [robot.capture(pan, 0.0) for pan in model.panorama_pans_rad]
        pose = robot.true_pose
        stop_poses.append(pose)
        for f in frames:
            pan = f.head.pan_rad if f.head is not None else 0.0
            places[f.frame_id] = Place(pose.x_m, pose.y_m, pose.yaw_rad + pan)
            images[f.frame_id] = f.image
        t0 = time.perf_counter()
        builder.add(Stop(frames))
        build_s += time.perf_counter() - t0

    photograph()
    for cmd in route_commands(start, read_waypoints(variant.route)):
        if stops is not None and len(stop_poses) >= stops:
            break
        if cmd.kind is CommandKind.TURN:
            robot.turn(cmd.amount)
            continue
        robot.move(cmd.amount)
        photograph()
    t0 = time.perf_counter()
    index = train_index(graph, params.localise)
    train_s = time.perf_counter() - t0
    views = [StoredView((n.node_id, j), v.frame_id, places[v.frame_id], images[v.frame_id], v.features)
             for n in graph.nodes for j, v in enumerate(n.views)]  # fmt: skip
    sift = SiftExtractor(params.features)
    sample = views[:: max(1, len(views) // 40)]
    t0 = time.perf_counter()
    for v in sample:
        sift(v.image)
    sift_ms = (time.perf_counter() - t0) * 1e3 / len(sample)
    return Reference(graph, index, params, views, stop_poses, build_s, train_s, sift_ms, variant)


def motion_blur(image: NDArray[np.uint8], length_px: float, angle_rad: float) -> NDArray[np.uint8]:
    """``image`` smeared along a line of ``length_px`` pixels at ``angle_rad`` (0: horizontal)."""
    size = math.ceil(length_px) | 1
    kernel = np.zeros((size * 4, size * 4), np.float32)  # drawn 4x finer, then shrunk: sub-pixel lengths
    c, half = size * 2 - 0.5, length_px * 2.0
    dx, dy = half * math.cos(angle_rad), -half * math.sin(angle_rad)
    p0 = (round((c - dx) * 16), round((c - dy) * 16))
    p1 = (round((c + dx) * 16), round((c + dy) * 16))
    cv2.line(kernel, p0, p1, 1.0, 1, cv2.LINE_AA, shift=4)
    small = np.asarray(cv2.resize(kernel, (size, size), interpolation=cv2.INTER_AREA), np.float32)
    small = small / max(float(small.sum()), 1e-9)
    return np.asarray(cv2.filter2D(image, -1, small, borderType=cv2.BORDER_REFLECT), np.uint8)


def degrade(image: NDArray[np.uint8], rng: np.random.Generator) -> NDArray[np.uint8]:
    """The query camera after the lens: washed-out colour, motion blur, noise, a JPEG round trip."""
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY).astype(np.float32)[:, :, None]
    out = grey + SATURATION * (image.astype(np.float32) - grey)
    blurred = motion_blur(np.clip(out, 0, 255).astype(np.uint8), float(rng.uniform(*BLUR_PX)),
                          math.radians(float(rng.uniform(-BLUR_ANGLE_DEG, BLUR_ANGLE_DEG))))  # fmt: skip
    noisy = blurred.astype(np.float32) + rng.normal(0.0, NOISE_STD, blurred.shape).astype(np.float32)
    clean = np.clip(noisy, 0, 255).astype(np.uint8)
    ok, buf = cv2.imencode(".jpg", clean, [cv2.IMWRITE_JPEG_QUALITY, QUERY_JPEG])
    return np.asarray(cv2.imdecode(buf, cv2.IMREAD_COLOR), np.uint8) if ok else clean


def _query_poses(ref: Reference, faces_world: World, stops: int | None, rng: np.random.Generator
                 ) -> list[tuple[Pose2D, float]]:  # fmt: skip
    """(pose, signed offset) of each query stop: between consecutive reference stops, off to one side."""
    faces = Scene.from_world(faces_world).faces
    clearance = RobotModel().radius_m + 0.05
    out: list[tuple[Pose2D, float]] = []
    side = 1.0
    for a, b in zip(ref.stop_poses, ref.stop_poses[1:], strict=False):
        if stops is not None and len(out) >= stops:
            break
        dx, dy = b.x_m - a.x_m, b.y_m - a.y_m
        if math.hypot(dx, dy) < 0.1:
            continue
        along = math.atan2(dy, dx)
        mx, my = (a.x_m + b.x_m) / 2.0, (a.y_m + b.y_m) / 2.0
        wanted = float(rng.uniform(*OFFSET_M))
        yaw = along + math.radians(float(rng.uniform(-YAW_JITTER_DEG, YAW_JITTER_DEG)))
        for off in (side * wanted, -side * wanted, side * OFFSET_M[0], -side * OFFSET_M[0]):
            x, y = mx - off * math.sin(along), my + off * math.cos(along)
            if not bool(collides(faces, np.array([[x, y]]), clearance)[0]):
                out.append((Pose2D(x, y, math.remainder(yaw, 2.0 * math.pi)), off))
                break
        side = -side
    return out


def query_pass(ref: Reference, stops: int | None = None, pans: int = QUERY_PANS) -> tuple[list[Query], float, float]:
    """Render the hard queries; returns them with SIFT ms per frame (native 160x120, then upsampled as localised).

    Args:
        ref: the reference pass (the query stops lie between its stops).
        stops: the first this many query stops (None: one between each pair of reference stops).
        pans: views per query stop, ``360 / pans`` deg apart from a per-stop start, each jittered.
    """
    rng = np.random.default_rng(ref.variant.seed + 1)
    world = query_world(load_world(ref.variant.world), ref.variant.moves)
    scene, camera = Scene.from_world(world), query_camera()
    effects = SensorEffects(exposure=EXPOSURE, noise_std=0.0)  # noise after the blur (degrade)
    height = RobotModel().camera_height_m
    localiser = Localiser(ref.graph, ref.index, ref.params)
    native = SiftExtractor(ref.params.features)
    queries: list[Query] = []
    native_s = upsampled_s = 0.0
    limit = math.radians(170.0)  # the head's pan range
    for k, (pose, off) in enumerate(_query_poses(ref, world, stops, rng)):
        first = float(rng.uniform(-math.pi, math.pi))
        for j in range(pans):
            pan = math.remainder(first + j * 2.0 * math.pi / pans, 2.0 * math.pi)
            pan += math.radians(float(rng.uniform(-PAN_JITTER_DEG, PAN_JITTER_DEG)))
            pan = max(-limit, min(limit, math.remainder(pan, 2.0 * math.pi)))
            view = render_view(scene, camera, pose, HeadAngles(pan, 0.0), height, effects, rng)
            image = degrade(view.image, rng)
            t0 = time.perf_counter()
            native(image)
            t1 = time.perf_counter()
            feats = localiser.features(image)
            upsampled_s += time.perf_counter() - t1
            native_s += t1 - t0
            place = Place(pose.x_m, pose.y_m, pose.yaw_rad + pan)
            queries.append(Query(f"q{k:03d}-{j}", k, off, place, image, feats))
    n = max(len(queries), 1)
    return queries, native_s * 1e3 / n, upsampled_s * 1e3 / n


# --- methods ----------------------------------------------------------------------------------------


def single_image(answer: Callable[[Query], Answer]) -> Run:
    """A method that answers each query on its own."""

    def run(queries: Sequence[Query]) -> list[Answer]:
        return [answer(q) for q in queries]

    return run


NO_ANSWER = Answer((), -math.inf)


def _localise(loc: Localiser, q: Query) -> Localisation | None:
    try:
        return loc.localise(q.frame_id, q.features, TOP_K)
    except LocalisationError:  # no SIFT at all: not localised
        return None


def _from_localisation(r: Localisation | None) -> Answer:
    if r is None or r.best is None:
        return NO_ANSWER
    return Answer(tuple((c.node, c.view) for c in r.candidates), float(r.best.score))


def localiser_method(params: Params | None = None) -> Method:
    """The product's localiser with ``params`` (default: the map's), one image at a time.

    When ``params`` asks for another global descriptor than the map's index, the factory trains
    an index for it (not timed), as ``graph build`` with those params would.
    """

    def make(ref: Reference) -> Run:
        p = params or ref.params
        index = ref.index
        if p.localise != ref.params.localise:
            index = train_index(ref.graph, p.localise)
        loc = Localiser(ref.graph, index, p)
        return single_image(lambda q: _from_localisation(_localise(loc, q)))

    return make


def _similarity_answer(sims: F32, keys: Sequence[Key]) -> Answer:
    order = np.argsort(-sims, kind="stable")[:TOP_K]
    return Answer(tuple(keys[i] for i in order), float(sims[order[0]]))


def global_method(describe: Callable[[NDArray[np.uint8]], F32]) -> Method:
    """The stored views ranked by the cosine of one global descriptor (``describe``: image -> unit vector)."""

    def make(ref: Reference) -> Run:
        stored = np.stack([describe(v.image) for v in ref.views])
        keys = [v.key for v in ref.views]
        return single_image(lambda q: _similarity_answer(stored @ describe(q.image), keys))

    return make


def _thumbnail(image: NDArray[np.uint8]) -> F32:
    return thumbnail_descriptor(working_grey(image, 160), THUMB_WIDTH_PX, THUMB_PATCH_PX)


def _colour(image: NDArray[np.uint8]) -> F32:
    return colour_descriptor(image, 160, *COLOUR_BINS)


def _zscore(x: F32) -> F32:
    return np.asarray((x - x.mean()) / (x.std() + 1e-9), np.float32)


def fusion_method(weights: dict[str, float]) -> Method:
    """Dense VLAD (the map's index) fused with thumbnail and colour cues, each cue's similarities z-scored per query."""

    def make(ref: Reference) -> Run:
        index = ref.index if ref.index.descriptor == "dense" else train_index(ref.graph, replace(
            ref.params.localise, descriptor="dense"))  # fmt: skip
        cues = {"thumbnail": _thumbnail, "colour": _colour}
        stored = {name: np.stack([cues[name](v.image) for v in ref.views]) for name in weights}
        row = {(int(a), int(b)): i for i, (a, b) in enumerate(index.keys)}
        order = [row[v.key] for v in ref.views]
        vectors = index.vectors[order]
        keys = [v.key for v in ref.views]

        def answer(q: Query) -> Answer:
            fused = _zscore(vectors @ index.encode_image(q.image))
            for name, w in weights.items():
                fused = fused + w * _zscore(stored[name] @ cues[name](q.image))
            return _similarity_answer(fused, keys)

        return single_image(answer)

    return make


def ratio_count(query: F32, train: F32, ratio: float) -> int:
    """``len(ratio_matches(query, train, ratio))`` (Lowe's test, one match per train keypoint), vectorised."""
    if len(query) < 2 or len(train) < 2:
        return 0
    part = (train * train).sum(1)[None, :] - 2.0 * (query @ train.T)  # squared distance less |q|^2
    rows = np.arange(len(query))
    nearest = np.argmin(part, axis=1)
    best = part[rows, nearest].copy()
    part[rows, nearest] = np.inf
    second = part.min(axis=1)
    qq = (query * query).sum(1)
    best, second = np.maximum(best + qq, 0.0), np.maximum(second + qq, 0.0)
    return int(np.unique(nearest[best < (ratio * ratio) * second]).size)


def brute_force(ref: Reference) -> Run:
    """Every stored view matched by the ratio test; most matches first ([M07] Eq. 4, no verification)."""
    f = ref.params.features
    stored = [descriptor_matrix(v.features, f.root_sift) for v in ref.views]
    keys = [v.key for v in ref.views]

    def answer(q: Query) -> Answer:
        d = descriptor_matrix(q.features, f.root_sift)
        if not len(d):
            return NO_ANSWER
        counts = np.array([ratio_count(d, s, f.ratio) for s in stored])
        order = np.argsort(-counts, kind="stable")[:TOP_K]
        return Answer(tuple(keys[i] for i in order), float(counts[order[0]]))

    return single_image(answer)


def _seqslam(ref: Reference, queries: Sequence[Query], causal: bool) -> list[int]:
    """SeqSLAM's node for each query (as ``localise --sequence --sequence-method seqslam``): a query stop's
    views averaged into one frame."""
    vectors = np.stack([ref.index.encode(q.features) for q in queries])
    d = difference_matrix(vectors, ref.index.vectors, ref.index.keys, len(ref.graph.nodes))
    sizes = [len(list(group)) for _stop, group in groupby(queries, key=lambda q: q.stop)]
    frames = seqslam_nodes(frame_columns(d, sizes), ref.params.localise, causal)
    return [node for node, size in zip(frames, sizes, strict=True) for _ in range(size)]


def sequence_method(causal: bool, method: str = "hmm") -> Method:
    """The localiser's candidates re-decided over the query sequence by the HMM or SeqSLAM (as ``localise
    --sequence [--sequence-method seqslam]``)."""

    def make(ref: Reference) -> Run:
        loc = Localiser(ref.graph, ref.index, ref.params)

        def run(queries: Sequence[Query]) -> list[Answer]:
            results = [_localise(loc, q) for q in queries]
            scores = []
            for r in results:
                by_node: dict[int, float] = {}
                for c in r.candidates if r is not None else ():
                    by_node[c.node] = max(by_node.get(c.node, 0.0), float(c.score))
                scores.append(by_node)
            if method == "seqslam":
                nodes = _seqslam(ref, queries, causal)
            else:
                nodes = hmm_nodes(scores, ref.graph, ref.params.localise, causal)
            out = []
            for q, r, node in zip(queries, results, nodes, strict=True):
                if r is None:
                    out.append(NO_ANSWER)
                    continue
                mine = [c for c in r.candidates if c.node == node]
                if not mine:  # the HMM chose a node the shortlist missed: match its views now
                    for j, view in enumerate(ref.graph.nodes[node].views):
                        matches, score, _ = verified_score(q.features, view.features, ref.params)
                        mine.append(Candidate(node, j, view.frame_id, 0.0, matches, score))
                best = max(mine, key=lambda c: (c.score, c.similarity))
                ranked = [best, *(c for c in r.candidates if c is not best)][:TOP_K]
                out.append(Answer(tuple((c.node, c.view) for c in ranked), float(best.score)))
            return out

        return run

    return make


def _no_verify(p: Params) -> Params:
    return replace(p, localise=replace(p.localise, verify="none"))


def _descriptor(p: Params, descriptor: str, verify_min_width_px: int | None = None) -> Params:
    loc = replace(p.localise, descriptor=descriptor)
    if verify_min_width_px is not None:
        loc = replace(loc, verify_min_width_px=verify_min_width_px)
    return replace(p, localise=loc)


THUMB_WIDTH_PX, THUMB_PATCH_PX = 24, 12  # the thumbnail's best on the validation variant (0.505; 32/8 0.452)
COLOUR_BINS = (8, 3, 8)  # hue x saturation, grey: the colour histogram's best on validation (0.081)

METHODS: dict[str, Method] = {
    "brute force (baseline)": brute_force,
    "localiser (SIFT VLAD, before)": localiser_method(_descriptor(Params(), "sift", 0)),
    "localiser": localiser_method(),
    "localiser, verified re-rank": localiser_method(_descriptor(Params(), "dense", 0)),
    "thumbnail (patch-normalised)": global_method(_thumbnail),
    "colour histogram": global_method(_colour),
    "fusion: dense + thumbnail": fusion_method({"thumbnail": 0.2}),
    "fusion: dense + thumb + colour": fusion_method({"thumbnail": 0.2, "colour": 0.1}),
    "sequence HMM": sequence_method(causal=False),
    "sequence HMM (causal)": sequence_method(causal=True),
    "sequence SeqSLAM": sequence_method(causal=False, method="seqslam"),
    "sequence SeqSLAM (causal)": sequence_method(causal=True, method="seqslam"),
}
BASELINE = "brute force (baseline)"


# --- scoring ----------------------------------------------------------------------------------------


def average_precision(correct: Sequence[bool], confidence: Sequence[float]) -> float:
    """PR AUC of top-1 answers: the step area of precision over recall (= correct / all) as the threshold falls."""
    n = len(correct)
    if n == 0:
        return 0.0
    conf = np.asarray(confidence, np.float64)
    hit = np.asarray(correct, bool)
    area, answered, right = 0.0, 0, 0
    for level in np.unique(conf)[::-1]:  # tied confidences enter together
        sel = conf == level
        answered += int(sel.sum())
        gained = int(hit[sel].sum())
        right += gained
        area += (right / answered) * gained / n
    return area


def score(ref: Reference, queries: Sequence[Query], answers: Sequence[Answer], seconds: float, name: str) -> Result:
    place = {v.key: v.place for v in ref.views}
    top1 = [bool(a.ranked) and place[a.ranked[0]].near(q.place) for q, a in zip(queries, answers, strict=True)]
    top5 = [any(place[k].near(q.place) for k in a.ranked[:TOP_K]) for q, a in zip(queries, answers, strict=True)]
    n = max(len(queries), 1)
    ap = average_precision(top1, [a.confidence for a in answers])
    return Result(name, sum(top1) / n, sum(top5) / n, ap, seconds * 1e3 / n)


def evaluate(ref: Reference, queries: Sequence[Query], methods: dict[str, Method] | None = None) -> list[Result]:
    """Each method's recall@1, recall@5, PR AUC and ms per query (its factory's set-up not timed)."""
    out = []
    for name, make in (methods or METHODS).items():
        run = make(ref)
        t0 = time.perf_counter()
        answers = run(queries)
        out.append(score(ref, queries, answers, time.perf_counter() - t0, name))
    return out


def bench(ref_stops: int | None = None, ref_pans: int | None = None, query_stops: int | None = None,
          query_pans: int = QUERY_PANS, methods: dict[str, Method] | None = None, variant: Variant = LAB
          ) -> Bench:  # fmt: skip
    """Both passes and every method (the defaults: the whole benchmark)."""
    t0 = time.perf_counter()
    ref = reference_pass(ref_stops, ref_pans, variant=variant)
    queries, native_ms, upsampled_ms = query_pass(ref, query_stops, query_pans)
    answerable = sum(any(v.place.near(q.place) for v in ref.views) for q in queries)
    results = evaluate(ref, queries, methods)
    return Bench(ref, queries, answerable, native_ms, upsampled_ms, results, time.perf_counter() - t0)


# --- output -----------------------------------------------------------------------------------------


def _setting(b: Bench) -> str:
    ref = b.reference
    nodes, views = len(ref.graph.nodes), len(ref.views)
    return (f"{nodes} stops x {views // max(nodes, 1)} pans = {views} views at {REF_SIZE[0]}x{REF_SIZE[1]}; "
            f"{len(b.queries)} queries ({b.answerable} answerable) at {QUERY_SIZE[0]}x{QUERY_SIZE[1]}")  # fmt: skip


def rows() -> list[Row]:
    """``benchmarks/run.py``'s rows; ratios against brute force (recall, AUC, time) and the 320x240 SIFT."""
    b = bench()
    base = next(r for r in b.results if r.name == BASELINE)
    out: list[Row] = []
    for metric, attr in (("hard recall@1", "recall_1"), ("hard recall@5", "recall_5"), ("hard PR AUC", "pr_auc"),
                         ("hard ms/query after SIFT", "ms_per_query")):  # fmt: skip
        ref_value = float(getattr(base, attr))
        for r in b.results:
            value = float(getattr(r, attr))
            out.append((metric, r.name, value, value / ref_value if ref_value else math.nan))
    sift = b.reference.sift_ms
    out += [
        ("hard SIFT ms/frame", "320x240 reference (baseline)", sift, 1.0),
        ("hard SIFT ms/frame", "160x120 query, native", b.query_native_ms, b.query_native_ms / sift),
        ("hard SIFT ms/frame", "160x120 query, upsampled x2", b.query_upsampled_ms, b.query_upsampled_ms / sift),
        ("hard total s", f"{len(b.reference.views)} views, {len(b.queries)} queries", b.seconds, 1.0),
    ]
    return out


def print_table(b: Bench) -> None:
    ref = b.reference
    print(f"localise-hard ({ref.variant.name}): {_setting(b)}")
    print(f"  queries: k1 {QUERY_K1}, {QUERY_HFOV_DEG:.0f} deg nominal, exposure {EXPOSURE}, lamps x{LAMP_GAINS}, "
          f"blur {BLUR_PX[0]:.0f}-{BLUR_PX[1]:.0f} px, noise {NOISE_STD}, JPEG {QUERY_JPEG}, "
          f"{OFFSET_M[0]}-{OFFSET_M[1]} m off the route, {len(ref.variant.moves)} obstacles moved")  # fmt: skip
    print(f"  map: {len(ref.graph.nodes)} nodes, {len(ref.graph.edges)} edges, built in {ref.build_s:.1f} s "
          f"(SIFT, relative poses); train_index {ref.train_s:.1f} s")  # fmt: skip
    print(f"{'method':<30} {'recall@1':>9} {'recall@5':>9} {'PR AUC':>7} {'ms/query':>9}")
    for r in b.results:
        print(f"{r.name:<30} {r.recall_1:>9.3f} {r.recall_5:>9.3f} {r.pr_auc:>7.3f} {r.ms_per_query:>9.1f}")
    print("PR AUC: average precision of the top-1 answers ranked by confidence (step area, ties together); "
          "ms/query after the query's SIFT")  # fmt: skip
    print(f"SIFT ms per frame: 320x240 {ref.sift_ms:.1f}; 160x120 native {b.query_native_ms:.1f}, "
          f"upsampled to {ref.params.localise.min_detect_width_px} px wide {b.query_upsampled_ms:.1f}")  # fmt: skip
    print(f"total {b.seconds:.0f} s")


def main(argv: list[str]) -> None:
    print_table(bench(variant=VALIDATION if "--validation" in argv else LAB))


if __name__ == "__main__":
    main(sys.argv[1:])
