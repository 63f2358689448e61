//! The bar's arcs: where the bar's midpoint is, relative to the pivot, at
//! every step of each rotation the gait search looks at.
//!
//! How it works: a rotation's bar angle is the gait's rest-to-rest
//! polynomial ([`GaitPhase::rotation`]); its midpoint is sampled at the
//! search path's step for each of the four start directions and the four
//! turns. They depend only on the scene's bar and the step, so the arcs made
//! lately are kept (a few scenes', keyed by the bits of what they depend on)
//! and a replan on the same scene takes them instead of making them again:
//! the same values.

use super::gait::GaitPhase;
use super::grid::Geometry;
use super::search::{checked_apart, DELTAS};
use std::f64::consts::FRAC_PI_2;

/// The bar's arcs per (start direction, delta), as [`arcs`] makes them.
pub(super) struct Arcs {
    /// Each arc's midpoint offsets from the pivot at every step, m.
    pub(super) points: Vec<Vec<[f64; 2]>>,
    /// Each arc's points that a rotation's check looks at, x and y apart
    /// ([`checked_apart`]).
    pub(super) checked_m: Vec<[Vec<f64>; 2]>,
}

/// What a scene's arcs depend on: the bar's length, the four rotations'
/// durations, the path's step (bits), and which rotations fit in the path.
#[derive(Clone, Copy, PartialEq, Eq)]
struct ArcsKey {
    d: u64,
    durations: [u64; 4],
    step: u64,
    fits: [bool; 4],
}

/// Arcs made lately, newest last (a session replans on one scene: its arcs
/// are made once, not on every replan).
static ARCS_KEPT: std::sync::Mutex<Vec<(ArcsKey, std::sync::Arc<Arcs>)>> =
    std::sync::Mutex::new(Vec::new());

/// How many scenes' arcs are kept.
const ARCS_KEPT_MAX: usize = 4;

/// [`arcs`], kept across searches with the same key (the same values, made once).
pub(super) fn kept_arcs(geo: &Geometry, step: f64, fine_steps: usize) -> std::sync::Arc<Arcs> {
    let fits = DELTAS.map(|delta| arc_steps(geo, delta, step, fine_steps).is_some());
    let key = ArcsKey {
        d: geo.d.to_bits(),
        durations: DELTAS.map(|delta| geo.rotation_s(delta).to_bits()),
        step: step.to_bits(),
        fits,
    };
    let found = {
        let kept = ARCS_KEPT.lock().unwrap_or_else(|e| e.into_inner());
        kept.iter().find(|(k, _)| *k == key).map(|(_, a)| a.clone())
    };
    if let Some(arcs) = found {
        return arcs;
    }
    let made = std::sync::Arc::new(arcs(geo, step, fine_steps));
    let mut kept = ARCS_KEPT.lock().unwrap_or_else(|e| e.into_inner());
    if kept.len() >= ARCS_KEPT_MAX {
        kept.remove(0);
    }
    kept.push((key, made.clone()));
    made
}

/// The steps of a rotation by `delta` at `step` spacing, when fewer than
/// `fine_steps` (else it can never be made on the path).
fn arc_steps(geo: &Geometry, delta: f64, step: f64, fine_steps: usize) -> Option<usize> {
    let steps = (geo.rotation_s(delta) / step).ceil();
    acroboter_inputs::count_of(steps).filter(|&n| n < fine_steps)
}

/// Per (start direction, delta): the bar's midpoint relative to the pivot at
/// every `step` of the rotation; empty for a rotation longer than the path of
/// `fine_steps` (it can never be made, and a bar slow enough would make it
/// any length).
fn arcs(geo: &Geometry, step: f64, fine_steps: usize) -> Arcs {
    let mut arcs: Vec<Vec<[f64; 2]>> = Vec::with_capacity(16);
    for dir0 in 0..4 {
        for delta in DELTAS {
            let duration = geo.rotation_s(delta);
            let theta0 = dir0 as f64 * FRAC_PI_2;
            let rot = GaitPhase::rotation(0.0, duration, (0, 0), theta0, theta0 + delta);
            let Some(steps) = arc_steps(geo, delta, step, fine_steps) else {
                arcs.push(Vec::new());
                continue;
            };
            arcs.push(
                (0..=steps)
                    .map(|j| {
                        let q1 = rot.bar((j as f64 * step).min(duration))[0];
                        [0.5 * geo.d * q1.cos(), 0.5 * geo.d * q1.sin()]
                    })
                    .collect(),
            );
        }
    }
    Arcs {
        checked_m: arcs.iter().map(|arc| checked_apart(arc)).collect(),
        points: arcs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use acroboter_inputs::Scene;

    /// Kept arcs are the arcs made afresh, bit for bit, for scenes and steps
    /// that come and go past the cache's size, and a rotation too long for
    /// the path is empty in both.
    #[test]
    fn kept_arcs_are_the_arcs_made_afresh() {
        let mut scenes = Vec::new();
        for (speed, spacing) in [(1.0, 0.6), (2.0, 0.6), (0.5, 0.5), (3.0, 0.7), (1.5, 0.4)] {
            let mut s = Scene::prototype();
            s.crawler.bar_speed_max_radps = speed;
            s.grid.spacing_m = spacing;
            scenes.push(Geometry::from_scene(&s));
        }
        for round in 0..3 {
            for (i, geo) in scenes.iter().enumerate() {
                for (step, fine_steps) in [(0.01, 801), (0.01, 40), (0.0125, 5000)] {
                    let kept = kept_arcs(geo, step, fine_steps);
                    let fresh = arcs(geo, step, fine_steps);
                    assert_eq!(kept.points.len(), 16);
                    for (a, b) in kept.points.iter().zip(&fresh.points) {
                        let bits = |v: &Vec<[f64; 2]>| -> Vec<[u64; 2]> {
                            v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
                        };
                        assert_eq!(bits(a), bits(b), "scene {i}, step {step}, round {round}");
                    }
                    if fine_steps == 40 {
                        assert!(
                            kept.points.iter().any(Vec::is_empty),
                            "a turn longer than 0.4 s is empty"
                        );
                    }
                }
            }
        }
    }
}
