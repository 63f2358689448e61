//! Commands worked out ahead: an RK4 run's plan commands solved on a second
//! thread while a reference plant integrates on the first.
//!
//! How it works: the instants an RK4 run asks for are known before it runs:
//! at step `i` its start `t = i·dt`, its middle `t + dt/2` and its end
//! `t + dt` (each formed as the driver and the plant form it, so the same
//! bits). The commands there do not depend on the plant. A scoped thread
//! solves them in blocks (a few steps first, so the run waits little,
//! doubling up to [`BLOCK_MAX_STEPS`]) and sends them down a channel that
//! holds one block, so at most three blocks are alive; the run takes each instant from the block
//! at hand. An instant no block holds (past the plan's end, or asked out of
//! the pattern) is solved by the plan's own commands, as without this. Every
//! command is [`CommandSolver::compute`] at the same instant either way, so a
//! run is the same to the bit on one thread or two.

use crate::{ActuatorCommand, CommandSolver, CommandSource, PlanCommands};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

/// The first block's steps (the run waits for it).
const BLOCK_MIN_STEPS: usize = 16;
/// The largest block's steps.
const BLOCK_MAX_STEPS: usize = 64;
/// Runs shorter than this many steps solve their commands in turn (a thread
/// would cost more than it saves).
const MIN_STEPS: usize = 256;

/// Commands solved ahead at consecutive instants, in time order.
#[derive(Default)]
struct Block {
    t_s: Vec<f64>,
    cmds: Vec<ActuatorCommand>,
}

/// A [`CommandSource`] that takes the commands a second thread solved ahead
/// where it has them, and the plan's own commands elsewhere.
struct CommandsAhead<'a, 'p> {
    plan_cmds: &'a PlanCommands<'p>,
    rx: Receiver<Block>,
    /// The block at hand and where in it the last instant was found.
    at_hand: std::cell::RefCell<(Block, usize)>,
    /// Whether the solving is over (every block taken).
    done: std::cell::Cell<bool>,
}

impl CommandSource for CommandsAhead<'_, '_> {
    fn at(&self, t_s: f64) -> ActuatorCommand {
        let mut at_hand = self.at_hand.borrow_mut();
        loop {
            let (block, cursor) = &mut *at_hand;
            // The instants asked for go forward: near the last one found.
            let near = cursor.saturating_sub(1)..(*cursor + 4).min(block.t_s.len());
            if let Some(j) = near
                .into_iter()
                .find(|&j| block.t_s[j].to_bits() == t_s.to_bits())
            {
                *cursor = j;
                return block.cmds[j];
            }
            // Past the block at hand: the next one (waiting for it).
            if self.done.get() || !block.t_s.last().is_none_or(|&last| t_s > last) {
                break;
            }
            match self.rx.recv() {
                Ok(next) => *at_hand = (next, 0),
                Err(_) => {
                    self.done.set(true);
                    break;
                }
            }
        }
        self.plan_cmds.at(t_s)
    }
}

/// Run `run` with the commands of `plan_cmds` for an RK4 run of `steps`
/// steps of `dt_s`: solved ahead on a second thread when the machine has one
/// and the run is long enough, else as asked. The same commands either way.
pub(crate) fn with_commands_ahead<R>(
    plan_cmds: &PlanCommands<'_>,
    dt_s: f64,
    steps: usize,
    run: impl FnOnce(&dyn CommandSource) -> R,
) -> R {
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    if threads < 2 || steps < MIN_STEPS {
        return run(plan_cmds);
    }
    ahead_on_thread(plan_cmds, dt_s, steps, run)
}

/// [`with_commands_ahead`] on a second thread, whatever the machine and the run.
fn ahead_on_thread<R>(
    plan_cmds: &PlanCommands<'_>,
    dt_s: f64,
    steps: usize,
    run: impl FnOnce(&dyn CommandSource) -> R,
) -> R {
    let solver = plan_cmds.solver();
    let stop = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let (tx, rx) = sync_channel(1);
        let stop = &stop;
        // A thread the system will not start drops `tx`: the run then finds
        // no block and solves every command itself.
        let _solving = std::thread::Builder::new()
            .name("commands ahead".into())
            .spawn_scoped(scope, move || solve_ahead(solver, dt_s, steps, &tx, stop));
        let ahead = CommandsAhead {
            plan_cmds,
            rx,
            at_hand: std::cell::RefCell::new((Block::default(), 0)),
            done: std::cell::Cell::new(false),
        };
        let out = run(&ahead);
        // A run that stopped early (a diverged plant) ends the solving now.
        stop.store(true, Ordering::Relaxed);
        drop(ahead);
        out
    })
}

