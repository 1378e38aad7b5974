"""MuJoCo's mj_step on the same robot scene as `soft_skin bench step --scene FILE --mujoco`.

Reads the soft_skin scene file (TOML): the first body's URDF, q0, torques, joint hold gains,
gravity compensation and the box/sphere obstacles; builds the MuJoCo model from the same URDF
(collision geometry only: visuals discarded), steps it with the same dt and torques, and prints
one line `mj_step_ns=<median> ncon=<mean contacts> warmup_s=<s> steps=<n>`.

Usage: python mujoco_step.py SCENE.toml [--warmup S] [--steps N]
"""

import argparse
import math
import pathlib
import statistics
import sys
import time
import tomllib
import xml.etree.ElementTree as ET

import mujoco
import numpy as np


def model_from_scene(scene_path):
    scene = tomllib.loads(pathlib.Path(scene_path).read_text())
    body = scene["body"][0]
    if body.get("floating", False):
        sys.exit("mujoco_step.py: a floating first body is not supported")
    urdf = (pathlib.Path(scene_path).parent / body["urdf"]).resolve()
    root = ET.parse(urdf).getroot()
    for link in root.iter("link"):
        for v in link.findall("visual"):
            link.remove(v)
        # Named geoms (MuJoCo warns about every unnamed one).
        for i, c in enumerate(link.findall("collision")):
            c.set("name", f"{link.get('name')}_collision_{i}")
    # MuJoCo's URDF compiler: keep every link (no static fusing) so joint names match.
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", discardvisual="true", fusestatic="false", balanceinertia="true")
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    spec.option.timestep = scene["dt"]
    spec.option.gravity = scene.get("gravity", [0, 0, -9.81])
    if body.get("gravity_compensation", False):
        for b in spec.bodies:
            b.gravcomp = 1.0
    for o in scene.get("obstacle", []):
        kind = o["type"]
        pos = o.get("position", [0, 0, 0])
        if kind == "box":
            size = [s / 2 for s in o["size"]]
            spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=size, pos=pos)
        elif kind == "sphere":
            spec.worldbody.add_geom(
                type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[o["radius"], 0, 0], pos=pos
            )
        elif kind == "plane":
            spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1], pos=pos)
        else:
            sys.exit(f"mujoco_step.py: obstacle type '{kind}' is not supported here")
    m = spec.compile()
    return scene, body, m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("--warmup", type=float, default=0.5)
    ap.add_argument("--steps", type=int, default=2000)
    a = ap.parse_args()
    scene, body, m = model_from_scene(a.scene)
    d = mujoco.MjData(m)
    qadr, dadr = {}, {}
    for j in range(m.njnt):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)
        qadr[name] = m.jnt_qposadr[j]
        dadr[name] = m.jnt_dofadr[j]
    for name, x in body.get("q0", {}).items():
        d.qpos[qadr[name]] = x
    for name, x in body.get("v0", {}).items():
        d.qvel[dadr[name]] = x
    q_ref = d.qpos.copy()
    tau = np.zeros(m.nv)
    for name, x in body.get("torque", {}).items():
        tau[dadr[name]] = x
    kp, kd = np.zeros(m.nv), np.zeros(m.nv)
    for name, x in body.get("hold_stiffness", {}).items():
        kp[dadr[name]] = x
    for name, x in body.get("hold_damping", {}).items():
        kd[dadr[name]] = x
    held = [(qadr[n], dadr[n]) for n in qadr]

    def control():
        f = tau.copy()
        for iq, iv in held:
            f[iv] += kp[iv] * (q_ref[iq] - d.qpos[iq]) - kd[iv] * d.qvel[iv]
        d.qfrc_applied[:] = f

    for _ in range(int(round(a.warmup / m.opt.timestep))):
        control()
        mujoco.mj_step(m, d)
    times, ncon = [], 0
    for _ in range(a.steps):
        control()
        t0 = time.perf_counter_ns()
        mujoco.mj_step(m, d)
        times.append(time.perf_counter_ns() - t0)
        ncon += d.ncon
    if not all(math.isfinite(x) for x in d.qpos):
        sys.exit("mujoco_step.py: MuJoCo diverged")
    print(
        f"mj_step_ns={statistics.median(times):.0f} ncon={ncon / a.steps:.1f} "
        f"warmup_s={a.warmup} steps={a.steps} mujoco={mujoco.__version__}"
    )


if __name__ == "__main__":
    main()
