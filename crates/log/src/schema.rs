//! The `ros2msg` schemas of a log, as rosbag2 writes them: each message
//! type's `.msg` definition (Jazzy, comments left out), then the definition
//! of every type its fields name, directly or not, each after a line of 80
//! `=` and `MSG: ` with the type as the field spells it (`MSG:
//! std_msgs/Header` for a field `std_msgs/Header header`; a type named
//! without its package, `Point position` in `geometry_msgs/Pose`, is
//! `geometry_msgs/Point`). The schema record's own name is the full
//! `pkg/msg/Type`. Foxglove (`@foxglove/rosmsg`), PlotJuggler, rosbags and
//! `mcap-ros2-support` find a field's type by the heading's name, so the
//! heading must be spelled as the field is.
//!
//! How it works: [`DEFINITION_TEXTS`] holds each type's definition;
//! [`msg_dependencies`] reads the types a definition names (the first word
//! of each line that is not a primitive, qualified with the definition's
//! package when it has no `/`), and [`ros2msg_schema`] appends each one's
//! definition depth first, the names at each level in sorted order, each
//! type once (rosbag2's `LocalMessageDefinitionSource::get_full_text`).

use std::collections::BTreeSet;

/// (type name, `.msg` text).
pub const DEFINITION_TEXTS: &[(&str, &str)] = &[
    ("builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"),
    ("builtin_interfaces/msg/Duration", "int32 sec\nuint32 nanosec\n"),
    (
        "std_msgs/msg/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n"),
    ("std_msgs/msg/String", "string data\n"),
    ("rosgraph_msgs/msg/Clock", "builtin_interfaces/Time clock\n"),
    (
        "std_msgs/msg/ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n"),
    (
        "sensor_msgs/msg/JointState",
        "std_msgs/Header header\n\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n"),
    (
        "sensor_msgs/msg/CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data\n"),
    (
        "trajectory_msgs/msg/JointTrajectory",
        "std_msgs/Header header\nstring[] joint_names\nJointTrajectoryPoint[] points\n"),
    (
        "trajectory_msgs/msg/JointTrajectoryPoint",
        "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\nbuiltin_interfaces/Duration time_from_start\n"),
    ("geometry_msgs/msg/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
    (
        "geometry_msgs/msg/Quaternion",
        "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"),
    (
        "geometry_msgs/msg/Pose",
        "Point position\nQuaternion orientation\n"),
    (
        "geometry_msgs/msg/PoseStamped",
        "std_msgs/Header header\nPose pose\n"),
    (
        "geometry_msgs/msg/Transform",
        "Vector3 translation\nQuaternion rotation\n"),
    (
        "geometry_msgs/msg/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"),
    (
        "tf2_msgs/msg/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n"),
    (
        "diagnostic_msgs/msg/KeyValue",
        "string key\nstring value\n"),
    (
        "diagnostic_msgs/msg/DiagnosticStatus",
        "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\n\nbyte level\nstring name\nstring message\nstring hardware_id\nKeyValue[] values\n"),
    (
        "diagnostic_msgs/msg/DiagnosticArray",
        "std_msgs/Header header\nDiagnosticStatus[] status\n"),
    (
        "rcl_interfaces/msg/Log",
        "byte DEBUG=10\nbyte INFO=20\nbyte WARN=30\nbyte ERROR=40\nbyte FATAL=50\n\nbuiltin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\nstring function\nuint32 line\n"),
    (
        "visualization_msgs/msg/UVCoordinate",
        "float32 u\nfloat32 v\n"),
    (
        "visualization_msgs/msg/MeshFile",
        "string filename\nuint8[] data\n"),
    (
        "visualization_msgs/msg/Marker",
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n\nstd_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\nMeshFile mesh_file\nbool mesh_use_embedded_materials\n"),
    (
        "visualization_msgs/msg/MarkerArray",
        "Marker[] markers\n"),
];

/// The 80 `=` that open each dependent definition.
pub const DEFINITION_SEPARATOR: &str =
    "================================================================================";

/// The primitive types of `.msg` files.
pub const PRIMITIVE_TYPES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
];

/// The full name (`std_msgs/msg/Header`) of a type as a field or heading
/// spells it (`std_msgs/Header`, or already in full).
pub fn full_type_name(name: &str) -> String {
    match name.split('/').collect::<Vec<_>>()[..] {
        [pkg, ty] => format!("{pkg}/msg/{ty}"),
        _ => name.to_string(),
    }
}

fn entry(full_name: &str) -> Option<&'static str> {
    DEFINITION_TEXTS
        .iter()
        .find(|(n, _)| *n == full_name)
        .map(|e| e.1)
}

/// The types the fields of `text` (a definition in package `package`) name,
/// spelled as rosbag2 spells them: as written when they have a `/`, else
/// `package/Type`; sorted, each once.
pub fn msg_dependencies(text: &str, package: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let Some(word) = line.split_whitespace().next() else {
            continue;
        };
        // `float64[] x`, `Point[<=3] y`, `string<=8 z`: the type without its bounds.
        let ty = word.split(['[', '<']).next().unwrap_or(word);
        if ty.is_empty() || PRIMITIVE_TYPES.contains(&ty) {
            continue;
        }
        if ty.contains('/') {
            out.insert(ty.to_string());
        } else {
            out.insert(format!("{package}/{ty}"));
        }
    }
    out
}

