"""Session tools: ``info``, ``import`` and ``recover``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from imgnav.adapters import image_files, pose_table
from imgnav.adapters.batch_files import expand_inputs
from imgnav.adapters.config_files import load_calibration
from imgnav.adapters.mcap import SessionWriter, TopicSelection, open_session, recover_session
from imgnav.api.batch import Executor, Job, JobOutput
from imgnav.api.batch_runner import JobRow, run_batch
from imgnav.errors import CalibrationError, ExitCode, InputError
from imgnav.session import CameraCalibration, DamageReport, Frame, SessionInfo

Progress = Callable[[int, int], None]  # (done, total)


def session_info(
    path: Path, selection: TopicSelection | None = None, on_progress: Progress | None = None
) -> SessionInfo:
    """Summarise an MCAP log (topics, rates, images, calibration, damage).

    ``on_progress`` gets (bytes checked, file size) as every chunk is verified.
    """
    return open_session(path, selection, on_progress).info()


def _info_job(path: Path, selection: TopicSelection | None) -> JobOutput:
    info = session_info(path, selection)
    images = next((t.count for t in info.topics if t.topic == info.image_topic), 0)
    damaged = () if info.damage is None else (f"{path}: damaged: {info.damage.describe()}",)
    return JobOutput(images, damaged, info)


@dataclass(frozen=True, slots=True)
class SessionInfoBatch:
    """``session info`` of many sessions."""

    sessions: tuple[SessionInfo, ...]  # every session that could be read, damaged ones too
    jobs: tuple[JobRow, ...]  # one per input; a damaged session's job failed with the damage as reason
    unreadable: tuple[str, ...]  # one line per session that could not be read at all
    exit_code: ExitCode


def session_info_batch(
    paths: list[Path],
    selection: TopicSelection | None = None,
    executor: Executor | None = None,
    on_progress: Progress | None = None,
) -> SessionInfoBatch:
    """:func:`session_info` of every session (paths or glob patterns), one job each.

    ``on_progress`` gets (sessions done, all sessions).
    """
    jobs = [Job(str(path), _info_job, (path, selection)) for path in expand_inputs(paths)]
    batch = run_batch(jobs, executor, on_progress=on_progress)
    infos = tuple(r.value for r in batch.results if r.value is not None)
    unreadable = tuple(line for r in batch.results if r.value is None for line in r.messages)
    return SessionInfoBatch(infos, batch.rows(), unreadable, batch.exit_code)


@dataclass(frozen=True, slots=True)
class ImportReport:
    """What ``session import`` wrote."""

    output: Path
    frames: int
    with_pose: int
    unmatched_pose_rows: tuple[str, ...]  # rows of the pose table naming no image


def import_session(
    folder: Path,
    output: Path,
    calib: Path | None = None,
    poses: Path | None = None,
    rate_hz: float = 10.0,
    on_progress: Progress | None = None,
) -> ImportReport:
    """Turn a folder of images (sorted by name) into a session; each frame keeps its file stem.

    Args:
        folder: folder of JPEG/PNG/... images.
        output: the MCAP file to write (replaced only once complete).
        calib: camera calibration file (ROS camera_info YAML or OpenCV YAML) for every frame.
        poses: CSV of ``frame_id, x_m, y_m, yaw_rad[, stamp_ns, pan_rad, tilt_rad]``.
        rate_hz: frame rate for stamps when the pose table gives none (frame i at i / rate_hz s).
        on_progress: called after each frame with (done, total).
    """
    if rate_hz <= 0:
        msg = f"--rate must be positive, got {rate_hz}"
        raise InputError(msg)
    files = image_files.list_images(folder)
    calibration: CameraCalibration | None = load_calibration(calib) if calib is not None else None
    rows = pose_table.read_pose_table(poses) if poses is not None else {}
    period_ns = round(1e9 / rate_hz)
    with_pose = 0
    meta = {"source": str(folder), "command": "session import"}
    with SessionWriter(output, metadata=meta) as writer:
        for i, path in enumerate(files):
            loaded = image_files.read_image(path)
            h, w = loaded.image.shape[:2]
            if calibration is not None and (calibration.width_px, calibration.height_px) != (w, h):
                msg = (
                    f"{path.name} is {w}x{h} but the calibration {calib} is "
                    f"{calibration.width_px}x{calibration.height_px}; pass the calibration of this camera"
                )
                raise CalibrationError(msg)
            row = rows.get(path.stem)
            with_pose += row is not None
            stamp = row.stamp_ns if row is not None and row.stamp_ns is not None else i * period_ns
            frame = Frame(
                frame_id=path.stem,
                stamp_ns=stamp,
                image=loaded.image,
                calibration=calibration,
                head=row.head if row is not None else None,
                odom=row.pose if row is not None else None,
            )
            writer.write_frame(frame, encoded=loaded.encoded)
            if on_progress is not None:
                on_progress(i + 1, len(files))
    stems = {p.stem for p in files}
    return ImportReport(Path(output), len(files), with_pose, tuple(sorted(set(rows) - stems)))


@dataclass(frozen=True, slots=True)
class RecoveryReport:
    """What ``session recover`` salvaged."""

    output: Path
    messages_written: int
    damage: DamageReport | None  # None: the input was intact

    @property
    def anything_lost(self) -> bool:
        return self.damage is not None and self.damage.anything_lost


def recover(broken: Path, fixed: Path, on_progress: Progress | None = None) -> RecoveryReport:
    """Salvage every message of every intact chunk of ``broken`` into ``fixed``.

    ``on_progress`` gets (bytes read, file size).
    """
    written, damage = recover_session(broken, fixed, on_progress)
    return RecoveryReport(Path(fixed), written, damage)


__all__ = ["ImportReport", "RecoveryReport", "SessionInfoBatch", "import_session", "recover", "session_info",
           "session_info_batch"]  # fmt: skip
