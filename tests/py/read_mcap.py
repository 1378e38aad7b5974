"""Reads an MCAP recording with two independent readers (rosbags' AnyReader and mcap +
mcap-ros2-support) and prints what they decoded as one JSON object:
{"profile", "channels": {topic: {type, encoding, schema_encoding, qos, count}},
 "rosbags": {topic: [decoded messages as dicts, in log order]}, "mcap_ros2_count": n,
 "agree": whether both readers decoded the same values}.

Usage: python read_mcap.py FILE.mcap [--stream]   (--stream: read without the summary, as after
a crash, and print only {"stream_count": n})
"""

import json
import sys
from pathlib import Path


def todict(m):
    if isinstance(m, float) and m != m:
        return None  # NaN: JSON has none
    if isinstance(m, (int, float, str, bool)) or m is None:
        return m
    if hasattr(m, "tolist"):
        return todict(m.tolist())
    if isinstance(m, (list, tuple)):
        return [todict(x) for x in m]
    if hasattr(m, "__slots__") or hasattr(m, "__dataclass_fields__") or hasattr(m, "__dict__"):
        names = getattr(m, "__dataclass_fields__", None) or getattr(m, "__slots__", None) or vars(m)
        return {k: todict(getattr(m, k)) for k in names if not k.startswith("_") and k != "__msgtype__"}
    return str(m)


def main():
    path = sys.argv[1]
    from mcap.reader import make_reader
    from mcap.stream_reader import StreamReader
    from mcap.records import Message

    if "--stream" in sys.argv:
        n = 0
        try:
            with open(path, "rb") as f:
                for rec in StreamReader(f, skip_magic=False).records:
                    if isinstance(rec, Message):
                        n += 1
        except Exception as e:  # the cut-off tail
            print(f"stream stopped: {type(e).__name__}: {e}", file=sys.stderr)
        print(json.dumps({"stream_count": n}))
        return

    from rosbags.highlevel import AnyReader
    from mcap_ros2.decoder import DecoderFactory

    out = {"channels": {}, "rosbags": {}}
    with open(path, "rb") as f:
        rd = make_reader(f, decoder_factories=[DecoderFactory()])
        out["profile"] = rd.get_header().profile
        summary = rd.get_summary()
        for cid, ch in summary.channels.items():
            sc = summary.schemas[ch.schema_id]
            out["channels"][ch.topic] = {
                "type": sc.name,
                "schema_encoding": sc.encoding,
                "encoding": ch.message_encoding,
                "qos": ch.metadata.get("offered_qos_profiles", ""),
                "count": summary.statistics.channel_message_counts.get(cid, 0),
            }
        mcap_values = {}
        for schema, channel, message, decoded in rd.iter_decoded_messages():
            mcap_values.setdefault(channel.topic, []).append(todict(decoded))
    with AnyReader([Path(path)]) as r:
        for con, t, raw in r.messages():
            m = r.deserialize(raw, con.msgtype)
            out["rosbags"].setdefault(con.topic, []).append({"log_time": t, "msg": todict(m)})
    out["mcap_ros2_count"] = sum(len(v) for v in mcap_values.values())
    # Both readers' values, field by field, for the joint states and the contacts.
    agree = True
    for topic in ("/joint_states", "/contacts"):
        a = [x["msg"] for x in out["rosbags"].get(topic, [])]
        b = mcap_values.get(topic, [])
        if len(a) != len(b):
            agree = False
            continue
        for x, y in zip(a, b):
            if topic == "/joint_states":
                agree &= x["position"] == list(y["position"]) and x["name"] == list(y["name"])
            else:
                agree &= [c["depth"] for c in x["contacts"]] == [c["depth"] for c in y["contacts"]]
    out["agree"] = bool(agree)
    print(json.dumps(out))


main()
