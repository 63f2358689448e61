#!/usr/bin/env python3
"""A ROS 2 peer on zenoh-ros2-sdk (PyPI), as an rmw_zenoh node meets the robot.

The SDK opens its Zenoh session with rmw_zenoh Jazzy's default session
config (peer mode, connect to the router at tcp/localhost:7447, listen on
tcp/localhost:0, multicast scouting off), so this peer finds the robot
through the router exactly as a ROS 2 node would. Nothing here is
acroboter's: the SDK's discovery, type hashes, CDR (rosbags) and
publishers; the message definitions the SDK reads are written from rosbags'
Jazzy typestore into a temporary folder (the SDK would otherwise clone them
from GitHub); the GID is checked with the `xxhash` package.

  rmw_peer.py check --domain D [--seconds S] [--move-m M]
      see the node `robot` and its topics in the graph, read
      /acroboter/joint_states for S seconds (rate, stamps against this
      clock, attachments, Zenoh timestamps, the publisher's GID against
      XXH3-128 of its liveliness token), then hold enable and send a winch
      move of M metres stamped now(); print a JSON summary
"""
import argparse
import json
import struct
import sys
import tempfile
import threading
import time

try:
    import xxhash
    from ros2_interop import write_definitions
except ImportError as e:  # the CI installs them (.ci/run)
    print(f"missing Python package: {e}; pip install zenoh-ros2-sdk==0.1.8 xxhash==3.5.0", file=sys.stderr)
    sys.exit(2)


def min_jerk(start, target, duration_s, n=20):
    """(t, position, velocity, acceleration) of a minimum-jerk move."""
    d = target - start
    out = []
    for k in range(n + 1):
        u = k / n
        s = u ** 3 * (10 - 15 * u + 6 * u * u)
        ds = 30 * u * u * (1 - u) ** 2 / duration_s
        dds = 60 * u * (1 - u) * (1 - 2 * u) / duration_s ** 2
        out.append((u * duration_s, start + d * s, d * ds, d * dds))
    return out


