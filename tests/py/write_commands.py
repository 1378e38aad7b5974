"""Writes torque commands to an MCAP file with an independent writer (mcap + mcap-ros2-support),
the way a rosbag2 or Foxglove recording holds them.

Usage: python write_commands.py OUT.mcap SPEC.json [CHUNK_BYTES]
SPEC: [{"t": seconds, "topic": "/joint_commands", "name": [...], "effort": [...]},
       {"t": seconds, "topic": "/effort_controller/commands", "data": [...]}, ...]
Log times are 1.7e18 ns + t (wall-clock-like, as rosbag2 writes them).
"""

import json
import sys

from mcap_ros2.writer import Writer

SEP = "=" * 80
TIME = "int32 sec\nuint32 nanosec\n"
HEADER = "builtin_interfaces/Time stamp\nstring frame_id\n"
JOINT_STATE = (
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n"
    f"{SEP}\nMSG: std_msgs/Header\n{HEADER}{SEP}\nMSG: builtin_interfaces/Time\n{TIME}"
)
F64_ARRAY = (
    "MultiArrayLayout layout\nfloat64[] data\n"
    f"{SEP}\nMSG: std_msgs/MultiArrayLayout\nMultiArrayDimension[] dim\nuint32 data_offset\n"
    f"{SEP}\nMSG: std_msgs/MultiArrayDimension\nstring label\nuint32 size\nuint32 stride\n"
)
BASE = 1_700_000_000_000_000_000


def main():
    out, spec = sys.argv[1], json.load(open(sys.argv[2]))
    with open(out, "wb") as f:
        chunk = int(sys.argv[3]) if len(sys.argv) > 3 else 1024 * 1024
        w = Writer(f, chunk_size=chunk)
        js = w.register_msgdef("sensor_msgs/msg/JointState", JOINT_STATE)
        fa = w.register_msgdef("std_msgs/msg/Float64MultiArray", F64_ARRAY)
        for m in spec:
            ns = BASE + round(m["t"] * 1e9)
            stamp = {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}
            if m["topic"] == "/joint_commands":
                msg = {
                    "header": {"stamp": stamp, "frame_id": ""},
                    "name": m["name"],
                    "position": [],
                    "velocity": [],
                    "effort": m["effort"],
                }
                w.write_message(m["topic"], js, msg, log_time=ns, publish_time=ns)
            else:
                msg = {"layout": {"dim": [], "data_offset": 0}, "data": m["data"]}
                w.write_message(m["topic"], fa, msg, log_time=ns, publish_time=ns)
        w.finish()


main()
