#!/usr/bin/env python3
"""An independent ROS 2 peer on Zenoh for acroboter's interop tests.

It speaks the rmw_zenoh wire format with other people's code: eclipse-zenoh
for the transport, rosbags' Jazzy typestore for the RIHS01 type hashes and
the CDR of the messages. Nothing here is acroboter's.

  ros2_peer.py hashes
      print the RIHS01 hash of every message type the link uses (JSON)
  ros2_peer.py listen --connect tcp/127.0.0.1:PORT [--seconds S]
      read /acroboter/joint_states, check every attachment, list the
      liveliness tokens; print a JSON summary
  ros2_peer.py command --connect tcp/127.0.0.1:PORT --mc M [--enable]
      hold enable (50 Hz) if asked, send one joint_trajectory moving the
      winch `mc` to M over 2 s, and report the mc positions seen
"""
import argparse
import json
import struct
import sys
import time

try:
    import zenoh
    from ros2_interop import LINK_TYPES, TS, key
except ImportError as e:  # the CI installs them (.ci/run)
    print(f"missing Python package: {e}; pip install eclipse-zenoh==1.10.2 rosbags==0.11.0", file=sys.stderr)
    sys.exit(2)


def attachment(seq, gid=b"\x42" * 16):
    return struct.pack("<qq", seq, time.time_ns()) + b"\x10" + gid


def session(endpoint):
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    return zenoh.open(conf)


def listen(args):
    s = session(args.connect)
    seen = {"samples": 0, "bad_attachments": 0, "seq": [], "names": None, "mc": []}

    def on_sample(sample):
        msg = TS.deserialize_cdr(bytes(sample.payload.to_bytes()), "sensor_msgs/msg/JointState")
        att = sample.attachment
        raw = bytes(att.to_bytes()) if att is not None else b""
        if len(raw) != 33 or raw[16] != 0x10:
            seen["bad_attachments"] += 1
        else:
            seen["seq"].append(struct.unpack("<q", raw[:8])[0])
        seen["samples"] += 1
        seen["names"] = list(msg.name)
        if "mc" in msg.name:
            seen["mc"].append(float(msg.position[list(msg.name).index("mc")]))

    sub = s.declare_subscriber(key("joint_states", "sensor_msgs/msg/JointState"), on_sample)
    time.sleep(args.seconds)
    tokens = [str(r.ok.key_expr) for r in s.liveliness().get("@ros2_lv/0/**", timeout=2.0) if r.ok]
    sub.undeclare()
    s.close()
    seq = seen.pop("seq")
    seen["seq_increasing"] = all(b > a for a, b in zip(seq, seq[1:]))
    seen["seq_first"] = seq[0] if seq else None
    seen["tokens"] = sorted(tokens)
    seen["mc"] = seen["mc"][-3:]
    print(json.dumps(seen))


def command(args):
    s = session(args.connect)
    mc_seen = []

    def on_sample(sample):
        msg = TS.deserialize_cdr(bytes(sample.payload.to_bytes()), "sensor_msgs/msg/JointState")
        if "mc" in msg.name:
            mc_seen.append(float(msg.position[list(msg.name).index("mc")]))

    sub = s.declare_subscriber(key("joint_states", "sensor_msgs/msg/JointState"), on_sample)
    time.sleep(1.0)
    if not mc_seen:
        print(json.dumps({"error": "no joint_states"}))
        return
    start = mc_seen[-1]
    Bool = TS.types["std_msgs/msg/Bool"]
    Header = TS.types["std_msgs/msg/Header"]
    Time = TS.types["builtin_interfaces/msg/Time"]
    Dur = TS.types["builtin_interfaces/msg/Duration"]
    Traj = TS.types["trajectory_msgs/msg/JointTrajectory"]
    Point = TS.types["trajectory_msgs/msg/JointTrajectoryPoint"]
    import numpy as np

    def point(t, q):
        return Point(positions=np.array([q]), velocities=np.array([0.0]), accelerations=np.array([0.0]),
                     effort=np.array([], dtype=np.float64), time_from_start=Dur(sec=int(t), nanosec=int((t % 1) * 1e9)))

    traj = Traj(header=Header(stamp=Time(sec=0, nanosec=0), frame_id="world"), joint_names=["mc"],
                points=[point(0.0, start), point(2.0, args.mc)])
    enable_pub = s.declare_publisher(key("enable", "std_msgs/msg/Bool"))
    traj_pub = s.declare_publisher(key("joint_trajectory", "trajectory_msgs/msg/JointTrajectory"))
    seq = 1
    t0 = time.time()
    sent = False
    while time.time() - t0 < 3.5:
        if args.enable:
            enable_pub.put(bytes(TS.serialize_cdr(Bool(data=True), "std_msgs/msg/Bool")), attachment=attachment(seq))
            seq += 1
        if not sent and time.time() - t0 > 0.3:
            traj_pub.put(bytes(TS.serialize_cdr(traj, "trajectory_msgs/msg/JointTrajectory")), attachment=attachment(seq))
            seq += 1
            sent = True
        time.sleep(0.02)
    sub.undeclare()
    s.close()
    print(json.dumps({"start": start, "end": mc_seen[-1], "target": args.mc}))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=["hashes", "listen", "command"])
    p.add_argument("--connect")
    p.add_argument("--seconds", type=float, default=1.5)
    p.add_argument("--mc", type=float, default=1.0)
    p.add_argument("--enable", action="store_true")
    a = p.parse_args()
    if a.mode == "hashes":
        print(json.dumps({t: TS.hash_rihs01(t) for t in LINK_TYPES}))
    elif a.mode == "listen":
        listen(a)
    else:
        command(a)


if __name__ == "__main__":
    main()
