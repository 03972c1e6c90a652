"""An MCAP file walked record by record in Python (https://mcap.dev/spec), independent of the
writer and of @mcap/core: magic, every record's opcode and length, schema and channel ids (from
1: 0 means "none" to readers such as rosbags, which then drop the channel), chunks decompressed
(zstd by python3-zstandard, lz4 frames by python3-lz4) and their uncompressed CRC-32 checked,
messages counted per channel. Raises ValueError naming the first fault."""
import struct
import zlib

import lz4.frame
import zstandard

MAGIC = b"\x89MCAP0\r\n"


def _string(data, at):
    (n,) = struct.unpack_from("<I", data, at)
    return data[at + 4:at + 4 + n].decode(), at + 4 + n


def _map(data, at):
    (size,) = struct.unpack_from("<I", data, at)
    end, out = at + 4 + size, {}
    at += 4
    while at < end:
        key, at = _string(data, at)
        value, at = _string(data, at)
        out[key] = value
    return out, end


def _records(data, at, end, out):
    while at < end:
        opcode, length = struct.unpack_from("<BQ", data, at)
        body = data[at + 9:at + 9 + length]
        at += 9 + length
        if opcode == 0x03:  # schema
            (schema_id,) = struct.unpack_from("<H", body, 0)
            name, _ = _string(body, 2)
            if schema_id == 0:
                raise ValueError(f"schema {name} has id 0 (0 means no schema)")
            out["schemas"][schema_id] = name
        elif opcode == 0x04:  # channel
            channel_id, schema_id = struct.unpack_from("<HH", body, 0)
            topic, p = _string(body, 4)
            encoding, p = _string(body, p)
            metadata, _ = _map(body, p)
            if channel_id == 0:
                raise ValueError(f"channel {topic} has id 0 (0 means no channel)")
            out["channels"][channel_id] = {"topic": topic, "schema": schema_id, "encoding": encoding, "metadata": metadata}
        elif opcode == 0x05:  # message
            channel_id, _, log_time = struct.unpack_from("<HIQ", body, 0)
            if channel_id not in out["channels"]:
                raise ValueError(f"a message on channel {channel_id}, which no channel record declared")
            out["counts"][channel_id] = out["counts"].get(channel_id, 0) + 1
            out["first"] = min(out.get("first", log_time), log_time)
            out["last"] = max(out.get("last", log_time), log_time)
        elif opcode == 0x06:  # chunk
            _, _, size, crc = struct.unpack_from("<QQQI", body, 0)
            compression, p = _string(body, 28)
            (records_size,) = struct.unpack_from("<Q", body, p)
            records = body[p + 8:p + 8 + records_size]
            if compression == "zstd":
                records = zstandard.ZstdDecompressor().decompress(records, max_output_size=size)
            elif compression == "lz4":
                records = lz4.frame.decompress(records)
            elif compression != "":
                raise ValueError(f"unknown chunk compression {compression!r}")
            if len(records) != size or zlib.crc32(records) != crc:
                raise ValueError(f"a {compression or 'plain'} chunk decompresses to {len(records)} bytes (says {size}) or fails its CRC")
            out["compressions"][compression] = out["compressions"].get(compression, 0) + 1
            _records(records, 0, len(records), out)
        elif opcode == 0x0F:  # data end
            return at
    return at


def read(path):
    """{'schemas': {id: name}, 'channels': {id: {...}}, 'counts': {id: n}, 'first', 'last', 'compressions'}"""
    data = open(path, "rb").read()
    if data[:8] != MAGIC or data[-8:] != MAGIC:
        raise ValueError("not an MCAP file (magic)")
    out = {"schemas": {}, "channels": {}, "counts": {}, "compressions": {}}
    _records(data, 8, len(data) - 8, out)
    return out
