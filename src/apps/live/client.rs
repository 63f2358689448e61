//! The app's end of the robot link for an interactive operator: a node on
//! its own thread, so a slow, lost or absent robot never blocks the window.
//!
//! How it works: [`RobotClient::start`] spawns a thread that opens the node
//! (Zenoh keeps retrying the endpoint, so a robot that is not there yet, or
//! restarts, is found again with no action), watches the robot's liveliness
//! token, and every 5 ms: takes the newest `joint_states`, `su_pose` and
//! `diagnostics`; publishes `enable = true` at 50 Hz while the operator holds
//! enable and one `false` on release; pings at 10 Hz (the ping's `frame_id`
//! carries its number, the robot answers on `pong`, so the round trip and
//! the share of pings lost are measured); and sends what the window asked
//! for (`stop`, `reset`, a trajectory). The window reads a [`LinkStatus`]
//! snapshot each frame and sends [`RobotClient`] calls, which only queue.
//! While recording ([`RobotClient::record`]), every message taken off the
//! link, every trajectory sent and every operator action also goes into the
//! session's log ([`Recording`]) on the same thread, so the window never
//! waits on the disk either. Headless teleoperation drives the same client:
//! it opens the node with [`RobotClient::connect`] (a bad configuration is
//! an error there), checks every sample heard through [`RobotClient::tap`],
//! and records through [`RobotClient::record_into`] with operator entries of
//! its own ([`RobotClient::note`]), taking the file back to close it with
//! its run's metadata ([`RobotClient::take_recording`]).
//!
//! The operator side of the rules (the robot enforces its own): Stop latches
//! here too: while latched, enable is not sent and trajectories are refused,
//! until Reset. Reset is sent only while the operator's enable controls are
//! released, and after a stop enable is held again only by a press that
//! began after a release following the Reset: the client never makes an
//! enable edge the operator did not (an IEC 60204-1 enabling device gives
//! motion only after a fresh press). A trajectory is refused unless the robot
//! is on the link with fresh state and enable is held.

use super::recording::{Recording, RecordingStatus};
use super::ros2_control::Ros2ControlMap;
use crate::inputs::{percentile, Scene};
use crate::link::{
    Bool, DiagnosticArray, Empty, Header, JointState, JointTrajectory, LinkConfig, Node,
    PoseStamped, StringMsg, Time, BOOL, DIAGNOSTIC_ARRAY, EMPTY, HEADER, JOINT_STATE,
    JOINT_TRAJECTORY, POSE_STAMPED, STRING,
};
use crate::log::LogLevel;
use crate::planning::Path as SuPath;
use std::collections::{BTreeMap, VecDeque};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub use super::link_state::{derive_state, LinkState};

pub use super::link_state::STALE_AFTER_S;
/// Pings remembered for the round trip and loss figures.
const PINGS_KEPT: usize = 50;
/// A ping unanswered this long counts as lost, s.
const PING_LOST_AFTER_S: f64 = 1.0;

/// The robot as last measured.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measured {
    /// The joints' names, in the order of the message.
    pub names: Vec<String>,
    /// Their positions (m; rad for angles).
    pub position: Vec<f64>,
    /// Their velocities.
    pub velocity: Vec<f64>,
    /// Their efforts (cable tensions, N).
    pub effort: Vec<f64>,
    /// The SU's centre, world frame, m (None until `su_pose` arrives).
    pub su_m: Option<[f64; 3]>,
    /// The SU's attitude, world from SU, (x, y, z, w).
    pub su_attitude_xyzw: [f64; 4],
}

impl Measured {
    /// The position of the joint `name`, if the robot has it.
    pub fn joint(&self, name: &str) -> Option<f64> {
        let i = self.names.iter().position(|n| n == name)?;
        self.position.get(i).copied()
    }
}

