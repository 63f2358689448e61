//! A simulated robot that speaks the link: trajectories, enable, stop and
//! reset in; joint states, the SU's pose and diagnostics out.
//!
//! How it works: a [`SimRobot`] owns a scene, a plant ([`new_plant`], built
//! resting at the start with the plant kind's own model), its own fan
//! stabiliser (as a session has), a [`TrajectoryExecutor`] and the [`Safety`]
//! machine, and advances in fixed plant steps on its own clock
//! ([`SimRobot::step`], [`SimRobot::advance_to`]: the caller decides how that
//! clock relates to real time). Each step first ticks the safety machine (the
//! watchdog, a move's end; a controlled stop when it asks for one), then steps
//! the executor (its last line: saturation at the limits) and the plant along
//! its commands and reads it through the stabiliser; a state the plant
//! [`Guard`](acroboter_plant::Guard) calls diverged is a fault. The handlers take
//! the instant a message arrives on the robot's clock (never before its
//! current time; within a step of it, the step's own instant);
//! [`SimRobot::on_commands`] applies one cycle's commands in their arrival
//! order with a stop first (a reset beside a stop is refused).
//!
//! Clock: the robot's clock counts from its start; [`SimRobot::set_ros_origin_ns`]
//! says what ROS time (ns since the Unix epoch) that start was. Every stamp
//! the robot writes is ROS time (origin + its clock), and a trajectory's
//! non-zero `header.stamp` (ROS time) is converted to the robot's clock.
//! The outputs report the
//! joints as realised (the stage and winches follow their commands exactly
//! in simulation), the cable tensions as efforts, the SU's pose, and the
//! safety state and counters; sensor noise, when asked for, is seeded and
//! deterministic. A second scene ([`RobotOptions::plant_scene`]) gives the
//! plant other physical parameters than those the app plans with (a heavier
//! SU): a model error the robot meets, as a real one would.

use crate::{
    joint_names, joint_set, joints_of_command, Action, DiagnosticArray, DiagnosticStatus, Header,
    HeaderEq, JointState, JointTrajectory, KeyValue, Point, Pose, PoseStamped, Quaternion, Refusal,
    RefusalKind, RobotState, Safety, Time, TrajectoryExecutor, WATCHDOG_DEFAULT_MS,
};
use acroboter_inputs::{PlantKind, Scene};
use acroboter_planning::{evaluate_path, Path, Segment};
use acroboter_plant::{
    new_plant, CommandSource, FanArray, Guard, GuardInput, PlanCommands, Plant, PlantState,
    SimOptions, Stabiliser,
};
use std::collections::BTreeMap;

/// Seeded sensor noise (Gaussian, zero mean).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Standard deviation of every measured position (joints, SU), m.
    pub position_sd_m: f64,
    /// The seed: the same seed gives the same noise.
    pub seed: u64,
}

/// How a [`SimRobot`] is built.
#[derive(Clone, Debug)]
pub struct RobotOptions {
    /// The plant (and so the joint set).
    pub plant: PlantKind,
    /// Where the SU rests at the start, world frame, m.
    pub start_m: [f64; 3],
    /// The watchdog on the enable signal, ms.
    pub watchdog_ms: f64,
    /// Whether the fan stabiliser runs (it damps the SU's swing about the rest
    /// under the commanded winch point).
    pub stabilise: bool,
    /// The plant's physical parameters when they differ from the scene's.
    pub plant_scene: Option<Scene>,
    /// Noise on what is measured.
    pub noise: Option<SensorNoise>,
    /// Accept trajectories that end moving, braking within the limits after
    /// their last point (default: refused, as ros2_control's
    /// joint_trajectory_controller refuses them).
    pub allow_nonzero_final_velocity: bool,
}

impl RobotOptions {
    /// A `plant` robot resting at `start_m`: default watchdog, fans off, the
    /// scene's parameters, no noise.
    pub fn new(plant: PlantKind, start_m: [f64; 3]) -> RobotOptions {
        RobotOptions {
            plant,
            start_m,
            watchdog_ms: WATCHDOG_DEFAULT_MS,
            stabilise: false,
            plant_scene: None,
            noise: None,
            allow_nonzero_final_velocity: false,
        }
    }
}

/// A deterministic generator (splitmix64) with Gaussian draws (Box–Muller).
#[derive(Clone, Debug)]
struct Noise {
    sd: f64,
    state: u64,
}

