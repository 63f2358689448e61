//! The preview planner: a thread that plans the move to the gizmo while the
//! window goes on drawing, so a slow plan (an automatic duration searched on
//! a software GPU's busy cores) never holds a frame.
//!
//! Requests carry what the session would plan from ([`PlanRequest`]); the
//! thread always plans the newest one it has (older ones waiting are
//! dropped) and sends back the plan with the request's number. A reply is
//! taken only if no newer request has been made and the preview has not been
//! invalidated since (a move carried out, a cancel, a restart): what is shown
//! is always the plan to where the gizmo was last asked for, or nothing.
//! The window uses the thread; the tests that drive the model without a
//! window plan on the spot (`ViewerModel::planner` is None), as before.

use crate::planning::Plan;
use crate::plant::PlanRequest;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::time::Instant;

/// A plan made on the thread.
pub(crate) struct Reply {
    /// The request's number.
    pub id: u64,
    /// The plan, or why there is none.
    pub result: Result<Plan, String>,
    /// How long planning took on the thread, ms.
    pub plan_ms: f64,
}

/// The planner thread's two ends.
pub(crate) struct PreviewPlanner {
    requests: Sender<(u64, PlanRequest)>,
    replies: Receiver<Reply>,
    /// The newest request's number.
    latest: u64,
    /// Replies to requests up to this number are dropped.
    invalid_up_to: u64,
    /// Wall times of the plans taken, ms (for the drag benchmark).
    pub plan_ms: Vec<f64>,
}

impl PreviewPlanner {
    /// Start the thread (it ends when the planner is dropped).
    pub fn spawn() -> std::io::Result<PreviewPlanner> {
        let (tx, rx) = channel::<(u64, PlanRequest)>();
        let (reply_tx, replies) = channel();
        std::thread::Builder::new()
            .name("preview planner".into())
            .spawn(move || {
                while let Ok(mut next) = rx.recv() {
                    // Plan only the newest request waiting.
                    while let Ok(newer) = rx.try_recv() {
                        next = newer;
                    }
                    let t0 = Instant::now();
                    let result = next.1.plan().map_err(|e| e.to_string());
                    let reply = Reply {
                        id: next.0,
                        result,
                        plan_ms: t0.elapsed().as_secs_f64() * 1e3,
                    };
                    if reply_tx.send(reply).is_err() {
                        break;
                    }
                }
            })?;
        Ok(PreviewPlanner {
            requests: tx,
            replies,
            latest: 0,
            invalid_up_to: 0,
            plan_ms: Vec::new(),
        })
    }

    /// Ask for a plan (replacing any not yet answered).
    pub fn request(&mut self, r: PlanRequest) {
        self.latest += 1;
        // A thread that has gone (it cannot while the planner lives) just
        // leaves the preview as it was.
        let _ = self.requests.send((self.latest, r));
    }

    /// Drop every reply to the requests made so far.
    pub fn invalidate(&mut self) {
        self.invalid_up_to = self.latest;
    }

    /// The newest reply that still stands, if one has come.
    pub fn poll(&mut self) -> Option<Reply> {
        let mut taken = None;
        while let Ok(r) = self.replies.try_recv() {
            if r.id > self.invalid_up_to {
                self.plan_ms.push(r.plan_ms);
                taken = Some(r);
            }
        }
        taken
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inputs::{Duration, PlantKind, Scene};
    use crate::plant::{Session, SessionConfig};
    use std::time::Duration as Wait;

    fn session() -> Session {
        let config = SessionConfig {
            plant: PlantKind::Double,
            model: crate::inputs::Model::Double,
            ..SessionConfig::default()
        };
        Session::new(Scene::prototype(), [0.6, 0.6, -0.82], config).unwrap()
    }

    fn wait_reply(p: &mut PreviewPlanner) -> Option<Reply> {
        for _ in 0..2000 {
            if let Some(r) = p.poll() {
                return Some(r);
            }
            std::thread::sleep(Wait::from_millis(5));
        }
        None
    }

    #[test]
    fn the_thread_plans_what_the_session_would_and_the_newest_request_wins() {
        let mut s = session();
        let mut p = PreviewPlanner::spawn().unwrap();
        let targets = [[0.9, 0.6, -0.85], [1.0, 0.7, -0.9], [1.1, 0.8, -0.95]];
        for t in targets {
            p.request(s.plan_request(t, Duration::Auto).unwrap());
        }
        // Replies come in order; the last one is for the newest request.
        let mut last = wait_reply(&mut p).unwrap();
        while last.id < 3 {
            last = wait_reply(&mut p).unwrap();
        }
        assert_eq!(last.id, 3);
        let plan = last.result.unwrap();
        let here = s.plan_move(targets[2], Duration::Auto).unwrap();
        assert_eq!(
            format!("{plan:?}"),
            format!("{here:?}"),
            "the thread's plan differs"
        );
        assert!(last.plan_ms > 0.0);
    }

    #[test]
    fn replies_to_invalidated_requests_are_dropped() {
        let mut s = session();
        let mut p = PreviewPlanner::spawn().unwrap();
        p.request(s.plan_request([0.9, 0.6, -0.85], Duration::Auto).unwrap());
        p.invalidate();
        std::thread::sleep(Wait::from_millis(300));
        assert!(p.poll().is_none(), "an invalidated reply was taken");
        p.request(s.plan_request([1.0, 0.6, -0.85], Duration::Auto).unwrap());
        let r = wait_reply(&mut p).expect("the new request's reply");
        assert_eq!(r.id, 2);
    }
}