/// A snapshot of the link for the window.
#[derive(Clone, Debug)]
pub struct LinkStatus {
    /// The endpoints the node connects to or listens on.
    pub endpoint: String,
    /// The link's state.
    pub state: LinkState,
    /// The robot's own state (its diagnostics), if heard.
    pub robot_state: Option<String>,
    /// The newest round trip, s.
    pub rtt_last_s: Option<f64>,
    /// The median of the last round trips, s.
    pub rtt_p50_s: Option<f64>,
    /// Share of the last pings not answered within 1 s, 0 … 1.
    pub loss: f64,
    /// Watchdog trips the robot reports.
    pub watchdog_trips: u64,
    /// Joint limit clamps the robot reports.
    pub clamps: u64,
    /// The robot as last measured (None until `joint_states` arrives).
    pub measured: Option<Measured>,
    /// Age of the newest `joint_states`, s.
    pub state_age_s: f64,
    /// Enable is being held (sent at 50 Hz).
    pub enable_held: bool,
    /// Stop is latched on this side until Reset.
    pub stop_latched: bool,
    /// Trajectories sent.
    pub trajectories_sent: u64,
    /// The node could not open (with why).
    pub error: Option<String>,
    /// The robot's latest events (`events`), oldest first, at most
    /// [`EVENTS_KEPT`].
    pub events: VecDeque<String>,
    /// The session's recording (the one under way, or the last one).
    pub recording: Option<RecordingStatus>,
    /// Driving a stock ros2_control robot: what the app did in its place.
    pub ros2_control: Option<Ros2ControlStatus>,
}

/// What the app does for a stock ros2_control robot, which has no watchdog,
/// enable or stop of its own (see [`super::ros2_control`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ros2ControlStatus {
    /// The controller's trajectory topic.
    pub trajectory_topic: String,
    /// Where the joint states come from.
    pub joint_states_topic: String,
    /// Where the operator's enable goes.
    pub enable_topic: String,
    /// Stop trajectories sent.
    pub stops_sent: u64,
    /// The last stop trajectory: why, how long after its cause it was sent
    /// (s), its time from start (s).
    pub last_stop: Option<(String, f64, f64)>,
    /// The last stop's time from its cause to every joint at rest, s (None
    /// until the robot rests).
    pub last_time_to_rest_s: Option<f64>,
}

/// Which robot the client drives.
#[derive(Clone, Debug, Default)]
pub enum Interface {
    /// A robot on the acroboter topics (`acroboter robot`).
    #[default]
    Acroboter,
    /// A stock ros2_control robot (a Jazzy joint_trajectory_controller and
    /// joint_state_broadcaster), joints mapped by the file (see
    /// [`super::ros2_control`]).
    Ros2Control(Box<Ros2ControlMap>),
}

/// Robot events the status keeps.
pub const EVENTS_KEPT: usize = 20;

impl LinkStatus {
    fn new(endpoint: String) -> LinkStatus {
        LinkStatus {
            endpoint,
            state: LinkState::Disconnected,
            robot_state: None,
            rtt_last_s: None,
            rtt_p50_s: None,
            loss: 0.0,
            watchdog_trips: 0,
            clamps: 0,
            measured: None,
            state_age_s: f64::INFINITY,
            enable_held: false,
            stop_latched: false,
            trajectories_sent: 0,
            error: None,
            events: VecDeque::new(),
            recording: None,
            ros2_control: None,
        }
    }
}

/// Why the client would not send something.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SendRefused {
    /// A stop is latched.
    #[error("stop is latched: press Reset (with enable released) first")]
    Latched,
    /// The robot is not on the link, or its state is stale.
    #[error("the robot is {0}: nothing was sent")]
    NotConnected(&'static str),
    /// Enable is not held.
    #[error("hold enable (Space, or the Enable button) to send a move")]
    NotEnabled,
    /// Reset while enable is held.
    #[error("release enable before Reset")]
    EnableHeld,
    /// The controller would refuse the trajectory (see
    /// [`Ros2ControlMap::validate`]).
    #[error("the joint_trajectory_controller would refuse it: {0}")]
    Refused(String),
}

pub(super) enum Request {
    Stop,
    Reset,
    Trajectory(Box<JointTrajectory>, Option<Box<SuPath>>),
    Record(RecordRequest),
    Tap(mpsc::Sender<Heard>),
}

/// What the client's thread is asked about the session's recording.
pub(super) enum RecordRequest {
    /// Start one into the file (of the scene's room), or none.
    Start(Option<(PathBuf, Option<Box<Scene>>)>),
    /// Carry on one the caller opened; its operator entries are the caller's.
    Into(Box<Recording>),
    /// An operator entry from the caller.
    Note(LogLevel, String),
    /// Hand the one under way back (unfinished).
    Take(mpsc::Sender<Option<Recording>>),
}

