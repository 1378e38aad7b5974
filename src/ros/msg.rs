//! The ROS 2 messages the node and the recordings use, as serde structs whose fields are in wire
//! order (`../shared/ros-messages.md`), so that CDR (`cdr-encoding`) gives ROS 2's bytes.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// Seconds → ROS time (floor to the nanosecond; negative times clamp to 0).
    pub fn from_secs(t: f64) -> Time {
        let ns = (t.max(0.0) * 1e9).round() as u64;
        Time {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    pub fn nanos(&self) -> u64 {
        self.sec.max(0) as u64 * 1_000_000_000 + self.nanosec as u64
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<&crate::dynamics::spatial::Vec3> for Vector3 {
    fn from(v: &crate::dynamics::spatial::Vec3) -> Self {
        Vector3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

/// geometry_msgs/Point (the same wire layout as Vector3).
pub type Point = Vector3;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl From<&crate::dynamics::spatial::Mat3> for Quaternion {
    fn from(r: &crate::dynamics::spatial::Mat3) -> Self {
        let q = nalgebra::UnitQuaternion::from_rotation_matrix(
            &nalgebra::Rotation3::from_matrix_unchecked(*r),
        );
        Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub transform: Transform,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TFMessage {
    pub transforms: Vec<TransformStamped>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    pub clock: Time,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    pub force: Vector3,
    pub torque: Vector3,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayDimension {
    pub label: String,
    pub size: u32,
    pub stride: u32,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayLayout {
    pub dim: Vec<MultiArrayDimension>,
    pub data_offset: u32,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64MultiArray {
    pub layout: MultiArrayLayout,
    pub data: Vec<f64>,
}

/// soft_skin_msgs/Contact (msg/soft_skin_msgs/msg/Contact.msg).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    pub body: String,
    pub link: String,
    pub other_body: String,
    pub other_link: String,
    pub position: Point,
    pub normal: Vector3,
    pub depth: f64,
    pub force: Vector3,
}

/// soft_skin_msgs/ContactArray.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactArray {
    pub header: Header,
    pub contacts: Vec<Contact>,
}

/// soft_skin_msgs/LinkWrench: the net contact wrench on one link, about its frame's origin, in
/// the header's frame (world).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LinkWrench {
    pub body: String,
    pub link: String,
    pub wrench: Wrench,
}

/// soft_skin_msgs/LinkWrenchArray.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LinkWrenchArray {
    pub header: Header,
    pub wrenches: Vec<LinkWrench>,
}

/// builtin_interfaces/Duration.
pub type Duration = Time;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRGBA {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    pub header: Header,
    pub format: String,
    pub data: Vec<u8>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UVCoordinate {
    pub u: f32,
    pub v: f32,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    pub filename: String,
    pub data: Vec<u8>,
}

/// visualization_msgs/Marker (Jazzy's fields, ../shared/ros-messages.md).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    pub r#type: i32,
    pub action: i32,
    pub pose: Pose,
    pub scale: Vector3,
    pub color: ColorRGBA,
    pub lifetime: Duration,
    pub frame_locked: bool,
    pub points: Vec<Point>,
    pub colors: Vec<ColorRGBA>,
    pub texture_resource: String,
    pub texture: CompressedImage,
    pub uv_coordinates: Vec<UVCoordinate>,
    pub text: String,
    pub mesh_resource: String,
    pub mesh_file: MeshFile,
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    pub const TRIANGLE_LIST: i32 = 11;
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    pub markers: Vec<Marker>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point32 {
    pub x: f32,
    pub y: f32,
    pub z: f32,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    pub points: Vec<Point32>,
}

/// shape_msgs/SolidPrimitive (Jazzy, and Humble from common_interfaces 4.2.2: one `polygon`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SolidPrimitive {
    /// BOX 1, SPHERE 2, CYLINDER 3, CONE 4, PRISM 5.
    pub r#type: u8,
    /// BOX: x, y, z sides; SPHERE: radius; CYLINDER, CONE: height, radius.
    pub dimensions: Vec<f64>,
    pub polygon: Polygon,
}

impl SolidPrimitive {
    pub const BOX: u8 = 1;
    pub const SPHERE: u8 = 2;
    pub const CYLINDER: u8 = 3;
    pub const CONE: u8 = 4;
    pub const PRISM: u8 = 5;
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshTriangle {
    pub vertex_indices: [u32; 3],
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    pub triangles: Vec<MeshTriangle>,
    pub vertices: Vec<Point>,
}

/// `a x + b y + c z + d = 0`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    pub coef: [f64; 4],
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectType {
    pub key: String,
    pub db: String,
}

/// moveit_msgs/CollisionObject (MoveIt 2, Humble and Jazzy).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CollisionObject {
    pub header: Header,
    pub pose: Pose,
    pub id: String,
    pub r#type: ObjectType,
    pub primitives: Vec<SolidPrimitive>,
    pub primitive_poses: Vec<Pose>,
    pub meshes: Vec<Mesh>,
    pub mesh_poses: Vec<Pose>,
    pub planes: Vec<Plane>,
    pub plane_poses: Vec<Pose>,
    pub subframe_names: Vec<String>,
    pub subframe_poses: Vec<Pose>,
    /// ADD 0, REMOVE 1, APPEND 2, MOVE 3.
    pub operation: u8,
}

impl CollisionObject {
    pub const ADD: u8 = 0;
    pub const REMOVE: u8 = 1;
    pub const APPEND: u8 = 2;
    pub const MOVE: u8 = 3;
}

/// A message that would not encode, or bytes that are not a message of the type.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CdrError(pub String);

/// CDR of a message as ROS 2 puts it on the wire and rosbag2 in a recording: the 4-byte
/// encapsulation header (CDR, little endian), then the body, aligned from after the header.
pub fn to_cdr<T: Serialize>(msg: &T, out: &mut Vec<u8>) -> Result<(), CdrError> {
    out.clear();
    out.extend_from_slice(&[0, 1, 0, 0]);
    cdr_encoding::to_writer::<T, byteorder::LittleEndian, _>(&mut *out, msg)
        .map_err(|e| CdrError(format!("CDR encoding failed: {e}")))
}

/// A message from its CDR bytes (encapsulation header first); a clear error for garbage.
pub fn from_cdr<T: for<'de> Deserialize<'de>>(bytes: &[u8]) -> Result<T, CdrError> {
    if bytes.len() < 4 {
        return Err(CdrError(format!(
            "{} bytes: shorter than the 4-byte CDR header",
            bytes.len()
        )));
    }
    let body = &bytes[4..];
    let r = match bytes[..2] {
        [0, 1] => cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body),
        [0, 0] => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body),
        _ => {
            return Err(CdrError(format!(
                "encapsulation {:02x} {:02x} is not plain CDR",
                bytes[0], bytes[1]
            )))
        }
    };
    r.map(|(m, _)| m)
        .map_err(|e| CdrError(format!("bad CDR payload ({} bytes): {e}", bytes.len())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_state_cdr_layout() {
        // Hand-laid CDR: stamp (8), frame_id "w" (len 2 + "w\0", padded to 4), name ["a"],
        // position [1.0]: its count ends at offset 32 after the header, where the float64 sits
        // aligned (alignment counts from after the 4-byte header).
        let m = JointState {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "w".into(),
            },
            name: vec!["a".into()],
            position: vec![1.0],
            velocity: vec![],
            effort: vec![],
        };
        let mut b = Vec::new();
        to_cdr(&m, &mut b).unwrap();
        let mut want = vec![0u8, 1, 0, 0];
        want.extend_from_slice(&1i32.to_le_bytes());
        want.extend_from_slice(&2u32.to_le_bytes());
        want.extend_from_slice(&2u32.to_le_bytes());
        want.extend_from_slice(b"w\0\0\0");
        want.extend_from_slice(&1u32.to_le_bytes());
        want.extend_from_slice(&2u32.to_le_bytes());
        want.extend_from_slice(b"a\0\0\0");
        want.extend_from_slice(&1u32.to_le_bytes());
        want.extend_from_slice(&1.0f64.to_le_bytes());
        want.extend_from_slice(&0u32.to_le_bytes());
        want.extend_from_slice(&0u32.to_le_bytes());
        assert_eq!(b, want);
        let back: JointState = from_cdr(&b).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        assert!(from_cdr::<JointState>(&[0, 1]).is_err());
        assert!(from_cdr::<JointState>(&[0, 1, 0, 0, 5, 0]).is_err());
        assert!(from_cdr::<JointState>(&[7, 7, 0, 0, 0, 0, 0, 0]).is_err());
        // A sequence count far beyond the payload.
        let mut b = vec![0u8, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0];
        b.extend_from_slice(&u32::MAX.to_le_bytes());
        assert!(from_cdr::<JointState>(&b).is_err());
    }
}
