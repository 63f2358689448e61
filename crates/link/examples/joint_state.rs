//! A `sensor_msgs/msg/JointState` as the robot publishes it: its CDR bytes
//! (what rmw_zenoh puts on the wire) and its RIHS01 type hash, decoded back.
//! No network: the wire format alone.
//!
//! Run: `cargo run -p acroboter-link --example joint_state`.

use acroboter_link::{decode, encode, type_hash, Header, JointState, Time};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let msg = JointState {
        header: Header {
            stamp: Time {
                sec: 1_797_644_901,
                nanosec: 500_000_000,
            },
            frame_id: String::new(),
        },
        name: ["cu_x", "cu_y", "mc"].map(String::from).to_vec(),
        position: vec![0.6, 0.6, 0.9],
        velocity: vec![0.0; 3],
        effort: vec![],
    };
    let bytes = encode(&msg)?;
    println!("{} bytes of CDR: {:02x?}…", bytes.len(), &bytes[..16]);
    println!(
        "type hash {}",
        type_hash("sensor_msgs/msg/JointState").unwrap_or_default()
    );
    let back: JointState = decode(&bytes)?;
    assert_eq!(back, msg);
    println!("decoded back: {:?}", back.position);
    Ok(())
}
