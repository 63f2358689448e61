//! The link's state as the operator sees it, derived from what was heard:
//! the robot's presence, the age of its state, a stop latched here, and the
//! state the robot reports.

/// How long without `joint_states` before the link is called stale, s.
pub const STALE_AFTER_S: f64 = 0.5;

/// The link as the operator sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LinkState {
    /// No robot on the link (not yet found, killed, or the link is down).
    Disconnected,
    /// The robot is there and not enabled.
    Connected,
    /// The robot is enabled (holding or moving).
    Enabled,
    /// The robot is there but its state stopped arriving.
    Stale,
    /// A latched stop (here or on the robot) until Reset.
    Stopped,
    /// The robot reports a fault.
    Fault,
}

impl LinkState {
    /// Its name as the panel and the state dump show it.
    pub fn name(self) -> &'static str {
        match self {
            LinkState::Disconnected => "disconnected",
            LinkState::Connected => "connected",
            LinkState::Enabled => "enabled",
            LinkState::Stale => "stale",
            LinkState::Stopped => "stopped",
            LinkState::Fault => "fault",
        }
    }
}

/// The link's state from what was heard (see [`LinkState`]).
pub fn derive_state(
    alive: bool,
    state_age_s: f64,
    latched: bool,
    robot_state: &Option<String>,
) -> LinkState {
    if !alive {
        return LinkState::Disconnected;
    }
    if state_age_s > STALE_AFTER_S {
        return LinkState::Stale;
    }
    match robot_state.as_deref() {
        Some("fault") => LinkState::Fault,
        Some("stopped") => LinkState::Stopped,
        _ if latched => LinkState::Stopped,
        Some("enabled" | "moving") => LinkState::Enabled,
        _ => LinkState::Connected,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_state_follows_presence_freshness_latch_and_the_robot() {
        let s = |x: &str| Some(x.to_string());
        assert_eq!(
            derive_state(false, 0.0, false, &s("moving")),
            LinkState::Disconnected
        );
        assert_eq!(
            derive_state(true, 0.6, false, &s("moving")),
            LinkState::Stale
        );
        assert_eq!(
            derive_state(true, 0.1, false, &s("fault")),
            LinkState::Fault
        );
        assert_eq!(
            derive_state(true, 0.1, false, &s("stopped")),
            LinkState::Stopped
        );
        assert_eq!(
            derive_state(true, 0.1, true, &s("moving")),
            LinkState::Stopped
        );
        assert_eq!(
            derive_state(true, 0.1, false, &s("moving")),
            LinkState::Enabled
        );
        assert_eq!(
            derive_state(true, 0.1, false, &s("enabled")),
            LinkState::Enabled
        );
        assert_eq!(
            derive_state(true, 0.1, false, &s("idle")),
            LinkState::Connected
        );
        assert_eq!(
            derive_state(true, 0.1, false, &s("tripped")),
            LinkState::Connected
        );
        assert_eq!(derive_state(true, 0.1, false, &None), LinkState::Connected);
    }
}