/// What the link heard, message by message, for a caller that checks every
/// one ([`RobotClient::tap`]).
#[derive(Clone, Debug)]
pub enum Heard {
    /// A `joint_states` sample, the plant's joint names.
    JointState(JointState),
    /// A ping's round trip (the pong's receipt less the ping's send), s.
    RoundTrip(f64),
}

/// The app's end of the link. See the module notes.
pub struct RobotClient {
    status: Arc<Mutex<LinkStatus>>,
    hold: Arc<AtomicBool>,
    latched: Arc<AtomicBool>,
    /// The operator's controls ask for enable (before the rules).
    wanted: AtomicBool,
    /// After a stop or a reset: enable waits for a release, then a press.
    fresh_press_needed: AtomicBool,
    requests: mpsc::Sender<Request>,
    quit: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    interface: Interface,
}

pub(super) fn lock(s: &Mutex<LinkStatus>) -> std::sync::MutexGuard<'_, LinkStatus> {
    s.lock().unwrap_or_else(|e| e.into_inner())
}

impl RobotClient {
    /// Start the client's thread for the node `config` (its name is the
    /// app's); it looks for the node `robot`.
    pub fn start(config: LinkConfig) -> RobotClient {
        RobotClient::start_with(config, Interface::Acroboter)
    }

    /// Start the client's thread for the node `config` driving `interface`.
    pub fn start_with(config: LinkConfig, interface: Interface) -> RobotClient {
        let i = interface.clone();
        let endpoint = endpoint_of(&config);
        RobotClient::spawn(endpoint, interface, move |worker, rx| match i {
            Interface::Acroboter => worker.run(config, rx),
            Interface::Ros2Control(map) => {
                super::ros2_control::run_client(worker, config, &map, rx)
            }
        })
    }

    /// Open the node `config` on the calling thread (an error is returned,
    /// not shown in the status), then start the client's thread on it,
    /// driving a robot on the acroboter topics.
    pub fn connect(config: LinkConfig) -> Result<RobotClient, crate::link::LinkError> {
        let endpoint = endpoint_of(&config);
        let link = Link::open(config)?;
        Ok(RobotClient::spawn(
            endpoint,
            Interface::Acroboter,
            move |worker, rx| worker.serve(link, rx),
        ))
    }

    fn spawn(
        endpoint: String,
        interface: Interface,
        run: impl FnOnce(Worker, mpsc::Receiver<Request>) + Send + 'static,
    ) -> RobotClient {
        let status = Arc::new(Mutex::new(LinkStatus::new(endpoint)));
        let hold = Arc::new(AtomicBool::new(false));
        let latched = Arc::new(AtomicBool::new(false));
        let quit = Arc::new(AtomicBool::new(false));
        let (tx, rx) = mpsc::channel();
        let worker = Worker {
            status: status.clone(),
            hold: hold.clone(),
            latched: latched.clone(),
            quit: quit.clone(),
        };
        let thread = std::thread::Builder::new()
            .name("robot-link".into())
            .spawn(move || run(worker, rx))
            .ok();
        RobotClient {
            status,
            hold,
            latched,
            wanted: AtomicBool::new(false),
            fresh_press_needed: AtomicBool::new(false),
            requests: tx,
            quit,
            thread,
            interface,
        }
    }

    /// The link now.
    pub fn status(&self) -> LinkStatus {
        lock(&self.status).clone()
    }

    /// The operator's enable controls: held (true) or released (false),
    /// called each time they are read. Enable is held only while no stop is
    /// latched and, after a stop or a reset, only from a press that began
    /// after a release (a control still held across Stop or Reset does not
    /// count: the client never makes an enable edge of its own).
    pub fn set_enable(&self, held: bool) {
        self.wanted.store(held, Ordering::SeqCst);
        if !held {
            self.fresh_press_needed.store(false, Ordering::SeqCst);
        }
        let held = held
            && !self.latched.load(Ordering::SeqCst)
            && !self.fresh_press_needed.load(Ordering::SeqCst);
        self.hold.store(held, Ordering::SeqCst);
    }

    /// Whether the operator's controls ask for enable (held now, whatever
    /// the rules make of it).
    pub fn enable_wanted(&self) -> bool {
        self.wanted.load(Ordering::SeqCst)
    }

