"""A ROS 2 peer on real DDS (Eclipse Cyclone DDS) that closes the grasp scene's fingers through
the node's /joint_commands and watches the box in the hand through /tf and /tf_static, then
reports one JSON line.

It waits for /joint_states, then publishes `--effort` on each of `--joints` every 50 ms (the
node drops a command older than its `command_timeout_s`, 0.5 s). From each /tf message it
notes the sim time the first finger has closed by 0.5 mm, composes the world poses of `--hand` and `--box` (every transform from its parent, the fixed
ones from /tf_static) and from sim time `--hold-from` to `--hold-to` tracks how far the box's
centre moves in the hand's frame.

Usage: python dds_grasp_peer.py --joints A B --effort X --hand FRAME --box FRAME
    --hold-from S --hold-to S [--timeout S]
"""

import argparse
import json
import os
import sys
import time

import numpy as np
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from ros_types import Header, JointState, TFMessage, Time


def rot(q):
    """The rotation matrix of a geometry_msgs Quaternion."""
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def world_pose(frame, tree):
    """(R, p) of `frame` in `world`, composed along its parents; None if a link is missing."""
    r, p = np.eye(3), np.zeros(3)
    seen = 0
    while frame != "world":
        if frame not in tree or seen > 100:
            return None
        parent, (rp, pp) = tree[frame]
        # x_parent = rp x_frame + pp: prepend.
        r, p = rp @ r, rp @ p + pp
        frame = parent
        seen += 1
    return r, p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--joints", nargs="+", required=True)
    ap.add_argument("--effort", type=float, required=True)
    ap.add_argument("--hand", required=True)
    ap.add_argument("--box", required=True)
    ap.add_argument("--hold-from", type=float, required=True)
    ap.add_argument("--hold-to", type=float, required=True)
    ap.add_argument("--timeout", type=float, default=60.0)
    a = ap.parse_args()
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0") or 0))
    qos = Qos(Policy.Reliability.Reliable(0), Policy.History.KeepLast(10))
    latched = Qos(
        Policy.Reliability.Reliable(0),
        Policy.Durability.TransientLocal,
        Policy.History.KeepLast(1),
    )
    states = DataReader(dp, Topic(dp, "rt/joint_states", JointState), qos=qos)
    commands = DataWriter(dp, Topic(dp, "rt/joint_commands", JointState), qos=qos)
    tf = DataReader(dp, Topic(dp, "rt/tf", TFMessage), qos=Qos(
        Policy.Reliability.Reliable(0), Policy.History.KeepLast(100)))
    tf_static = DataReader(dp, Topic(dp, "rt/tf_static", TFMessage), qos=latched)
    deadline = time.time() + a.timeout
    tree = {}

    def take(msg):
        for t in msg.transforms:
            tr = t.transform.translation
            tree[t.child_frame_id] = (
                t.header.frame_id,
                (rot(t.transform.rotation), np.array([tr.x, tr.y, tr.z])),
            )

    sim_t = None
    while sim_t is None:
        if time.time() > deadline:
            sys.exit("dds_grasp_peer: no /joint_states from the node")
        for s in states.take(N=100):
            sim_t = s.header.stamp.sec + s.header.stamp.nanosec * 1e-9
        time.sleep(0.01)
    opening = None
    out = {"closing_from": None, "box_z_start": None, "box_z_end": None,
           "slip_max": 0.0, "hold_samples": 0, "hold_span": 0.0}
    held = None
    last_cmd = 0.0
    while True:
        if time.time() > deadline:
            sys.exit(f"dds_grasp_peer: timed out at sim time {sim_t}: {out}")
        if time.time() - last_cmd >= 0.05:
            commands.write(JointState(Header(Time(0, 0), ""), list(a.joints), [], [],
                                      [a.effort] * len(a.joints)))
            last_cmd = time.time()
        for s in states.take(N=100):
            sim_t = s.header.stamp.sec + s.header.stamp.nanosec * 1e-9
            i = list(s.name).index(a.joints[0])
            if opening is None:
                opening = s.position[i]
            # The fingers move 0.5 mm: the command is in force (the effort reported is the
            # applied one, with the gravity compensation and the damper in it).
            if out["closing_from"] is None and s.position[i] < opening - 5e-4:
                out["closing_from"] = sim_t
        for m in tf_static.take(N=10):
            take(m)
        for m in tf.take(N=100):
            take(m)
            if not m.transforms:
                continue
            st = m.transforms[0].header.stamp
            t = st.sec + st.nanosec * 1e-9
            hand, box = world_pose(a.hand, tree), world_pose(a.box, tree)
            if hand is None or box is None:
                continue
            if out["box_z_start"] is None:
                out["box_z_start"] = box[1][2]
            out["box_z_end"] = box[1][2]
            if a.hold_from <= t <= a.hold_to:
                rel = hand[0].T @ (box[1] - hand[1])
                if held is None:
                    held = (t, rel)
                out["slip_max"] = max(out["slip_max"], float(np.linalg.norm(rel - held[1])))
                out["hold_samples"] += 1
                out["hold_span"] = t - held[0]
        if sim_t is not None and sim_t > a.hold_to:
            break
        time.sleep(0.005)
    print(json.dumps(out))


main()