/// Solve the commands of steps `0..=steps` in blocks and send them, until
/// the plan's end, `stop`, or the run no longer listens.
fn solve_ahead(
    solver: &CommandSolver<'_>,
    dt_s: f64,
    steps: usize,
    tx: &SyncSender<Block>,
    stop: &AtomicBool,
) {
    let end_s = solver.end_s();
    let (mut i, mut block_steps) = (0, BLOCK_MIN_STEPS);
    while i <= steps {
        let mut block = Block::default();
        let upto = (i + block_steps).min(steps + 1);
        for step in i..upto {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            // As the driver and the plants form them.
            let t = step as f64 * dt_s;
            for tq in [t, t + 0.5 * dt_s, t + dt_s] {
                let repeat = block
                    .t_s
                    .last()
                    .is_some_and(|l| l.to_bits() == tq.to_bits());
                if tq < end_s && !repeat {
                    block.t_s.push(tq);
                    block.cmds.push(solver.compute(tq));
                }
            }
        }
        if block.t_s.is_empty() || tx.send(block).is_err() {
            return; // past the plan's end, or the run is over
        }
        i = upto;
        block_steps = (2 * block_steps).min(BLOCK_MAX_STEPS);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimOptions;
    use acroboter_inputs::{MovePath, PlantKind, Scene};
    use acroboter_planning::{plan, Model, PlanOptions};

    /// Every instant a run asks for, taken from the commands solved ahead,
    /// is the plan's own command (bit for bit, NaN fields too): for plans
    /// of every model on the plants they drive, instants out of the pattern
    /// and past the plan's end, runs to the end and runs that stop early
    /// (which must end the solving, not hang).
    #[test]
    fn commands_ahead_are_the_plans_own() {
        let scene = Scene::prototype();
        let moves = MovePath::from_ron_str(
            include_str!("../../../assets/moves/paper_rectangle.ron"),
            "paper_rectangle.ron",
        )
        .expect("the bundled move");
        let same = |a: &ActuatorCommand, b: &ActuatorCommand| format!("{a:?}") == format!("{b:?}");
        for (model, plant) in [
            (Model::Single, PlantKind::Single),
            (Model::Double, PlantKind::Double),
            (Model::Single, PlantKind::Double),
            (Model::Spatial, PlantKind::Single),
            (Model::Planar, PlantKind::Double),
        ] {
            let p = plan(&scene, &moves, &PlanOptions::new(model)).expect("the rectangle plans");
            let opts = SimOptions::new(&scene, plant);
            let cmds = PlanCommands::new(&scene, &p, &opts);
            let fresh = PlanCommands::new(&scene, &p, &opts);
            let dt = opts.step_s;
            let steps = ((p.path.duration_s() + 0.5) / dt).ceil() as usize;
            for stop_at in [steps, steps / 3, 5] {
                let asked = ahead_on_thread(&cmds, dt, steps, |source| {
                    let mut asked = 0;
                    for i in 0..=stop_at {
                        let t = i as f64 * dt;
                        let mut ts = vec![t, t, t + 0.5 * dt, t + dt];
                        if i % 97 == 0 {
                            ts.push(t + 0.25 * dt); // out of the pattern
                        }
                        for tq in ts {
                            let (a, b) = (source.at(tq), fresh.at(tq));
                            assert!(
                                same(&a, &b),
                                "{model:?} on {plant:?}, t = {tq}: {a:?} != {b:?}"
                            );
                            asked += 1;
                        }
                    }
                    asked
                });
                assert!(
                    asked > 3 * stop_at,
                    "{model:?} on {plant:?}: {asked} instants asked"
                );
            }
        }
    }
}
