//! Reading the SLAM pose and the commands from a bag, with the checks that name the topic
//! and message: the topics exist with usable types, the messages decode, the stamps do not go
//! back in time, and the covariance is a covariance (finite, non-negative variances, not zero
//! throughout).

use super::BagError;
use super::messages::{self, StampedPose};
use std::collections::BTreeMap;

/// Where the commanded actions come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CommandSource {
    /// `geometry_msgs/msg/Twist` velocity commands on this topic (log times), cut into actions
    /// by speed and duration.
    Twist(String),
    /// `std_msgs/msg/String` action names on this topic, each starting that action at its
    /// log time.
    Labels(String),
}

impl CommandSource {
    /// The topic.
    pub fn topic(&self) -> &str {
        match self {
            CommandSource::Twist(t) | CommandSource::Labels(t) => t,
        }
    }
}

/// The commands read from a bag.
#[derive(Clone, Debug, PartialEq)]
pub enum Commands {
    /// `(log time in ns, linear.x in m/s, angular.z in rad/s)` per message.
    Twist(Vec<(i64, f64, f64)>),
    /// `(log time in ns, action name)` per message.
    Labels(Vec<(i64, String)>),
}

/// What a bag holds for the fit: the SLAM poses (by stamp) and the commands (by log time).
#[derive(Clone, Debug, PartialEq)]
pub struct BagLog {
    /// The pose topic.
    pub pose_topic: String,
    /// Its type.
    pub pose_type: String,
    /// Its messages, stamps non-decreasing.
    pub poses: Vec<StampedPose>,
    /// The command topic.
    pub command_topic: String,
    /// Its messages, log times non-decreasing.
    pub commands: Commands,
}

/// One topic's messages: type, encoding, and (log time, data) per message.
struct Topic<'a> {
    schema: String,
    encoding: String,
    messages: Vec<(i64, std::borrow::Cow<'a, [u8]>)>,
}

/// The wanted topics by name, and every topic's type by name (for error messages).
type Topics<'a> = (BTreeMap<String, Topic<'a>>, BTreeMap<String, String>);

/// Every message of the wanted topics, and every topic's type (for error messages).
fn collect_topics<'a>(bytes: &'a [u8], wanted: &[&str]) -> Result<Topics<'a>, BagError> {
    let mut topics: BTreeMap<String, Topic<'a>> = BTreeMap::new();
    let mut all = BTreeMap::new();
    let mut count = 0usize;
    let complete = bytes.ends_with(mcap::MAGIC);
    super::chunks::check_chunks(bytes)
        .map_err(|super::chunks::BadChunk { at, what }| BagError::BadChunk { at, what })?;
    let options = mcap::read::Options::IgnoreEndMagic.into();
    let stream =
        mcap::MessageStream::new_with_options(bytes, options).map_err(|e| BagError::Truncated {
            what: e.to_string(),
            messages: 0,
        })?;
    for message in stream {
        let message = message.map_err(|e| {
            let what = match e {
                mcap::McapError::UnsupportedCompression(c) => format!(
                    "its chunks are compressed with {c}, and only uncompressed bags are read: record with --storage-preset-profile fastwrite, or convert the bag with ros2 bag convert"
                ),
                e => e.to_string(),
            };
            if complete {
                BagError::Mcap {
                    what,
                    messages: count,
                }
            } else {
                BagError::Truncated {
                    what,
                    messages: count,
                }
            }
        })?;
        count += 1;
        let channel = &message.channel;
        let schema = channel
            .schema
            .as_ref()
            .map_or_else(String::new, |s| s.name.clone());
        all.entry(channel.topic.clone())
            .or_insert_with(|| schema.clone());
        if wanted.contains(&channel.topic.as_str()) {
            topics
                .entry(channel.topic.clone())
                .or_insert_with(|| Topic {
                    schema,
                    encoding: channel.message_encoding.clone(),
                    messages: Vec::new(),
                })
                .messages
                .push((
                    i64::try_from(message.log_time).unwrap_or(i64::MAX),
                    message.data,
                ));
        }
    }
    if !complete {
        return Err(BagError::Truncated {
            what: "the file does not end with the MCAP magic bytes".to_owned(),
            messages: count,
        });
    }
    Ok((topics, all))
}

fn topic<'a>(
    topics: &mut BTreeMap<String, Topic<'a>>,
    all: &BTreeMap<String, String>,
    name: &str,
) -> Result<Topic<'a>, BagError> {
    let t = topics.remove(name).ok_or_else(|| BagError::UnknownTopic {
        topic: name.to_owned(),
        available: if all.is_empty() {
            "none".to_owned()
        } else {
            all.iter()
                .map(|(t, ty)| format!("{t} ({ty})"))
                .collect::<Vec<_>>()
                .join(", ")
        },
    })?;
    if t.encoding != "cdr" {
        return Err(BagError::Encoding {
            topic: name.to_owned(),
            encoding: t.encoding,
        });
    }
    Ok(t)
}

