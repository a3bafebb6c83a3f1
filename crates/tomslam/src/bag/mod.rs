//! ROS 2 bags in and out: a robot's own SLAM log as transitions for the model fit (paper
//! Section V: the one-dimensional model "is obtained using the data from the SLAM
//! algorithm", whichever it is), and a simulated mission as a ROS 2 bag.
//!
//! A bag here is one MCAP file with the `ros2` profile: CDR messages ([`cdr`]) whose schemas
//! are `ros2msg` definitions ([`definitions`]), as `ros2 bag record` (ROS 2 Iron and later)
//! and the `rosbags` Python package write them. Only uncompressed chunks are read (`ros2 bag
//! record --storage-preset-profile fastwrite`, or `ros2 bag convert` to recompress).
//!
//! * [`read`]: the pose-with-covariance and command topics of a bag, checked (types, stamp
//!   order, covariance).
//! * [`segment`]: the commands cut into the scenario's actions, `p` and `d` at their ends:
//!   the transitions that `tomslam collect` writes ([`crate::collect::Transition`]).
//! * [`write`](mod@write): a mission as a bag that `ros2 bag play` replays into RViz.

pub mod cdr;
pub mod chunks;
pub mod definitions;
pub mod messages;
pub mod read;
pub mod segment;
pub mod write;

pub use read::{BagLog, CommandSource, Commands, read_bag};
pub use segment::{
    BagDistance, BagOptions, BagTransitions, Skipped, transitions_from_bag, transitions_of_log,
};
pub use write::{TOPICS, export_options, write_bag, write_bag_file};

/// Largest bag read (bytes): the whole file is read into memory.
pub const MAX_BAG_BYTES: u64 = 4 << 30;

/// An error reading a bag or making transitions of it; each names the topic or record.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// The file is not a complete MCAP file.
    #[error(
        "the bag is truncated or not an MCAP file: {what} (after {messages} complete messages)"
    )]
    Truncated {
        /// What is wrong.
        what: String,
        /// Messages read before the damage.
        messages: usize,
    },
    /// A chunk's fields or inner records do not fit in it (checked before the reader runs,
    /// see [`chunks`]).
    #[error("the MCAP chunk at byte {at}: {what}")]
    BadChunk {
        /// Byte offset of the chunk record in the file.
        at: usize,
        /// What is wrong.
        what: String,
    },
    /// The MCAP reader failed at a record.
    #[error("MCAP record after message {messages}: {what}")]
    Mcap {
        /// The reader's message.
        what: String,
        /// Messages read before it.
        messages: usize,
    },
    /// A topic asked for is not in the bag.
    #[error("topic {topic} is not in the bag; its topics: {available}")]
    UnknownTopic {
        /// The topic asked for.
        topic: String,
        /// The bag's topics (with types).
        available: String,
    },
    /// A topic has a type that cannot serve.
    #[error("topic {topic} has type {found}; expected {expected}")]
    WrongType {
        /// The topic.
        topic: String,
        /// Its type.
        found: String,
        /// The types accepted.
        expected: String,
    },
    /// The pose topic's type carries no covariance.
    #[error(
        "topic {topic} has type {found}, which carries no covariance: record the SLAM pose as geometry_msgs/msg/PoseWithCovarianceStamped or nav_msgs/msg/Odometry"
    )]
    MissingCovariance {
        /// The topic.
        topic: String,
        /// Its type.
        found: String,
    },
    /// Every pose of the topic has a zero covariance: the SLAM system does not publish one.
    #[error(
        "topic {topic}: the pose covariance is zero in all {count} messages; the SLAM system does not fill it in"
    )]
    ZeroCovariance {
        /// The topic.
        topic: String,
        /// Messages.
        count: usize,
    },
    /// A pose's covariance is not a covariance.
    #[error("topic {topic}, message {record}: {what}")]
    BadCovariance {
        /// The topic.
        topic: String,
        /// Index of the message on the topic (from 0).
        record: usize,
        /// What is wrong.
        what: String,
    },
    /// A message's stamp is earlier than the one before it on the same topic.
    #[error(
        "topic {topic}, message {record}: stamp {stamp_s:.9} s is earlier than the previous message's {previous_s:.9} s"
    )]
    OutOfOrder {
        /// The topic.
        topic: String,
        /// Index of the message on the topic (from 0).
        record: usize,
        /// Its stamp (s).
        stamp_s: f64,
        /// The previous stamp (s).
        previous_s: f64,
    },
    /// A message is not CDR or does not decode as its type.
    #[error("topic {topic}, message {record}: {source}")]
    Decode {
        /// The topic.
        topic: String,
        /// Index of the message on the topic (from 0).
        record: usize,
        /// The CDR error.
        source: cdr::CdrError,
    },
    /// A channel's message encoding is not CDR.
    #[error("topic {topic} has message encoding {encoding:?}; a ROS 2 bag's is \"cdr\"")]
    Encoding {
        /// The topic.
        topic: String,
        /// Its encoding.
        encoding: String,
    },
    /// An action label names no action of the scenario.
    #[error("topic {topic}, message {record}: {name:?} is not an action of the scenario ({known})")]
    UnknownAction {
        /// The topic.
        topic: String,
        /// Index of the message on the topic (from 0).
        record: usize,
        /// The label.
        name: String,
        /// The scenario's action names.
        known: String,
    },
    /// The scenario's metric needs more than the pose covariance.
    #[error(
        "the scenario's error bound is the {0}, which a pose message does not carry: use max_diag_pose_cov, trace_pose_cov or det_pose_cov"
    )]
    Metric(crate::metric::ErrorMetric),
    /// An option is out of range.
    #[error("{0}")]
    Option(String),
    /// Writing a bag failed.
    #[error("writing the bag: {0}")]
    Write(String),
}

/// Reads a bag file of at most [`MAX_BAG_BYTES`] (see [`crate::input::open_bounded`]).
///
/// # Errors
/// [`crate::input::InputError`], naming the path.
pub fn read_file(path: &std::path::Path) -> Result<Vec<u8>, crate::input::InputError> {
    use std::io::Read;
    let mut bytes = Vec::new();
    crate::input::open_bounded(path, MAX_BAG_BYTES)?
        .read_to_end(&mut bytes)
        .map_err(|error| crate::input::InputError::Io {
            path: path.display().to_string(),
            error,
        })?;
    Ok(bytes)
}
