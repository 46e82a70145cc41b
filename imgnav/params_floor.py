"""Floor segmentation parameters ([S08] Sect. II-A): the stage owned by imgnav/perception/floor*.py.

This module holds :class:`FloorParams` (every tunable constant of floor segmentation, the paper's
values the defaults where [S08] gives them, with the ``first_view_*`` values a first view uses) and
the two choices it names, :class:`FloorMethod` (which segmentation runs) and
:class:`SuperpixelAlgorithm` (which over-segmentation); :mod:`imgnav.params` gathers it into
:class:`imgnav.params.Params` and re-exports these names.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import StrEnum


# --- floor segmentation ([S08] Sect. II-A); this block is owned by imgnav/perception/floor*.py ---
class SuperpixelAlgorithm(StrEnum):
    """``cv2.ximgproc`` over-segmentation algorithms ([S08] II-A uses graph-based segmentation, ref. [12])."""

    GRAPH = "graph"  # Felzenszwalb-Huttenlocher, [S08] ref. [12]
    SLIC = "slic"
    SEEDS = "seeds"
    SCAN = "scan"  # ScanSegment


class FloorMethod(StrEnum):
    """Which floor segmentation method to run (``imgnav.perception.floor``)."""

    LEARNED = "learned"  # a network trained on simulator renders (floor_learned.py); the default
    CLASSICAL = "classical"  # S08 plus a background model, position prior, connectivity and clean-up
    S08 = "s08"  # [S08] Sect. II-A as published


@dataclass(frozen=True, slots=True)
class FloorParams:
    """Floor segmentation constants; the paper's values are the defaults where [S08] gives them.

    [S08] II-A gives the structure (superpixels, adaptive HSV histogram, Eq. 1 with an entropy
    threshold, a Sobel texture cue, a trapezoid seed) but no numbers; the values below without a
    citation were chosen on the simulator and checked on floor-dev (see benchmarks/floor_eval.py).
    """

    # the method where a caller names none: explore, drive and the library's segment_floor(). The
    # commands segment, horizons and eval default to learned; explore and drive stay classical until
    # the closed loop is measured with the learned floor (issue 21, item 7): their drive checks
    # read the colour model's histograms
    method: FloorMethod = FloorMethod.CLASSICAL
    seed_bottom_width: float = 0.6  # [S08] II-A: trapezoid at the bottom of the first view (fraction of width)
    seed_top_width: float = 0.3  # its top edge, fraction of the image width
    seed_height: float = 0.2  # its height, fraction of the image height
    work_width_px: int = 160  # images are segmented at this width, the mask is scaled back (speed)
    hist_bins_h: int = 16  # [S08] II-A: HSV histogram ([S08] ref. [13]); hue bins
    hist_bins_s: int = 8  # saturation bins
    hist_bins_v: int = 8  # value bins
    entropy_scale: float = 0.5  # [S08] Eq. 1: T = entropy_scale * exp(-entropy) (rule in histogram.py)
    score_threshold: float = 0.5  # [S08] II-A: X(S_i) above this labels S_i floor
    adapt_rate: float = 0.3  # [S08] II-A "adaptive" histogram: weight of the new frame's floor
    s08_superpixels: SuperpixelAlgorithm = SuperpixelAlgorithm.SLIC  # measured: best IoU per ms (floor_eval.py)
    default_superpixels: SuperpixelAlgorithm = SuperpixelAlgorithm.SLIC  # graph ([S08] [12]): +0.01 IoU, 1.4x slower
    superpixel_size_px: int = 8  # SEEDS/SLIC/ScanSegment grid step at the working resolution
    superpixel_iterations: int = 4  # SEEDS/SLIC refinement iterations
    graph_sigma: float = 0.5  # graph segmentation pre-smoothing ([S08] ref. [12]: sigma 0.5)
    graph_k: float = 100.0  # its scale k, larger gives bigger segments (tuned on floor-dev: 100 vs 300)
    graph_min_size_px: int = 20  # its smallest segment
    edge_threshold: float = 80.0  # [S08] II-A texture cue: Sobel magnitude of a strong edge (0..1020)
    edge_step_px: int = 3  # [S08] II-A: texture measured "at regular intervals" along edges
    patch_offset_px: int = 3  # patch centres this far either side of the edge, along the gradient
    patch_radius_px: int = 2  # patches are (2r+1)^2 pixels
    texture_rgb_threshold: float = 40.0  # [S08] II-A: mean-RGB distance that is a "large difference"
    texture_var_ratio: float = 6.0  # [S08] II-A: intensity-variance ratio that is a "large difference"
    blocked_agreement: float = 0.35  # seed pixels the carried model calls floor below this: blocked ahead
    new_floor_agreement: float = 0.05  # ...unless the whole image agrees less than this: a new floor, re-learn
    learned_model: str = ""  # learned method: ONNX floor model to run ("" = the one imgnav ships)
    learned_threshold: float = 0.5  # learned method: floor where the network's probability exceeds this
    # learned method, adaptation (floor_adapt.py): weight of the session's driven-over colour log-odds
    # added to the network's logit; 1 = naive Bayes of two independent cues, 0 = off (not tuned)
    adapt_weight: float = 1.0
    new_floor_frames: int = 1  # ...that many frames running (2 fixes the arena pen boards, delays floor changes)
    background_height: float = 0.2  # default method: background colours learned from this top band
    background_weight: float = 0.5  # default method: prior mass of the uniform part of the background model
    prior_strength: float = 1.0  # default method: log-odds of the vertical position prior (bottom +, top -)
    smooth_histograms: bool = True  # default method: spread histogram mass to neighbouring HSV bins
    floor_mix: float = 0.02  # default method: uniform mass mixed into the floor model (no zero likelihoods)
    close_px: int = 3  # default method: morphological closing kernel at the working resolution (0 = off)
    hole_max_fraction: float = 0.01  # default method: fill non-floor holes up to this fraction of the image
    keep_connected: bool = True  # default method: keep only floor connected to the seed region
    refit: bool = False  # default method: second pass with floor/background models refitted to pass one
    use_texture: bool = False  # default method: apply [S08]'s texture cue as well
    grabcut_iterations: int = 0  # default method: GrabCut refinement iterations (0 = off)
    grabcut_width_px: int = 96  # default method: GrabCut runs at this width
    edge_penalty: float = 0.0  # default: log-odds above each column's first horizontal edge (0 = off; sim grid)
    edge_canny_low: float = 50.0  # its Canny thresholds (working-resolution grey levels)
    edge_canny_high: float = 150.0
    edge_skip: float = 0.05  # the scan starts this fraction of the height above the bottom row
    edge_min_width_px: int = 4  # edge fragments narrower than this (working-res columns) are floor texture, ignored
    grow_edge_max: float = 0.0  # default: grow floor superpixels across boundaries less edged than this (0 = off)
    # A first view (no carried model, or one that has learned nothing) has no learned floor, so it
    # leans on geometry and position: the default method then uses these in place of the fields
    # without the prefix (``FloorParams.first_view``); later frames of a session use the plain ones.
    # Tuned on floor-dev (benchmarks/floor_search.py, 2-fold by clip): its search ended at 0.569 on all
    # 109 photos but gained only 0.005-0.02 on held-out clips and hurt the simulator's first views, so
    # these are milder values between it and the previous defaults: 0.560 on floor-dev (0.498 before);
    # 0.564 with edge_min_width_px = 4 (picked by both folds, gained on the held-out one).
    first_view_prior_strength: float = 2.0
    first_view_background_height: float = 0.3
    first_view_background_weight: float = 0.6
    first_view_background_above_edge: bool = True  # background also learned above each column's first edge
    first_view_edge_penalty: float = 3.0
    first_view_grow_edge_max: float = 0.5
    first_view_grabcut_iterations: int = 1
    first_view_grabcut_width_px: int = 48

    def first_view(self) -> FloorParams:
        """These parameters with the ``first_view_*`` values in place of their plain counterparts."""
        return replace(
            self,
            prior_strength=self.first_view_prior_strength,
            background_height=self.first_view_background_height,
            background_weight=self.first_view_background_weight,
            edge_penalty=self.first_view_edge_penalty,
            grow_edge_max=self.first_view_grow_edge_max,
            grabcut_iterations=self.first_view_grabcut_iterations,
            grabcut_width_px=self.first_view_grabcut_width_px,
        )


__all__ = ["FloorMethod", "FloorParams", "SuperpixelAlgorithm"]
