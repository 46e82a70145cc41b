"""``imgnav session info/import/recover`` driven as a user would: a subprocess, exit codes, output."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from cli_runner import assert_one_error_line, imgnav
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from synthetic import make_frames, write_session

from imgnav import __version__
from imgnav.adapters.config_files import save_calibration
from imgnav.adapters.mcap import open_session
from imgnav.adapters.mcap.reader import message_counts
from imgnav.session import CameraCalibration

WIDTH, HEIGHT = 64, 48
BASE_NS = 1_700_000_000_000_000_000


# --- info -------------------------------------------------------------------------------------


@pytest.fixture
def run_mcap(tmp_path: Path) -> Path:
    return write_session(tmp_path / "run.mcap", make_frames(6, WIDTH, HEIGHT))


def test_info_table_lists_topics_and_counts(run_mcap: Path) -> None:
    result = imgnav("session", "info", run_mcap)
    assert result.returncode == 0, result.stderr
    rows = {line.split()[1]: line.split() for line in result.stdout.splitlines() if line.startswith("│ /")}
    expected = {
        "/camera/camera_info": "1",
        "/camera/image/compressed": "6",
        "/odom": "6",
        "/head/joint_states": "6",
        "/imgnav/frame_id": "6",
    }
    for topic, count in expected.items():
        assert topic in rows, f"{topic} missing from\n{result.stdout}"
        assert rows[topic][7] == count
    assert "64x48" in result.stdout
    assert result.stderr == ""


def test_info_json(run_mcap: Path) -> None:
    result = imgnav("session", "info", run_mcap, "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    counts = message_counts(run_mcap)
    assert info["message_count"] == sum(counts.values())
    assert {t["topic"]: t["count"] for t in info["topics"]} == dict(counts)
    assert info["image_size"] == [WIDTH, HEIGHT]
    assert info["image_topic"] == "/camera/image/compressed"
    assert info["has_calibration"] is True
    assert info["has_odometry"] is True
    assert info["damage"] is None
    assert info["start_ns"] == BASE_NS
    assert info["end_ns"] == BASE_NS + 5 * 100_000_000


# --- import -----------------------------------------------------------------------------------


def _image(seed: int) -> np.ndarray:
    # smooth gradients plus noise, so JPEG's loss is visible but the picture is distinct per seed
    rng = np.random.default_rng(seed)
    ramp = np.linspace(0, 200, WIDTH, dtype=np.float64)[None, :, None]
    noise = rng.integers(0, 55, (HEIGHT, WIDTH, 3))
    return (ramp + noise).astype(np.uint8)


def _encode(image: np.ndarray, suffix: str) -> bytes:
    ok, buf = cv2.imencode(suffix, image)
    assert ok
    return buf.tobytes()


@pytest.fixture
def image_folder(tmp_path: Path) -> Path:
    """Three images written out of name order (PNG and JPEG), plus a file that is not one."""
    folder = tmp_path / "images"
    folder.mkdir()
    for seed, name in enumerate(("b_0002.png", "a_0001.jpg", "c_0003.jpeg")):
        suffix = ".png" if name.endswith(".png") else ".jpg"
        (folder / name).write_bytes(_encode(_image(seed), suffix))
    (folder / "notes.txt").write_text("not an image")
    return folder


@pytest.fixture
def calib_file(tmp_path: Path) -> tuple[Path, CameraCalibration]:
    K = np.array([[58.0, 0.0, 31.75], [0.0, 59.5, 23.25], [0.0, 0.0, 1.0]])
    calib = CameraCalibration(WIDTH, HEIGHT, K, np.array([-0.12, 0.02, 0.001, -0.0005, 0.0]), frame_id="head_cam")
    path = tmp_path / "calib.yaml"
    save_calibration(calib, path)
    return path, calib


POSES = {  # frame_id: (x_m, y_m, yaw_rad, stamp_ns, pan_rad, tilt_rad)
    "a_0001": (0.0, 0.0, 0.0, BASE_NS, -math.pi / 2, math.radians(30.0)),
    "b_0002": (0.25, -0.5, 1.25, BASE_NS + 100_000_000, 0.0, 0.0),
    "c_0003": (0.5, -1.0, -2.5, BASE_NS + 200_000_001, math.pi / 4, math.radians(30.0)),
}


@pytest.fixture
def poses_file(tmp_path: Path) -> Path:
    lines = ["frame_id,x_m,y_m,yaw_rad,stamp_ns,pan_rad,tilt_rad"]
    lines += [f"{name},{x!r},{y!r},{yaw!r},{t},{p!r},{q!r}" for name, (x, y, yaw, t, p, q) in POSES.items()]
    lines.append(f"ghost,1,1,1,{BASE_NS + 900_000_000},0,0")  # names no image
    path = tmp_path / "poses.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_import_folder_with_calibration_and_poses(
    tmp_path: Path, image_folder: Path, calib_file: tuple[Path, CameraCalibration], poses_file: Path
) -> None:
    out = tmp_path / "out.mcap"
    calib_path, calib = calib_file
    result = imgnav("session", "import", image_folder, "-o", out, "--calib", calib_path, "--poses", poses_file)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f"wrote 3 frames (3 with a pose) to {out}"
    assert "1 pose rows name no image, e.g. 'ghost'" in result.stderr

    frames = list(open_session(out).frames())
    assert [f.frame_id for f in frames] == ["a_0001", "b_0002", "c_0003"]
    for frame in frames:
        x, y, yaw, stamp, pan, tilt = POSES[frame.frame_id]
        assert frame.stamp_ns == stamp
        assert frame.odom is not None
        assert (frame.odom.x_m, frame.odom.y_m) == (x, y)
        assert frame.odom.yaw_rad == pytest.approx(yaw, abs=1e-12)
        assert frame.head is not None
        assert frame.head.pan_rad == pytest.approx(pan, abs=1e-12)
        assert frame.head.tilt_rad == pytest.approx(tilt, abs=1e-12)
        assert frame.calibration is not None
        assert frame.calibration.same_as(calib), (frame.calibration.K, frame.calibration.D)

    # the stored images are the files' own bytes: JPEG decodes as the file does, PNG losslessly
    for frame in frames:
        (path,) = image_folder.glob(f"{frame.frame_id}.*")
        expected = cv2.imdecode(np.frombuffer(path.read_bytes(), np.uint8), cv2.IMREAD_COLOR)
        np.testing.assert_array_equal(frame.image, expected)
    np.testing.assert_array_equal(frames[1].image, _image(0))  # b_0002.png, lossless
    # and byte for byte, in the CompressedImage messages
    with out.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        messages = reader.iter_decoded_messages(topics=["/camera/image/compressed"])
        stored = [(msg.format, bytes(msg.data)) for _schema, _channel, _message, msg in messages]
    files = sorted(p for p in image_folder.iterdir() if p.suffix != ".txt")
    assert [data for _fmt, data in stored] == [p.read_bytes() for p in files]
    assert [fmt for fmt, _data in stored] == ["jpeg", "png", "jpeg"]


def test_import_json_report(tmp_path: Path, image_folder: Path) -> None:
    out = tmp_path / "out.mcap"
    result = imgnav("session", "import", image_folder, "-o", out, "--rate", "5", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report == {"output": str(out), "frames": 3, "with_pose": 0, "unmatched_pose_rows": []}
    frames = list(open_session(out).frames())
    assert [f.stamp_ns for f in frames] == [0, 200_000_000, 400_000_000]  # frame i at i / 5 Hz
    assert all(f.odom is None and f.calibration is None for f in frames)


# --- errors -----------------------------------------------------------------------------------


def test_missing_file_is_one_error_line(tmp_path: Path) -> None:
    line = assert_one_error_line(imgnav("session", "info", tmp_path / "missing.mcap"))
    assert "missing.mcap" in line


def test_wrong_image_topic_names_the_available_topics(run_mcap: Path) -> None:
    line = assert_one_error_line(imgnav("session", "info", run_mcap, "--image-topic", "/cam/tilted"))
    assert "'/cam/tilted' not in run.mcap" in line
    assert "available: /camera/camera_info, /camera/image/compressed" in line
    assert "--image-topic" in line


def test_import_calibration_size_mismatch(tmp_path: Path, image_folder: Path) -> None:
    calib_path = tmp_path / "big.yaml"
    save_calibration(CameraCalibration.from_fov(640, 480, math.radians(60.0)), calib_path)
    out = tmp_path / "out.mcap"
    line = assert_one_error_line(imgnav("session", "import", image_folder, "-o", out, "--calib", calib_path))
    assert "a_0001.jpg is 64x48" in line and "640x480" in line
    assert not out.exists(), "a failed import must not leave an output file"


def test_import_bad_pose_table_names_line_and_column(tmp_path: Path, image_folder: Path) -> None:
    poses = tmp_path / "poses.csv"
    poses.write_text("frame_id,x_m,y_m,yaw_rad\na_0001,0,zero,0\n")
    line = assert_one_error_line(imgnav("session", "import", image_folder, "-o", tmp_path / "o.mcap", "--poses", poses))
    assert "poses.csv:2: column 'y_m' is not a number" in line


def test_import_empty_folder(tmp_path: Path) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    line = assert_one_error_line(imgnav("session", "import", empty, "-o", tmp_path / "o.mcap"))
    assert "no images" in line


def test_unknown_option_is_a_usage_error(run_mcap: Path) -> None:
    result = imgnav("session", "info", run_mcap, "--bogus")
    assert result.returncode == 2
    assert "--bogus" in result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout == ""


def test_debug_shows_the_traceback(tmp_path: Path) -> None:
    result = imgnav("--debug", "session", "info", tmp_path / "missing.mcap")
    assert result.returncode == 1
    assert "Traceback (most recent call last)" in result.stderr
    assert "SessionError" in result.stderr
    assert result.stderr.rstrip().splitlines()[-1].startswith("error: ")


# --- recover, version -------------------------------------------------------------------------


def test_recover_intact_file_copies_it(tmp_path: Path, run_mcap: Path) -> None:
    fixed = tmp_path / "fixed.mcap"
    result = imgnav("session", "recover", run_mcap, "-o", fixed)
    assert result.returncode == 0, result.stderr
    counts = message_counts(run_mcap)
    assert result.stdout.strip() == f"{run_mcap} is intact; copied {sum(counts.values())} messages to {fixed}"
    assert message_counts(fixed) == counts
    before, after = list(open_session(run_mcap).frames()), list(open_session(fixed).frames())
    assert len(after) == len(before) == 6
    for a, b in zip(before, after, strict=True):
        assert (b.frame_id, b.stamp_ns) == (a.frame_id, a.stamp_ns)
        np.testing.assert_array_equal(b.image, a.image)
        assert b.odom == a.odom and b.head == a.head
        assert a.calibration is not None and b.calibration is not None and b.calibration.same_as(a.calibration)


def test_version() -> None:
    result = imgnav("--version")
    assert result.returncode == 0
    assert result.stdout.strip() == f"imgnav {__version__}"
