//! The plants and the session: simulation, the platform, the stabiliser, soaks and the memory of long runs.

#[path = "../common/mod.rs"]
mod common;

mod platform;
mod session;
mod sim;
mod soak;
mod speed_guard_plant;
mod stabiliser;
