"""The station's marker, rendered from in front of it, reads the right way round (its own id)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from imgnav.adapters.world_files import builtin_worlds, load_world
from imgnav.graph.station import station_markers
from imgnav.session import HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, render_view
from imgnav.sim.scene import Scene


@pytest.mark.parametrize("name", ["lab", "corridor-t", "aibo-arena"])
def test_marker_seen_from_the_front_decodes_as_its_id(name: str) -> None:
    assert name in builtin_worlds()
    world = load_world(name)
    st = world.station
    assert st is not None
    x = st.position[0] + 1.2 * math.cos(st.yaw_rad)
    y = st.position[1] + 1.2 * math.sin(st.yaw_rad)
    pose = Pose2D(x, y, st.yaw_rad + math.pi)  # 1.2 m in front, facing it
    view = render_view(Scene.from_world(world), Camera.default(), pose, HeadAngles(0.0, math.radians(10.0)), 0.4,
                       SensorEffects(noise_std=0.0), np.random.default_rng(0))  # fmt: skip
    assert station_markers(view.image) == [st.marker_id]
