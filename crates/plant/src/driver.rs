//! The simulation driver: a plan carried out on a plant, with the fan
//! stabiliser and the disturbances, recorded.
//!
//! How it works: [`new_plant`] builds the plant the options name (the one
//! factory, for [`simulate`] and a session alike) at rest where the plan's
//! first command puts it. [`simulate_with_contacts`] then reads the plant at
//! every step (state, stabiliser, sample: [`Stabiliser::sense`]), records it,
//! and steps the plant on, over the plan and the settle window after it; the
//! [`crate::Guard`] stops a run whose plant diverged, at that step.
//! A reference plant's RK4 run takes its commands from a second thread that
//! solves them ahead ([`super::ahead`]: the same commands, to the bit).

use crate::ahead::with_commands_ahead;
use crate::{
    check_options, disturbance_at, Guard, GuardInput, Recorder, ReferencePlant, Stabiliser,
};
use crate::{
    ActuatorCommand, CommandSource, ContactEvent, FanArray, PlanCommands, Plant, RapierPlant,
    SimError, SimOptions, SimRun,
};
use acroboter_inputs::{Integrator, PlantKind, Scene};
use acroboter_planning::Plan;

/// The plant `opts.plant` names, at rest where `cmd0` (the plan's first
/// command) puts it; the rapier plant needs a plan with three orienting cables.
pub fn new_plant(
    scene: &Scene,
    plan: &Plan,
    opts: &SimOptions,
    cmd0: &ActuatorCommand,
) -> Result<Box<dyn Plant>, SimError> {
    Ok(match opts.plant {
        PlantKind::Single | PlantKind::Double => Box::new(ReferencePlant::new(scene, opts, cmd0)),
        PlantKind::Rapier => Box::new(RapierPlant::new(scene, plan, opts, cmd0)?),
    })
}

/// Simulate the plan on the chosen plant.
pub fn simulate(scene: &Scene, plan: &Plan, opts: &SimOptions) -> Result<SimRun, SimError> {
    Ok(simulate_with_contacts(scene, plan, opts)?.0)
}

/// [`simulate`], also returning the SU's contacts (the `rapier` plant reports them).
pub fn simulate_with_contacts(
    scene: &Scene,
    plan: &Plan,
    opts: &SimOptions,
) -> Result<(SimRun, Vec<ContactEvent>), SimError> {
    check_options(scene, opts)?;
    check_cable_bias(plan, opts)?;
    let cmds = PlanCommands::new(scene, plan, opts);
    let mut plant = new_plant(scene, plan, opts, &cmds.at(0.0))?;
    let mut stabiliser = Stabiliser::new(
        FanArray::from_scene(scene, &opts.failed_fans),
        opts.stabilise,
    );
    let mut rec = Recorder::new(scene, plan, opts);
    let guard = Guard::new(scene);
    let steps = rec.steps()?;
    let dt = opts.step_s;
    // A reference plant's RK4 steps ask for commands known ahead: solved on
    // a second thread (the rapier plant's are a few per cent of its step).
    let ahead = opts.plant != PlantKind::Rapier && opts.integrator == Integrator::Rk4;
    let mut run = |source: &dyn CommandSource| {
        for i in 0..=steps {
            let t = i as f64 * dt;
            let c = source.at(t);
            let push = disturbance_at(opts, t);
            let (st, sample) = stabiliser.sense(scene, plant.as_ref(), &c, push);
            // A diverged plant stops the run at this step, recorded as the last sample.
            let divergence = guard.check(t, &GuardInput::of(&st));
            rec.record(sample, st.slack, i == steps || divergence.is_some());
            if i == steps || divergence.is_some() {
                return divergence;
            }
            plant.step(source, t, dt, stabiliser.thrust(), push);
        }
        None
    };
    let divergence = if ahead {
        with_commands_ahead(&cmds, dt, steps, run)
    } else {
        run(&cmds)
    };
    let c_end = cmds.at(plan.path.duration_s());
    let hang = match opts.plant {
        PlantKind::Single => c_end.l1[0],
        PlantKind::Double => c_end.l1[0] + c_end.l2.map_or(0.0, |l| l[0]),
        PlantKind::Rapier => c_end.l1[0] + plan.samples.last().map_or(0.0, |s| s.link_length_m),
    };
    let mut run = rec.finish(hang);
    if let Some(d) = &divergence {
        run.metrics.simulated_s = d.t_s;
    }
    run.divergence = divergence;
    Ok((run, plant.contacts()))
}

/// Every cable the winches realise must stay longer than zero.
fn check_cable_bias(plan: &Plan, opts: &SimOptions) -> Result<(), SimError> {
    let shortest = plan
        .samples
        .iter()
        .flat_map(|s| {
            [s.mc_length_m]
                .into_iter()
                .chain(s.oc_length_m.into_iter().filter(|l| l.is_finite()))
        })
        .fold(f64::INFINITY, f64::min);
    if shortest + opts.cable_length_bias_m <= 0.0 {
        return Err(SimError::Option {
            field: "cable_length_bias_m",
            value: opts.cable_length_bias_m,
            rule: "must leave every cable longer than 0 (the plan's shortest cable plus the bias)",
        });
    }
    Ok(())
}
