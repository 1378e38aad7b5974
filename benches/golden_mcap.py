"""A recording as per-topic digests, for the golden check (benches/golden.sh): one line a topic
with its schema and message count, then one line a message, `topic log_time sha256(data)`, in
log-time order within the topic. Read with mcap's own reader (independent of soft_skin)."""

import hashlib
import sys

from mcap.reader import make_reader


def main():
    topics = {}
    with open(sys.argv[1], "rb") as f:
        for schema, channel, msg in make_reader(f).iter_messages(log_time_order=False):
            key = channel.topic
            entry = topics.setdefault(key, {"schema": schema.name if schema else "", "msgs": []})
            entry["msgs"].append((msg.log_time, msg.publish_time, hashlib.sha256(msg.data).hexdigest()))
    for topic in sorted(topics):
        e = topics[topic]
        print(f"# {topic} {e['schema']} {len(e['msgs'])}")
        for log, pub, h in sorted(e["msgs"]):
            print(f"{topic} {log} {pub} {h}")


if __name__ == "__main__":
    main()