impl Noise {
    fn next_u(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.next_u(), self.next_u());
        self.sd * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// A simulated robot (see the module notes).
pub struct SimRobot {
    scene: Scene,
    kind: PlantKind,
    step_s: f64,
    plant: Box<dyn Plant>,
    stabiliser: Stabiliser,
    executor: TrajectoryExecutor,
    safety: Safety,
    guard: Guard,
    step_index: u64,
    last: PlantState,
    noise: Option<std::cell::RefCell<Noise>>,
    fault: Option<String>,
    ros_origin_ns: i64,
    refused: BTreeMap<RefusalKind, u64>,
    resets_refused: u64,
}

/// A command as the robot receives it.
#[derive(Clone, Debug)]
pub enum Command {
    /// A joint trajectory.
    Trajectory(JointTrajectory),
    /// The enable signal.
    Enable(bool),
    /// Stop (latched).
    Stop,
    /// Reset.
    Reset,
}

/// What one command did, for the events: `key` groups reports for rate
/// limiting (`accepted`, `refused_<kind>`, `reset_refused`, `enable_refused`).
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The group.
    pub key: String,
    /// The event's text.
    pub text: String,
}

impl SimRobot {
    /// A robot in `scene` built as `opts` says, at rest at its start, `Idle`.
    pub fn new(scene: Scene, opts: RobotOptions) -> Result<SimRobot, String> {
        if !opts.start_m.iter().all(|x| x.is_finite()) {
            return Err("start_m: must be finite".into());
        }
        let physics = opts.plant_scene.clone().unwrap_or_else(|| scene.clone());
        physics.validate("plant scene").map_err(|e| e.to_string())?;
        let mut path = Path::new();
        path.push(Segment::dwell(0.0, 0.1, opts.start_m));
        let model = opts.plant.own_model();
        let rest = evaluate_path(
            &scene,
            path,
            model,
            model.required_smoothness(),
            scene.planner.rate_hz,
            &Default::default(),
        )
        .map_err(|e| e.to_string())?;
        let mut sim = SimOptions::new(&physics, opts.plant);
        sim.stabilise = opts.stabilise;
        let cmd0 = PlanCommands::new(&scene, &rest, &sim).at(0.0);
        let plant = new_plant(&physics, &rest, &sim, &cmd0).map_err(|e| e.to_string())?;
        let [p0, _, _] = joints_of_command(opts.plant, &cmd0);
        let mut executor = TrajectoryExecutor::new(opts.plant, joint_set(&scene, opts.plant), &p0);
        executor.set_allow_nonzero_final_velocity(opts.allow_nonzero_final_velocity);
        let mut robot = SimRobot {
            stabiliser: Stabiliser::new(FanArray::from_scene(&scene, &[]), opts.stabilise),
            kind: opts.plant,
            step_s: sim.step_s,
            plant,
            executor,
            safety: Safety::new(opts.watchdog_ms),
            guard: Guard::new(&scene),
            step_index: 0,
            last: PlantState {
                su_m: opts.start_m,
                su_vel_mps: [0.0; 3],
                su_yaw_rad: 0.0,
                su_yaw_rate_radps: 0.0,
                su_attitude_xyzw: [0.0, 0.0, 0.0, 1.0],
                cc_m: None,
                mc_tension_n: f64::NAN,
                link_tension_n: None,
                slack: false,
            },
            noise: opts.noise.map(|n| {
                std::cell::RefCell::new(Noise {
                    sd: n.position_sd_m.abs(),
                    state: n.seed,
                })
            }),
            fault: None,
            ros_origin_ns: 0,
            refused: BTreeMap::new(),
            resets_refused: 0,
            scene,
        };
        robot.sense();
        Ok(robot)
    }

