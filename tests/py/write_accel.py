"""Write an AccelBlock MCAP with the reference Python libraries (for tests/source_python.rs).

Usage: python3 write_accel.py OUT.mcap lz4|zstd|none MSGDEF_FILE
Writes 5 blocks of 50 samples for sensor "py/acc1" on /vib/py/acc1/accel, unit "g",
x[i] = 0.001 * (block * 50 + i), y empty, z[i] = 1.0 + 0.5 * i / 50, flags = block,
stamp = 1700000000 s + block * 0.5 s, rate 100 Hz, first_sample_index = block * 50.
"""
import sys

from mcap.writer import CompressionType
from mcap_ros2.writer import Writer


def main() -> None:
    out, comp, msgdef_file = sys.argv[1], sys.argv[2], sys.argv[3]
    compression = {"lz4": CompressionType.LZ4, "zstd": CompressionType.ZSTD, "none": CompressionType.NONE}[comp]
    msgdef = open(msgdef_file, encoding="utf-8").read()
    with open(out, "wb") as f:
        w = Writer(f, chunk_size=4096, compression=compression)
        schema = w.register_msgdef("metrovib_msgs/msg/AccelBlock", msgdef)
        for b in range(5):
            t_ns = 1_700_000_000 * 1_000_000_000 + b * 500_000_000
            msg = {
                "stamp": {"sec": t_ns // 1_000_000_000, "nanosec": t_ns % 1_000_000_000},
                "sensor_id": "py/acc1",
                "frame_id": "acc1",
                "sample_rate_hz": 100.0,
                "first_sample_index": b * 50,
                "unit": "g",
                "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
                "x": [0.001 * (b * 50 + i) for i in range(50)],
                "y": [],
                "z": [1.0 + 0.5 * i / 50 for i in range(50)],
                "flags": b,
            }
            w.write_message("/vib/py/acc1/accel", schema, msg, log_time=t_ns, publish_time=t_ns, sequence=b)
        w.finish()


if __name__ == "__main__":
    main()
