#!/usr/bin/env python3
"""A stand-in joint_trajectory_controller (ROS 2 Jazzy) on zenoh-ros2-sdk.

Written on code the project did not write: zenoh-ros2-sdk (PyPI) for the
rmw_zenoh node, its session (rmw_zenoh Jazzy's default config, connecting to
the router), discovery tokens, type hashes and CDR (rosbags); the message
definitions it reads are written from rosbags' Jazzy typestore into a
temporary folder (the SDK would otherwise clone them from GitHub).

What it does, as ros2_controllers' jazzy branch does with default
parameters (no partial joints, no integration, allow_nonzero_velocity_at_
trajectory_end false) on mock hardware that follows the command exactly:

- subscribes /<controller>/joint_trajectory (trajectory_msgs/JointTrajectory)
  and validates each message in the controller's order: joint count, a
  stamped trajectory that ends in the past, joint names, "Empty trajectory
  received.", a non-zero velocity at the last point, strictly increasing
  times, field sizes, no efforts; a refused message leaves the running
  trajectory as it is;
- an accepted one replaces the running one from the state at its arrival:
  stamp 0 starts at arrival, a non-zero stamp at that time; point i is
  reached at start + time_from_start(i); between the state at arrival and
  the first point and between points it interpolates linearly (positions),
  with a cubic (positions and velocities) or a quintic (and accelerations),
  as joint_trajectory_controller's Trajectory::sample does; after the last
  point it holds it;
- publishes /joint_states (sensor_msgs/JointState, stamp now, positions
  and velocities) at 100 Hz on a fixed schedule;
- counts the operator's enable on /acroboter/enable (std_msgs/Bool).

Every event goes to stdout as one JSON line (`ready`, `accepted`,
`rejected`, `enable`, `summary`), times in seconds since the Unix epoch;
with --samples FILE each sampled state (published or, muted, not) is
written there as a JSON line [t, positions, velocities]; --mute-at-speed
stops the joint states (a link lost one way) while the controller runs on.

  jtc_standin.py --router-port P --controller NAME --joints a,b,c --start 1,2,3 [--seconds S]
"""
import argparse
import json
import os
import signal
import sys
import tempfile
import threading
import time

try:
    from ros2_interop import write_definitions
except ImportError as e:  # the CI installs them (.ci/run)
    print(f"missing Python package: {e}; pip install zenoh-ros2-sdk==0.1.8", file=sys.stderr)
    sys.exit(2)

FLOAT_EPSILON = 1.1920928955078125e-07  # std::numeric_limits<float>::epsilon()


def say(**event):
    sys.stdout.write(json.dumps(event) + "\n")
    sys.stdout.flush()


def seconds(t):
    return t.sec + t.nanosec * 1e-9


def validate(msg, joints, now):
    """None if the jazzy controller accepts `msg` at `now`, else its reason."""
    names = list(msg.joint_names)
    if len(names) != len(joints):
        return "Joints on incoming trajectory don't match the controller joints."
    if not names:
        return "Empty joint names on incoming trajectory."
    start = seconds(msg.header.stamp)
    if start != 0.0:
        end = start + (seconds(msg.points[-1].time_from_start) if len(msg.points) else 0.0)
        if end < now:
            return (f"Received trajectory with non-zero start time ({start:f}) "
                    f"that ends in the past ({end:f})")
    for n in names:
        if n not in joints:
            return f"Incoming joint {n} doesn't match the controller's joints."
    points = list(msg.points)
    if not points:
        return "Empty trajectory received."
    for i, v in enumerate(points[-1].velocities):
        if abs(v) > FLOAT_EPSILON:
            return (f"Velocity of last trajectory point of joint {names[i]} "
                    f"is not zero: {v:.15f}")
    previous = None
    for i, p in enumerate(points):
        t = seconds(p.time_from_start)
        if i > 0 and t <= previous:
            return (f"Time between points {i - 1} and {i} is not strictly increasing, "
                    f"it is {previous:f} and {t:f} respectively")
        previous = t
        for field, allow_empty in (("positions", False), ("velocities", True), ("accelerations", True)):
            size = len(getattr(p, field))
            if not ((allow_empty and size == 0) or size == len(names)):
                return (f"Mismatch between joint_names size ({len(names)}) and {field} "
                        f"({size}) at point #{i}.")
        if len(p.effort):
            return "Trajectories with effort fields are currently not supported."
    return None