    /// The robot's clock, s (a whole number of plant steps).
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.step_s
    }
    /// The plant step, s.
    pub fn step_s(&self) -> f64 {
        self.step_s
    }
    /// The safety state.
    pub fn state(&self) -> RobotState {
        self.safety.state()
    }
    /// The safety machine (its counters).
    pub fn safety(&self) -> &Safety {
        &self.safety
    }
    /// The executor (the commanded joints, the clamps).
    pub fn executor(&self) -> &TrajectoryExecutor {
        &self.executor
    }
    /// Why the robot is in fault (None: it is not).
    pub fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }
    /// The plant's latest state, without noise.
    pub fn plant_state(&self) -> &PlantState {
        &self.last
    }
    /// Say that the robot's clock started at `ns` ROS time (ns since the
    /// Unix epoch); 0 (the default) makes ROS time the robot's clock itself.
    pub fn set_ros_origin_ns(&mut self, ns: i64) {
        self.ros_origin_ns = ns;
    }
    /// The ROS time the robot's clock started at, ns.
    pub fn ros_origin_ns(&self) -> i64 {
        self.ros_origin_ns
    }
    /// The ROS time of `t_s` on the robot's clock.
    pub fn ros_time(&self, t_s: f64) -> Time {
        // In integers: an f64 of ~1.8e18 ns keeps only 256 ns.
        let offset_ns = if t_s.is_finite() {
            (t_s * 1e9).round() as i64
        } else {
            0
        };
        Time::from_ns(self.ros_origin_ns.saturating_add(offset_ns).max(0) as u64)
    }
    /// The robot-clock instant of a ROS time `stamp`, s.
    pub fn robot_time_of(&self, stamp: Time) -> f64 {
        let ns = stamp.sec as i64 * 1_000_000_000 + stamp.nanosec as i64;
        (ns - self.ros_origin_ns) as f64 * 1e-9
    }
    /// Trajectories refused since the start, per kind.
    pub fn refused(&self) -> &BTreeMap<RefusalKind, u64> {
        &self.refused
    }
    /// Resets refused since the start (enable held, a stop beside it, a fault).
    pub fn resets_refused(&self) -> u64 {
        self.resets_refused
    }
    /// The scene the robot's limits come from.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Advance by `dt_s` (rounded to whole steps); the steps taken.
    pub fn step(&mut self, dt_s: f64) -> u64 {
        let n = if dt_s.is_finite() {
            (dt_s / self.step_s).round().max(0.0) as u64
        } else {
            0
        };
        for _ in 0..n {
            self.one_step();
        }
        n
    }

    /// Advance to `t_s` on the robot clock (whole steps, not past it); the steps taken.
    pub fn advance_to(&mut self, t_s: f64) -> u64 {
        let mut n = 0;
        while (self.step_index + 1) as f64 * self.step_s <= t_s + 1e-9 * self.step_s {
            self.one_step();
            n += 1;
        }
        n
    }

    fn one_step(&mut self) {
        let t = self.time_s();
        if self.safety.tick(t, self.executor.done(t)) == Action::ControlledStop {
            self.executor.controlled_stop(t);
        }
        self.executor.step(t, self.step_s);
        if self.fault.is_none() {
            self.plant.step(
                &self.executor,
                t,
                self.step_s,
                self.stabiliser.thrust(),
                [0.0; 3],
            );
        }
        self.step_index += 1;
        if self.fault.is_none() {
            self.sense();
        }
    }

    fn sense(&mut self) {
        let t = self.time_s();
        let c = self.executor.at(t);
        let (st, _) = self
            .stabiliser
            .sense(&self.scene, self.plant.as_ref(), &c, [0.0; 3]);
        self.last = st;
        if let Some(d) = self.guard.check(t, &GuardInput::of(&st)) {
            self.on_fault(&format!("the plant diverged: {}", d.message), t);
        }
    }

    /// The instant of a message: `now_s`, never before the robot's clock;
    /// within a step after it, the robot's clock itself (commands apply at
    /// the step they arrive in).
    fn at(&self, now_s: f64) -> f64 {
        let t = self.time_s();
        if now_s.is_finite() && now_s >= t + self.step_s {
            now_s
        } else {
            t
        }
    }

    /// A trajectory arrived at `now_s`: carried out, or refused with the
    /// reason (not enabled, stopped, …; malformed; a motion beyond the
    /// limits: see [`TrajectoryExecutor::accept`]), counted per kind. A
    /// non-zero `header.stamp` is ROS time, converted to the robot's clock.
    pub fn on_trajectory(&mut self, traj: &JointTrajectory, now_s: f64) -> Result<(), Refusal> {
        let t = self.at(now_s);
        let before = self.safety.state();
        if let Err(text) = self.safety.trajectory(t) {
            let kind = match before {
                RobotState::Stopped => RefusalKind::Stopped,
                RobotState::Tripped => RefusalKind::Tripped,
                RobotState::Fault => RefusalKind::Fault,
                _ => RefusalKind::NotEnabled,
            };
            *self.refused.entry(kind).or_default() += 1;
            let text = text.trim_start_matches("trajectory refused: ").to_string();
            return Err(Refusal { kind, text });
        }
        let stamp = traj.header.stamp;
        let start_s = (!stamp.is_zero()).then(|| self.robot_time_of(stamp));
        if let Err(e) = self.executor.accept(traj, t, start_s) {
            self.safety
                .count_reject(&format!("trajectory refused: {e}"));
            self.safety.force(before);
            *self.refused.entry(e.kind).or_default() += 1;
            return Err(e);
        }
        Ok(())
    }

    /// One cycle's commands at `now_s`, in the order they arrived, with a
    /// stop first: a stop among them is applied before any other, and a
    /// reset among them is refused (a stop always wins over a reset that
    /// arrives with it). What each did, for the events.
    pub fn on_commands(&mut self, cmds: Vec<Command>, now_s: f64) -> Vec<Report> {
        let mut out = Vec::new();
        let stop = cmds.iter().any(|c| matches!(c, Command::Stop));
        if stop {
            self.on_stop(now_s);
        }
        for c in cmds {
            match c {
                Command::Stop => {}
                Command::Reset if stop => {
                    self.resets_refused += 1;
                    out.push(Report {
                        key: "reset_refused".into(),
                        text: "reset refused: a stop arrived in the same cycle (a stop wins)"
                            .into(),
                    });
                }
                Command::Reset => {
                    if let Err(e) = self.on_reset(now_s) {
                        out.push(Report {
                            key: "reset_refused".into(),
                            text: e,
                        });
                    }
                }
                Command::Enable(on) => {
                    let before = self.safety.refused_presses();
                    self.on_enable(on, now_s);
                    if self.safety.refused_presses() > before {
                        out.push(Report {
                            key: "enable_refused".into(),
                            text: format!(
                                "enable refused: after a reset, release enable (an enable=false, or no enable for {:.0} ms) and press again",
                                self.safety.watchdog_s() * 1e3
                            ),
                        });
                    }
                }
                Command::Trajectory(t) => match self.on_trajectory(&t, now_s) {
                    Ok(()) => out.push(Report {
                        key: "accepted".into(),
                        text: format!(
                            "trajectory accepted: {} joint(s), {} point(s), {:.3} s",
                            t.joint_names.len(),
                            t.points.len(),
                            t.points.last().map_or(0.0, |p| p.time_from_start.as_s())
                        ),
                    }),
                    Err(e) => out.push(Report {
                        key: format!("refused_{}", e.kind.name()),
                        text: format!("trajectory refused ({}): {e}", e.kind.name()),
                    }),
                },
            }
        }
        out
    }

    /// The enable signal arrived at `now_s`.
    pub fn on_enable(&mut self, on: bool, now_s: f64) {
        let t = self.at(now_s);
        if self.safety.enable(on, t) == Action::ControlledStop {
            self.executor.controlled_stop(t);
        }
    }

    /// Stop arrived at `now_s`: a controlled stop, latched until reset.
    pub fn on_stop(&mut self, now_s: f64) {
        let t = self.at(now_s);
        if self.safety.stop(t) == Action::ControlledStop {
            self.executor.controlled_stop(t);
        }
    }

    /// Reset arrived at `now_s`: clears a stop or a trip while enable is not held.
    pub fn on_reset(&mut self, now_s: f64) -> Result<(), String> {
        let t = self.at(now_s);
        let r = self.safety.reset(t);
        if r.is_err() {
            self.resets_refused += 1;
        }
        r
    }

    /// A fault at `now_s` (the robot found its plant diverged, or a test): a
    /// controlled stop, and the robot stays in `Fault`.
    pub fn on_fault(&mut self, reason: &str, now_s: f64) {
        let t = self.at(now_s);
        if self.safety.state() != RobotState::Fault {
            self.executor.controlled_stop(t);
        }
        self.safety.force(RobotState::Fault);
        self.fault = Some(reason.to_string());
    }

    fn noisy(&self, x: f64) -> f64 {
        match &self.noise {
            Some(n) => x + n.borrow_mut().gauss(),
            None => x,
        }
    }

    fn header(&self, now_s: f64) -> Header {
        Header {
            stamp: self.ros_time(now_s),
            frame_id: "world".into(),
        }
    }

    /// Every joint of the set at the robot's latest step (stamped `now_s`):
    /// positions and velocities as realised, efforts the cable tensions (N:
    /// `mc` the main cable's, `link` the link's; NaN where not measured: the
    /// stage, and the orienting cables).
    pub fn joint_state(&self, now_s: f64) -> JointState {
        let [p, v, _] = self.executor.state_at(self.time_s());
        let effort = joint_names(self.kind)
            .iter()
            .map(|n| match *n {
                "mc" => self.last.mc_tension_n,
                "link" => self.last.link_tension_n.unwrap_or(f64::NAN),
                _ => f64::NAN,
            })
            .collect();
        JointState {
            header: self.header(now_s),
            name: joint_names(self.kind)
                .iter()
                .map(|s| s.to_string())
                .collect(),
            position: p.into_iter().map(|x| self.noisy(x)).collect(),
            velocity: v,
            effort,
        }
    }

    /// The SU's pose at the robot's latest step (centre and attitude, world).
    pub fn su_pose(&self, now_s: f64) -> PoseStamped {
        let s = &self.last;
        let q = s.su_attitude_xyzw;
        PoseStamped {
            header: self.header(now_s),
            pose: Pose {
                position: Point {
                    x: self.noisy(s.su_m[0]),
                    y: self.noisy(s.su_m[1]),
                    z: self.noisy(s.su_m[2]),
                },
                orientation: Quaternion {
                    x: q[0],
                    y: q[1],
                    z: q[2],
                    w: q[3],
                },
            },
        }
    }

    /// The robot's diagnostics at `now_s`: its state in words (level OK while
    /// idle, enabled or moving; WARN stopped or tripped; ERROR in fault), the
    /// last command's and the enable's age, watchdog trips, limit saturations
    /// (`saturations`, and under `clamps`), rejected trajectories and the last
    /// reason, whether it awaits a release after a reset, presses refused,
    /// resets refused, and trajectories refused per kind (`refused_<kind>`);
    /// stamped in ROS time.
    pub fn diagnostics(&self, now_s: f64) -> DiagnosticArray {
        let st = self.safety.state();
        let level = match st {
            RobotState::Idle | RobotState::Enabled | RobotState::Moving => 0,
            RobotState::Stopped | RobotState::Tripped => 1,
            RobotState::Fault => 2,
        };
        let s = &self.safety;
        let kv = |key: &str, value: String| KeyValue {
            key: key.into(),
            value,
        };
        let message = match &self.fault {
            Some(f) => format!("{}: {f}", st.name()),
            None => st.name().to_string(),
        };
        let h = self.header(now_s);
        DiagnosticArray {
            header: HeaderEq {
                stamp: h.stamp,
                frame_id: h.frame_id,
            },
            status: vec![DiagnosticStatus {
                level,
                name: "acroboter robot".into(),
                message,
                hardware_id: format!("sim-{}", self.kind.name()),
                values: vec![
                    kv("state", st.name().into()),
                    kv("time_s", format!("{:.3}", self.time_s())),
                    kv("command_age_s", format!("{:.3}", s.command_age_s(now_s))),
                    kv("enable_age_s", format!("{:.3}", s.enable_age_s(now_s))),
                    kv("watchdog_ms", format!("{:.0}", s.watchdog_s() * 1e3)),
                    kv("watchdog_trips", s.watchdog_trips().to_string()),
                    kv("clamps", self.executor.clamps().to_string()),
                    kv("saturations", self.executor.saturations().to_string()),
                    kv("rejected_trajectories", s.rejected().to_string()),
                    kv("last_reject", s.last_reason().to_string()),
                    kv("awaiting_release", s.awaiting_release().to_string()),
                    kv("refused_presses", s.refused_presses().to_string()),
                    kv("resets_refused", self.resets_refused.to_string()),
                ]
                .into_iter()
                .chain(RefusalKind::ALL.iter().map(|k| {
                    kv(
                        &format!("refused_{}", k.name()),
                        self.refused.get(k).copied().unwrap_or(0).to_string(),
                    )
                }))
                .collect(),
            }],
        }
    }
}
