#!/usr/bin/env python3
"""An independent reader of acroboter's MCAP logs: the `mcap` package reads
the file (chunks, indexes, summary) and `mcap-ros2-support` decodes every
message's CDR with the `ros2msg` schemas the log carries, nothing of ours;
rosbags parses each schema too (`get_types_from_msg`, the headings taken as
written) and decodes every message again, to the same SU poses.

Usage: read_mcap.py FILE.mcap OUT.json

Writes, per topic, the count, the message type and the log times (first,
last, whether non-decreasing), and the decoded values the Rust test compares
against what it wrote: SU poses (t, x, y, z), joint states (names and
positions of the first and last), the frames of /tf (child names, the su
translation of the last), the events (level, name, msg), the plans (joint
names, point count) and the scene markers (namespaces). Exit 0 when every
message decoded; any failure is one line on stderr and exit 1.
"""

import json
import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.typesys import Stores, get_types_from_msg, get_typestore


def clean(x):
    """NaN (an effort not measured) as null: JSON has no NaN."""
    if isinstance(x, float) and math.isnan(x):
        return None
    if isinstance(x, list):
        return [clean(v) for v in x]
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    return x


def main() -> int:
    path, out = sys.argv[1], sys.argv[2]
    topics = {}
    stores = {}

    def rosbags_decode(schema, data):
        """The message decoded by rosbags from the schema's own text."""
        store = stores.get(schema.id)
        if store is None:
            store = get_typestore(Stores.EMPTY)
            store.register(get_types_from_msg(schema.data.decode(), schema.name))
            stores[schema.id] = store
        return store.deserialize_cdr(data, schema.name)

    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for schema, channel, message, msg in reader.iter_decoded_messages(log_time_order=True):
            t = topics.setdefault(
                channel.topic,
                {"type": schema.name, "encoding": schema.encoding, "count": 0, "times": [], "values": []},
            )
            t["count"] += 1
            t["times"].append(message.log_time)
            name = schema.name
            again = rosbags_decode(schema, message.data)
            if name == "geometry_msgs/msg/PoseStamped":
                p = msg.pose.position
                q = again.pose.position
                if (p.x, p.y, p.z) != (q.x, q.y, q.z):
                    raise ValueError(f"{channel.topic}: rosbags decodes ({q.x}, {q.y}, {q.z}), mcap-ros2-support ({p.x}, {p.y}, {p.z})")
                t["values"].append([msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, p.x, p.y, p.z])
            elif name == "sensor_msgs/msg/JointState":
                t["values"].append({"name": list(msg.name), "position": list(msg.position), "effort": list(msg.effort)})
            elif name == "tf2_msgs/msg/TFMessage":
                t["values"].append(
                    {
                        x.child_frame_id: [x.header.frame_id, x.transform.translation.x, x.transform.translation.y, x.transform.translation.z, x.transform.rotation.w]
                        for x in msg.transforms
                    }
                )
            elif name == "rcl_interfaces/msg/Log":
                t["values"].append([msg.level, msg.name, msg.msg])
            elif name == "trajectory_msgs/msg/JointTrajectory":
                t["values"].append({"joint_names": list(msg.joint_names), "points": len(msg.points)})
            elif name == "visualization_msgs/msg/MarkerArray":
                t["values"].append([[m.ns, m.id, m.type, len(m.points)] for m in msg.markers])
    result = {"channels": len(summary.channels) if summary else 0, "metadata": metadata, "topics": {}}
    for topic, t in topics.items():
        times = t.pop("times")
        t["first_ns"], t["last_ns"] = times[0], times[-1]
        t["monotonic"] = all(b >= a for a, b in zip(times, times[1:]))
        if t["type"] == "sensor_msgs/msg/JointState":
            t["values"] = [t["values"][0], t["values"][-1]]
        elif t["type"] == "tf2_msgs/msg/TFMessage":
            t["values"] = [t["values"][-1]]
        result["topics"][topic] = t
    with open(out, "w") as f:
        json.dump(clean(result), f, allow_nan=False)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as e:  # one line, for the Rust test to show
        print(f"read_mcap.py: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(1)
