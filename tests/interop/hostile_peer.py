#!/usr/bin/env python3
"""A careless or hostile ROS 2 peer on Zenoh against `acroboter robot`.

It publishes on the robot's own command keys with other people's code:
eclipse-zenoh for the transport, rosbags' Jazzy typestore for the RIHS01
type hashes and the CDR. Nothing here is acroboter's. Each subcommand prints
one JSON object on stdout; the Rust test (tests/robot_safety.rs) judges it.

  hostile_peer.py order --connect EP --trials N --gap-ms G
      N times: reset, G ms later stop, then a ping; the robot's state (from
      its events) when the pong comes back. Then enable streamed with a move.
  hostile_peer.py motion --connect EP --case NAME
      hold enable, send the case's trajectory (far0, far05, jump3m, winch2m,
      finalvel, replace), read joint_states at full rate: the refusals seen
      and the largest speed and acceleration per joint between samples.
  hostile_peer.py stamped --connect EP
      a trajectory stamped with this peer's now() moves the winch; one
      stamped 10 s in the past is refused; joint_states stamps against now.
  hostile_peer.py rate --connect EP --seconds S
      joint_states rate and period over S seconds.
  hostile_peer.py release --connect EP
      enable streamed true through a stop and a reset: no motion until an
      explicit release and press.
  hostile_peer.py malformed --connect EP
      undecodable samples on every command topic: events and counters.
  hostile_peer.py latency --connect EP --trials N
      stop and watchdog latency (sample sent -> state event received, and ->
      first joint_states sample whose speed falls).
"""
import argparse
import json
import struct
import sys
import threading
import time

try:
    import numpy as np
    import zenoh
    from ros2_interop import LINK_TYPES, TS, key
except ImportError as e:  # the CI installs them (.ci/run)
    print(f"missing Python package: {e}; pip install eclipse-zenoh==1.10.2 rosbags==0.11.0", file=sys.stderr)
    sys.exit(2)

T = TS.types
JS, TRAJ, BOOL, EMPTY, STRING, HEADER, _POSE_STAMPED, DIAG = LINK_TYPES


