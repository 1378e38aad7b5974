"""A ROS 2 parameter client on real DDS (Eclipse Cyclone DDS), as `ros2 param list/get/set`
talks to a node: rcl_interfaces services over `rq/<node>/<service>Request` and
`rr/<node>/<service>Reply`. It lists, gets and sets the node's parameters, then watches
/joint_states, and reports one JSON line.

Usage: python dds_param_peer.py [--node soft_skin] [--joint NAME] [--timeout S]
"""

import argparse
import json
import os
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from ros_types import *  # noqa: F401,F403 (the ROS 2 types, with their DDS names)


def value(v):
    """A ParameterValue from a Python value (float → DOUBLE, int → INTEGER, ...)."""
    p = ParameterValue(0, False, 0, 0.0, "", [], [], [], [], [])
    if isinstance(v, bool):
        p.type, p.bool_value = 1, v
    elif isinstance(v, int):
        p.type, p.integer_value = 2, v
    elif isinstance(v, float):
        p.type, p.double_value = 3, v
    elif isinstance(v, str):
        p.type, p.string_value = 4, v
    elif isinstance(v, list):
        p.type, p.double_array_value = 8, [float(x) for x in v]
    return p


def plain(p):
    return {
        1: lambda: p.bool_value,
        2: lambda: p.integer_value,
        3: lambda: p.double_value,
        4: lambda: p.string_value,
        8: lambda: list(p.double_array_value),
    }.get(p.type, lambda: None)()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", default="soft_skin")
    ap.add_argument("--joint", default="joint1")
    ap.add_argument("--timeout", type=float, default=30.0)
    a = ap.parse_args()
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0") or 0))
    qos = Qos(Policy.Reliability.Reliable(0), Policy.History.KeepLast(10))
    deadline = time.time() + a.timeout

    def service(name, req_t, resp_t):
        w = DataWriter(dp, Topic(dp, f"rq/{a.node}/{name}Request", req_t), qos=qos)
        r = DataReader(dp, Topic(dp, f"rr/{a.node}/{name}Reply", resp_t), qos=qos)

        def call(req):
            # Re-sent until answered: a request sent before the match is lost (volatile).
            while time.time() < deadline:
                w.write(req)
                t = time.time()
                while time.time() - t < 0.5:
                    got = r.take(N=1)
                    if got:
                        return got[0]
                    time.sleep(0.01)
            sys.exit(f"dds_param_peer: no reply from {name}")

        return call

    list_p = service("list_parameters", ListRequest, ListResponse)
    get_p = service("get_parameters", GetRequest, GetResponse)
    set_p = service("set_parameters", SetRequest, SetResponse)
    states = DataReader(dp, Topic(dp, "rt/joint_states", JointState), qos=qos)
    while not states.take(N=10):
        if time.time() > deadline:
            sys.exit("dds_param_peer: no /joint_states")
        time.sleep(0.01)

    out = {}
    out["list"] = sorted(list_p(ListRequest([], 0)).result.names)
    names = ["rate_hz", "publish_rate_hz", "gravity", "use_sim_time", "realtime_factor"]
    got = get_p(GetRequest(names)).values
    out["get"] = {n: plain(v) for n, v in zip(names, got)}
    tries = [
        ("rate_hz", -5.0),
        ("rate_hz", 500),
        ("record_path", "/tmp/elsewhere.mcap"),
        ("no_such_parameter", 1.0),
        ("gravity", [9.81, 0.0, 0.0]),
        ("publish_rate_hz", 50.0),
    ]
    res = set_p(SetRequest([Parameter(n, value(v)) for n, v in tries])).results
    out["set"] = [
        {"name": n, "value": v, "ok": r.successful, "reason": r.reason}
        for (n, v), r in zip(tries, res)
    ]
    got = get_p(GetRequest(["gravity", "publish_rate_hz", "rate_hz"])).values
    out["after"] = {n: plain(v) for n, v in zip(["gravity", "publish_rate_hz", "rate_hz"], got)}

    # Sideways gravity swings the pendulum towards +x (joint1 negative); states at 50 Hz.
    time.sleep(0.2)
    states.take(N=1000)
    seen = []
    t = time.time()
    while time.time() - t < 1.0:
        for s in states.take(N=1000):
            seen.append((s.header.stamp.sec + s.header.stamp.nanosec * 1e-9,
                         s.position[list(s.name).index(a.joint)]))
        time.sleep(0.01)
    if len(seen) < 3:
        sys.exit(f"dds_param_peer: only {len(seen)} joint states after the change")
    gaps = sorted(b[0] - a[0] for a, b in zip(seen, seen[1:]))
    out["states"] = {
        "count": len(seen),
        "median_gap": gaps[len(gaps) // 2],
        "first": seen[0][1],
        "last": seen[-1][1],
    }
    print(json.dumps(out))


main()