    /// Whether enable is held now.
    pub fn enable_held(&self) -> bool {
        self.hold.load(Ordering::SeqCst)
    }

    /// Stop: latched here and sent; enable is released (and needs a fresh
    /// press after Reset).
    pub fn stop(&self) {
        self.latched.store(true, Ordering::SeqCst);
        self.fresh_press_needed.store(true, Ordering::SeqCst);
        self.hold.store(false, Ordering::SeqCst);
        let _ = self.requests.send(Request::Stop);
    }

    /// Reset the latched stop, here and on the robot. Refused (nothing is
    /// sent) while the operator's controls hold enable; after it, enable
    /// needs a release and a fresh press.
    pub fn reset(&self) -> Result<(), SendRefused> {
        if self.wanted.load(Ordering::SeqCst) || self.hold.load(Ordering::SeqCst) {
            return Err(SendRefused::EnableHeld);
        }
        self.fresh_press_needed.store(true, Ordering::SeqCst);
        self.latched.store(false, Ordering::SeqCst);
        let _ = self.requests.send(Request::Reset);
        Ok(())
    }

    /// Whether the stop is latched on this side.
    pub fn stop_latched(&self) -> bool {
        self.latched.load(Ordering::SeqCst)
    }

    /// Send a trajectory, if the rules allow (see the module notes); the
    /// plan's SU path, if given, goes into the recording as the planned SU.
    pub fn send(&self, traj: JointTrajectory, su_path: Option<SuPath>) -> Result<(), SendRefused> {
        if self.latched.load(Ordering::SeqCst) {
            return Err(SendRefused::Latched);
        }
        let st = self.status();
        match st.state {
            LinkState::Disconnected | LinkState::Stale | LinkState::Fault | LinkState::Stopped => {
                return Err(SendRefused::NotConnected(st.state.name()))
            }
            LinkState::Connected | LinkState::Enabled => {}
        }
        if !self.hold.load(Ordering::SeqCst) {
            return Err(SendRefused::NotEnabled);
        }
        let traj = match &self.interface {
            Interface::Acroboter => traj,
            Interface::Ros2Control(map) => map
                .to_controller(&traj, crate::link::unix_now_ns())
                .map_err(SendRefused::Refused)?,
        };
        let _ = self
            .requests
            .send(Request::Trajectory(Box::new(traj), su_path.map(Box::new)));
        Ok(())
    }

    /// Start recording the session into `path` (a file of `scene`'s room;
    /// one under way is finished first), or stop (None). The outcome shows
    /// in [`LinkStatus::recording`].
    pub fn record(&self, to: Option<(PathBuf, Option<Scene>)>) {
        let to = to.map(|(p, s)| (p, s.map(Box::new)));
        let _ = self
            .requests
            .send(Request::Record(RecordRequest::Start(to)));
    }

    /// Carry on recording into `rec` (opened by the caller; one under way is
    /// finished first). Its operator entries are the caller's
    /// ([`RobotClient::note`]): the client writes none of its own into it.
    pub fn record_into(&self, rec: Recording) {
        let into = RecordRequest::Into(Box::new(rec));
        let _ = self.requests.send(Request::Record(into));
    }

    /// An operator entry into the recording, in order with what the client
    /// sends and logs.
    pub fn note(&self, level: LogLevel, msg: String) {
        let _ = self
            .requests
            .send(Request::Record(RecordRequest::Note(level, msg)));
    }

    /// The recording under way, handed back unfinished (for the caller to
    /// close with its own metadata); None if there is none or the client's
    /// thread is gone.
    pub fn take_recording(&self) -> Option<Recording> {
        let (tx, rx) = mpsc::channel();
        let _ = self.requests.send(Request::Record(RecordRequest::Take(tx)));
        rx.recv_timeout(Duration::from_secs(5)).ok().flatten()
    }

    /// Every `joint_states` sample and every ping's round trip from now on,
    /// in the order heard (for a caller that checks each one: the status
    /// keeps only the newest).
    pub fn tap(&self) -> mpsc::Receiver<Heard> {
        let (tx, rx) = mpsc::channel();
        let _ = self.requests.send(Request::Tap(tx));
        rx
    }
}

