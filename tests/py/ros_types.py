"""ROS 2 message and service types as Cyclone DDS IDL structs, with ROS 2's DDS type names
(`pkg::msg::dds_::Type_`), for the test peers (dds_peer.py, dds_scene_peer.py,
dds_param_peer.py). Field order is the wire order (../shared/ros-messages.md, rcl_interfaces).
"""

from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float32, float64, int32, int64, sequence, uint8, uint32, uint64


def ros(pkg, name):
    return f"{pkg}::msg::dds_::{name}_"


@dataclass
class Time(IdlStruct, typename=ros("builtin_interfaces", "Time")):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename=ros("std_msgs", "Header")):
    stamp: Time
    frame_id: str


@dataclass
class Vector3(IdlStruct, typename=ros("geometry_msgs", "Vector3")):
    x: float64
    y: float64
    z: float64


@dataclass
class Point(IdlStruct, typename=ros("geometry_msgs", "Point")):
    x: float64
    y: float64
    z: float64


@dataclass
class Quaternion(IdlStruct, typename=ros("geometry_msgs", "Quaternion")):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
class Pose(IdlStruct, typename=ros("geometry_msgs", "Pose")):
    position: Point
    orientation: Quaternion


@dataclass
class Transform(IdlStruct, typename=ros("geometry_msgs", "Transform")):
    translation: Vector3
    rotation: Quaternion


@dataclass
class TransformStamped(IdlStruct, typename=ros("geometry_msgs", "TransformStamped")):
    header: Header
    child_frame_id: str
    transform: Transform


@dataclass
class TFMessage(IdlStruct, typename=ros("tf2_msgs", "TFMessage")):
    transforms: sequence[TransformStamped]


@dataclass
class JointState(IdlStruct, typename=ros("sensor_msgs", "JointState")):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


# The same type name, other layouts: what a buggy or hostile publisher might send.
@dataclass
class GarbageJointState(IdlStruct, typename=ros("sensor_msgs", "JointState")):
    data: sequence[uint8]


@dataclass
class TruncatedJointState(IdlStruct, typename=ros("sensor_msgs", "JointState")):
    sec: int32


@dataclass
class ObjectType(IdlStruct, typename="object_recognition_msgs::msg::dds_::ObjectType_"):
    key: str
    db: str


@dataclass
class Point32(IdlStruct, typename=ros("geometry_msgs", "Point32")):
    x: float32
    y: float32
    z: float32


@dataclass
class Polygon(IdlStruct, typename=ros("geometry_msgs", "Polygon")):
    points: sequence[Point32]


@dataclass
class SolidPrimitive(IdlStruct, typename=ros("shape_msgs", "SolidPrimitive")):
    type: uint8
    dimensions: sequence[float64, 3]
    polygon: Polygon


@dataclass
class MeshTriangle(IdlStruct, typename=ros("shape_msgs", "MeshTriangle")):
    vertex_indices: array[uint32, 3]


@dataclass
class Mesh(IdlStruct, typename=ros("shape_msgs", "Mesh")):
    triangles: sequence[MeshTriangle]
    vertices: sequence[Point]


@dataclass
class Plane(IdlStruct, typename=ros("shape_msgs", "Plane")):
    coef: array[float64, 4]


@dataclass
class CollisionObject(IdlStruct, typename=ros("moveit_msgs", "CollisionObject")):
    header: Header
    pose: Pose
    id: str
    type: ObjectType
    primitives: sequence[SolidPrimitive]
    primitive_poses: sequence[Pose]
    meshes: sequence[Mesh]
    mesh_poses: sequence[Pose]
    planes: sequence[Plane]
    plane_poses: sequence[Pose]
    subframe_names: sequence[str]
    subframe_poses: sequence[Pose]
    operation: uint8


@dataclass
class Contact(IdlStruct, typename=ros("soft_skin_msgs", "Contact")):
    body: str
    link: str
    other_body: str
    other_link: str
    position: Point
    normal: Vector3
    depth: float64
    force: Vector3


@dataclass
class ContactArray(IdlStruct, typename=ros("soft_skin_msgs", "ContactArray")):
    header: Header
    contacts: sequence[Contact]


@dataclass
class ColorRGBA(IdlStruct, typename=ros("std_msgs", "ColorRGBA")):
    r: float32
    g: float32
    b: float32
    a: float32


@dataclass
class CompressedImage(IdlStruct, typename=ros("sensor_msgs", "CompressedImage")):
    header: Header
    format: str
    data: sequence[uint8]


@dataclass
class UVCoordinate(IdlStruct, typename=ros("visualization_msgs", "UVCoordinate")):
    u: float32
    v: float32


@dataclass
class MeshFile(IdlStruct, typename=ros("visualization_msgs", "MeshFile")):
    filename: str
    data: sequence[uint8]


@dataclass
class Duration(IdlStruct, typename=ros("builtin_interfaces", "Duration")):
    sec: int32
    nanosec: uint32


@dataclass
class Marker(IdlStruct, typename=ros("visualization_msgs", "Marker")):
    header: Header
    ns: str
    id: int32
    type: int32
    action: int32
    pose: Pose
    scale: Vector3
    color: ColorRGBA
    lifetime: Duration
    frame_locked: bool
    points: sequence[Point]
    colors: sequence[ColorRGBA]
    texture_resource: str
    texture: CompressedImage
    uv_coordinates: sequence[UVCoordinate]
    text: str
    mesh_resource: str
    mesh_file: MeshFile
    mesh_use_embedded_materials: bool


@dataclass
class MarkerArray(IdlStruct, typename=ros("visualization_msgs", "MarkerArray")):
    markers: sequence[Marker]


def srv(name):
    return f"rcl_interfaces::srv::dds_::{name}_"


@dataclass
class ParameterValue(IdlStruct, typename="rcl_interfaces::msg::dds_::ParameterValue_"):
    type: uint8
    bool_value: bool
    integer_value: int64
    double_value: float64
    string_value: str
    byte_array_value: sequence[uint8]
    bool_array_value: sequence[bool]
    integer_array_value: sequence[int64]
    double_array_value: sequence[float64]
    string_array_value: sequence[str]


@dataclass
class Parameter(IdlStruct, typename="rcl_interfaces::msg::dds_::Parameter_"):
    name: str
    value: ParameterValue


@dataclass
class ListParametersResult(IdlStruct, typename="rcl_interfaces::msg::dds_::ListParametersResult_"):
    names: sequence[str]
    prefixes: sequence[str]


@dataclass
class SetParametersResult(IdlStruct, typename="rcl_interfaces::msg::dds_::SetParametersResult_"):
    successful: bool
    reason: str


@dataclass
class ListRequest(IdlStruct, typename=srv("ListParameters_Request")):
    prefixes: sequence[str]
    depth: uint64


@dataclass
class ListResponse(IdlStruct, typename=srv("ListParameters_Response")):
    result: ListParametersResult


@dataclass
class GetRequest(IdlStruct, typename=srv("GetParameters_Request")):
    names: sequence[str]


@dataclass
class GetResponse(IdlStruct, typename=srv("GetParameters_Response")):
    values: sequence[ParameterValue]


@dataclass
class SetRequest(IdlStruct, typename=srv("SetParameters_Request")):
    parameters: sequence[Parameter]


@dataclass
class SetResponse(IdlStruct, typename=srv("SetParameters_Response")):
    results: sequence[SetParametersResult]