fn ordered(topic: &str, stamps: impl Iterator<Item = i64>) -> Result<(), BagError> {
    let mut previous = i64::MIN;
    for (record, s) in stamps.enumerate() {
        if s < previous {
            return Err(BagError::OutOfOrder {
                topic: topic.to_owned(),
                record,
                stamp_s: s as f64 * 1e-9,
                previous_s: previous as f64 * 1e-9,
            });
        }
        previous = s;
    }
    Ok(())
}

/// The checks of the pose covariances: finite, non-negative variances, not all zero.
fn check_covariance(topic: &str, poses: &[StampedPose]) -> Result<(), BagError> {
    for (record, p) in poses.iter().enumerate() {
        let c = messages::pose_cov_of(&p.covariance);
        let bad = |what: String| BagError::BadCovariance {
            topic: topic.to_owned(),
            record,
            what,
        };
        if let Some(v) = c.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!("the pose covariance has the entry {v}")));
        }
        for (name, v) in [("xx", c[0]), ("yy", c[3]), ("yaw-yaw", c[5])] {
            if v < 0.0 {
                return Err(bad(format!("the {name} variance is negative ({v})")));
            }
        }
    }
    let zero = |p: &StampedPose| {
        messages::pose_cov_of(&p.covariance)
            .iter()
            .all(|&v| v == 0.0)
    };
    if poses.iter().all(zero) {
        return Err(BagError::ZeroCovariance {
            topic: topic.to_owned(),
            count: poses.len(),
        });
    }
    Ok(())
}

fn decode<T>(
    topic: &str,
    messages: &[(i64, std::borrow::Cow<'_, [u8]>)],
    f: impl Fn(&[u8]) -> Result<T, super::cdr::CdrError>,
) -> Result<Vec<(i64, T)>, BagError> {
    messages
        .iter()
        .enumerate()
        .map(|(record, (t, data))| {
            f(data).map(|v| (*t, v)).map_err(|source| BagError::Decode {
                topic: topic.to_owned(),
                record,
                source,
            })
        })
        .collect()
}

/// Reads the SLAM poses of `pose_topic` (a `PoseWithCovarianceStamped` or `Odometry`; if
/// `pose_type` is given, that type) and the commands of `commands` from the MCAP bytes of a
/// ROS 2 bag.
///
/// # Errors
/// [`BagError`] naming the topic or message: a truncated file, a missing topic, a wrong type
/// or one without covariance, a message that does not decode, stamps going back in time, a
/// covariance with a negative or non-finite variance, or zero throughout.
pub fn read_bag(
    bytes: &[u8],
    pose_topic: &str,
    pose_type: Option<&str>,
    commands: &CommandSource,
) -> Result<BagLog, BagError> {
    let command_topic = commands.topic();
    let (mut topics, all) = collect_topics(bytes, &[pose_topic, command_topic])?;
    let poses = topic(&mut topics, &all, pose_topic)?;
    let accepted = [messages::POSE_WITH_COVARIANCE_STAMPED, messages::ODOMETRY];
    let expected = pose_type.map_or_else(|| accepted.join(" or "), str::to_owned);
    if !accepted.contains(&poses.schema.as_str()) || pose_type.is_some_and(|t| t != poses.schema) {
        let without = ["geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/Pose"];
        if without.contains(&poses.schema.as_str()) {
            return Err(BagError::MissingCovariance {
                topic: pose_topic.to_owned(),
                found: poses.schema,
            });
        }
        return Err(BagError::WrongType {
            topic: pose_topic.to_owned(),
            found: poses.schema,
            expected,
        });
    }
    let read = if poses.schema == messages::ODOMETRY {
        messages::read_odometry
    } else {
        messages::read_pose_with_covariance_stamped
    };
    let poses_read: Vec<StampedPose> = decode(pose_topic, &poses.messages, read)?
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    ordered(pose_topic, poses_read.iter().map(|p| p.stamp_ns))?;
    check_covariance(pose_topic, &poses_read)?;
    let cmd = topic(&mut topics, &all, command_topic)?;
    let want = match commands {
        CommandSource::Twist(_) => messages::TWIST,
        CommandSource::Labels(_) => messages::STRING,
    };
    if cmd.schema != want {
        return Err(BagError::WrongType {
            topic: command_topic.to_owned(),
            found: cmd.schema,
            expected: want.to_owned(),
        });
    }
    ordered(command_topic, cmd.messages.iter().map(|(t, _)| *t))?;
    let commands = match commands {
        CommandSource::Twist(_) => Commands::Twist(
            decode(command_topic, &cmd.messages, messages::read_twist)?
                .into_iter()
                .map(|(t, (v, w))| (t, v, w))
                .collect(),
        ),
        CommandSource::Labels(_) => {
            Commands::Labels(decode(command_topic, &cmd.messages, messages::read_string)?)
        }
    };
    Ok(BagLog {
        pose_topic: pose_topic.to_owned(),
        pose_type: poses.schema,
        poses: poses_read,
        command_topic: command_topic.to_owned(),
        commands,
    })
}
