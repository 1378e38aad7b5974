"""MuJoCo on `soft_skin chart`'s contact case (issue 16's peer chart): the bundled 2 kg block
(0.2 x 0.2 x 0.1 m) dropped flat from 4 cm onto the ground, its contact matched to a spring of
stiffness K (N/m, the flesh's modulus times the face's area) and damping C (N s/m). Prints CSV rows
`engine,dt_s,cpu_s_per_sim_s,peak_force_n`: the largest net ground force over 0.3 s, per step.

Matching (docs/benchmarks.md): MuJoCo's soft contact with `solref` negative, its direct
stiffness and damping per unit of the contact's mass (-K/m, -C/m: the block's four corner
contacts share them as its face's springs do), `solimp` 0.9999 0.9999 (the impedance as near 1
as MuJoCo allows, so that the reference spring-damper is the contact's dynamics; at d < 1 MuJoCo
also scales the weight the contact carries by 1 - d), no friction (a flat drop), Euler. MuJoCo's
reference dynamics leave gravity out of the contact's spring (`a = (1 - d) a0 + d a_ref`), so its
converged peak is m g above the Kelvin-Voigt oscillator's: that is its model, and the chart
shows it.

Usage: python tests/py/peer_drop.py --stiffness K --damping C [--dt 2e-3,1e-3,5e-4,2.5e-4]
"""

import argparse
import time

import mujoco
import numpy as np

XML = """
<mujoco>
  <option timestep="{dt}" gravity="0 0 -9.81" integrator="Euler"/>
  <worldbody>
    <geom name="ground" type="plane" size="5 5 0.1" friction="0 0 0" condim="1"
          solref="{sr0} {sr1}" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <body name="block" pos="0 0 {z0}">
      <freejoint/>
      <geom type="box" size="0.1 0.1 0.05" mass="2" friction="0 0 0" condim="1"
            solref="{sr0} {sr1}" solimp="0.9999 0.9999 0.001 0.5 2"/>
    </body>
  </worldbody>
</mujoco>
"""


def peak(dt, k, c, mass=2.0, height=0.04):
    m = mujoco.MjModel.from_xml_string(
        XML.format(dt=dt, sr0=-k / mass, sr1=-c / mass, z0=0.05 + height)
    )
    d = mujoco.MjData(m)
    f6 = np.zeros(6)
    best = 0.0
    steps = round(0.3 / dt)
    t0 = time.process_time()
    for _ in range(steps):
        mujoco.mj_step(m, d)
        total = 0.0
        for i in range(d.ncon):
            mujoco.mj_contactForce(m, d, i, f6)
            total += f6[0]
        best = max(best, total)
    return best, (time.process_time() - t0) / 0.3


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--stiffness", type=float, required=True)
    p.add_argument("--damping", type=float, required=True)
    p.add_argument("--dt", default="2e-3,1e-3,5e-4,2.5e-4")
    a = p.parse_args()
    print("engine,dt_s,cpu_s_per_sim_s,peak_force_n")
    for dt in [float(x) for x in a.dt.split(",")]:
        f, cpu = peak(dt, a.stiffness, a.damping)
        print(f"mujoco {mujoco.__version__},{dt},{cpu:.6e},{f:.6f}")


if __name__ == "__main__":
    main()
