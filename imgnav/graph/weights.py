"""[M07] III-C edge weights learned on use: -10 for the edge followed, +10 for the ones passed over.

"Once an edge has been followed, its weight is decreased. ... if an edge is not used, its weight
is increased. If its value is above a certain threshold, the edge is removed" ([M07] III-C; IV:
initial 100, step 10, threshold 150). A choice point offers the edges leaving the current
vertex towards the views it matched; the one taken is reinforced, the others decay.
"""

from __future__ import annotations

from collections.abc import Iterable

from imgnav.errors import MappingError
from imgnav.graph.model import MapGraph
from imgnav.params import GraphParams


def _key(a: int, b: int) -> tuple[int, int]:
    return (min(a, b), max(a, b))


def update_weights(graph: MapGraph, followed: tuple[int, int] | None, offered: Iterable[tuple[int, int]],
                   params: GraphParams) -> list[tuple[int, int]]:  # fmt: skip
    """Reinforce the followed edge, decay the other offered ones, remove those above the threshold.

    Args:
        graph: the map (changed in place).
        followed: the edge the robot took (either node order), or None when it took none.
        offered: the edges it could have taken at this choice point.
        params: ``weight_step`` and ``weight_remove``.

    Returns:
        The edges removed.

    Raises:
        MappingError: an edge named is not in the map.
    """
    keys = {_key(*e) for e in offered}
    taken = _key(*followed) if followed is not None else None
    if taken is not None:
        keys.add(taken)
    missing = sorted(k for k in keys if k not in graph.edges)
    if missing:
        msg = f"edges {missing} are not in the map"
        raise MappingError(msg)
    removed = []
    for key in sorted(keys):
        edge = graph.edges[key]
        edge.weight_m07 += -params.weight_step if key == taken else params.weight_step
        if edge.weight_m07 > params.weight_remove:
            del graph.edges[key]
            removed.append(key)
    return removed


__all__ = ["update_weights"]
