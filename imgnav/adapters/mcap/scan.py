"""A fault-tolerant pass over an MCAP file, record by record, that survives truncation and corruption.

mcap's seeking reader raises on a truncated file and its stream reader stops at the first bad
chunk. This scanner frames top-level records itself, checks every chunk on its own (CRC,
decompression, inner records) and keeps going past a bad one, so ``info`` can say what is damaged
and ``recover`` can keep every message of every intact chunk.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import BinaryIO

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import (
    Attachment,
    Channel,
    Chunk,
    DataEnd,
    Footer,
    Header,
    Message,
    MessageIndex,
    Metadata,
    Schema,
    Statistics,
)
from mcap.stream_reader import MAGIC_SIZE, breakup_chunk

from imgnav.errors import SessionError
from imgnav.session import DamageReport

MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEAD = struct.Struct("<BQ")

Decoded = tuple[Schema | None, Channel, Message]


@dataclass
class ScanState:
    """What a scan found; filled in as the scan goes (a value owned by one scan)."""

    file_size: int
    header: Header | None = None
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    statistics: Statistics | None = None
    compressions: set[str] = field(default_factory=set)
    chunk_count: int = 0
    attachments: int = 0
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    messages_read: int = 0
    data_end_seen: bool = False
    footer_seen: bool = False
    readable_until: int = 0
    truncated: bool = False
    bad_chunks: list[tuple[int, str]] = field(default_factory=list)
    lost_in_bad_chunks: int = 0  # from the message-index records that follow bad chunks
    bad_chunks_uncounted: int = 0  # bad chunks with no message index to count them by
    lost_lower_bound: int = 0  # complete messages seen in a cut chunk's readable prefix

    def damage(self) -> DamageReport | None:
        """The damage report, or None for an intact file."""
        if not self.truncated and not self.bad_chunks:
            return None
        lost: int | None
        exact = False
        if self.statistics is not None and not self.truncated:
            lost, exact = max(0, self.statistics.message_count - self.messages_read), True
        elif self.data_end_seen and self.bad_chunks_uncounted == 0:
            lost, exact = self.lost_in_bad_chunks, True
        else:
            lost = self.lost_in_bad_chunks + self.lost_lower_bound
        return DamageReport(
            file_size_bytes=self.file_size,
            readable_until_byte=self.readable_until,
            truncated=self.truncated,
            bad_chunks=tuple(self.bad_chunks),
            messages_read=self.messages_read,
            messages_lost=lost,
            lost_is_exact=exact,
        )


def _messages_in_prefix(compression: str, data: bytes) -> int:
    """Count complete message records in the readable prefix of a cut chunk."""
    try:
        if compression == "zstd":
            data = zstandard.ZstdDecompressor().decompressobj().decompress(data)
        elif compression != "":
            return 0
    except zstandard.ZstdError:
        return 0
    count, pos = 0, 0
    while pos + 9 <= len(data):  # a record whose head is readable existed, even if its body was cut
        opcode, length = _RECORD_HEAD.unpack_from(data, pos)
        pos += 9 + length
        count += opcode == Opcode.MESSAGE
    return count


def summary_topics(path: Path) -> frozenset[str] | None:
    """The topics a log's summary section lists, read without scanning its chunks; None when the file
    has no readable summary (truncated, or written without one): then only a scan can tell."""
    try:
        with Path(path).open("rb") as f:
            summary = make_reader(f).get_summary()
    except (OSError, McapError, ValueError, struct.error):
        return None
    return None if summary is None else frozenset(c.topic for c in summary.channels.values())


class McapScan:
    """Iterate ``(schema, channel, message)`` of every readable message; ``state`` holds the rest.

    Messages whose channel record was lost are matched against the summary's repeated channels
    when the file has them; otherwise they count as lost.
    """

    def __init__(self, path: Path, on_progress: Callable[[int, int], None] | None = None) -> None:
        self.path = Path(path)
        self._on_progress = on_progress
        try:
            size = self.path.stat().st_size
        except OSError as err:
            msg = f"{self.path}: {err.strerror or 'cannot be read'}; check the path"
            raise SessionError(msg) from err
        self.state = ScanState(file_size=size)
        self._orphans: list[Message] = []
        self._counted: set[int] = set()

    def __iter__(self) -> Iterator[Decoded]:
        with open(self.path, "rb") as f:
            magic = f.read(MAGIC_SIZE)
            if magic != MAGIC[: len(magic)] or (len(magic) < MAGIC_SIZE and self.state.file_size >= MAGIC_SIZE):
                msg = f"{self.path}: not an MCAP file (bad magic); pass an .mcap log"
                raise SessionError(msg)
            if len(magic) < MAGIC_SIZE:
                self.state.truncated = True
                return
            self.state.readable_until = MAGIC_SIZE
            yield from self._records(f)
        yield from self._adopt_orphans()

    def _records(self, f: BinaryIO) -> Iterator[Decoded]:
        st = self.state
        pos = MAGIC_SIZE
        chunk_pos: int | None = None
        while True:
            head = f.read(9)
            if len(head) < 9:
                st.truncated = True
                return
            opcode, length = _RECORD_HEAD.unpack(head)
            if length > st.file_size - pos - 9:
                st.truncated = True
                if opcode == Opcode.CHUNK:
                    st.lost_lower_bound += self._cut_chunk_bound(f.read())
                return
            body = f.read(length)
            end = pos + 9 + length
            if opcode == Opcode.CHUNK:
                chunk_pos = pos
                yield from self._chunk(body, pos)
            elif opcode == Opcode.MESSAGE_INDEX and chunk_pos is not None:
                self._count_index(body, chunk_pos)
            else:
                chunk_pos = None
                decoded = self._record(opcode, body, pos)
                if decoded is not None:
                    yield decoded
            st.readable_until = end
            pos = end
            if self._on_progress is not None:
                self._on_progress(pos, st.file_size)
            if opcode == Opcode.FOOTER:
                st.footer_seen = True
                st.truncated = f.read(MAGIC_SIZE) != MAGIC
                return

    def _cut_chunk_bound(self, rest: bytes) -> int:
        try:
            stream = ReadDataStream(BytesIO(rest))
            stream.read(8 + 8 + 8 + 4)
            compression = stream.read_prefixed_string()
            stream.read8()
            return _messages_in_prefix(compression, rest[stream.count :])
        except Exception:  # noqa: BLE001 - any garbage in a cut header just means no bound
            return 0

    def _count_index(self, body: bytes, chunk_pos: int) -> None:
        if self.state.bad_chunks and self.state.bad_chunks[-1][0] == chunk_pos:
            try:
                index = MessageIndex.read(ReadDataStream(BytesIO(body)))
            except Exception:  # noqa: BLE001 - a damaged index cannot count anything
                return
            self.state.lost_in_bad_chunks += len(index.records)
            if chunk_pos not in self._counted:
                self._counted.add(chunk_pos)
                self.state.bad_chunks_uncounted -= 1

    def _chunk(self, body: bytes, pos: int) -> Iterator[Decoded]:
        st = self.state
        st.chunk_count += 1
        try:
            chunk = Chunk.read(ReadDataStream(BytesIO(body)))
            st.compressions.add(chunk.compression)
            records = breakup_chunk(chunk, validate_crc=True)
        except Exception as err:  # noqa: BLE001 - corrupt bytes raise anything (zstd, lz4, struct, CRC)
            st.bad_chunks.append((pos, type(err).__name__ if not str(err) else str(err)[:80]))
            st.bad_chunks_uncounted += 1
            return
        for record in records:
            decoded = self._inner(record)
            if decoded is not None:
                yield decoded

    def _inner(self, record: object) -> Decoded | None:
        st = self.state
        if isinstance(record, Schema):
            st.schemas[record.id] = record
        elif isinstance(record, Channel):
            st.channels[record.id] = record
        elif isinstance(record, Message):
            channel = st.channels.get(record.channel_id)
            if channel is None:
                self._orphans.append(record)
                return None
            st.messages_read += 1
            return st.schemas.get(channel.schema_id), channel, record
        return None

    def _record(self, opcode: int, body: bytes, pos: int) -> Decoded | None:
        readers: dict[int, Callable[[ReadDataStream], object]] = {
            Opcode.HEADER: Header.read,
            Opcode.SCHEMA: Schema.read,
            Opcode.CHANNEL: Channel.read,
            Opcode.STATISTICS: Statistics.read,
            Opcode.DATA_END: DataEnd.read,
            Opcode.FOOTER: Footer.read,
            Opcode.METADATA: Metadata.read,
            Opcode.ATTACHMENT: Attachment.read,
        }
        stream = ReadDataStream(BytesIO(body))
        try:
            if opcode == Opcode.MESSAGE:
                return self._inner(Message.read(stream, len(body)))
            reader = readers.get(opcode)
            record = reader(stream) if reader is not None else None
        except Exception as err:  # noqa: BLE001 - a corrupt record is reported, not raised
            self.state.bad_chunks.append((pos, f"corrupt record (opcode 0x{opcode:02x}): {type(err).__name__}"))
            return None
        return self._note(record)

    def _note(self, record: object) -> Decoded | None:
        st = self.state
        if isinstance(record, Header):
            st.header = record
        elif isinstance(record, Statistics):
            st.statistics = record
        elif isinstance(record, DataEnd):
            st.data_end_seen = True
        elif isinstance(record, Metadata):
            st.metadata[record.name] = dict(record.metadata)
        elif isinstance(record, Attachment):
            st.attachments += 1
        else:
            return self._inner(record)
        return None

    def _adopt_orphans(self) -> Iterator[Decoded]:
        st = self.state
        for message in self._orphans:
            channel = st.channels.get(message.channel_id)
            if channel is not None:
                st.messages_read += 1
                yield st.schemas.get(channel.schema_id), channel, message
        self._orphans.clear()
