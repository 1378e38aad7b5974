"""Writes torque commands to an MCAP file with an independent writer (mcap + mcap-ros2-support),
the way a rosbag2 or Foxglove recording holds them.

Usage: python write_commands.py OUT.mcap SPEC.json [CHUNK_BYTES]
SPEC: [{"t": seconds, "topic": "/joint_commands", "name": [...], "effort": [...]},
       {"t": seconds, "topic": "/effort_controller/commands", "data": [...]},
       {"t": seconds, "topic": "/collision_object", "id": ..., "frame": ..., "operation": 0..3,
        "pose": [x, y, z], "boxes": [[sx, sy, sz, x, y, z], ...]}, ...]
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
POSE = (
    f"{SEP}\nMSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n"
    f"{SEP}\nMSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n"
    f"{SEP}\nMSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
)
# moveit_msgs/CollisionObject as MoveIt 2 (Humble, Jazzy) defines it, written out here
# independently of soft_skin's own schema text.
COLLISION_OBJECT = (
    "std_msgs/Header header\ngeometry_msgs/Pose pose\nstring id\n"
    "object_recognition_msgs/ObjectType type\nshape_msgs/SolidPrimitive[] primitives\n"
    "geometry_msgs/Pose[] primitive_poses\nshape_msgs/Mesh[] meshes\ngeometry_msgs/Pose[] mesh_poses\n"
    "shape_msgs/Plane[] planes\ngeometry_msgs/Pose[] plane_poses\nstring[] subframe_names\n"
    "geometry_msgs/Pose[] subframe_poses\nbyte ADD=0\nbyte REMOVE=1\nbyte APPEND=2\nbyte MOVE=3\n"
    "byte operation\n"
    f"{SEP}\nMSG: std_msgs/Header\n{HEADER}{SEP}\nMSG: builtin_interfaces/Time\n{TIME}"
    + POSE
    + f"{SEP}\nMSG: object_recognition_msgs/ObjectType\nstring key\nstring db\n"
    f"{SEP}\nMSG: shape_msgs/SolidPrimitive\nuint8 BOX=1\nuint8 SPHERE=2\nuint8 CYLINDER=3\n"
    "uint8 CONE=4\nuint8 PRISM=5\nuint8 type\nfloat64[<=3] dimensions\ngeometry_msgs/Polygon polygon\n"
    f"{SEP}\nMSG: geometry_msgs/Polygon\nPoint32[] points\n"
    f"{SEP}\nMSG: geometry_msgs/Point32\nfloat32 x\nfloat32 y\nfloat32 z\n"
    f"{SEP}\nMSG: shape_msgs/Mesh\nMeshTriangle[] triangles\ngeometry_msgs/Point[] vertices\n"
    f"{SEP}\nMSG: shape_msgs/MeshTriangle\nuint32[3] vertex_indices\n"
    f"{SEP}\nMSG: shape_msgs/Plane\nfloat64[4] coef\n"
)
BASE = 1_700_000_000_000_000_000


def pose(x, y, z):
    return {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}


def main():
    out, spec = sys.argv[1], json.load(open(sys.argv[2]))
    with open(out, "wb") as f:
        chunk = int(sys.argv[3]) if len(sys.argv) > 3 else 1024 * 1024
        w = Writer(f, chunk_size=chunk)
        js = w.register_msgdef("sensor_msgs/msg/JointState", JOINT_STATE)
        fa = w.register_msgdef("std_msgs/msg/Float64MultiArray", F64_ARRAY)
        co = w.register_msgdef("moveit_msgs/msg/CollisionObject", COLLISION_OBJECT)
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
            elif m["topic"] == "/collision_object":
                boxes = m.get("boxes", [])
                msg = {
                    "header": {"stamp": stamp, "frame_id": m.get("frame", "world")},
                    "pose": pose(*m.get("pose", [0.0, 0.0, 0.0])),
                    "id": m["id"],
                    "type": {"key": "", "db": ""},
                    "primitives": [
                        {"type": 1, "dimensions": b[:3], "polygon": {"points": []}} for b in boxes
                    ],
                    "primitive_poses": [pose(*b[3:]) for b in boxes],
                    "meshes": [], "mesh_poses": [], "planes": [], "plane_poses": [],
                    "subframe_names": [], "subframe_poses": [],
                    "operation": m["operation"],
                }
                w.write_message(m["topic"], co, msg, log_time=ns, publish_time=ns)
            else:
                msg = {"layout": {"dim": [], "data_offset": 0}, "data": m["data"]}
                w.write_message(m["topic"], fa, msg, log_time=ns, publish_time=ns)
        w.finish()


main()
