//! Where the link's data lives on Zenoh, as rmw_zenoh (ROS 2's Zenoh
//! middleware) lays it out, so ROS 2 nodes on `rmw_zenoh_cpp` see it.
//!
//! How it works:
//! - A topic's key is `<domain>/<fully qualified name without its leading
//!   slash>/<DDS type name>/<RIHS01 hash>`, e.g.
//!   `0/acroboter/joint_states/sensor_msgs::msg::dds_::JointState_/RIHS01_a13e…`.
//! - Every node, publisher and subscription declares a liveliness token under
//!   `@ros2_lv/<domain>/<zid>/<node id>/<entity id>/<NN|MP|MS>/<enclave>/<namespace>/<node>`
//!   (and for MP/MS `/<topic>/<type>/<hash>/<qos>`), `/` in names replaced by
//!   `%` (`%` alone for an empty namespace or enclave), so `ros2 node list`
//!   and `ros2 topic list` show them.
//! - Every sample carries a 33-byte attachment: the publisher's sequence
//!   number (i64 LE, from 1), the source timestamp (i64 LE, ns since the Unix
//!   epoch), and the 16-byte GID after its length byte (`0x10`), as zenoh-ext
//!   serialises rmw_zenoh's attachment. A GID is rmw_zenoh's: the XXH3-128
//!   hash of the entity's whole liveliness key (as [`Token::key`] writes it),
//!   its low 64 bits then its high 64 bits, each little-endian, so
//!   `message_info.publisher_gid` matches the GID a ROS 2 node finds in the
//!   graph.
//! - The QoS chunk is rmw_zenoh's with every default left empty and the
//!   history depth given: `::,<depth>:,:,:,,` (reliable, volatile, keep last).

use super::MessageType;

/// A fully qualified topic name: `namespace` (`/acroboter`, or `/`) and `topic`
/// (`joint_states`) joined by one `/`.
pub fn fully_qualified(namespace: &str, topic: &str) -> String {
    let ns = namespace.trim_end_matches('/');
    let topic = topic.trim_start_matches('/');
    if ns.is_empty() {
        format!("/{topic}")
    } else if ns.starts_with('/') {
        format!("{ns}/{topic}")
    } else {
        format!("/{ns}/{topic}")
    }
}

/// The data key of a topic (see the module notes).
pub fn topic_key(domain: u32, fq_topic: &str, ty: &MessageType) -> String {
    format!(
        "{domain}/{}/{}/{}",
        fq_topic.trim_start_matches('/').trim_end_matches('/'),
        ty.dds_name(),
        ty.hash
    )
}

/// A name with every `/` replaced by `%` (`%` for an empty name).
pub fn mangle(name: &str) -> String {
    if name.is_empty() {
        "%".into()
    } else {
        name.replace('/', "%")
    }
}

/// What a liveliness token announces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entity {
    /// A node (`NN`).
    Node,
    /// A publisher (`MP`).
    Publisher,
    /// A subscription (`MS`).
    Subscription,
}

/// The liveliness key of an entity (see the module notes).
pub struct Token<'a> {
    /// The ROS domain.
    pub domain: u32,
    /// The Zenoh session's id, lower-case hex.
    pub zid: &'a str,
    /// The node's entity id.
    pub node_id: u32,
    /// This entity's id (the node's own for a node).
    pub entity_id: u32,
    /// What it is.
    pub entity: Entity,
    /// The namespace (`/acroboter`).
    pub namespace: &'a str,
    /// The node's name.
    pub node: &'a str,
    /// For a publisher or subscription: the fully qualified topic, its type and QoS depth.
    pub topic: Option<(&'a str, &'a MessageType, u32)>,
}

impl Token<'_> {
    /// The key.
    pub fn key(&self) -> String {
        let kind = match self.entity {
            Entity::Node => "NN",
            Entity::Publisher => "MP",
            Entity::Subscription => "MS",
        };
        let mut k = format!(
            "@ros2_lv/{}/{}/{}/{}/{kind}/%/{}/{}",
            self.domain,
            self.zid,
            self.node_id,
            self.entity_id,
            mangle(self.namespace.trim_end_matches('/')),
            mangle(self.node)
        );
        if let Some((topic, ty, depth)) = self.topic {
            k += &format!(
                "/{}/{}/{}/::,{depth}:,:,:,,",
                mangle(topic),
                mangle(&ty.dds_name()),
                ty.hash
            );
        }
        k
    }
}

