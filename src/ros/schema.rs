//! `.msg` definitions for MCAP schemas, rosbag2's way: the type's own text, then every
//! dependency (depth-first, each once) after a line of 80 `=` and `MSG: pkg/Type`. Without the
//! dependencies neither rosbags nor mcap_ros2 can decode (measured here).

/// (full name `pkg/msg/Type`, its `.msg` text, the types its fields name, as `pkg/Type`).
const DEFS: &[(&str, &str, &[&str])] = &[
    (
        "builtin_interfaces/msg/Time",
        "int32 sec\nuint32 nanosec\n",
        &[],
    ),
    (
        "std_msgs/msg/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
        &["builtin_interfaces/Time"],
    ),
    (
        "geometry_msgs/msg/Vector3",
        "float64 x\nfloat64 y\nfloat64 z\n",
        &[],
    ),
    (
        "geometry_msgs/msg/Point",
        "float64 x\nfloat64 y\nfloat64 z\n",
        &[],
    ),
    (
        "geometry_msgs/msg/Quaternion",
        "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
        &[],
    ),
    (
        "geometry_msgs/msg/Pose",
        "Point position\nQuaternion orientation\n",
        &["geometry_msgs/Point", "geometry_msgs/Quaternion"],
    ),
    (
        "geometry_msgs/msg/Transform",
        "Vector3 translation\nQuaternion rotation\n",
        &["geometry_msgs/Vector3", "geometry_msgs/Quaternion"],
    ),
    (
        "geometry_msgs/msg/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
        &["std_msgs/Header", "geometry_msgs/Transform"],
    ),
    (
        "geometry_msgs/msg/Wrench",
        "Vector3 force\nVector3 torque\n",
        &["geometry_msgs/Vector3"],
    ),
    (
        "tf2_msgs/msg/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n",
        &["geometry_msgs/TransformStamped"],
    ),
    (
        "rosgraph_msgs/msg/Clock",
        "builtin_interfaces/Time clock\n",
        &["builtin_interfaces/Time"],
    ),
    (
        "sensor_msgs/msg/JointState",
        "std_msgs/Header header\n\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
        &["std_msgs/Header"],
    ),
    (
        "std_msgs/msg/MultiArrayDimension",
        "string label\nuint32 size\nuint32 stride\n",
        &[],
    ),
    (
        "std_msgs/msg/MultiArrayLayout",
        "MultiArrayDimension[] dim\nuint32 data_offset\n",
        &["std_msgs/MultiArrayDimension"],
    ),
    (
        "std_msgs/msg/Float64MultiArray",
        "MultiArrayLayout layout\nfloat64[] data\n",
        &["std_msgs/MultiArrayLayout"],
    ),
    (
        "builtin_interfaces/msg/Duration",
        "int32 sec\nuint32 nanosec\n",
        &[],
    ),
    (
        "std_msgs/msg/ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
        &[],
    ),
    (
        "sensor_msgs/msg/CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data\n",
        &["std_msgs/Header"],
    ),
    (
        "visualization_msgs/msg/UVCoordinate",
        "float32 u\nfloat32 v\n",
        &[],
    ),
    (
        "visualization_msgs/msg/MeshFile",
        "string filename\nuint8[] data\n",
        &[],
    ),
    (
        "visualization_msgs/msg/Marker",
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n\
         int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n\
         int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n\
         int32 ARROW_STRIP=12\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n\
         std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n\
         geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n\
         builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n\
         std_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\n\
         UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\nMeshFile mesh_file\n\
         bool mesh_use_embedded_materials\n",
        &[
            "std_msgs/Header",
            "geometry_msgs/Pose",
            "geometry_msgs/Vector3",
            "std_msgs/ColorRGBA",
            "builtin_interfaces/Duration",
            "geometry_msgs/Point",
            "sensor_msgs/CompressedImage",
            "visualization_msgs/UVCoordinate",
            "visualization_msgs/MeshFile",
        ],
    ),
    (
        "visualization_msgs/msg/MarkerArray",
        "Marker[] markers\n",
        &["visualization_msgs/Marker"],
    ),
    (
        "geometry_msgs/msg/Point32",
        "float32 x\nfloat32 y\nfloat32 z\n",
        &[],
    ),
    (
        "geometry_msgs/msg/Polygon",
        "Point32[] points\n",
        &["geometry_msgs/Point32"],
    ),
    (
        "shape_msgs/msg/SolidPrimitive",
        "uint8 BOX=1\nuint8 SPHERE=2\nuint8 CYLINDER=3\nuint8 CONE=4\nuint8 PRISM=5\n\
         uint8 type\nfloat64[<=3] dimensions\n\
         uint8 BOX_X=0\nuint8 BOX_Y=1\nuint8 BOX_Z=2\nuint8 SPHERE_RADIUS=0\n\
         uint8 CYLINDER_HEIGHT=0\nuint8 CYLINDER_RADIUS=1\nuint8 CONE_HEIGHT=0\n\
         uint8 CONE_RADIUS=1\nuint8 PRISM_HEIGHT=0\ngeometry_msgs/Polygon polygon\n",
        &["geometry_msgs/Polygon"],
    ),
    (
        "shape_msgs/msg/MeshTriangle",
        "uint32[3] vertex_indices\n",
        &[],
    ),
    (
        "shape_msgs/msg/Mesh",
        "MeshTriangle[] triangles\ngeometry_msgs/Point[] vertices\n",
        &["shape_msgs/MeshTriangle", "geometry_msgs/Point"],
    ),
    ("shape_msgs/msg/Plane", "float64[4] coef\n", &[]),
    (
        "object_recognition_msgs/msg/ObjectType",
        "string key\nstring db\n",
        &[],
    ),
    (
        "moveit_msgs/msg/CollisionObject",
        "std_msgs/Header header\ngeometry_msgs/Pose pose\nstring id\n\
         object_recognition_msgs/ObjectType type\nshape_msgs/SolidPrimitive[] primitives\n\
         geometry_msgs/Pose[] primitive_poses\nshape_msgs/Mesh[] meshes\n\
         geometry_msgs/Pose[] mesh_poses\nshape_msgs/Plane[] planes\n\
         geometry_msgs/Pose[] plane_poses\nstring[] subframe_names\n\
         geometry_msgs/Pose[] subframe_poses\nbyte ADD=0\nbyte REMOVE=1\nbyte APPEND=2\n\
         byte MOVE=3\nbyte operation\n",
        &[
            "std_msgs/Header",
            "geometry_msgs/Pose",
            "object_recognition_msgs/ObjectType",
            "shape_msgs/SolidPrimitive",
            "shape_msgs/Mesh",
            "shape_msgs/Plane",
        ],
    ),
    (
        "soft_skin_msgs/msg/Contact",
        include_str!("../../msg/soft_skin_msgs/msg/Contact.msg"),
        &["geometry_msgs/Point", "geometry_msgs/Vector3"],
    ),
    (
        "soft_skin_msgs/msg/ContactArray",
        include_str!("../../msg/soft_skin_msgs/msg/ContactArray.msg"),
        &["std_msgs/Header", "soft_skin_msgs/Contact"],
    ),
    (
        "soft_skin_msgs/msg/LinkWrench",
        include_str!("../../msg/soft_skin_msgs/msg/LinkWrench.msg"),
        &["geometry_msgs/Wrench"],
    ),
    (
        "soft_skin_msgs/msg/LinkWrenchArray",
        include_str!("../../msg/soft_skin_msgs/msg/LinkWrenchArray.msg"),
        &["std_msgs/Header", "soft_skin_msgs/LinkWrench"],
    ),
];

