#![doc = include_str!("../README.md")]
//!
//! The log layer (the fifth of eight): runs written as MCAP files of ROS 2 messages, the files
//! Foxglove, PlotJuggler, rosbag tools and `mcap` readers open, and read back.
//!
//! How it works: [`LogWriter`] puts messages on channels (`cdr`, the same
//! CDR as [`acroboter_link`] puts on the wire, with `ros2msg` schemas from
//! [`ros2msg_schema`]) in zstd-compressed, indexed chunks through the `mcap`
//! crate. [`RunLog`] records a run on it: the simulated state against the
//! plan at [`STATE_RATE_HZ`] of the run's clock, the frames
//! `world → cu, cc, su, su_planned`, tensions, fan thrusts, events, `/clock`
//! and the scene's markers once ([`TOPICS`] lists the channels); the log
//! time and every stamp are the simulation's time in nanoseconds. [`Log`] reads a file
//! back record by record, each channel in time order and decoded to this
//! crate's structs, and says where a broken file breaks and what came before
//! it; [`write_topic_csv`] flattens a channel for pandas and PlotJuggler.
//! [`LiveLog`] records a live session the same way: what the operator sent
//! and what the robot measured, on ROS time (the system clock). Both write
//! a metadata record at the start, so a log cut short keeps it.
//! The messages the link lacks (transforms, `rcl_interfaces/msg/Log`,
//! markers, the clock) are in [`messages`](TfMessage). docs/logs.md is the
//! user's reference.
//!
//! Dependencies inside the layer run one way: messages, schemas, topics and
//! the reader (which holds [`LogError`]), then the writer, then the
//! recorders (the live one uses the run's scene markers); the CSV export reads through the reader.

mod chunk;
mod csv;
mod live_log;
mod messages;
mod reader;
mod run_log;
mod schema;
mod topics;
mod writer;

pub use self::csv::{csv_file_name, write_topic_csv, CSV_TYPES};
pub use live_log::{
    dated_log_name, robot_event_level, trajectory_positions_at, LiveLog, LIVE_CLOCK,
    LIVE_METADATA_NAME,
};
pub use messages::{
    Clock, ColorRgba, CompressedImage, LogEntry, LogLevel, Marker, MarkerArray, MeshFile,
    TfMessage, Transform, TransformStamped, UvCoordinate, Vector3,
};
pub use reader::{Broken, ChannelInfo, Log, LogError, MAX_CHUNK_BYTES};
pub use run_log::{
    scene_markers, scene_sha256, RunLog, ANCHOR_LABEL_M, METADATA_NAME, OBSTACLE_LABEL_M, SIM_CLOCK,
};
pub use schema::{
    full_type_name, msg_dependencies, ros2msg_schema, DEFINITION_SEPARATOR, DEFINITION_TEXTS,
    PRIMITIVE_TYPES,
};
pub use topics::{
    InLogs, Topic, CLOCK, DIAGNOSTICS, EVENTS, FANS, MEASURED_JOINT_STATES, MEASURED_SU_POSE,
    PLANNED_JOINT_STATES, PLANNED_SU_POSE, SCENE, SENT_TRAJECTORY, SIM_JOINT_STATES, SIM_SU_POSE,
    STATE_RATE_HZ, TENSIONS, TF, TOPICS,
};
pub use writer::{t_ns_of, LogWriter, CHUNK_BYTES, ZSTD_LEVEL};
