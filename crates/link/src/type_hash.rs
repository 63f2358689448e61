//! The ROS 2 type hashes (RIHS01) of the link's messages, recomputed from
//! their definitions.
//!
//! How it works (REP-2011, as rosidl computes it): a message's type
//! description lists its fields (name, a numeric field type from
//! `type_description_interfaces/msg/FieldType`, capacities, the nested type's
//! name), followed by the descriptions of every type it refers to, directly or
//! not, sorted by name. That description as JSON with `", "` and `": "` as
//! separators and no default values is hashed with SHA-256; the hash is
//! `RIHS01_` and the digest in lower-case hex. [`DEFINITIONS`] holds the
//! definitions (Jazzy), [`type_hash`] computes a hash, and [`MessageType`]
//! names a type with its hash constant (a test checks each constant against
//! the computation, and the interop test against an independent one).

use sha2::{Digest, Sha256};

/// Field types (`type_description_interfaces/msg/FieldType`).
mod field {
    pub const NESTED: u8 = 1;
    pub const UINT8: u8 = 3;
    pub const INT32: u8 = 6;
    pub const UINT32: u8 = 7;
    pub const DOUBLE: u8 = 11;
    pub const BOOLEAN: u8 = 15;
    pub const BYTE: u8 = 16;
    pub const STRING: u8 = 17;
    /// Added to a type for an unbounded sequence of it.
    pub const SEQUENCE: u8 = 144;
}

/// One field of a definition: name, field type, nested type name (or "").
type Field = (&'static str, u8, &'static str);

/// The definitions the link uses and the types they refer to: (type name, fields).
pub const DEFINITIONS: &[(&str, &[Field])] = {
    use field::*;
    &[
        (
            "builtin_interfaces/msg/Time",
            &[("sec", INT32, ""), ("nanosec", UINT32, "")],
        ),
        (
            "builtin_interfaces/msg/Duration",
            &[("sec", INT32, ""), ("nanosec", UINT32, "")],
        ),
        (
            "std_msgs/msg/Header",
            &[
                ("stamp", NESTED, "builtin_interfaces/msg/Time"),
                ("frame_id", STRING, ""),
            ],
        ),
        ("std_msgs/msg/Bool", &[("data", BOOLEAN, "")]),
        (
            "std_msgs/msg/Empty",
            &[("structure_needs_at_least_one_member", UINT8, "")],
        ),
        ("std_msgs/msg/String", &[("data", STRING, "")]),
        (
            "sensor_msgs/msg/JointState",
            &[
                ("header", NESTED, "std_msgs/msg/Header"),
                ("name", STRING + SEQUENCE, ""),
                ("position", DOUBLE + SEQUENCE, ""),
                ("velocity", DOUBLE + SEQUENCE, ""),
                ("effort", DOUBLE + SEQUENCE, ""),
            ],
        ),
        (
            "trajectory_msgs/msg/JointTrajectoryPoint",
            &[
                ("positions", DOUBLE + SEQUENCE, ""),
                ("velocities", DOUBLE + SEQUENCE, ""),
                ("accelerations", DOUBLE + SEQUENCE, ""),
                ("effort", DOUBLE + SEQUENCE, ""),
                ("time_from_start", NESTED, "builtin_interfaces/msg/Duration"),
            ],
        ),
        (
            "trajectory_msgs/msg/JointTrajectory",
            &[
                ("header", NESTED, "std_msgs/msg/Header"),
                ("joint_names", STRING + SEQUENCE, ""),
                (
                    "points",
                    NESTED + SEQUENCE,
                    "trajectory_msgs/msg/JointTrajectoryPoint",
                ),
            ],
        ),
        (
            "geometry_msgs/msg/Point",
            &[("x", DOUBLE, ""), ("y", DOUBLE, ""), ("z", DOUBLE, "")],
        ),
        (
            "geometry_msgs/msg/Quaternion",
            &[
                ("x", DOUBLE, ""),
                ("y", DOUBLE, ""),
                ("z", DOUBLE, ""),
                ("w", DOUBLE, ""),
            ],
        ),
        (
            "geometry_msgs/msg/Pose",
            &[
                ("position", NESTED, "geometry_msgs/msg/Point"),
                ("orientation", NESTED, "geometry_msgs/msg/Quaternion"),
            ],
        ),
        (
            "geometry_msgs/msg/PoseStamped",
            &[
                ("header", NESTED, "std_msgs/msg/Header"),
                ("pose", NESTED, "geometry_msgs/msg/Pose"),
            ],
        ),
        (
            "diagnostic_msgs/msg/KeyValue",
            &[("key", STRING, ""), ("value", STRING, "")],
        ),
        (
            "diagnostic_msgs/msg/DiagnosticStatus",
            &[
                ("level", BYTE, ""),
                ("name", STRING, ""),
                ("message", STRING, ""),
                ("hardware_id", STRING, ""),
                ("values", NESTED + SEQUENCE, "diagnostic_msgs/msg/KeyValue"),
            ],
        ),
        (
            "diagnostic_msgs/msg/DiagnosticArray",
            &[
                ("header", NESTED, "std_msgs/msg/Header"),
                (
                    "status",
                    NESTED + SEQUENCE,
                    "diagnostic_msgs/msg/DiagnosticStatus",
                ),
            ],
        ),
    ]
};