/// The session's recording as a client's thread keeps it: the one under way
/// or the outcome of the last, and whether its operator entries are the
/// caller's ([`RobotClient::record_into`]) rather than the thread's own.
#[derive(Default)]
pub(super) struct SessionLog {
    rec: Option<Recording>,
    last: Option<RecordingStatus>,
    callers_notes: bool,
}

impl SessionLog {
    /// Carry out `r`; a recording finished here gets the metadata of `status`.
    pub(super) fn apply(&mut self, r: RecordRequest, status: &Mutex<LinkStatus>) {
        match r {
            RecordRequest::Start(to) => {
                self.finish(status);
                if let Some((path, scene)) = to {
                    match Recording::create(&path, scene.as_deref()) {
                        Ok(r) => self.rec = Some(r),
                        Err(e) => {
                            self.last = Some(RecordingStatus {
                                path,
                                error: Some(e.to_string()),
                                ..RecordingStatus::default()
                            })
                        }
                    }
                }
            }
            RecordRequest::Into(r) => {
                self.finish(status);
                self.rec = Some(*r);
                self.callers_notes = true;
            }
            RecordRequest::Note(level, msg) => {
                if let Some(r) = &mut self.rec {
                    r.operator(level, msg);
                }
            }
            RecordRequest::Take(reply) => {
                self.callers_notes = false;
                let _ = reply.send(self.rec.take());
            }
        }
    }

    /// Finish the recording under way with the metadata of `status`.
    fn finish(&mut self, status: &Mutex<LinkStatus>) {
        if let Some(r) = self.rec.take() {
            self.last = Some(r.finish(session_metadata(&lock(status))));
        }
        self.callers_notes = false;
    }

    /// The recording under way, to log what was heard or sent.
    pub(super) fn rec(&mut self) -> Option<&mut Recording> {
        self.rec.as_mut()
    }

    /// The client's own operator entry (none while they are the caller's).
    pub(super) fn operator(&mut self, level: LogLevel, msg: &str) {
        if let (Some(r), false) = (&mut self.rec, self.callers_notes) {
            r.operator(level, msg.to_string());
        }
    }

    /// The status of the recording under way, or of the last one.
    pub(super) fn status(&self) -> Option<RecordingStatus> {
        self.rec
            .as_ref()
            .map(|r| r.status().clone())
            .or(self.last.clone())
    }

    /// Close the recording as the client's thread ends.
    pub(super) fn close(mut self, status: &Mutex<LinkStatus>) {
        if self.rec.is_some() {
            self.finish(status);
            lock(status).recording = self.last;
        }
    }
}

/// Add `event` to the events the status keeps (the oldest dropped past
/// [`EVENTS_KEPT`]).
pub(super) fn push_event(st: &mut LinkStatus, event: String) {
    if st.events.len() >= EVENTS_KEPT {
        st.events.pop_front();
    }
    st.events.push_back(event);
}

