"""The physics step's cost, one build against another, in one run.

    python benches/speed_vs.py OLD_BIN NEW_BIN [REPEATS [SCENES]]
        `simulate --scene` of the bundled scenes (1 s each) by each binary in turn, REPEATS
        rounds (default 5); per scene the least CPU seconds of each and their ratio (new / old).
    python benches/speed_vs.py --instructions OLD_BIN NEW_BIN
        the instructions each executes (valgrind's callgrind, deterministic: the measure to trust
        on a shared, noisy machine) over a short run of four scenes, and their ratio.
SCENES: a comma list of names under urdf/ (without .scene.toml)."""

import os
import resource
import subprocess
import sys

SCENES = ["block_drop", "blocks_collide", "bowling", "octopus", "panda_box", "panda_push"]
# Short runs for the instruction count (callgrind runs ~50x slower).
SHORT = [("bowling", 0.3), ("octopus", 0.2), ("panda_push", 0.5), ("block_drop", 1.0)]


def cpu(binary, scene, duration=1.0):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([binary, "simulate", "--scene", f"urdf/{scene}.scene.toml", "--duration",
                    str(duration)], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def instructions(binary, scene, duration):
    out = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                          binary, "simulate", "--scene", f"urdf/{scene}.scene.toml", "--duration",
                          str(duration)], check=True, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True).stderr
    line = next(l for l in out.splitlines() if "Collected" in l)
    return int(line.split()[-1])


def main():
    os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    if sys.argv[1] == "--instructions":
        old, new = sys.argv[2], sys.argv[3]
        to, tn = 0, 0
        for s, d in SHORT:
            a, b = instructions(old, s, d), instructions(new, s, d)
            to, tn = to + a, tn + b
            print(f"{s} ({d} s): old {a:.4e}, new {b:.4e} instructions, ratio {b / a:.4f}")
        print(f"all: ratio {tn / to:.4f}")
        return
    old, new = sys.argv[1], sys.argv[2]
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    scenes = sys.argv[4].split(",") if len(sys.argv) > 4 else SCENES
    total_old = total_new = 0.0
    for s in scenes:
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
