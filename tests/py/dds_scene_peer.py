"""A ROS 2 peer on real DDS (Eclipse Cyclone DDS) that exercises the node's whole interface with
ROS 2's DDS names (`rt/<topic>`, `pkg::msg::dds_::Type_`), and reports one JSON line:

1. the QoS of the node's writers, as DDS discovery shows them (DCPSPublication);
2. garbage and truncated payloads on /joint_commands (from a second participant whose type has
   the same name but another layout): the node must warn and keep running;
3. a box added on /collision_object in link `--link`'s frame, pressing into its flesh: the
   links and objects named in /contacts, and the net force;
4. /tf (every transform once) and one /skin MarkerArray, summarised;
5. a MOVE of the box far away: /contacts empties;
6. a torque on `--joint` after all that: the joint moves (the node still works).

Usage: python dds_scene_peer.py --link NAME --at X Y Z --box SX SY SZ --joint NAME [--timeout S]
"""

import argparse
import json
import os
import sys
import time

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from ros_types import *  # noqa: F401,F403 (the ROS 2 types, with their DDS names)


def identity(x=0.0, y=0.0, z=0.0):
    return Pose(Point(x, y, z), Quaternion(0.0, 0.0, 0.0, 1.0))


def box_object(frame, op, at, size, pose=None):
    empty = []
    return CollisionObject(
        Header(Time(0, 0), frame),
        pose or identity(),
        "probe",
        ObjectType("", ""),
        [SolidPrimitive(1, list(size), Polygon([]))] if op == 0 else empty,
        [identity(*at)] if op == 0 else empty,
        [], [], [], [], [], [],
        op,
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--link", required=True)
    ap.add_argument("--at", type=float, nargs=3, required=True)
    ap.add_argument("--box", type=float, nargs=3, required=True)
    ap.add_argument("--joint", required=True)
    ap.add_argument("--timeout", type=float, default=30.0)
    a = ap.parse_args()
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    qos = Qos(Policy.Reliability.Reliable(0), Policy.History.KeepLast(10))
    dp = DomainParticipant(domain)
    pubs = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)
    states = DataReader(dp, Topic(dp, "rt/joint_states", JointState), qos=qos)
    tf = DataReader(
        dp, Topic(dp, "rt/tf", TFMessage),
        qos=Qos(Policy.Reliability.Reliable(0), Policy.History.KeepLast(100)),
    )
    contacts = DataReader(dp, Topic(dp, "rt/contacts", ContactArray), qos=qos)
    skin = DataReader(dp, Topic(dp, "rt/skin", MarkerArray), qos=qos)
    objects = DataWriter(dp, Topic(dp, "rt/collision_object", CollisionObject), qos=qos)
    commands = DataWriter(dp, Topic(dp, "rt/joint_commands", JointState), qos=qos)
    # The bad publishers live in their own participant (one participant, one type per topic).
    bad = DomainParticipant(domain)
    garbage = DataWriter(bad, Topic(bad, "rt/joint_commands", GarbageJointState), qos=qos)
    truncated = DataWriter(bad, Topic(bad, "rt/joint_commands", TruncatedJointState), qos=qos)
    deadline = time.time() + a.timeout
    out = {}

    def wait(what, cond):
        while True:
            got = cond()
            if got is not None:
                return got
            if time.time() > deadline:
                sys.exit(f"dds_scene_peer: timed out waiting for {what}; so far: {json.dumps(out)}")
            time.sleep(0.01)

    def last(reader):
        got = None
        for s in reader.take(N=1000):
            got = s
        return got

    first = wait("/joint_states", lambda: last(states))
    i = list(first.name).index(a.joint)
    # Let every endpoint match (volatile topics drop what is sent before).
    time.sleep(1.0)

    # 1. QoS of the node's writers as discovery reports them.
    seen = {}
    # (History is not part of DDS discovery data: depth cannot be seen from here.)
    for p in pubs.take(N=1000):
        if not p.topic_name.startswith("rt/") or p.participant_key == dp.guid:
            continue
        q = p.qos.asdict()
        seen[p.topic_name[len("rt/"):]] = {
            "type": p.type_name,
            "reliability": q.get("Reliability", {}).get("kind"),
            "durability": q.get("Durability", {}).get("kind"),
        }
    out["qos"] = seen

    # 2. Bad payloads.
    for k in range(3):
        garbage.write(GarbageJointState(list(range(7 + k))))
        truncated.write(TruncatedJointState(12345))
    time.sleep(0.3)

    # 3. The probe on the link: contacts on that link.
    objects.write(box_object(a.link, 0, a.at, a.box))

    def touching():
        # The first message whose contacts push: the probe may push the link away at once, and
        # a contact can carry no force at an instant (its spring's damping cancelling its
        # compression as the link swings away), which says nothing about the direction.
        for m in contacts.take(N=1000):
            if m.contacts and any(c.force.x or c.force.y or c.force.z for c in m.contacts):
                return m
        return None

    m = wait("contacts with the probe", touching)
    out["contacts"] = {
        "n": len(m.contacts),
        "links": sorted({c.link for c in m.contacts}),
        "others": sorted({c.other_body for c in m.contacts}),
        "force": [sum(c.force.x for c in m.contacts), sum(c.force.y for c in m.contacts),
                  sum(c.force.z for c in m.contacts)],
        "frame": m.header.frame_id,
    }

    # 4. /tf and /skin.
    t = wait("/tf", lambda: last(tf))
    out["tf"] = {
        tr.child_frame_id: {
            "parent": tr.header.frame_id,
            "translation": [tr.transform.translation.x, tr.transform.translation.y,
                            tr.transform.translation.z],
        }
        for tr in t.transforms
    }
    s = wait("/skin", lambda: last(skin))
    out["skin"] = [
        {"ns": mk.ns, "frame": mk.header.frame_id, "type": mk.type, "points": len(mk.points)}
        for mk in s.markers
    ]

    # 5. MOVE the probe far away: no more contacts.
    objects.write(box_object("world", 3, a.at, a.box, pose=identity(5.0, 5.0, 5.0)))

    def clear():
        m = last(contacts)
        return m if m is not None and not m.contacts else None

    wait("/contacts to empty after the MOVE", clear)
    out["moved_away"] = True

    # 6. The node still obeys commands.
    before = last(states) or first
    t0 = time.time()
    latest = before
    while time.time() - t0 < 0.6:
        commands.write(JointState(Header(Time(0, 0), ""), [a.joint], [], [], [2.0]))
        time.sleep(0.1)
        latest = last(states) or latest
    out["command"] = {
        "before": before.position[i],
        "after": latest.position[i],
        "effort_seen": latest.effort[i],
    }
    print(json.dumps(out))


main()
