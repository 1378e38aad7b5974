"""A ROS 2 peer on real DDS (Eclipse Cyclone DDS, the `cyclonedds` package), speaking ROS 2's
DDS names (`rt/<topic>`, `pkg::msg::dds_::Type_`): it waits for /joint_states from the node,
then publishes a torque on one joint on /joint_commands, and reports, as one JSON line, the
joint's position before the command and after `--after` seconds of it.

Usage: python dds_peer.py --joint NAME --effort X [--after S] [--timeout S]
Discovery on a loopback without multicast: run with
CYCLONEDDS_URI='<Discovery><ParticipantIndex>auto</ParticipantIndex></Discovery>'.
"""

import argparse
import json
import sys
import time

from cyclonedds.core import Qos, Policy
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from ros_types import Header, JointState, Time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--joint", required=True)
    ap.add_argument("--effort", type=float, required=True)
    ap.add_argument("--after", type=float, default=0.5)
    ap.add_argument("--timeout", type=float, default=20.0)
    a = ap.parse_args()
    qos = Qos(Policy.Reliability.Reliable(0), Policy.History.KeepLast(10))
    import os
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0") or 0))
    states = DataReader(dp, Topic(dp, "rt/joint_states", JointState), qos=qos)
    commands = DataWriter(dp, Topic(dp, "rt/joint_commands", JointState), qos=qos)
    deadline = time.time() + a.timeout

    def latest():
        got = None
        for s in states.take(N=100):
            got = s
        return got

    first = None
    while first is None:
        if time.time() > deadline:
            sys.exit("dds_peer: no /joint_states from the node")
        first = latest()
        time.sleep(0.01)
    i = list(first.name).index(a.joint)
    before = first.position[i]
    # Wait for the node to see our writer, then command (again every 0.1 s: commands time out).
    t_start = None
    last = first
    while True:
        if time.time() > deadline:
            sys.exit("dds_peer: timed out")
        cmd = JointState(Header(Time(0, 0), ""), [a.joint], [], [], [a.effort])
        commands.write(cmd)
        if t_start is None:
            t_start = time.time()
        time.sleep(0.1)
        s = latest()
        if s is not None:
            last = s
        if time.time() - t_start >= a.after:
            break
    print(json.dumps({
        "before": before,
        "after": last.position[i],
        "effort_seen": last.effort[i],
        "names": list(last.name),
        "stamp": last.header.stamp.sec + last.header.stamp.nanosec * 1e-9,
    }))


main()
