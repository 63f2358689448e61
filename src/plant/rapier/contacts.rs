//! The SU's contacts with the room and the obstacles, as intervals.
//!
//! How it works: after every step the narrow phase's active contact pairs of
//! the SU's collider are read; each names the fixed collider touched, and a
//! contact with the same collider within 1.5 steps of its last one stretches
//! that contact's interval, else a new contact begins.

use super::RapierPlant;
use crate::plant::{ContactEvent, Interval};

impl RapierPlant {
    /// Note the SU's active contacts at the current time.
    pub(super) fn record_contacts(&mut self) {
        let t = self.t_s;
        for pair in self.world.narrow_phase.contact_pairs_with(self.su_collider) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == self.su_collider {
                pair.collider2
            } else {
                pair.collider1
            };
            let name = self
                .names
                .iter()
                .find(|(h, _)| *h == other)
                .map_or("?".to_string(), |(_, n)| n.clone());
            let dt = self.dt;
            let last = self.contacts.iter_mut().rev().find(|c| c.with == name);
            if !last.is_some_and(|c| c.interval.extend_to(t, dt)) {
                self.contacts.push(ContactEvent {
                    with: name,
                    interval: Interval { t0_s: t, t1_s: t },
                });
            }
        }
    }
}
