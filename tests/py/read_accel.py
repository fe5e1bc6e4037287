"""Decode a metrovib AccelBlock MCAP with the reference Python libraries and print JSON.

Used by tests/source_python.rs. Needs `pip install mcap mcap-ros2-support`.
Usage: python3 read_accel.py FILE.mcap  -> JSON on stdout:
{"profile": ..., "messages": [{"topic", "schema", "log_time", "publish_time", "channel_metadata",
  "stamp_sec", "stamp_nanosec", "sensor_id", "frame_id", "sample_rate_hz", "first_sample_index",
  "unit", "orientation": [x, y, z, w], "x": [...], "y": [...], "z": [...], "flags"}, ...]}
"""
import json
import sys

from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages


def main() -> None:
    path = sys.argv[1]
    with open(path, "rb") as f:
        profile = make_reader(f).get_header().profile
    out = []
    for m in read_ros2_messages(path):
        r = m.ros_msg
        out.append(
            {
                "topic": m.channel.topic,
                "schema": m.schema.name,
                "schema_encoding": m.schema.encoding,
                "message_encoding": m.channel.message_encoding,
                "log_time": m.log_time_ns,
                "publish_time": m.publish_time_ns,
                "channel_metadata": dict(m.channel.metadata),
                "stamp_sec": r.stamp.sec,
                "stamp_nanosec": r.stamp.nanosec,
                "sensor_id": r.sensor_id,
                "frame_id": r.frame_id,
                "sample_rate_hz": r.sample_rate_hz,
                "first_sample_index": r.first_sample_index,
                "unit": r.unit,
                "orientation": [r.orientation.x, r.orientation.y, r.orientation.z, r.orientation.w],
                "x": [float(v) for v in r.x],
                "y": [float(v) for v in r.y],
                "z": [float(v) for v in r.z],
                "flags": r.flags,
            }
        )
    json.dump({"profile": profile, "messages": out}, sys.stdout)


if __name__ == "__main__":
    main()