class Peer:
    """One session: publishers on the command keys, the robot's outputs recorded."""

    def __init__(self, endpoint):
        conf = zenoh.Config()
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("scouting/multicast/enabled", "false")
        conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
        self.s = zenoh.open(conf)
        self.seq = 0
        self.lock = threading.Lock()
        # One timeline of what arrived, in callback order: (kind, receipt ns, payload).
        self.timeline = []
        self.joints = []  # (receipt ns, stamp ns, names, positions, velocities)
        self.diag = None
        self.pubs = {t: self.s.declare_publisher(key(t, ty)) for t, ty in [
            ("enable", BOOL), ("stop", EMPTY), ("reset", EMPTY),
            ("joint_trajectory", TRAJ), ("ping", HEADER)]}
        self.subs = [
            self.s.declare_subscriber(key("joint_states", JS), self._on_js),
            self.s.declare_subscriber(key("events", STRING), self._on_event),
            self.s.declare_subscriber(key("pong", HEADER), self._on_pong),
            self.s.declare_subscriber(key("diagnostics", DIAG), self._on_diag),
        ]

    def _on_js(self, sample):
        m = TS.deserialize_cdr(bytes(sample.payload.to_bytes()), JS)
        stamp = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
        with self.lock:
            self.joints.append((time.time_ns(), stamp, list(m.name), list(m.position), list(m.velocity)))

    def _on_event(self, sample):
        m = TS.deserialize_cdr(bytes(sample.payload.to_bytes()), STRING)
        with self.lock:
            self.timeline.append(("event", time.time_ns(), m.data))

    def _on_pong(self, sample):
        m = TS.deserialize_cdr(bytes(sample.payload.to_bytes()), HEADER)
        with self.lock:
            self.timeline.append(("pong", time.time_ns(), m.frame_id))

    def _on_diag(self, sample):
        m = TS.deserialize_cdr(bytes(sample.payload.to_bytes()), DIAG)
        with self.lock:
            self.diag = {kv.key: kv.value for kv in m.status[0].values}
            self.diag["message"] = m.status[0].message

    def att(self):
        self.seq += 1
        return struct.pack("<qq", self.seq, time.time_ns()) + b"\x10" + b"\x42" * 16

    def put_raw(self, topic, payload):
        self.pubs[topic].put(payload, attachment=self.att())

    def put(self, topic, msg, ty):
        self.put_raw(topic, bytes(TS.serialize_cdr(msg, ty)))

    def enable(self, on):
        self.put("enable", T[BOOL](data=on), BOOL)

    def empty(self, topic):
        self.put(topic, T[EMPTY](structure_needs_at_least_one_member=0), EMPTY)

    def ping(self, label):
        h = T[HEADER](stamp=T["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id=label)
        self.put("ping", h, HEADER)

    def trajectory(self, names, points, stamp_ns=0):
        Time = T["builtin_interfaces/msg/Time"]
        Dur = T["builtin_interfaces/msg/Duration"]
        Point = T["trajectory_msgs/msg/JointTrajectoryPoint"]

        def pt(t, q, v):
            return Point(positions=np.array(q, dtype=np.float64), velocities=np.array(v, dtype=np.float64),
                         accelerations=np.array([], dtype=np.float64), effort=np.array([], dtype=np.float64),
                         time_from_start=Dur(sec=int(t), nanosec=int(round((t % 1) * 1e9)) % 1_000_000_000))

        msg = T[TRAJ](header=T[HEADER](stamp=Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000),
                                       frame_id="world"),
                      joint_names=names, points=[pt(t, q, v) for t, q, v in points])
        self.put("joint_trajectory", msg, TRAJ)

    def events(self):
        with self.lock:
            return [e[2] for e in self.timeline if e[0] == "event"]

    def latest(self):
        for _ in range(500):
            with self.lock:
                if self.joints:
                    _, _, names, pos, vel = self.joints[-1]
                    return dict(zip(names, pos)), dict(zip(names, vel))
            time.sleep(0.01)
        raise SystemExit(json.dumps({"error": "no joint_states"}))

    def hold(self, seconds, every=0.02):
        """Stream enable=true for `seconds` at 50 Hz."""
        end = time.time() + seconds
        while time.time() < end:
            self.enable(True)
            time.sleep(every)

    def wait_event(self, needle, timeout=2.0, since=0):
        end = time.time() + timeout
        while time.time() < end:
            ev = self.events()
            for k in range(since, len(ev)):
                if needle in ev[k]:
                    return ev[k]
            time.sleep(0.002)
        return None

    def close(self):
        for s in self.subs:
            s.undeclare()
        self.s.close()


def state_of(text, state):
    """The state after an event: `state A → B` moves it to B."""
    if text.startswith("state ") and "→" in text:
        return text.split("→")[1].split()[0]
    return state


def busy_wait(seconds):
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        pass


def cmd_order(p, a):
    p.latest()
    p.empty("stop")
    end = time.time() + 3.0
    while time.time() < end and (p.diag or {}).get("state") != "stopped":
        time.sleep(0.01)
    missing = 0
    for k in range(a.trials):
        p.empty("reset")
        if a.gap_ms > 0:
            busy_wait(a.gap_ms * 1e-3)
        p.empty("stop")
        label = f"trial {k}"
        p.ping(label)
        end = time.time() + 2.0
        while time.time() < end:
            with p.lock:
                if any(e[0] == "pong" and e[2] == label for e in p.timeline):
                    break
            time.sleep(0.0005)
        else:
            missing += 1
        # Let this trial's events land (the pong may overtake them on the
        # way: another topic), then mark the trial's end.
        time.sleep(0.004)
        with p.lock:
            p.timeline.append(("mark", time.time_ns(), k))
    time.sleep(0.3)
    # The robot's state at each trial's end, from the events before it.
    state, at_end = "stopped", {}
    with p.lock:
        timeline = list(p.timeline)
    for kind, _, data in timeline:
        if kind == "event":
            state = state_of(data, state)
        elif kind == "mark":
            at_end[data] = state
    lost = [k for k, st in at_end.items() if st != "stopped"]
    ev = [e[2] for e in timeline if e[0] == "event"]
    # Then enable streamed with a move: nothing may move.
    pos0, _ = p.latest()
    start = time.time()
    sent = False
    while time.time() - start < 0.6:
        p.enable(True)
        if not sent and time.time() - start > 0.2:
            p.trajectory(["cu_x"], [(0.0, [pos0["cu_x"]], [0.0]), (1.0, [pos0["cu_x"] + 0.1], [0.0])])
            sent = True
        time.sleep(0.02)
    time.sleep(0.3)
    pos1, _ = p.latest()
    return {
        "trials": a.trials, "gap_ms": a.gap_ms, "pongs_missing": missing, "ends": len(at_end),
        "lost": lost, "final_state": state,
        "resets_refused_with_a_stop": sum(1 for e in ev if "a stop arrived in the same cycle" in e),
        "stopped_to_idle": sum(1 for e in ev if e.startswith("state stopped → idle")),
        "moved_m": abs(pos1["cu_x"] - pos0["cu_x"]),
        "resets_refused_diag": (p.diag or {}).get("resets_refused"),
        "trajectory_refused": any("trajectory refused (stopped)" in e for e in p.events()),
    }


def limits_seen(samples, names):
    """Per joint the largest |dp/dt| and |dv/dt| between consecutive samples (robot stamps)."""
    out = {n: {"speed": 0.0, "accel": 0.0} for n in names}
    for a, b in zip(samples, samples[1:]):
        dt = (b[1] - a[1]) * 1e-9
        if dt <= 0:
            continue
        for n in names:
            i = a[2].index(n)
            out[n]["speed"] = max(out[n]["speed"], abs(b[3][i] - a[3][i]) / dt, abs(b[4][i]))
            out[n]["accel"] = max(out[n]["accel"], abs(b[4][i] - a[4][i]) / dt)
    return out


def fresh(p):
    """Whatever state the robot is in: released, reset, released again, pressed."""
    p.latest()
    p.enable(False)
    time.sleep(0.05)
    p.empty("reset")
    time.sleep(0.05)
    if not arm(p):
        raise SystemExit(json.dumps({"error": "not enabled", "events": p.events()}))


def cmd_motion(p, a):
    fresh(p)
    pos, _ = p.latest()
    x0, mc0 = pos["cu_x"], pos["mc"]
    p.hold(0.3)
    with p.lock:
        first = len(p.joints)
    n_ev = len(p.events())
    case = a.case
    start = time.time()
    sent = []

    def keep(seconds):
        end = time.time() + seconds
        while time.time() < end:
            p.enable(True)
            time.sleep(0.02)

    if case == "far0":
        p.trajectory(["cu_x"], [(0.0, [x0 + 3.0], [0.0]), (1.0, [x0 + 3.0], [0.0])])
    elif case == "far05":
        p.trajectory(["cu_x"], [(0.5, [x0 + 3.0], [0.0])])
    elif case == "jump3m":
        p.trajectory(["cu_x"], [(0.001, [x0 + 3.0], [0.0])])
    elif case == "winch2m":
        p.trajectory(["mc"], [(0.01, [mc0 + 2.0], [0.0])])
    elif case == "finalvel":
        p.trajectory(["cu_x"], [(1.0, [x0 + 0.3], [1.0])])
    elif case == "replace":
        p.trajectory(["cu_x"], [(0.0, [x0], [0.0]), (2.0, [x0 + 0.6], [0.0])])
        keep(1.0)
        # Reverse at once, joined from where the robot is: back to the start
        # in 0.3 s (beyond the limits), then in 1.5 s (within them).
        p.trajectory(["cu_x"], [(0.3, [x0], [0.0])])
        keep(0.1)
        p.trajectory(["cu_x"], [(1.5, [x0], [0.0])])
    else:
        return {"error": f"unknown case {case}"}
    sent.append(case)
    keep(3.0 if case != "replace" else 2.5)
    with p.lock:
        samples = p.joints[first:]
    ev = p.events()[n_ev:]
    names = samples[0][2] if samples else []
    end_pos = dict(zip(samples[-1][2], samples[-1][3])) if samples else {}
    return {
        "case": case, "events": ev,
        "refused": [e for e in ev if e.startswith("trajectory refused")],
        "accepted": [e for e in ev if e.startswith("trajectory accepted")],
        "samples": len(samples), "seen": limits_seen(samples, names),
        "moved_m": {n: abs(end_pos.get(n, 0.0) - pos[n]) for n in ("cu_x", "mc")},
        "elapsed_s": time.time() - start,
    }


def cmd_stamped(p, a):
    fresh(p)
    pos, _ = p.latest()
    with p.lock:
        recent = p.joints[-20:]
    # Stamps against this peer's clock at receipt.
    skew_ms = max(abs(r[0] - r[1]) for r in recent) * 1e-6
    p.hold(0.3)
    mc0 = pos["mc"]
    now = time.time_ns()
    p.trajectory(["mc"], [(0.0, [mc0], [0.0]), (1.0, [mc0 + 0.05], [0.0])], stamp_ns=now)
    p.hold(1.6)
    pos1, _ = p.latest()
    n_ev = len(p.events())
    past = time.time_ns() - 10_000_000_000
    p.trajectory(["mc"], [(0.0, [pos1["mc"]], [0.0]), (1.0, [mc0], [0.0])], stamp_ns=past)
    p.hold(0.5)
    pos2, _ = p.latest()
    ev = p.events()
    return {
        "stamp_skew_ms": skew_ms, "mc_start": mc0, "mc_after_now": pos1["mc"], "mc_after_past": pos2["mc"],
        "refused_past": [e for e in ev[n_ev:] if "in_the_past" in e],
        "events": ev,
    }


def cmd_rate(p, a):
    p.latest()
    time.sleep(0.5)
    with p.lock:
        first = len(p.joints)
    t0 = time.time()
    time.sleep(a.seconds)
    with p.lock:
        got = p.joints[first:]
    elapsed = time.time() - t0
    stamps = [g[1] for g in got]
    periods = sorted((b - a) * 1e-6 for a, b in zip(stamps, stamps[1:]))
    recv = sorted((b[0] - a[0]) * 1e-6 for a, b in zip(got, got[1:]))
    pick = lambda v, q: v[min(len(v) - 1, int(round((len(v) - 1) * q)))] if v else None
    return {
        "samples": len(got), "seconds": elapsed, "hz": len(got) / elapsed,
        "stamp_hz": (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9) if len(stamps) > 1 else 0.0,
        "stamp_period_ms": {"min": pick(periods, 0), "p50": pick(periods, 0.5), "p99": pick(periods, 0.99), "max": pick(periods, 1)},
        "receipt_period_ms": {"p50": pick(recv, 0.5), "p99": pick(recv, 0.99), "max": pick(recv, 1)},
        "diagnostics": p.diag,
    }


def cmd_release(p, a):
    fresh(p)
    pos0, _ = p.latest()
    x0 = pos0["cu_x"]
    p.hold(0.3)
    p.empty("stop")
    p.hold(0.3)
    # Reset with enable still streamed: refused.
    p.empty("reset")
    p.hold(0.3)
    refused_held = p.wait_event("reset refused: release enable first", 0.5)
    # The client goes quiet (enable stale), resets, streams true again.
    time.sleep(0.4)
    n_ev = len(p.events())
    p.empty("reset")
    time.sleep(0.01)
    start = time.time()
    sent = False
    while time.time() - start < 1.5:
        p.enable(True)
        if not sent and time.time() - start > 0.5:
            p.trajectory(["cu_x"], [(1.0, [x0 + 0.1], [0.0])])
            sent = True
        time.sleep(0.02)
    held = p.events()[n_ev:]
    pos1, _ = p.latest()
    # An explicit release, then a press: it arms, and a move is carried out.
    p.enable(False)
    time.sleep(0.05)
    n_ev2 = len(p.events())
    p.hold(0.3)
    p.trajectory(["cu_x"], [(1.0, [x0 + 0.1], [0.0])])
    p.hold(1.5)
    pos2, _ = p.latest()
    return {
        "reset_refused_while_held": refused_held is not None,
        "events_while_streamed": held,
        "moved_while_streamed_m": abs(pos1["cu_x"] - x0),
        "events_after_press": p.events()[n_ev2:],
        "moved_after_press_m": abs(pos2["cu_x"] - x0),
    }


def cmd_malformed(p, a):
    p.latest()
    for topic in ("stop", "enable", "reset", "joint_trajectory", "ping"):
        for k in range(20):
            # Shorter than the 4-byte CDR header: undecodable as any type.
            p.put_raw(topic, [b"", b"\x00", b"\x00\x01\x00"][k % 3])
        time.sleep(0.02)
    time.sleep(1.5)
    # A second burst after the first second: reported again.
    for k in range(5):
        p.put_raw("stop", b"\x00\x01")
    time.sleep(1.5)
    ev = p.events()
    return {
        "undecodable_events": [e for e in ev if e.startswith("undecodable")],
        "diagnostics": {k: v for k, v in (p.diag or {}).items() if k.startswith("undecodable_")},
        "state": p.diag.get("state") if p.diag else None,
    }


def speed_falls_at(p, since_ns, joint):
    """The robot stamp of the first joint_states sample after `since_ns` whose |v| fell."""
    with p.lock:
        js = [j for j in p.joints if j[0] >= since_ns - 20_000_000]
    for a_, b in zip(js, js[1:]):
        i = b[2].index(joint)
        if b[1] >= since_ns and abs(b[4][i]) < abs(a_[4][i]) - 1e-9:
            return b[1]
    return None


def arm(p):
    """From idle (or awaiting a release): released, pressed, enabled."""
    p.enable(False)
    time.sleep(0.03)
    n = len(p.events())
    start = time.time()
    while time.time() - start < 2.0:
        p.enable(True)
        if any("→ enabled" in e for e in p.events()[n:]):
            return True
        time.sleep(0.02)
    return False


def cmd_latency(p, a):
    fresh(p)
    p.enable(False)
    time.sleep(0.05)
    pos, _ = p.latest()
    x0 = pos["cu_x"]
    out = {"stop_event_ms": [], "stop_decel_ms": [], "watchdog_event_ms": [], "watchdog_decel_ms": []}
    for trial in range(2 * a.trials):
        watchdog = trial % 2 == 1
        if not arm(p):
            return {"error": f"trial {trial}: not enabled", "events": p.events()[-10:]}
        # Up to 0.3 m/s at 1 m/s², 1 s at that speed, down again; cut at
        # 0.8 s, in the middle of the constant speed.
        p.trajectory(["cu_x"], [(0.3, [x0 + 0.045], [0.3]), (1.3, [x0 + 0.345], [0.3]), (1.6, [x0 + 0.39], [0.0])])
        p.hold(0.8)
        p.enable(True)
        if watchdog:
            sent = time.time_ns()
            needle = "→ tripped"
        else:
            p.empty("stop")
            sent = time.time_ns()
            needle = "→ stopped"
        ev_ns = None
        end = time.time() + 1.0
        while time.time() < end and ev_ns is None:
            with p.lock:
                for kind, t_ns, data in p.timeline:
                    if kind == "event" and needle in data and t_ns >= sent:
                        ev_ns = t_ns
                        break
            time.sleep(0.0005)
        time.sleep(0.1)
        fall = speed_falls_at(p, sent, "cu_x")
        key = "watchdog" if watchdog else "stop"
        if ev_ns is not None:
            out[f"{key}_event_ms"].append((ev_ns - sent) * 1e-6)
        if fall is not None:
            out[f"{key}_decel_ms"].append((fall - sent) * 1e-6)
        # Back to idle (a release; a reset clears a stop), then back to the start.
        p.enable(False)
        time.sleep(0.05)
        if not watchdog:
            p.empty("reset")
            time.sleep(0.05)
        if not arm(p):
            return {"error": f"trial {trial}: not re-enabled", "events": p.events()[-10:]}
        p.trajectory(["cu_x"], [(1.0, [x0], [0.0])])
        p.hold(1.1)
        p.enable(False)
        time.sleep(0.05)

    def stats(v):
        v = sorted(v)
        if not v:
            return None
        q = lambda f: v[min(len(v) - 1, int(round((len(v) - 1) * f)))]
        return {"n": len(v), "p50": q(0.5), "p99": q(0.99), "max": v[-1]}

    return {k: stats(v) for k, v in out.items()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["order", "motion", "stamped", "rate", "release", "malformed", "latency"])
    ap.add_argument("--connect", required=True)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--gap-ms", type=float, default=0.1)
    ap.add_argument("--case", default="far0")
    ap.add_argument("--seconds", type=float, default=3.0)
    a = ap.parse_args()
    p = Peer(a.connect)
    try:
        out = globals()[f"cmd_{a.mode}"](p, a)
    finally:
        p.close()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
