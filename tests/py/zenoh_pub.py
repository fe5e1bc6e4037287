"""A Python eclipse-zenoh publisher for tests/zenoh_source.rs: it encodes the CDR itself with
`struct` (no ROS, no metrovib code), so the Rust decoder is checked against an independent
encoder.

Usage:
  python3 zenoh_pub.py accel ENDPOINT KEY SENSOR_ID COUNT
      COUNT AccelBlocks of 100 samples at 1000 Hz, encoding application/cdr with schema
      metrovib_msgs/msg/AccelBlock: block b has stamp 1700000000 s + b * 0.1 s,
      first_sample_index b * 100, unit "m/s^2", flags b % 4,
      x[i] = 0.001 * (b * 100 + i), y[i] = -0.5 + 0.01 * i, z[i] = 9.81 + 0.0001 * i.
  python3 zenoh_pub.py imu ENDPOINT KEY FRAME_ID COUNT
      COUNT sensor_msgs/msg/Imu messages at 100 Hz: message k has stamp
      1700000000 s + k * 10 ms and linear_acceleration (0.01 * k, -0.02, 9.8).

The session connects to ENDPOINT (peer mode, multicast scouting off), waits until the
subscriber matches (at most 10 s), publishes with congestion control BLOCK, and waits 1 s
before closing so that everything is flushed. Prints "published N" on success.
"""
import json
import struct
import sys
import time

import zenoh

T0_NS = 1_700_000_000 * 1_000_000_000


class Cdr:
    """Little-endian CDR with the 4-byte encapsulation header; alignment counts from after it."""

    def __init__(self) -> None:
        self.b = bytearray(b"\x00\x01\x00\x00")

    def align(self, n: int) -> None:
        self.b += b"\x00" * ((-(len(self.b) - 4)) % n)

    def pack(self, fmt: str, size: int, v) -> None:
        self.align(size)
        self.b += struct.pack("<" + fmt, v)

    def string(self, s: str) -> None:
        data = s.encode() + b"\x00"
        self.pack("I", 4, len(data))
        self.b += data

    def f32_seq(self, vals) -> None:
        self.pack("I", 4, len(vals))
        self.b += struct.pack("<%df" % len(vals), *vals)


def accel_block(b: int, sensor_id: str) -> bytes:
    n = 100
    t = T0_NS + b * 100_000_000
    c = Cdr()
    c.pack("i", 4, t // 1_000_000_000)
    c.pack("I", 4, t % 1_000_000_000)
    c.string(sensor_id)
    c.string("frame")
    c.pack("d", 8, 1000.0)
    c.pack("Q", 8, b * n)
    c.string("m/s^2")
    for q in (0.0, 0.0, 0.0, 1.0):
        c.pack("d", 8, q)
    c.f32_seq([0.001 * (b * n + i) for i in range(n)])
    c.f32_seq([-0.5 + 0.01 * i for i in range(n)])
    c.f32_seq([9.81 + 0.0001 * i for i in range(n)])
    c.pack("I", 4, b % 4)
    return bytes(c.b)


def imu(k: int, frame_id: str) -> bytes:
    t = T0_NS + k * 10_000_000
    c = Cdr()
    c.pack("i", 4, t // 1_000_000_000)
    c.pack("I", 4, t % 1_000_000_000)
    c.string(frame_id)
    oc = [-1.0] + [0.0] * 8
    for v in [0.0, 0.0, 0.0, 1.0] + oc + [0.0] * 3 + [0.0] * 9 + [0.01 * k, -0.02, 9.8] + [0.0] * 9:
        c.pack("d", 8, v)
    return bytes(c.b)


def main() -> None:
    kind, endpoint, key, name, count = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
    zenoh.init_log_from_env_or("error")
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps("peer"))
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    schema = "metrovib_msgs/msg/AccelBlock" if kind == "accel" else "sensor_msgs/msg/Imu"
    with zenoh.open(conf) as session:
        pub = session.declare_publisher(
            key,
            encoding=zenoh.Encoding.APPLICATION_CDR.with_schema(schema),
            congestion_control=zenoh.CongestionControl.BLOCK,
        )
        deadline = time.monotonic() + 10.0
        while not pub.matching_status.matching and time.monotonic() < deadline:
            time.sleep(0.05)
        if not pub.matching_status.matching:
            sys.exit("no matching subscriber within 10 s")
        for i in range(count):
            pub.put(accel_block(i, name) if kind == "accel" else imu(i, name))
        time.sleep(1.0)
        pub.undeclare()
    print(f"published {count}")


if __name__ == "__main__":
    main()
