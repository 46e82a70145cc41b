"""Map exports read back by their own tools: networkx GraphML, JSON, MCAP (mcap-ros2 and rosbags)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import networkx as nx
import pytest
from graph.graph_builders import square_graph
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from imgnav.adapters.graph_export import GRAPH_TOPIC, export_graphml, export_json, export_mcap
from imgnav.errors import InputError
from imgnav.graph.model import MapGraph
from imgnav.graph.summary import graph_stats, to_networkx


def test_graphml_round_trip(tmp_path: Path) -> None:
    graph = square_graph()
    path = export_graphml(graph, tmp_path / "map.graphml")
    assert path.is_file() and not (tmp_path / "map.graphml.partial").exists()
    back = nx.read_graphml(path, node_type=int)
    expected = to_networkx(graph)
    assert sorted(back.nodes) == sorted(expected.nodes)
    assert {frozenset(e) for e in back.edges} == {frozenset(e) for e in expected.edges}
    for n, attrs in expected.nodes(data=True):
        assert back.nodes[n] == pytest.approx(attrs)
    for a, b, attrs in expected.edges(data=True):
        assert back.edges[a, b] == pytest.approx(attrs)
    assert back.graph["builder"] == "sequence" and back.graph["sources"] == "run.mcap"


def test_json_round_trip(tmp_path: Path) -> None:
    graph = square_graph()
    path = export_json(graph, tmp_path / "map.json")
    data = json.loads(path.read_text())
    assert data["format"] == "imgnav-graph" and data["params"] == {}
    assert [n["id"] for n in data["nodes"]] == list(range(7))
    assert [(e["a"], e["b"]) for e in data["edges"]] == [(0, 1), (0, 3), (1, 2), (2, 3), (4, 5)]
    assert data["nodes"][2]["flags"] == ["station"] and len(data["nodes"][0]["views"]) == 3
    assert data["edges"][1]["T_a_b"]["yaw_rad"] == pytest.approx(-math.pi / 2)
    assert data["stats"] == json.loads(json.dumps(graph_stats(graph)))
    assert "jpeg" not in path.read_text().replace("jpeg_bytes", "")
    assert export_json(graph, tmp_path / "again.json").read_bytes() == path.read_bytes()  # stable


def test_json_of_an_empty_graph(tmp_path: Path) -> None:
    data = json.loads(export_json(MapGraph(), tmp_path / "empty.json").read_text())
    assert data["nodes"] == [] and data["edges"] == [] and data["stats"]["nodes"] == 0


def test_export_to_a_missing_folder_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="cannot write"):
        export_json(square_graph(), tmp_path / "no" / "map.json")
    with pytest.raises(InputError, match="cannot write"):
        export_graphml(square_graph(), tmp_path / "no" / "map.graphml")
    with pytest.raises(InputError, match="cannot write"):
        export_mcap(square_graph(), tmp_path / "no" / "map.mcap")


def test_mcap_scene_read_by_mcap_ros2(tmp_path: Path) -> None:
    path = export_mcap(square_graph(), tmp_path / "map.mcap")
    with open(path, "rb") as file:
        decoded = list(make_reader(file, decoder_factories=[DecoderFactory()]).iter_decoded_messages())
    assert len(decoded) == 1
    _schema, channel, _message, scene = decoded[0]
    assert channel.topic == GRAPH_TOPIC
    (entity,) = scene.entities
    assert entity.frame_id == "map" and len(entity.spheres) == 7 and len(entity.lines) == 5
    assert len(entity.texts) == 7 and entity.texts[2].text == "2 station"
    assert (entity.spheres[1].pose.position.x, entity.spheres[1].pose.position.y) == (1.0, 0.0)
    assert entity.spheres[2].color.r == 1.0 and entity.spheres[2].color.g == 0.0  # the station
    assert [(p.x, p.y) for p in entity.lines[0].points] == [(0.0, 0.0), (1.0, 0.0)]


def test_mcap_scene_read_by_rosbags(tmp_path: Path) -> None:
    path = export_mcap(square_graph(), tmp_path / "map.mcap")
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        messages = [reader.deserialize(raw, c.msgtype) for c, _t, raw in reader.messages()]
    (scene,) = messages
    assert len(scene.entities[0].spheres) == 7 and len(scene.entities[0].lines) == 5


def test_mcap_of_an_empty_graph(tmp_path: Path) -> None:
    path = export_mcap(MapGraph(), tmp_path / "empty.mcap")
    with open(path, "rb") as file:
        (decoded,) = list(make_reader(file, decoder_factories=[DecoderFactory()]).iter_decoded_messages())
    assert decoded.decoded_message.entities[0].spheres == []