impl Drop for RobotClient {
    fn drop(&mut self) {
        self.hold.store(false, Ordering::SeqCst);
        self.quit.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

pub(super) struct Worker {
    pub(super) status: Arc<Mutex<LinkStatus>>,
    pub(super) hold: Arc<AtomicBool>,
    pub(super) latched: Arc<AtomicBool>,
    pub(super) quit: Arc<AtomicBool>,
}

impl Worker {
    fn run(self, config: LinkConfig, requests: mpsc::Receiver<Request>) {
        // Opening fails only on a bad configuration (the endpoints are
        // retried by Zenoh); that is shown, and the window goes on.
        match Link::open(config) {
            Ok(link) => self.serve(link, requests),
            Err(e) => lock(&self.status).error = Some(e.to_string()),
        }
    }

    fn serve(self, link: Link, requests: mpsc::Receiver<Request>) {
        let started = Instant::now();
        // Number, send time (s since start; ns since the Unix epoch), round trip.
        let mut pings: VecDeque<(u64, f64, i64, Option<f64>)> = VecDeque::new();
        let (mut next_ping_s, mut next_enable_s) = (0.0, 0.0);
        let mut ping_no = 0u64;
        let mut was_held = false;
        let mut last_state: Option<(Instant, Measured)> = None;
        let mut su: Option<([f64; 3], [f64; 4])> = None;
        let mut diag: Option<DiagnosticArray> = None;
        let mut sent = 0u64;
        let mut log = SessionLog::default();
        let mut tap: Option<mpsc::Sender<Heard>> = None;
        while !self.quit.load(Ordering::SeqCst) {
            let now_s = started.elapsed().as_secs_f64();
            // The operator's enable: 50 Hz while held, one false on release.
            let held = self.hold.load(Ordering::SeqCst) && !self.latched.load(Ordering::SeqCst);
            if held && now_s >= next_enable_s {
                let _ = link.enable.put(&Bool { data: true });
                next_enable_s = now_s + 0.02;
            }
            if was_held && !held {
                let _ = link.enable.put(&Bool { data: false });
            }
            if was_held != held {
                let what = if held { "held" } else { "released" };
                log.operator(LogLevel::Info, &format!("enable {what}"));
            }
            was_held = held;
            for r in requests.try_iter() {
                match r {
                    Request::Stop => {
                        let _ = link.stop.put(&Empty::default());
                        log.operator(LogLevel::Warn, "stop sent (latched until reset)");
                    }
                    Request::Reset => {
                        let _ = link.reset.put(&Empty::default());
                        // Reset goes only while enable is released: say so
                        // after it, so the robot's next press is a fresh one.
                        let _ = link.enable.put(&Bool { data: false });
                        log.operator(LogLevel::Info, "reset sent");
                    }
                    Request::Trajectory(t, su_path) => {
                        if link.trajectory.put(t.as_ref()).is_ok() {
                            sent += 1;
                            if let Some(r) = log.rec() {
                                r.sent(&t, su_path.as_deref());
                            }
                        }
                    }
                    Request::Record(r) => log.apply(r, &self.status),
                    Request::Tap(to) => tap = Some(to),
                }
            }
            if now_s >= next_ping_s {
                ping_no += 1;
                let _ = link.ping.put(&Header {
                    stamp: Time::from_s(now_s),
                    frame_id: ping_no.to_string(),
                });
                pings.push_back((ping_no, now_s, crate::link::unix_now_ns(), None));
                if pings.len() > PINGS_KEPT {
                    pings.pop_front();
                }
                next_ping_s = now_s + 0.1;
            }
            for r in link.pong.take() {
                let no = r.msg.frame_id.parse::<u64>().ok();
                if let Some(p) = pings.iter_mut().find(|p| Some(p.0) == no && p.3.is_none()) {
                    let rtt_s = (r.received_ns - p.2) as f64 * 1e-9;
                    p.3 = Some(rtt_s);
                    if let Some(t) = &tap {
                        let _ = t.send(Heard::RoundTrip(rtt_s));
                    }
                }
            }
            let joint_states = link.joint_states.take();
            let su_poses = link.su_pose.take();
            let diagnostics = link.diagnostics.take();
            let events = link.events.take();
            if let Some(r) = log.rec() {
                joint_states.iter().for_each(|m| r.joint_states(&m.msg));
                su_poses.iter().for_each(|m| r.su_pose(&m.msg));
                diagnostics.iter().for_each(|m| r.diagnostics(&m.msg));
                events.iter().for_each(|m| r.robot_event(&m.msg.data));
            }
            if let Some(t) = &tap {
                for js in &joint_states {
                    let _ = t.send(Heard::JointState(js.msg.clone()));
                }
            }
            if let Some(js) = joint_states.into_iter().last() {
                last_state = Some((Instant::now(), measured_of(js.msg)));
            }
            if let Some(p) = su_poses.last() {
                let (q, o) = (p.msg.pose.position, p.msg.pose.orientation);
                su = Some(([q.x, q.y, q.z], [o.x, o.y, o.z, o.w]));
            }
            if let Some(d) = diagnostics.into_iter().last() {
                diag = Some(d.msg);
            }
            let alive = link.watch.alive();
            let mut st = lock(&self.status);
            for e in events {
                push_event(&mut st, e.msg.data);
            }
            st.recording = log.status();
            st.enable_held = held;
            st.stop_latched = self.latched.load(Ordering::SeqCst);
            st.trajectories_sent = sent;
            st.state_age_s = last_state
                .as_ref()
                .map_or(f64::INFINITY, |(t, _)| t.elapsed().as_secs_f64());
            st.measured = last_state.as_ref().map(|(_, m)| {
                let mut m = m.clone();
                if let Some((at, q)) = su {
                    m.su_m = Some(at);
                    m.su_attitude_xyzw = q;
                }
                m
            });
            if let Some(d) = &diag {
                st.robot_state = d.value("state").map(str::to_string);
                st.watchdog_trips = d
                    .value("watchdog_trips")
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0);
                st.clamps = d.value("clamps").and_then(|v| v.parse().ok()).unwrap_or(0);
            }
            let answered: Vec<f64> = pings.iter().filter_map(|p| p.3).collect();
            st.rtt_last_s = pings.iter().rev().find_map(|p| p.3);
            st.rtt_p50_s = median(answered);
            let due: Vec<_> = pings
                .iter()
                .filter(|p| now_s - p.1 > PING_LOST_AFTER_S)
                .collect();
            st.loss = if due.is_empty() {
                0.0
            } else {
                due.iter().filter(|p| p.3.is_none()).count() as f64 / due.len() as f64
            };
            st.state = derive_state(alive, st.state_age_s, st.stop_latched, &st.robot_state);
            drop(st);
            std::thread::sleep(Duration::from_millis(5));
        }
        // Leaving: enable released once, as on any release; the recording
        // closed.
        if was_held {
            let _ = link.enable.put(&Bool { data: false });
        }
        log.close(&self.status);
    }
}

/// The endpoints `config` connects to or listens on, as the status shows them.
fn endpoint_of(config: &LinkConfig) -> String {
    let mut endpoints = config.connect.clone();
    endpoints.extend(config.listen.iter().map(|l| format!("listening on {l}")));
    endpoints.join(", ")
}

/// The metadata of a live session's log from the link's status.
pub(super) fn session_metadata(st: &LinkStatus) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("endpoint".into(), st.endpoint.clone());
    m.insert("link_state_at_end".into(), st.state.name().into());
    if let Some(s) = &st.robot_state {
        m.insert("robot_state_at_end".into(), s.clone());
    }
    m.insert("watchdog_trips".into(), st.watchdog_trips.to_string());
    m.insert("clamps".into(), st.clamps.to_string());
    if let Some(r) = st.rtt_p50_s {
        m.insert("rtt_p50_ms".into(), format!("{:.3}", r * 1e3));
    }
    m.insert("ping_loss".into(), format!("{:.3}", st.loss));
    m
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    percentile(&v, 0.5)
}