def check(args):
    folder = tempfile.mkdtemp(prefix="rmw_peer_msgs_")
    rosbags_ts = write_definitions(folder)
    # The registry reads the folder from now on (before any SDK entity).
    from zenoh_ros2_sdk import (ROS2Publisher, ROS2Subscriber, ZenohSession, get_registry,
                                get_topic_info, get_topic_names_and_types)
    get_registry(folder)
    out = {"errors": []}
    domain = args.domain
    ns = "/acroboter"

    arrivals = []  # (arrival s, stamp s, mc)
    lock = threading.Lock()

    def on_joint_state(msg):
        now = time.time()
        names = list(msg.name)
        mc = float(msg.position[names.index("mc")]) if "mc" in names else None
        with lock:
            arrivals.append((now, msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, mc))

    sub = ROS2Subscriber(topic=f"{ns}/joint_states", msg_type="sensor_msgs/msg/JointState",
                         callback=on_joint_state, node_name="sdk_peer", domain_id=domain)
    out["sdk_type_hash"] = sub.type_hash
    out["rosbags_type_hash"] = rosbags_ts.hash_rihs01("sensor_msgs/msg/JointState")
    session = ZenohSession.get_instance()
    out["session_mode"] = json.loads(session.conf.get_json("mode"))
    out["session_connect"] = json.loads(session.conf.get_json("connect/endpoints"))
    out["session_listen"] = json.loads(session.conf.get_json("listen/endpoints"))
    out["session_multicast"] = json.loads(session.conf.get_json("scouting/multicast/enabled"))

    # The graph: the robot's node and topics, as ros2 node/topic list would
    # show them (asked again until the robot's publishers, subscriptions and
    # node are all there: the peer may still be connecting to it).
    deadline = time.time() + 20
    topics, nodes = [], []
    while time.time() < deadline:
        topics = dict(get_topic_names_and_types(domain_id=domain, timeout=1.0))
        nodes = sorted({str(r.ok.key_expr)
                        for r in session.liveliness.get(f"@ros2_lv/{domain}/*/*/*/NN/**", timeout=1.0)
                        if r.ok is not None})
        if (f"{ns}/joint_states" in topics and f"{ns}/joint_trajectory" in topics
                and any(n.endswith("/robot") for n in nodes)):
            break
        time.sleep(0.2)
    out["topics"] = topics
    out["nodes"] = nodes
    info = get_topic_info(f"{ns}/joint_states", domain_id=domain, timeout=1.0, verbose=True)
    out["joint_states_publishers"] = [
        {"node": p.node_name, "namespace": p.node_namespace, "type": p.topic_type, "type_hash": p.type_hash}
        for p in (info.publishers if info else [])]

    # The attachments and Zenoh timestamps, on the SDK's own session (the
    # SDK's subscriber hands its callback the message only).
    raw = {"samples": 0, "bad_attachments": 0, "gids": set(), "timestamps": 0, "ts_offsets": []}

    def on_raw(sample):
        raw["samples"] += 1
        att = sample.attachment
        b = bytes(att.to_bytes()) if att is not None else b""
        if len(b) != 33 or b[16] != 0x10:
            raw["bad_attachments"] += 1
        else:
            raw["gids"].add(b[17:33].hex())
        if sample.timestamp is not None:
            raw["timestamps"] += 1
            raw["ts_offsets"].append(time.time() - sample.timestamp.get_time().timestamp())

    raw_sub = session.session.declare_subscriber(sub.keyexpr, on_raw)

    # Rate and stamps over the window.
    time.sleep(1.0)
    with lock:
        arrivals.clear()
    t0 = time.time()
    time.sleep(args.seconds)
    t1 = time.time()
    with lock:
        window = [a for a in arrivals if t0 <= a[0] <= t1]
    out["window_s"] = t1 - t0
    out["joint_states"] = len(window)
    out["rate_hz"] = len(window) / (t1 - t0)
    offsets = [arr - stamp for arr, stamp, _ in window]
    out["stamp_offset_max_abs_s"] = max((abs(o) for o in offsets), default=None)
    out["stamp_offset_median_s"] = sorted(offsets)[len(offsets) // 2] if offsets else None
    out["first_stamp_s"] = window[0][1] if window else None
    out["arrival_s"] = window[0][0] if window else None

    # The GID in the attachments against XXH3-128 of the publisher's token.
    tokens = [str(r.ok.key_expr) for r in session.liveliness.get(f"@ros2_lv/{domain}/*/*/*/MP/**", timeout=1.0)
              if r.ok is not None]
    mine = [t for t in tokens if "/%acroboter%joint_states/" in t]
    out["joint_states_tokens"] = mine
    out["token_gids"] = [xxhash.xxh3_128_intdigest(t.encode()).to_bytes(16, "little").hex() for t in mine]
    out["attachment_gids"] = sorted(raw["gids"])
    out["raw_samples"] = raw["samples"]
    out["bad_attachments"] = raw["bad_attachments"]
    out["zenoh_timestamps"] = raw["timestamps"]
    out["zenoh_timestamp_offset_max_abs_s"] = max((abs(o) for o in raw["ts_offsets"]), default=None)
    raw_sub.undeclare()

    # Drive the winch: enable held at 50 Hz, one trajectory stamped now().
    with lock:
        start = arrivals[-1][2] if arrivals else None
    out["mc_start"] = start
    if start is None:
        out["errors"].append("no joint_states with mc")
    else:
        target = start + args.move_m if start + args.move_m < 1.5 else start - args.move_m
        out["mc_target"] = target
        enable = ROS2Publisher(topic=f"{ns}/enable", msg_type="std_msgs/msg/Bool",
                               node_name="sdk_peer", domain_id=domain)
        traj = ROS2Publisher(topic=f"{ns}/joint_trajectory", msg_type="trajectory_msgs/msg/JointTrajectory",
                             node_name="sdk_peer", domain_id=domain)
        types = session.store.types
        Header = types["std_msgs/msg/Header"]
        Time = types["builtin_interfaces/msg/Time"]
        Dur = types["builtin_interfaces/msg/Duration"]
        Point = types["trajectory_msgs/msg/JointTrajectoryPoint"]
        import numpy as np
        t_start = time.time()
        sent_at = None
        while time.time() - t_start < 0.4 + args.move_s + 1.0:
            enable.publish(data=True)
            if sent_at is None and time.time() - t_start > 0.4:
                now_ns = time.time_ns()
                points = [Point(positions=np.array([q]), velocities=np.array([v]), accelerations=np.array([a]),
                                effort=np.array([], dtype=np.float64),
                                time_from_start=Dur(sec=int(t), nanosec=int(round((t % 1) * 1e9)) % 1_000_000_000))
                          for t, q, v, a in min_jerk(start, target, args.move_s)]
                traj.publish(header=Header(stamp=Time(sec=now_ns // 1_000_000_000, nanosec=now_ns % 1_000_000_000),
                                           frame_id="world"),
                             joint_names=["mc"], points=points)
                sent_at = time.time()
            time.sleep(0.02)
        with lock:
            tail = [a for a in arrivals if a[0] > sent_at]
        out["mc_end"] = tail[-1][2] if tail else None
        out["mc_max_step_m"] = max((abs(b[2] - a[2]) for a, b in zip(tail, tail[1:])), default=None)
        enable.publish(data=False)
        enable.close()
        traj.close()
    sub.close()
    print(json.dumps(out))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=["check"])
    p.add_argument("--domain", type=int, default=0)
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--move-m", type=float, default=0.2)
    p.add_argument("--move-s", type=float, default=2.0)
    a = p.parse_args()
    check(a)


if __name__ == "__main__":
    main()
