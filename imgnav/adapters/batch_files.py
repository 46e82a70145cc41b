"""The file side of batch runs: glob expansion, input fingerprints and per-output stamps.

A stamp is a small JSON file written into a job's output folder *last* (temporary file, then an
atomic rename), so its presence means "this output is complete". It records the input's
fingerprint (size and modification time; for a folder, those of every file in it), a digest of
the resolved parameters and the tool version; a later run skips the job when all three match.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

STAMP_NAME = "imgnav-stamp.json"


@dataclass(frozen=True, slots=True)
class OutputStamp:
    """What a finished output was made from (compared field by field to decide a skip)."""

    command: str  # "segment", "horizons", ...
    version: str  # imgnav's version
    source: str  # the input's absolute path
    fingerprint: str  # input_fingerprint() of the input when the job started
    params_digest: str  # digest of the resolved options
    frames: int = 0  # what the finished job processed (reported again on a skip)

    def matches(self, other: OutputStamp) -> bool:
        """Same command, version, input and parameters (frames are not compared)."""
        return (self.command, self.version, self.source, self.fingerprint, self.params_digest) == (
            other.command, other.version, other.source, other.fingerprint, other.params_digest)  # fmt: skip


def expand_inputs(patterns: list[Path] | list[str]) -> list[Path]:
    """Expand glob patterns (``*``, ``?``, ``[..]``, ``**``) in input arguments, in sorted order.

    The shell usually expands them; this makes quoted globs work too. A pattern that matches
    nothing is kept as it is, so the job for it fails with "no such file" (bash's default).
    Duplicates (the same path named twice) are dropped, keeping the first.
    """
    paths: list[Path] = []
    for pattern in map(str, patterns):
        # glob.glob, not Path.glob: a pattern may be absolute, relative or have ** anywhere
        matches = sorted(glob.glob(pattern, recursive=True)) if glob.has_magic(pattern) else []  # noqa: PTH207
        paths.extend(Path(m) for m in matches or [pattern])
    return list(dict.fromkeys(paths))


def input_fingerprint(path: Path) -> str:
    """A cheap identity of an input: ``size:mtime_ns`` of a file, a hash of a folder's listing.

    A missing input gives ``"missing"`` (its job fails anyway).
    """
    path = Path(path)
    if path.is_dir():
        digest = hashlib.sha256()
        for child in sorted(path.iterdir()):
            if child.is_file():
                st = child.stat()
                digest.update(f"{child.name}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
        return f"dir:{digest.hexdigest()[:16]}"
    try:
        st = path.stat()
    except OSError:
        return "missing"
    return f"{st.st_size}:{st.st_mtime_ns}"


def input_bytes(path: Path) -> int:
    """The size of a file, or of the files directly in a folder (0 when missing): a job's cost."""
    path = Path(path)
    try:
        if path.is_dir():
            return sum(child.stat().st_size for child in path.iterdir() if child.is_file())
        return path.stat().st_size
    except OSError:
        return 0


def read_stamp(path: Path) -> OutputStamp | None:
    """The stamp at ``path``, or None when it is absent or unreadable (the job is then redone)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        return OutputStamp(**data)
    except (OSError, ValueError, TypeError):
        return None


def write_stamp(path: Path, stamp: OutputStamp) -> Path:
    """Write ``stamp`` to ``path`` atomically (a temporary file renamed over it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(asdict(stamp), indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)  # atomic on POSIX: a reader sees no stamp or the whole stamp
    return path


def remove_stamp(path: Path) -> None:
    """Delete a stamp before its job rewrites the output (a crash then leaves no stale stamp)."""
    Path(path).unlink(missing_ok=True)


__all__ = ["STAMP_NAME", "OutputStamp", "expand_inputs", "input_bytes", "input_fingerprint", "read_stamp",
           "remove_stamp", "write_stamp"]  # fmt: skip