fn fields_of(name: &str) -> Option<&'static [Field]> {
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, f)| *f)
}

fn fields_json(fields: &[Field]) -> String {
    let items: Vec<String> = fields
        .iter()
        .map(|(name, id, nested)| {
            format!(
                "{{\"name\": \"{name}\", \"type\": {{\"type_id\": {id}, \"capacity\": 0, \"string_capacity\": 0, \"nested_type_name\": \"{nested}\"}}}}"
            )
        })
        .collect();
    format!("[{}]", items.join(", "))
}

/// The RIHS01 hash of `type_name` (`sensor_msgs/msg/JointState`), from
/// [`DEFINITIONS`]; `None` for a type not defined there.
pub fn type_hash(type_name: &str) -> Option<String> {
    let fields = fields_of(type_name)?;
    // Every type referred to, directly or not, sorted by name.
    let mut referenced: Vec<&str> = Vec::new();
    let mut todo: Vec<&str> = fields
        .iter()
        .map(|f| f.2)
        .filter(|n| !n.is_empty())
        .collect();
    while let Some(n) = todo.pop() {
        if referenced.contains(&n) {
            continue;
        }
        referenced.push(n);
        todo.extend(fields_of(n)?.iter().map(|f| f.2).filter(|n| !n.is_empty()));
    }
    referenced.sort_unstable();
    let mut refs = Vec::new();
    for n in referenced {
        refs.push(format!(
            "{{\"type_name\": \"{n}\", \"fields\": {}}}",
            fields_json(fields_of(n)?)
        ));
    }
    let json = format!(
        "{{\"type_description\": {{\"type_name\": \"{type_name}\", \"fields\": {}}}, \"referenced_type_descriptions\": [{}]}}",
        fields_json(fields),
        refs.join(", ")
    );
    let digest = Sha256::digest(json.as_bytes());
    Some(format!(
        "RIHS01_{}",
        digest
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect::<String>()
    ))
}

/// A message type of the link: its ROS name and its RIHS01 hash.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MessageType {
    /// `pkg/msg/Name`.
    pub name: &'static str,
    /// `RIHS01_…` (checked against [`type_hash`] by a test).
    pub hash: &'static str,
}

impl MessageType {
    /// The DDS type name rmw_zenoh puts in keys: `pkg::msg::dds_::Name_`.
    pub fn dds_name(&self) -> String {
        let mut parts = self.name.rsplitn(2, '/');
        let base = parts.next().unwrap_or_default();
        let ns = parts.next().unwrap_or_default().replace('/', "::");
        format!("{ns}::dds_::{base}_")
    }
}

/// `sensor_msgs/msg/JointState`.
pub const JOINT_STATE: MessageType = MessageType {
    name: "sensor_msgs/msg/JointState",
    hash: "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e",
};
/// `trajectory_msgs/msg/JointTrajectory`.
pub const JOINT_TRAJECTORY: MessageType = MessageType {
    name: "trajectory_msgs/msg/JointTrajectory",
    hash: "RIHS01_179b33eba59d676f6d967ac71fe35e7ca2f64b2f3928f4a018cec115e213796e",
};
/// `std_msgs/msg/Bool`.
pub const BOOL: MessageType = MessageType {
    name: "std_msgs/msg/Bool",
    hash: "RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9",
};
/// `std_msgs/msg/Empty`.
pub const EMPTY: MessageType = MessageType {
    name: "std_msgs/msg/Empty",
    hash: "RIHS01_20b625256f32d5dbc0d04fee44f43c41e51c70d3502f84b4a08e7a9c26a96312",
};
/// `std_msgs/msg/String`.
pub const STRING: MessageType = MessageType {
    name: "std_msgs/msg/String",
    hash: "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
};
/// `std_msgs/msg/Header`.
pub const HEADER: MessageType = MessageType {
    name: "std_msgs/msg/Header",
    hash: "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01",
};
/// `geometry_msgs/msg/PoseStamped`.
pub const POSE_STAMPED: MessageType = MessageType {
    name: "geometry_msgs/msg/PoseStamped",
    hash: "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8",
};
/// `diagnostic_msgs/msg/DiagnosticArray`.
pub const DIAGNOSTIC_ARRAY: MessageType = MessageType {
    name: "diagnostic_msgs/msg/DiagnosticArray",
    hash: "RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e",
};

/// Every message type of the link.
pub const MESSAGE_TYPES: &[MessageType] = &[
    JOINT_STATE,
    JOINT_TRAJECTORY,
    BOOL,
    EMPTY,
    STRING,
    HEADER,
    POSE_STAMPED,
    DIAGNOSTIC_ARRAY,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_constants_are_the_hashes_of_the_definitions() {
        for t in MESSAGE_TYPES {
            assert_eq!(Some(t.hash.to_string()), type_hash(t.name), "{}", t.name);
        }
    }

    #[test]
    fn dds_names() {
        assert_eq!(
            JOINT_STATE.dds_name(),
            "sensor_msgs::msg::dds_::JointState_"
        );
    }
}