fn find(name: &str) -> Option<&'static (&'static str, &'static str, &'static [&'static str])> {
    // `pkg/Type` or `pkg/msg/Type`.
    let full = match name.split('/').collect::<Vec<_>>()[..] {
        [p, t] => format!("{p}/msg/{t}"),
        _ => name.to_string(),
    };
    DEFS.iter().find(|d| d.0 == full)
}

/// The MCAP schema text (encoding `ros2msg`) of `pkg/msg/Type`, or `None` if unknown here.
pub fn ros2msg(name: &str) -> Option<String> {
    let (_, text, deps) = find(name)?;
    let mut out = text.to_string();
    let mut seen: Vec<&str> = Vec::new();
    fn walk(deps: &[&'static str], seen: &mut Vec<&'static str>, out: &mut String) {
        for &d in deps {
            if seen.contains(&d) {
                continue;
            }
            seen.push(d);
            let (_, text, sub) = find(d).expect("every dependency is defined");
            out.push_str(&"=".repeat(80));
            out.push_str(&format!("\nMSG: {d}\n"));
            out.push_str(text);
            walk(sub, seen, out);
        }
    }
    walk(deps, &mut seen, &mut out);
    Some(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_dependency_is_defined_and_listed_once() {
        for (name, _, _) in super::DEFS {
            let s = super::ros2msg(name).unwrap();
            let mut msgs: Vec<&str> = s.lines().filter(|l| l.starts_with("MSG: ")).collect();
            let n = msgs.len();
            msgs.sort();
            msgs.dedup();
            assert_eq!(n, msgs.len(), "{name}");
        }
        let js = super::ros2msg("sensor_msgs/msg/JointState").unwrap();
        assert!(js.contains("MSG: std_msgs/Header\n"));
        assert!(js.contains("MSG: builtin_interfaces/Time\nint32 sec"));
    }
}