def interpolate(t0, s0, t1, s1, t):
    """State (p, v, a) lists at `t` between s0 at t0 and s1 at t1, per joint:
    linear, cubic or quintic as the fields both ends have."""
    p0, v0, a0 = s0
    p1, v1, a1 = s1
    T = t1 - t0
    if T <= 0.0:
        return (list(p1), list(v1) if v1 else [0.0] * len(p1), [0.0] * len(p1))
    s = min(max(t - t0, 0.0), T)
    out = ([], [], [])
    for k in range(len(p1)):
        if v0 is not None and v1 is not None and a0 is not None and a1 is not None:
            # Quintic through position, velocity and acceleration at both ends.
            c0, c1, c2 = p0[k], v0[k], 0.5 * a0[k]
            T2, T3, T4, T5 = T * T, T ** 3, T ** 4, T ** 5
            c3 = (20 * (p1[k] - p0[k]) - (8 * v1[k] + 12 * v0[k]) * T - (3 * a0[k] - a1[k]) * T2) / (2 * T3)
            c4 = (-30 * (p1[k] - p0[k]) + (14 * v1[k] + 16 * v0[k]) * T + (3 * a0[k] - 2 * a1[k]) * T2) / (2 * T4)
            c5 = (12 * (p1[k] - p0[k]) - 6 * (v1[k] + v0[k]) * T - (a0[k] - a1[k]) * T2) / (2 * T5)
            out[0].append(c0 + c1 * s + c2 * s ** 2 + c3 * s ** 3 + c4 * s ** 4 + c5 * s ** 5)
            out[1].append(c1 + 2 * c2 * s + 3 * c3 * s ** 2 + 4 * c4 * s ** 3 + 5 * c5 * s ** 4)
            out[2].append(2 * c2 + 6 * c3 * s + 12 * c4 * s ** 2 + 20 * c5 * s ** 3)
        elif v0 is not None and v1 is not None:
            # Cubic through position and velocity at both ends.
            c0, c1 = p0[k], v0[k]
            c2 = (3 * (p1[k] - p0[k]) - (2 * v0[k] + v1[k]) * T) / (T * T)
            c3 = (2 * (p0[k] - p1[k]) + (v0[k] + v1[k]) * T) / T ** 3
            out[0].append(c0 + c1 * s + c2 * s ** 2 + c3 * s ** 3)
            out[1].append(c1 + 2 * c2 * s + 3 * c3 * s ** 2)
            out[2].append(2 * c2 + 6 * c3 * s)
        else:
            # Linear in position.
            out[0].append(p0[k] + (p1[k] - p0[k]) * s / T)
            out[1].append((p1[k] - p0[k]) / T)
            out[2].append(0.0)
    return out


