"""Compares two golden output folders (benches/golden.sh): CSVs, MCAPs and other files byte for
byte, JSON summaries less wall_s and realtime_factor, node digests per message (/skin where
both drew the same time). Prints one line per file and `N passed, N failed`; exit 1 on any
difference."""

import json
import sys
from pathlib import Path

# Wall-clock figures (simulate --summary, coat --json): they differ between two runs of one build.
TIMING = {"wall_s", "realtime_factor", "coating_s"}


def summary(p):
    j = json.loads(p.read_text())
    if isinstance(j, dict):
        for k in TIMING:
            j.pop(k, None)
    return j


# CPU-time columns of the sweeps' CSVs, and the Pareto flags that follow from them.
CPU_COLUMNS = {"cpu_s_per_sim_s", "ns_per_spring_step", "cpu_s", "step_ns", "pareto"}


def sweep_csv(p):
    import csv
    rows = list(csv.DictReader(p.open()))
    return [{k: v for k, v in r.items() if k not in CPU_COLUMNS} for r in rows]


def digest(p):
    """topic -> {log_time: line}; the /skin lines only where present."""
    out = {}
    for line in p.read_text().splitlines():
        if line.startswith("#"):
            continue
        topic, log, pub, h = line.split()
        out.setdefault(topic, {})[log] = (pub, h)
    return out


def compare(a, b):
    if a.suffix == ".json" and a.name not in ("cmds.json", "push_cmds.json"):
        try:
            ja = summary(a)
        except json.JSONDecodeError:
            return a.read_bytes() == b.read_bytes(), "bytes"
        return ja == summary(b), "json less timing"
    if a.suffix == ".digest":
        da, db = digest(a), digest(b)
        if set(da) != set(db):
            return False, f"topics {sorted(da)} vs {sorted(db)}"
        for t in da:
            if t == "/skin":
                common = set(da[t]) & set(db[t])
                if not common or any(da[t][k] != db[t][k] for k in common):
                    return False, f"/skin: {len(common)} common times differ"
            elif da[t] != db[t]:
                n = sum(1 for k in set(da[t]) | set(db[t]) if da[t].get(k) != db[t].get(k))
                return False, f"{t}: {n} messages differ"
        return True, "per message"
    if a.suffix == ".csv" and a.name.startswith(("chart_", "stability_", "scaling")):
        return sweep_csv(a) == sweep_csv(b), "less CPU columns"
    if a.suffix == ".stdout":
        return True, "not compared (wall time)"
    return a.read_bytes() == b.read_bytes(), "bytes"


def main():
    base, head = Path(sys.argv[1]), Path(sys.argv[2])
    names = sorted({p.name for p in base.iterdir()} | {p.name for p in head.iterdir()} - {"done"})
    passed = failed = 0
    for n in names:
        if n == "done":
            continue
        a, b = base / n, head / n
        if not a.exists() or not b.exists():
            ok, how = False, "missing in " + ("base" if not a.exists() else "work tree")
        else:
            ok, how = compare(a, b)
        print(f"{'same' if ok else 'DIFFERS'}  {n}  ({how})")
        passed += ok
        failed += not ok
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
