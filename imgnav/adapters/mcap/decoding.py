"""Pick a decoder for each channel: CDR (ROS 2), protobuf or JSON; None for anything else."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from mcap.records import Channel, Schema
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory

Decoder = Callable[[bytes], Any]


def _json(data: bytes) -> Any:
    return json.loads(data)


class ChannelDecoders:
    """Caches one decoder per channel; a channel no decoder understands maps to None."""

    def __init__(self) -> None:
        self._ros2 = Ros2DecoderFactory()
        self._protobuf = ProtobufDecoderFactory()
        self._cache: dict[int, Decoder | None] = {}

    def for_channel(self, schema: Schema | None, channel: Channel) -> Decoder | None:
        if channel.id in self._cache:
            return self._cache[channel.id]
        decoder: Decoder | None = None
        encoding = channel.message_encoding
        try:
            if encoding == "json":
                decoder = _json
            elif encoding == "cdr":
                decoder = self._ros2.decoder_for(encoding, schema)
            elif encoding == "protobuf":
                decoder = self._protobuf.decoder_for(encoding, schema)
        except Exception:  # noqa: BLE001 - a schema the factories cannot parse is simply not ours
            decoder = None
        self._cache[channel.id] = decoder
        return decoder
