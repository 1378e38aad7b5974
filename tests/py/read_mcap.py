"""Reads an MCAP recording with two independent readers (rosbags' AnyReader and mcap +
mcap-ros2-support) and prints what they decoded as one JSON object:
{"profile", "channels": {topic: {type, encoding, schema_encoding, qos, count}},
 "rosbags": {topic: [decoded messages as dicts, in log order]}, "mcap_ros2_count": n,
 "agree": whether both readers decoded the same values}.

Usage: python read_mcap.py FILE.mcap [--stream]   (--stream: read without the summary, as after
a crash, and print what stream() returns)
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


def stream(path):
    """Reads a recording cut short, as after a crash. The independent reader (mcap's
    StreamReader, no summary) counts the messages and chunks it can decode before it stops; the
    record framing (opcode u8, length u64 LE, body) is walked here to find what a completed
    record is and what the tail left unfinished is."""
    import struct
    from mcap.stream_reader import StreamReader
    from mcap.records import Chunk, Message

    out = {"stream_count": 0, "stream_chunks": 0, "topics": {}}
    channels = {}
    try:
        with open(path, "rb") as f:
            for rec in StreamReader(f, skip_magic=False).records:
                if isinstance(rec, Message):
                    out["stream_count"] += 1
                    topic = channels.get(rec.channel_id, str(rec.channel_id))
                    out["topics"][topic] = out["topics"].get(topic, 0) + 1
                elif hasattr(rec, "topic") and hasattr(rec, "id"):
                    channels[rec.id] = rec.topic
    except Exception as e:  # the cut-off tail
        out["stream_error"] = f"{type(e).__name__}: {e}"
    try:
        with open(path, "rb") as f:
            for rec in StreamReader(f, skip_magic=False, emit_chunks=True).records:
                out["stream_chunks"] += isinstance(rec, Chunk)
    except Exception:
        pass
    data = open(path, "rb").read()
    pos, complete_chunks, tail = 8, 0, None
    while pos < len(data):
        if pos + 9 > len(data):
            tail = {"offset": pos, "opcode": data[pos], "why": "header cut off"}
            break
        op, length = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
        if length == 2**64 - 1 or pos + 9 + length > len(data):
            why = "length not written" if length == 2**64 - 1 else "body cut off"
            tail = {"offset": pos, "opcode": op, "why": why}
            break
        complete_chunks += op == 0x06
        pos += 9 + length
    out["file_bytes"] = len(data)
    out["complete_chunks"] = complete_chunks
    out["tail"] = tail
    return out


def main():
    path = sys.argv[1]
    from mcap.reader import make_reader
    from mcap.stream_reader import StreamReader
    from mcap.records import Message

    if "--stream" in sys.argv:
        print(json.dumps(stream(path)))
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
