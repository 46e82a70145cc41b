"""Shared fixtures."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from synthetic import make_frames, write_session


@pytest.fixture
def session_file(tmp_path: Path) -> Callable[..., Path]:
    """Factory: ``session_file(n=12, chunk_size_bytes=...)`` writes a session and returns its path."""

    def make(n: int = 12, chunk_size_bytes: int = 1024 * 1024, name: str = "run.mcap") -> Path:
        return write_session(tmp_path / name, make_frames(n), chunk_size_bytes)

    return make