fn measured_of(js: JointState) -> Measured {
    Measured {
        names: js.name,
        position: js.position,
        velocity: js.velocity,
        effort: js.effort,
        su_m: None,
        su_attitude_xyzw: [0.0, 0.0, 0.0, 1.0],
    }
}

/// The node and its topics.
struct Link {
    watch: crate::link::Watch,
    joint_states: crate::link::Subscription<JointState>,
    su_pose: crate::link::Subscription<PoseStamped>,
    diagnostics: crate::link::Subscription<DiagnosticArray>,
    pong: crate::link::Subscription<Header>,
    events: crate::link::Subscription<StringMsg>,
    enable: crate::link::Publisher,
    stop: crate::link::Publisher,
    reset: crate::link::Publisher,
    trajectory: crate::link::Publisher,
    ping: crate::link::Publisher,
    // Last: the node outlives its publishers and subscriptions.
    _node: Node,
}

impl Link {
    fn open(config: LinkConfig) -> Result<Link, crate::link::LinkError> {
        let node = Node::open(config)?;
        Ok(Link {
            watch: node.watch("robot")?,
            joint_states: node.subscribe("joint_states", JOINT_STATE, 256)?,
            su_pose: node.subscribe("su_pose", POSE_STAMPED, 256)?,
            diagnostics: node.subscribe("diagnostics", DIAGNOSTIC_ARRAY, 64)?,
            pong: node.subscribe("pong", HEADER, 64)?,
            events: node.subscribe("events", STRING, 64)?,
            enable: node.publisher("enable", BOOL)?,
            stop: node.publisher("stop", EMPTY)?,
            reset: node.publisher("reset", EMPTY)?,
            trajectory: node.publisher("joint_trajectory", JOINT_TRAJECTORY)?,
            ping: node.publisher("ping", HEADER)?,
            _node: node,
        })
    }
}
