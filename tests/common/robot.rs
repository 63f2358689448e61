//! One `acroboter robot` process for the tests and the benches: listening
//! on a free loopback port, ended after 120 s at the latest, killed when
//! dropped. (The benches take this file with `#[path]`.)

use std::process::{Child, Command, Stdio};

/// A TCP port free on the loopback interface now.
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// The robot process; killed when dropped.
pub struct RobotProcess {
    child: Child,
    /// Where it listens, `tcp/127.0.0.1:PORT`.
    pub endpoint: String,
}

impl RobotProcess {
    /// `acroboter robot --exit-after 120 --listen tcp/127.0.0.1:PORT EXTRA…` on a free port.
    pub fn start(extra: &[&str]) -> RobotProcess {
        RobotProcess::start_on(free_port(), extra)
    }

    /// [`RobotProcess::start`] on `port` (a robot started again where one was).
    pub fn start_on(port: u16, extra: &[&str]) -> RobotProcess {
        let endpoint = format!("tcp/127.0.0.1:{port}");
        let child = Command::new(env!("CARGO_BIN_EXE_acroboter"))
            .args(["robot", "--exit-after", "120", "--listen", &endpoint])
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("the robot starts");
        RobotProcess { child, endpoint }
    }
}

impl Drop for RobotProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The first `joint_states` sample on `joints` (the robot's, waiting up to
/// 15 s for it).
#[allow(dead_code)] // Not every includer of this file waits for a robot.
pub fn first_joint_state(
    joints: &acroboter::link::Subscription<acroboter::link::JointState>,
) -> acroboter::link::JointState {
    let t = std::time::Instant::now();
    loop {
        if let Some(r) = joints.latest() {
            return r.msg;
        }
        assert!(
            t.elapsed() < std::time::Duration::from_secs(15),
            "no joint_states from the robot"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}
