"""Truncated and corrupt sessions: info says what is damaged; recover keeps every intact chunk."""

from __future__ import annotations

import subprocess
import sys
from io import BytesIO
from pathlib import Path

import pytest
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import breakup_chunk
from synthetic import make_frames, write_session

from imgnav.adapters.mcap import open_session
from imgnav.adapters.mcap.reader import message_counts
from imgnav.api.session import recover, session_info
from imgnav.errors import DamagedSessionError


def _chunks(path: Path) -> list[tuple[int, int, int]]:
    """(start, end, messages) of each chunk, read with mcap's own reader from the intact file."""
    data = path.read_bytes()
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    chunks = []
    for ci in summary.chunk_indexes:
        body = data[ci.chunk_start_offset + 9 : ci.chunk_start_offset + ci.chunk_length]  # past opcode+length
        records = breakup_chunk(Chunk.read(ReadDataStream(BytesIO(body))), validate_crc=True)
        n = sum(isinstance(r, Message) for r in records)
        chunks.append((ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length, n))
    return chunks


@pytest.fixture(scope="module")
def intact(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("intact") / "run.mcap"
    write_session(path, make_frames(60), chunk_size_bytes=24_000)
    return path


def test_fixture_has_many_chunks(intact: Path) -> None:
    chunks = _chunks(intact)
    assert len(chunks) >= 10
    assert sum(n for _, _, n in chunks) == sum(message_counts(intact).values())


@pytest.mark.parametrize("fraction", [0.10, 0.50, 0.999])
def test_truncated_session(intact: Path, tmp_path: Path, fraction: float) -> None:
    data = intact.read_bytes()
    cut = int(len(data) * fraction)
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(data[:cut])
    expected = sum(n for _, end, n in _chunks(intact) if end <= cut)
    total = sum(n for _, _, n in _chunks(intact))

    info = session_info(broken)
    assert info.damage is not None and info.damage.truncated
    assert info.message_count == expected
    assert f"readable up to byte {info.damage.readable_until_byte} of {cut}" in info.damage.describe()
    with pytest.raises(DamagedSessionError, match="session recover"):
        next(iter(open_session(broken).frames()))

    report = recover(broken, tmp_path / "fixed.mcap")
    assert report.messages_written == expected
    fixed = open_session(tmp_path / "fixed.mcap")
    assert fixed.info().damage is None and fixed.info().message_count == expected
    assert sum(message_counts(tmp_path / "fixed.mcap").values()) == expected
    frames = list(fixed.frames())  # every recovered image decodes
    assert (
        len(frames)
        == fixed.info().topics[[t.topic for t in fixed.info().topics].index("/camera/image/compressed")].count
    )
    damage = report.damage
    assert damage is not None
    if expected == total:  # cut inside the summary: the data section ended, nothing was lost
        assert damage.lost_is_exact and damage.messages_lost == 0 and not report.anything_lost
    else:
        assert not damage.lost_is_exact and report.anything_lost
        assert damage.messages_lost is not None and 0 <= damage.messages_lost <= total - expected


def test_flipped_byte_in_a_chunk(intact: Path, tmp_path: Path) -> None:
    chunks = _chunks(intact)
    start, end, lost = chunks[len(chunks) // 2]
    data = bytearray(intact.read_bytes())
    data[(start + end) // 2] ^= 0xFF
    broken = tmp_path / "flipped.mcap"
    broken.write_bytes(bytes(data))
    total = sum(n for _, _, n in chunks)

    info = session_info(broken)
    assert info.damage is not None and not info.damage.truncated
    assert [offset for offset, _ in info.damage.bad_chunks] == [start]
    assert info.damage.lost_is_exact and info.damage.messages_lost == lost
    assert f"corrupt chunk at byte {start}" in info.damage.describe()

    report = recover(broken, tmp_path / "fixed.mcap")
    assert report.messages_written == total - lost
    assert sum(message_counts(tmp_path / "fixed.mcap").values()) == total - lost
    assert report.anything_lost


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "imgnav_cli.main", *args], capture_output=True, text=True, check=False)


def test_cli_reports_damage_and_exits_3(intact: Path, tmp_path: Path) -> None:
    data = intact.read_bytes()
    broken = tmp_path / "half.mcap"
    broken.write_bytes(data[: len(data) // 2])
    info = _cli("session", "info", str(broken))
    assert info.returncode == 3, info.stderr
    assert "damaged: truncated" in info.stderr and "Traceback" not in info.stderr
    rec = _cli("session", "recover", str(broken), "-o", str(tmp_path / "fixed.mcap"))
    assert rec.returncode == 3, rec.stderr
    assert "recovered" in rec.stdout and "lost" in rec.stderr
    assert (tmp_path / "fixed.mcap").exists()


def test_recover_refuses_to_overwrite_its_input(intact: Path) -> None:
    proc = _cli("session", "recover", str(intact), "-o", str(intact))
    assert proc.returncode == 1 and "overwrite its input" in proc.stderr
