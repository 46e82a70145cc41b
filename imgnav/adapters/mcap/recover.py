"""Salvage every message of every intact chunk of a damaged MCAP into a new, indexed file."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from mcap.records import Channel, Schema
from mcap.writer import CompressionType, Writer

from imgnav import __version__
from imgnav.adapters.mcap.scan import McapScan
from imgnav.errors import SessionError
from imgnav.session import DamageReport


def recover_session(
    broken: Path, fixed: Path, on_progress: Callable[[int, int], None] | None = None
) -> tuple[int, DamageReport | None]:
    """Copy every readable message of ``broken`` into ``fixed`` with a fresh summary and index.

    Schemas, channels, metadata and the profile are kept; messages keep their log and publish
    times, sequence numbers and bytes. The output is written to ``fixed.partial`` and renamed.

    Returns:
        (messages written, damage report of ``broken`` or None when it was intact).
    """
    if Path(fixed).resolve() == Path(broken).resolve():
        msg = f"recover would overwrite its input {broken}; pass another -o path"
        raise SessionError(msg)
    scan = McapScan(broken, on_progress)
    partial = Path(fixed).with_name(Path(fixed).name + ".partial")
    written = 0
    with open(partial, "wb") as f:
        writer = Writer(f, compression=CompressionType.ZSTD)
        started = False
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}
        for schema, channel, message in scan:
            if not started:
                header = scan.state.header
                profile = header.profile if header is not None else ""
                writer.start(profile=profile, library=f"imgnav {__version__} recover")
                started = True
            out_channel = channel_ids.get(channel.id)
            if out_channel is None:
                out_channel = _register(writer, schema, channel, schema_ids)
                channel_ids[channel.id] = out_channel
            writer.add_message(out_channel, message.log_time, message.data, message.publish_time, message.sequence)
            written += 1
        if not started:
            header = scan.state.header
            writer.start(profile=header.profile if header else "", library=f"imgnav {__version__} recover")
        for name, data in scan.state.metadata.items():
            writer.add_metadata(name, data)
        writer.finish()
        f.flush()
        os.fsync(f.fileno())
    partial.replace(fixed)
    return written, scan.state.damage()


def _register(writer: Writer, schema: Schema | None, channel: Channel, schema_ids: dict[int, int]) -> int:
    out_schema = 0
    if schema is not None:
        out_schema = schema_ids.get(schema.id, 0)
        if out_schema == 0:
            out_schema = writer.register_schema(schema.name, schema.encoding, schema.data)
            schema_ids[schema.id] = out_schema
    return writer.register_channel(channel.topic, channel.message_encoding, out_schema, dict(channel.metadata))
