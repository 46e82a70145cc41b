"""A picture of an exploration's coverage: which free floor was seen, which was missed, and the path.

Drawn over the world's top view (:func:`imgnav.sim.topdown.draw_map`): every coverage cell seen in
some floor view is green, a reachable cell never seen red (what the exploration missed), a cell the
robot's body cannot reach and never saw grey; the true path joins the stops, and a cross marks each
bump (a simulated run's).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from imgnav.evaluation.explore import CoverageFloor, ExploreScore
from imgnav.sim.topdown import BUMP_BGR, CellLayer, MapLayers, draw_map
from imgnav.sim.world import World

SEEN_BGR = (80, 190, 60)
MISSED_BGR = (60, 60, 230)
OUT_OF_REACH_BGR = (170, 170, 170)


def draw_coverage(world: World, floor: CoverageFloor, score: ExploreScore, px_per_m: float = 60.0) -> NDArray[np.uint8]:
    """(H, W, 3) uint8 BGR: ``score``'s seen cells over ``world``, with the stops' true path.

    Raises:
        ValueError: ``score.seen`` is not a mask of ``floor``'s cells.
    """
    seen = score.seen
    if seen.shape != (len(floor.grid.centres_xy),):
        msg = f"the score's seen mask has {seen.shape} cells, the floor {len(floor.grid.centres_xy)}"
        raise ValueError(msg)
    colors = np.empty((len(seen), 3), dtype=np.uint8)
    colors[:] = OUT_OF_REACH_BGR
    colors[floor.reachable] = MISSED_BGR
    colors[seen] = SEEN_BGR
    legend = ((f"seen {score.coverage:.1%}", SEEN_BGR),
              (f"missed (reachable {1.0 - score.coverage_reachable:.1%})", MISSED_BGR),
              ("out of reach", OUT_OF_REACH_BGR), (_bumps_label(score), BUMP_BGR))  # fmt: skip
    cells = CellLayer(floor.grid.centres_xy, floor.grid.cell_m, colors)
    return draw_map(world, MapLayers(truth=score.path, cells=cells, legend=legend, bumps=score.bumps), px_per_m)


def _bumps_label(score: ExploreScore) -> str:
    """A recording's bumps are counted from its commands, not placed: the legend says how many are drawn."""
    placed = len(score.bumps)
    return f"bumps {score.collisions}" + ("" if placed == score.collisions else f" ({placed} drawn)")


__all__ = ["MISSED_BGR", "OUT_OF_REACH_BGR", "SEEN_BGR", "draw_coverage"]
