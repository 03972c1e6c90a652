#!/usr/bin/env python3
"""Golden wire vectors for vimu, written from the byte tables in protocol/README.md.

This is an independent implementation (Python struct packing and bit-by-bit CRCs, no code
shared with the C++ encoder). Its output, golden_frames.txt, is committed; the C++ tests
encode the same samples and must produce these bytes, and decode these bytes back to the
same samples. Run it again only when the protocol version changes:
    python3 tests/golden/make_golden.py > tests/golden/golden_frames.txt
"""
import struct


def crc8_sae_j1850(data):
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def crc32c(data):
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ 0x82F63B78 if crc & 1 else crc >> 1
    return crc ^ 0xFFFFFFFF


def crc16_ccitt_false(data):
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


assert crc8_sae_j1850(b"123456789") == 0x4B
assert crc16_ccitt_false(b"123456789") == 0x29B1
assert crc32c(b"123456789") == 0xE3069283


def cobs_encode(data):
    out, block = bytearray(), bytearray()
    for byte in data:
        if byte == 0:
            out += bytes([len(block) + 1]) + block
            block = bytearray()
        else:
            block.append(byte)
            if len(block) == 254:
                out += bytes([255]) + block
                block = bytearray()
    out += bytes([len(block) + 1]) + block
    return bytes(out)


def frame_id(bus_base, node, kind):
    return bus_base + 16 * node + kind


def classic_frame(can_id, body7):
    assert len(body7) == 7
    crc = crc8_sae_j1850(bytes([can_id & 0xFF, can_id >> 8]) + body7)
    return bytes([crc]) + body7


def fd_frame(can_id, body):
    crc = crc32c(bytes([can_id & 0xFF, can_id >> 8]) + body)
    return struct.pack("<I", crc) + body


def to_wire16(q31):
    return max(-32768, min(32767, (q31 + 32768) >> 16))


def temperature_wire12(q8):
    return max(-2048, min(2047, (q8 + 8) >> 4)) & 0xFFF


def hexs(data):
    return data.hex().upper()


def sample_vectors(name, node, bus_base, counter, time_ns, gyro, accel, temp_q8, status):
    c8 = counter & 0xFF
    rate = classic_frame(frame_id(bus_base, node, 0), struct.pack("<B3h", c8, *[to_wire16(v) for v in gyro]))
    acc = classic_frame(frame_id(bus_base, node, 1), struct.pack("<B3h", c8, *[to_wire16(v) for v in accel]))
    word = temperature_wire12(temp_q8) | ((status & 0x0F) << 12)
    # TIME: the sample check (CRC-16 over the TIME id, RATE and ACCEL bytes 1-7, TIME bytes 2-7).
    time_id = frame_id(bus_base, node, 2)
    time_body = struct.pack("<IH", (time_ns // 1000) & 0xFFFFFFFF, word)
    check = crc16_ccitt_false(bytes([time_id & 0xFF, time_id >> 8]) + rate[1:] + acc[1:] + time_body)
    time = struct.pack("<H", check) + time_body
    fd_id = frame_id(bus_base, node, 4)
    fd = fd_frame(fd_id, struct.pack("<IQ3i3ihB5x", counter, time_ns, *gyro, *accel, temp_q8, status & 0x0F))
    assert len(fd) == 48
    serial = cobs_encode(struct.pack("<H", fd_id) + fd) + b"\x00"
    fields = (f"sample {name} node={node} bus_base={bus_base} counter={counter} time_ns={time_ns} "
              f"gyro={','.join(map(str, gyro))} accel={','.join(map(str, accel))} temp_q8={temp_q8} status={status}")
    return [fields, f"rate {hexs(rate)}", f"accel {hexs(acc)}", f"time {hexs(time)}", f"fd {hexs(fd)}",
            f"serial {hexs(serial)}"]


def info_vectors(name, node, bus_base, info_counter, protocol, profile, rate_hz, gyro_dps, accel_g, fw_major, fw_minor,
                 config_hash):
    info_id = frame_id(bus_base, node, 3)
    c8 = info_counter & 0xFF
    pages = [
        classic_frame(info_id, struct.pack("<BBBBHB", c8, 0, protocol, profile, rate_hz, 0)),
        classic_frame(info_id, struct.pack("<BBHBBB", (c8 + 1) & 0xFF, 1, gyro_dps, accel_g, fw_major, fw_minor)),
        classic_frame(info_id, struct.pack("<BBIB", (c8 + 2) & 0xFF, 2, config_hash, 0)),
    ]
    fd_id = frame_id(bus_base, node, 5)
    fd = fd_frame(fd_id, struct.pack("<IIHHBBBBB3x", info_counter, config_hash, rate_hz, gyro_dps, protocol, profile,
                                     accel_g, fw_major, fw_minor))
    assert len(fd) == 24
    serial = cobs_encode(struct.pack("<H", fd_id) + fd) + b"\x00"
    fields = (f"info {name} node={node} bus_base={bus_base} info_counter={info_counter} protocol={protocol} "
              f"profile={profile} rate_hz={rate_hz} gyro_dps={gyro_dps} accel_g={accel_g} fw={fw_major}.{fw_minor} "
              f"config_hash={config_hash}")
    return [fields] + [f"info_page {hexs(p)}" for p in pages] + [f"fd {hexs(fd)}", f"serial {hexs(serial)}"]


def main():
    lines = ["# vimu golden wire vectors, protocol version 2 (generated by tests/golden/make_golden.py)"]
    I32_MAX, I32_MIN = 2**31 - 1, -2**31
    vectors = [
        sample_vectors("zero", 0, 0x100, 0, 0, [0, 0, 0], [0, 0, 0], 0, 0),
        sample_vectors("typical", 0, 0x100, 17, 85_000_000, [12_345_678, -98_765_432, 1_000_000],
                       [-500_000_000, 250_000_000, 1_050_000_000], 25 * 256 + 37, 0),
        sample_vectors("extremes", 15, 0x100, 255, 4_294_967_295_999, [I32_MAX, I32_MIN, -1],
                       [I32_MIN, I32_MAX, 1], 32767, 0x0F),
        sample_vectors("rounding_ties", 7, 0x100, 256, 4_294_967_296_000, [32768, -32768, -98304],
                       [98304, -65537, 65535], -8, 0x05),
        sample_vectors("cold_wrap", 3, 0x200, 0xFFFFFFFF, 18_000_000_000_123, [-1_073_741_824, 1_073_741_824, 0],
                       [7, -7, 2**30], -32768, 0x0A),
        sample_vectors("zero_bytes", 1, 0x100, 0x01000000, 0x0000010000000000, [256, 0, 65536],
                       [0, 0x7F000000, 0], 0, 0),
    ]
    infos = [
        info_vectors("course", 0, 0x100, 0, 2, 1, 200, 2000, 8, 0, 1, 0x5EED0001),
        info_vectors("adis", 12, 0x100, 254, 2, 2, 200, 1000, 18, 3, 14, 0xDEADBEEF),
    ]
    for group in vectors + infos:
        lines += group
    print("\n".join(lines))


if __name__ == "__main__":
    main()
