#!/usr/bin/python3
"""Writes a 16 MiB log-flash image for the USB tests: erased (0xFF) flash holding three
sessions whose sectors carry valid log-format-v1 sector headers (docs/log-format.md)
and pseudo-random bytes after them. The third session wraps past the end of the flash.
The content past the headers is not a decodable log: the USB tests check that transport
moves every byte unchanged, and the session index only reads headers.

usage: make_test_image.py OUT [--seed N]
"""
import random
import struct
import sys

SIZE = 16 * 1024 * 1024
SECTOR = 4096
MAGIC = 0x474F4C4B  # "KLOG"


def crc32c(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0x82F63B78 if crc & 1 else crc >> 1
    return crc ^ 0xFFFFFFFF


def header(sequence, session_id, first_frame, session_sector):
    head = struct.pack("<IHHIIII", MAGIC, 1, 32, sequence, session_id, first_frame, session_sector)
    return head + struct.pack("<II", crc32c(head), 0xFFFFFFFF)


def main():
    out = sys.argv[1]
    seed = int(sys.argv[3]) if len(sys.argv) > 3 and sys.argv[2] == "--seed" else 1
    rng = random.Random(seed)
    image = bytearray(b"\xff" * SIZE)
    sectors = SIZE // SECTOR
    # (session id, first sector, sector count): in ring order, the last one wrapping.
    sessions = [(1, 30, 40), (2, 70, 200), (3, sectors - 6, 30)]
    sequence = 1000
    for sid, first, count in sessions:
        for k in range(count):
            s = (first + k) % sectors
            body = bytes(rng.getrandbits(8) for _ in range(SECTOR - 32))
            image[s * SECTOR:(s + 1) * SECTOR] = header(sequence, sid, k * 100, k) + body
            sequence += 1
    with open(out, "wb") as f:
        f.write(image)


if __name__ == "__main__":
    main()