/// The `ros2msg` schema of `type_name` (`sensor_msgs/msg/JointState`): its
/// definition, then every type it refers to (see the module notes); `None`
/// for a type [`DEFINITION_TEXTS`] does not hold, or one whose fields name
/// a type it does not hold.
pub fn ros2msg_schema(type_name: &str) -> Option<String> {
    fn append(name: &str, out: &mut String, seen: &mut BTreeSet<String>, depth: u32) -> Option<()> {
        if depth == 0 {
            return None;
        }
        let text = entry(&full_type_name(name))?;
        out.push_str(text);
        let package = name.split('/').next().unwrap_or("");
        for dep in msg_dependencies(text, package) {
            if seen.insert(dep.clone()) {
                out.push('\n');
                out.push_str(DEFINITION_SEPARATOR);
                out.push_str("\nMSG: ");
                out.push_str(&dep);
                out.push('\n');
                append(&dep, out, seen, depth - 1)?;
            }
        }
        Some(())
    }
    let mut out = String::new();
    append(type_name, &mut out, &mut BTreeSet::new(), 32)?;
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (heading, text) of each definition in `schema`, the first named `root`.
    fn sections<'a>(root: &'a str, schema: &'a str) -> Vec<(&'a str, String)> {
        let mut out = vec![(root, String::new())];
        let sep = format!("{DEFINITION_SEPARATOR}\nMSG: ");
        let mut rest = schema;
        loop {
            let (text, next) = match rest.find(&sep) {
                Some(i) => (&rest[..i], Some(&rest[i + sep.len()..])),
                None => (rest, None),
            };
            out.last_mut().expect("a section").1 = text.to_string();
            let Some(next) = next else { break };
            let (name, after) = next.split_once('\n').expect("a heading line");
            out.push((name, String::new()));
            rest = after;
        }
        out
    }

    /// Every complex field type of every definition is found, by the exact
    /// heading rosbag2 gives it and by Foxglove's rule (the one heading that
    /// ends with `/Type`, or with `pkg/Type` as the field spells it), with
    /// nothing tidied: `std_msgs/Header` is not `std_msgs/msg/Header`.
    #[test]
    fn every_field_type_has_one_heading_spelled_as_the_field_spells_it() {
        for (name, _) in DEFINITION_TEXTS {
            let schema = ros2msg_schema(name).unwrap_or_else(|| panic!("{name}: undefined"));
            let secs = sections(name, &schema);
            let headings: Vec<&str> = secs.iter().map(|s| s.0).collect();
            for (i, h) in headings.iter().enumerate() {
                assert!(!headings[i + 1..].contains(h), "{name}: {h} defined twice");
                if i > 0 {
                    assert!(
                        !h.contains("/msg/"),
                        "{name}: heading MSG: {h} is not as a field spells it"
                    );
                }
            }
            for (sec, text) in &secs {
                let package = sec.split('/').next().expect("a package");
                for line in text.lines().filter(|l| !l.trim().is_empty()) {
                    let ty = line.split_whitespace().next().expect("a type");
                    let ty = ty.split(['[', '<']).next().expect("a type");
                    if PRIMITIVE_TYPES.contains(&ty) {
                        continue;
                    }
                    let want = if ty.contains('/') {
                        ty.to_string()
                    } else {
                        format!("{package}/{ty}")
                    };
                    assert!(
                        headings[1..].contains(&want.as_str()),
                        "{name}: {sec}'s field type {ty} has no heading MSG: {want} ({headings:?})"
                    );
                    let end = if ty.contains('/') {
                        ty.to_string()
                    } else {
                        format!("/{ty}")
                    };
                    let found = headings[1..].iter().filter(|h| h.ends_with(&end)).count();
                    assert_eq!(
                        found, 1,
                        "{name}: {sec}'s {ty}: {found} headings end with {end}"
                    );
                }
            }
        }
        assert!(ros2msg_schema("nope/msg/Nope").is_none());
    }

    #[test]
    fn a_schema_is_byte_for_byte_what_rosbag2_writes_without_the_comments() {
        let sep = DEFINITION_SEPARATOR;
        let want = format!(
            "std_msgs/Header header\nPose pose\n\n{sep}\nMSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n\n{sep}\nMSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n\n{sep}\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n\n{sep}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\n{sep}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
        );
        assert_eq!(
            ros2msg_schema("geometry_msgs/msg/PoseStamped").as_deref(),
            Some(want.as_str())
        );
        let deps = msg_dependencies(
            "byte OK=0\nKeyValue[] values\nstd_msgs/Header header\nstring<=8 s # c\n",
            "diagnostic_msgs",
        );
        let deps: Vec<&str> = deps.iter().map(String::as_str).collect();
        assert_eq!(deps, ["diagnostic_msgs/KeyValue", "std_msgs/Header"]);
        assert_eq!(full_type_name("std_msgs/Header"), "std_msgs/msg/Header");
        assert_eq!(full_type_name("std_msgs/msg/Header"), "std_msgs/msg/Header");
    }

    #[test]
    fn the_link_types_have_the_same_fields_as_their_hashed_definitions() {
        // Field names in the schema text match the link's hashed definitions.
        for (name, fields) in acroboter_link::DEFINITIONS {
            let Some(text) = entry(name) else {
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