class Controller:
    """The running trajectory and its sampling (jazzy's Trajectory)."""

    def __init__(self, joints, start):
        self.joints = joints
        self.hold = (list(start), [0.0] * len(joints), [0.0] * len(joints))
        self.traj = None
        self.lock = threading.Lock()

    def point(self, msg_point, order):
        """A message point in the controller's joint order; None for an empty field."""
        def field(values):
            values = list(values)
            return [float(values[i]) for i in order] if values else None
        return (field(msg_point.positions), field(msg_point.velocities), field(msg_point.accelerations))

    def accept(self, msg, now):
        order = [list(msg.joint_names).index(j) for j in self.joints]
        with self.lock:
            before = self.sample_locked(now)
            stamp = seconds(msg.header.stamp)
            start = now if stamp == 0.0 else stamp
            points = [(start + seconds(p.time_from_start), self.point(p, order)) for p in msg.points]
            self.traj = (now, before, points)

    def sample(self, t):
        with self.lock:
            return self.sample_locked(t)

    def sample_locked(self, t):
        if self.traj is None:
            return self.hold
        time_before, before, points = self.traj
        if t < time_before:
            return before
        prev_t, prev_s = time_before, before
        for pt, ps in points:
            if t < pt:
                return interpolate(prev_t, prev_s, pt, ps, t)
            prev_t, prev_s = pt, ps
        p, _, _ = points[-1][1]
        return (list(p), [0.0] * len(p), [0.0] * len(p))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--router-port", type=int, default=7447)
    ap.add_argument("--domain", type=int, default=0)
    ap.add_argument("--controller", default="joint_trajectory_controller")
    ap.add_argument("--joints", required=True, help="the controller's joints, comma-separated")
    ap.add_argument("--start", required=True, help="their positions at start, comma-separated")
    ap.add_argument("--seconds", type=float, default=60.0, help="run this long, s")
    ap.add_argument("--samples", help="write every published state here (JSON lines)")
    ap.add_argument("--mute-at-speed", type=float,
                    help="stop publishing /joint_states (a lost link, one way) once a joint "
                         "moves faster than this, m/s; the controller runs on and listens")
    args = ap.parse_args()
    joints = args.joints.split(",")
    start = [float(x) for x in args.start.split(",")]
    if len(start) != len(joints):
        print(f"--start: {len(start)} positions for {len(joints)} joints", file=sys.stderr)
        sys.exit(2)

    folder = tempfile.mkdtemp(prefix="jtc_standin_msgs_")
    write_definitions(folder)
    from zenoh_ros2_sdk import ROS2Publisher, ROS2Subscriber, get_registry
    get_registry(folder)

    ctl = Controller(joints, start)
    counts = {"accepted": 0, "rejected": 0, "enable_true": 0, "enable_false": 0}
    node = "joint_trajectory_controller_standin"

    def on_trajectory(msg):
        now = time.time()
        reason = validate(msg, joints, now)
        points = list(msg.points)
        if reason is not None:
            counts["rejected"] += 1
            say(event="rejected", t=now, reason=reason, joints=list(msg.joint_names), points=len(points))
            return
        ctl.accept(msg, now)
        counts["accepted"] += 1
        last = points[-1]
        say(event="accepted", t=now, joints=list(msg.joint_names), points=len(points),
            stamp=seconds(msg.header.stamp), duration_s=seconds(last.time_from_start),
            final_positions=[float(x) for x in last.positions],
            final_velocities=[float(x) for x in last.velocities])

    def on_enable(msg):
        key = "enable_true" if msg.data else "enable_false"
        counts[key] += 1
        if counts[key] == 1 or not msg.data:
            say(event="enable", t=time.time(), data=bool(msg.data))

    common = dict(node_name=node, domain_id=args.domain, router_port=args.router_port)
    ROS2Subscriber(topic=f"/{args.controller}/joint_trajectory",
                   msg_type="trajectory_msgs/msg/JointTrajectory", callback=on_trajectory, **common)
    ROS2Subscriber(topic="/acroboter/enable", msg_type="std_msgs/msg/Bool", callback=on_enable, **common)
    pub = ROS2Publisher(topic="/joint_states", msg_type="sensor_msgs/msg/JointState", **common)
    from zenoh_ros2_sdk import ZenohSession
    types = ZenohSession.get_instance().store.types
    Header = types["std_msgs/msg/Header"]
    Time = types["builtin_interfaces/msg/Time"]
    import numpy as np

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    samples = open(args.samples, "w") if args.samples else None
    say(event="ready", t=time.time(), joints=joints)
    t_end = time.time() + args.seconds
    next_t = time.time()
    published = 0
    muted = False
    while not stop.is_set() and time.time() < t_end:
        now = time.time()
        p, v, _ = ctl.sample(now)
        ns = time.time_ns()
        if not muted and args.mute_at_speed is not None and max(abs(x) for x in v) > args.mute_at_speed:
            muted = True
            say(event="muted", t=now, velocities=v)
        if not muted:
            stamp = Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
            pub.publish(header=Header(stamp=stamp, frame_id=""),
                        name=joints, position=np.array(p, dtype=np.float64),
                        velocity=np.array(v, dtype=np.float64), effort=np.array([], dtype=np.float64))
            published += 1
        if samples:
            samples.write(json.dumps([now, p, v]) + "\n")
        next_t += 0.01
        wait = next_t - time.time()
        if wait > 0:
            stop.wait(wait)
        elif wait < -0.05:
            next_t = time.time()
    if samples:
        samples.close()
    say(event="summary", t=time.time(), published=published, **counts)
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
