"""The physics step's cost, one build against another, in one run: `simulate --scene` of the
bundled scenes by each binary in turn, REPEATS rounds; prints per scene the least CPU seconds of
each and their ratio (new / old). Usage: python benches/speed_vs.py OLD_BIN NEW_BIN [REPEATS]"""

import os
import resource
import subprocess
import sys

SCENES = sys.argv[4].split(",") if len(sys.argv) > 4 else ["block_drop", "blocks_collide", "bowling", "octopus", "panda_box", "panda_push"]


def cpu(binary, scene):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([binary, "simulate", "--scene", f"urdf/{scene}.scene.toml", "--duration", "1"],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    old, new = sys.argv[1], sys.argv[2]
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    os.chdir(os.path.join(os.path.dirname(__file__), ".."))
    total_old = total_new = 0.0
    for s in SCENES:
        a, b = [], []
        for _ in range(repeats):
            a.append(cpu(old, s))
            b.append(cpu(new, s))
        total_old += min(a)
        total_new += min(b)
        print(f"{s}: old {min(a):.3f} s, new {min(b):.3f} s, ratio {min(b) / min(a):.3f}")
    print(f"all: old {total_old:.3f} s, new {total_new:.3f} s, ratio {total_new / total_old:.3f}")


if __name__ == "__main__":
    main()