/// An entity's GID as rmw_zenoh computes it: XXH3-128 of its liveliness
/// key, the low 64 bits then the high 64 bits, each little-endian.
pub fn gid_of(liveliness_key: &str) -> [u8; 16] {
    let h = xxhash_rust::xxh3::xxh3_128(liveliness_key.as_bytes());
    let mut g = [0u8; 16];
    g[..8].copy_from_slice(&(h as u64).to_le_bytes());
    g[8..].copy_from_slice(&((h >> 64) as u64).to_le_bytes());
    g
}

/// The attachment of a sample (see the module notes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Attachment {
    /// The publisher's sequence number, from 1.
    pub sequence_number: i64,
    /// When it was published, ns since the Unix epoch.
    pub source_timestamp_ns: i64,
    /// The publisher's GID.
    pub source_gid: [u8; 16],
}

impl Attachment {
    /// The 33 bytes on the wire.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(33);
        b.extend_from_slice(&self.sequence_number.to_le_bytes());
        b.extend_from_slice(&self.source_timestamp_ns.to_le_bytes());
        b.push(16);
        b.extend_from_slice(&self.source_gid);
        b
    }

    /// From the wire; `None` unless it is exactly that layout.
    pub fn from_bytes(b: &[u8]) -> Option<Attachment> {
        if b.len() != 33 || b[16] != 16 {
            return None;
        }
        let i64_at = |k: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[k..k + 8]);
            i64::from_le_bytes(a)
        };
        let mut gid = [0u8; 16];
        gid.copy_from_slice(&b[17..33]);
        Some(Attachment {
            sequence_number: i64_at(0),
            source_timestamp_ns: i64_at(8),
            source_gid: gid,
        })
    }
}

/// Nanoseconds since the Unix epoch now (0 if the clock is before it).
pub fn unix_now_ns() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos().min(i64::MAX as u128) as i64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::JOINT_STATE;

    #[test]
    fn keys_as_rmw_zenoh_lays_them_out() {
        let fq = fully_qualified("/acroboter", "joint_states");
        assert_eq!(fq, "/acroboter/joint_states");
        assert_eq!(fully_qualified("/", "chatter"), "/chatter");
        assert_eq!(
            topic_key(0, &fq, &JOINT_STATE),
            format!(
                "0/acroboter/joint_states/sensor_msgs::msg::dds_::JointState_/{}",
                JOINT_STATE.hash
            )
        );
        let node = Token {
            domain: 0,
            zid: "aac3178e",
            node_id: 0,
            entity_id: 0,
            entity: Entity::Node,
            namespace: "/",
            node: "listener",
            topic: None,
        };
        assert_eq!(node.key(), "@ros2_lv/0/aac3178e/0/0/NN/%/%/listener");
        let publ = Token {
            entity_id: 10,
            entity: Entity::Publisher,
            node: "talker",
            topic: Some(("/chatter", &crate::STRING, 7)),
            ..node
        };
        assert_eq!(
            publ.key(),
            format!("@ros2_lv/0/aac3178e/0/10/MP/%/%/talker/%chatter/std_msgs::msg::dds_::String_/{}/::,7:,:,:,,", crate::STRING.hash)
        );
    }

    #[test]
    fn a_gid_is_xxh3_128_of_the_token_low_half_first() {
        // XXH3-128 of the empty input (xxHash's own test vector):
        // 0x99aa06d3014798d86001c324468d497f.
        assert_eq!(
            gid_of(""),
            [
                0x7f, 0x49, 0x8d, 0x46, 0x24, 0xc3, 0x01, 0x60, 0xd8, 0x98, 0x47, 0x01, 0xd3, 0x06,
                0xaa, 0x99
            ]
        );
        let a = gid_of("@ros2_lv/0/aac3178e/0/0/NN/%/%/listener");
        assert_ne!(a, gid_of("@ros2_lv/0/aac3178e/0/0/NN/%/%/talker"));
    }

    #[test]
    fn attachments_round_trip_and_refuse_other_layouts() {
        let a = Attachment {
            sequence_number: 1,
            source_timestamp_ns: 1_700_000_000_123_456_789,
            source_gid: [7; 16],
        };
        let b = a.to_bytes();
        assert_eq!(b.len(), 33);
        assert_eq!(b[16], 0x10);
        assert_eq!(Attachment::from_bytes(&b), Some(a));
        for bad in [&b[..32], &[0u8; 34][..], &[]] {
            assert_eq!(Attachment::from_bytes(bad), None);
        }
    }
}
