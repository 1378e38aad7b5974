"""MuJoCo on `soft_skin bench slope`'s case (issue 16's peer chart): a 0.5 kg brick
(0.1 x 0.06 x 0.04 m) resting flat on a plane tilted 20 deg, friction 0.8 on both (well inside the
cone: tan 20 deg = 0.36). Prints CSV rows `engine,dt_s,cpu_s_per_sim_s,creep_m`: how far the brick
moves downhill between t = 0.5 s and 2 s (the ideal is 0), and MuJoCo's CPU per simulated second,
per step size and friction cone.

Matching (written down in docs/benchmarks.md): the same mass, box, tilt and friction (MuJoCo's
geom friction, sliding part; a contact takes the larger of its two geoms', as soft_skin does);
MuJoCo's default soft contact (solref 0.02 1, solimp 0.9 0.95 0.001), its box-plane contact
(4 corner points); gravity tilted instead of the plane (the same physics). The brick starts
1 mm above the plane, at rest.

Usage: python tests/py/peer_slope.py [--dt 2e-3,1e-3,5e-4,2.5e-4]
"""

import argparse
import math
import time

import mujoco

XML = """
<mujoco>
  <option timestep="{dt}" gravity="{gx} 0 {gz}" cone="{cone}" integrator="Euler"/>
  <worldbody>
    <geom name="plane" type="plane" size="5 5 0.1" friction="0.8 0.005 0.0001"/>
    <body name="brick" pos="0 0 {z0}">
      <freejoint/>
      <geom type="box" size="0.05 0.03 0.02" mass="0.5" friction="0.8 0.005 0.0001"/>
    </body>
  </worldbody>
</mujoco>
"""


def creep(dt, cone, tilt_deg=20.0):
    t = math.radians(tilt_deg)
    g = 9.81
    m = mujoco.MjModel.from_xml_string(
        XML.format(dt=dt, gx=g * math.sin(t), gz=-g * math.cos(t), cone=cone, z0=0.021)
    )
    d = mujoco.MjData(m)
    x_at = {}
    steps = round(2.0 / dt)
    t0 = time.process_time()
    for k in range(1, steps + 1):
        mujoco.mj_step(m, d)
        if k == round(0.5 / dt):
            x_at[0.5] = d.qpos[0]
    cpu = time.process_time() - t0
    return d.qpos[0] - x_at[0.5], cpu / 2.0


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--dt", default="2e-3,1e-3,5e-4,2.5e-4")
    a = p.parse_args()
    print("engine,dt_s,cpu_s_per_sim_s,creep_m")
    for cone in ("pyramidal", "elliptic"):
        for dt in [float(x) for x in a.dt.split(",")]:
            c, cpu = creep(dt, cone)
            print(f"mujoco {mujoco.__version__} {cone},{dt},{cpu:.6e},{abs(c):.6e}")


if __name__ == "__main__":
    main()
