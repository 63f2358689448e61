//! The `ros2msg` schemas of a log: each message type's `.msg` definition
//! (Jazzy, comments left out) followed by the definitions of every type it
//! refers to, directly or not, each after a line of 80 `=` and
//! `MSG: pkg/msg/Name` — the form rosbag2 writes and Foxglove,
//! `mcap-ros2-support` and rosbags read (REP of rosbag2's
//! `message_definition_encoding.md`).
//!
//! How it works: [`DEFINITION_TEXTS`] holds (type, definition, the types its
//! fields name); [`ros2msg_schema`] walks the references depth first, each
//! type once, in the order they are first met.

/// (type name, `.msg` text, the types its fields refer to).
pub const DEFINITION_TEXTS: &[(&str, &str, &[&str])] = &[
    ("builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n", &[]),
    ("builtin_interfaces/msg/Duration", "int32 sec\nuint32 nanosec\n", &[]),
    (
        "std_msgs/msg/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
        &["builtin_interfaces/msg/Time"],
    ),
    ("std_msgs/msg/String", "string data\n", &[]),
    (
        "std_msgs/msg/ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
        &[],
    ),
    (
        "sensor_msgs/msg/JointState",
        "std_msgs/Header header\n\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
        &["std_msgs/msg/Header"],
    ),
    (
        "sensor_msgs/msg/CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data\n",
        &["std_msgs/msg/Header"],
    ),
    (
        "trajectory_msgs/msg/JointTrajectory",
        "std_msgs/Header header\nstring[] joint_names\nJointTrajectoryPoint[] points\n",
        &["std_msgs/msg/Header", "trajectory_msgs/msg/JointTrajectoryPoint"],
    ),
    (
        "trajectory_msgs/msg/JointTrajectoryPoint",
        "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\nbuiltin_interfaces/Duration time_from_start\n",
        &["builtin_interfaces/msg/Duration"],
    ),
    ("geometry_msgs/msg/Point", "float64 x\nfloat64 y\nfloat64 z\n", &[]),
    ("geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n", &[]),
    (
        "geometry_msgs/msg/Quaternion",
        "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
        &[],
    ),
    (
        "geometry_msgs/msg/Pose",
        "Point position\nQuaternion orientation\n",
        &["geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion"],
    ),
    (
        "geometry_msgs/msg/PoseStamped",
        "std_msgs/Header header\nPose pose\n",
        &["std_msgs/msg/Header", "geometry_msgs/msg/Pose"],
    ),
    (
        "geometry_msgs/msg/Transform",
        "Vector3 translation\nQuaternion rotation\n",
        &["geometry_msgs/msg/Vector3", "geometry_msgs/msg/Quaternion"],
    ),
    (
        "geometry_msgs/msg/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
        &["std_msgs/msg/Header", "geometry_msgs/msg/Transform"],
    ),
    (
        "tf2_msgs/msg/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n",
        &["geometry_msgs/msg/TransformStamped"],
    ),
    (
        "diagnostic_msgs/msg/KeyValue",
        "string key\nstring value\n",
        &[],
    ),
    (
        "diagnostic_msgs/msg/DiagnosticStatus",
        "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\n\nbyte level\nstring name\nstring message\nstring hardware_id\nKeyValue[] values\n",
        &["diagnostic_msgs/msg/KeyValue"],
    ),
    (
        "diagnostic_msgs/msg/DiagnosticArray",
        "std_msgs/Header header\nDiagnosticStatus[] status\n",
        &["std_msgs/msg/Header", "diagnostic_msgs/msg/DiagnosticStatus"],
    ),
    (
        "rcl_interfaces/msg/Log",
        "byte DEBUG=10\nbyte INFO=20\nbyte WARN=30\nbyte ERROR=40\nbyte FATAL=50\n\nbuiltin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\nstring function\nuint32 line\n",
        &["builtin_interfaces/msg/Time"],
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
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n\nstd_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\nMeshFile mesh_file\nbool mesh_use_embedded_materials\n",
        &[
            "std_msgs/msg/Header",
            "geometry_msgs/msg/Pose",
            "geometry_msgs/msg/Vector3",
            "std_msgs/msg/ColorRGBA",
            "builtin_interfaces/msg/Duration",
            "geometry_msgs/msg/Point",
            "sensor_msgs/msg/CompressedImage",
            "visualization_msgs/msg/UVCoordinate",
            "visualization_msgs/msg/MeshFile",
        ],
    ),
    (
        "visualization_msgs/msg/MarkerArray",
        "Marker[] markers\n",
        &["visualization_msgs/msg/Marker"],
    ),
];

/// The 80 `=` that open each dependent definition.
pub const DEFINITION_SEPARATOR: &str =
    "================================================================================";

fn entry(name: &str) -> Option<&'static (&'static str, &'static str, &'static [&'static str])> {
    DEFINITION_TEXTS.iter().find(|(n, _, _)| *n == name)
}

/// The `ros2msg` schema of `type_name` (`sensor_msgs/msg/JointState`): its
/// definition, then every type it refers to (see the module notes); `None`
/// for a type [`DEFINITION_TEXTS`] does not hold.
pub fn ros2msg_schema(type_name: &str) -> Option<String> {
    let (_, text, refs) = entry(type_name)?;
    let mut out = String::from(*text);
    let mut seen: Vec<&str> = vec![type_name];
    // Depth first, each type once, in the order first met.
    let mut stack: Vec<&str> = refs.iter().rev().copied().collect();
    while let Some(n) = stack.pop() {
        if seen.contains(&n) {
            continue;
        }
        seen.push(n);
        let (_, t, r) = entry(n)?;
        out.push_str(DEFINITION_SEPARATOR);
        out.push_str("\nMSG: ");
        out.push_str(n);
        out.push('\n');
        out.push_str(t);
        stack.extend(r.iter().rev().copied());
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_reference_is_defined_and_each_appears_once() {
        for (name, _, _) in DEFINITION_TEXTS {
            let s = ros2msg_schema(name).expect("defined");
            for (other, _, _) in DEFINITION_TEXTS {
                let n = s.matches(&format!("MSG: {other}\n")).count();
                assert!(n <= 1, "{name}: {other} {n}×");
            }
        }
        let s = ros2msg_schema("tf2_msgs/msg/TFMessage").expect("tf");
        assert!(s.starts_with("geometry_msgs/TransformStamped[] transforms\n"));
        assert!(s.contains("\nMSG: builtin_interfaces/msg/Time\n"));
        assert!(s.contains("\nMSG: geometry_msgs/msg/Vector3\n"));
        assert!(ros2msg_schema("nope/msg/Nope").is_none());
    }

    #[test]
    fn the_link_types_have_the_same_fields_as_their_hashed_definitions() {
        // Field names in the schema text match the link's hashed definitions.
        for (name, fields) in crate::link::DEFINITIONS {
            let Some((_, text, _)) = entry(name) else {
                continue;
            };
            let names: Vec<&str> = text
                .lines()
                .filter(|l| !l.is_empty() && !l.contains('='))
                .filter_map(|l| l.split_whitespace().nth(1))
                .collect();
            let want: Vec<&str> = fields.iter().map(|f| f.0).collect();
            assert_eq!(names, want, "{name}");
        }
    }
}
