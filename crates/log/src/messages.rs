//! The ROS 2 messages a log carries besides the link's: transforms
//! (`tf2_msgs/msg/TFMessage`), events (`rcl_interfaces/msg/Log`), the
//! scene's markers (`visualization_msgs/msg/MarkerArray`) and the
//! simulation's clock (`rosgraph_msgs/msg/Clock`), field for field as
//! their `.msg` definitions (Jazzy) declare them, so that serde's order is the
//! CDR order (as in [`acroboter_link`]'s messages, which they nest).

use acroboter_link::{Duration, Header, Point, Pose, Quaternion, Time};
use serde::{Deserialize, Serialize};

/// `geometry_msgs/msg/Vector3`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x, m (or the unit of the vector).
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Transform`: the child frame's origin and attitude in
/// the parent frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// The child's origin in the parent frame, m.
    pub translation: Vector3,
    /// Parent from child.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and the parent frame (`world`).
    pub header: Header,
    /// The child frame (`cu`, `cc`, `su`).
    pub child_frame_id: String,
    /// The child in the parent.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`: `/tf`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// One transform per frame.
    pub transforms: Vec<TransformStamped>,
}

/// `rcl_interfaces/msg/Log`: an event on `/events`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LogEntry {
    /// When it happened, on the run's clock.
    pub stamp: Time,
    /// [`LogLevel`] as its number (10 debug … 50 fatal).
    pub level: u8,
    /// What it is about: `move`, `disturbance`, `warning.KIND`, `fault`.
    pub name: String,
    /// In words.
    pub msg: String,
    /// Source file (empty).
    pub file: String,
    /// Function (empty).
    pub function: String,
    /// Line (0).
    pub line: u32,
}

/// The levels of `rcl_interfaces/msg/Log`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogLevel {
    /// 10.
    Debug = 10,
    /// 20: moves started and ended, disturbances.
    Info = 20,
    /// 30: the session's warnings.
    Warn = 30,
    /// 40: faults (the plant diverged).
    Error = 40,
    /// 50.
    Fatal = 50,
}

/// `std_msgs/msg/ColorRGBA`, each 0 … 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRgba {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity.
    pub a: f32,
}

/// `sensor_msgs/msg/CompressedImage` (a marker's texture; empty here).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Stamp and frame.
    pub header: Header,
    /// `jpeg`, `png`.
    pub format: String,
    /// The image's bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/msg/UVCoordinate`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UvCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

/// `visualization_msgs/msg/MeshFile` (empty here).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    /// Its name.
    pub filename: String,
    /// Its bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/msg/Marker` (Jazzy's fields).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and frame (`world`).
    pub header: Header,
    /// Namespace: `room`, `anchors`, `obstacles`.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// [`Marker::CUBE`], [`Marker::SPHERE_LIST`], [`Marker::LINE_LIST`], …
    pub r#type: i32,
    /// [`Marker::ADD`].
    pub action: i32,
    /// The marker's centre and attitude, world frame, m.
    pub pose: Pose,
    /// Size along its axes (cube: edges; sphere list: diameters; line list:
    /// x the line width), m.
    pub scale: Vector3,
    /// Its colour.
    pub color: ColorRgba,
    /// How long it lasts (zero: for ever).
    pub lifetime: Duration,
    /// Whether it moves with its frame.
    pub frame_locked: bool,
    /// Points of a list marker, in its pose's frame, m.
    pub points: Vec<Point>,
    /// Per-point colours (none: `color`).
    pub colors: Vec<ColorRgba>,
    /// Texture (empty).
    pub texture_resource: String,
    /// Texture (empty).
    pub texture: CompressedImage,
    /// Texture coordinates (none).
    pub uv_coordinates: Vec<UvCoordinate>,
    /// Text of a text marker.
    pub text: String,
    /// Mesh (empty).
    pub mesh_resource: String,
    /// Mesh (empty).
    pub mesh_file: MeshFile,
    /// Mesh materials (false).
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    /// A box.
    pub const CUBE: i32 = 1;
    /// A line segment for each pair of points.
    pub const LINE_LIST: i32 = 5;
    /// A sphere at each point.
    pub const SPHERE_LIST: i32 = 7;
    /// `text` facing the camera at the pose, `scale.z` high (m).
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// Add or modify.
    pub const ADD: i32 = 0;
}

/// `visualization_msgs/msg/MarkerArray`: `/scene`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}

/// `rosgraph_msgs/msg/Clock`: `/clock`, the simulation's time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Clock {
    /// The simulation's time now.
    pub clock: Time,
}
