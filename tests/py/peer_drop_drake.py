"""Drake on `soft_skin chart`'s contact case (issue 16's peer chart), as tests/py/peer_drop.py
does for MuJoCo: the bundled 2 kg block (0.2 x 0.2 x 0.1 m) dropped flat from 4 cm, its contact
matched to a spring K (N/m) and damper C (N s/m). Prints CSV rows
`engine,dt_s,cpu_s_per_sim_s,peak_force_n`: the largest net ground force over 0.3 s, per step.

Matching (docs/benchmarks.md): Drake's hydroelastic contact, the block compliant and the ground
rigid. A compliant box's pressure rises linearly from its surface to its deepest point (half its
smallest side, 0.05 m in), so a face pressed d in carries (E / 0.05) A d: the hydroelastic
modulus is E = 0.05 K / A. The damping is SAP's linear Kelvin-Voigt model, its relaxation time
C / K. No friction. A discrete MultibodyPlant at each step size (SAP).

Usage: python tests/py/peer_drop_drake.py --stiffness K --damping C [--dt 2e-3,1e-3,5e-4,2.5e-4]
"""

import argparse
import logging
import time
from importlib.metadata import version

from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial,
                              AddRigidHydroelasticProperties, Box, HalfSpace,
                              ProximityProperties)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, ContactModel, CoulombFriction,
                                     DiscreteContactApproximation)
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

FACE = 0.2 * 0.2
DEPTH = 0.05  # the box's deepest point below its bottom face: half its smallest side


def peak(dt, k, c, mass=2.0, height=0.04):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=dt)
    plant.set_contact_model(ContactModel.kHydroelastic)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    body = plant.AddRigidBody("block", SpatialInertia.SolidBoxWithMass(mass, 0.2, 0.2, 0.1))
    none = CoulombFriction(0.0, 0.0)
    soft = ProximityProperties()
    AddCompliantHydroelasticProperties(0.02, DEPTH * k / FACE, soft)
    AddContactMaterial(friction=none, properties=soft)
    soft.AddProperty("material", "relaxation_time", c / k)
    plant.RegisterCollisionGeometry(body, RigidTransform(), Box(0.2, 0.2, 0.1), "block", soft)
    hard = ProximityProperties()
    AddRigidHydroelasticProperties(hard)
    AddContactMaterial(friction=none, properties=hard)
    hard.AddProperty("material", "relaxation_time", c / k)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground",
                                    hard)
    plant.Finalize()
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetFreeBodyPose(pc, body, RigidTransform([0.0, 0.0, 0.05 + height]))
    sim.Initialize()
    port = plant.get_contact_results_output_port()
    best = 0.0
    steps = round(0.3 / dt)
    t0 = time.process_time()
    for i in range(1, steps + 1):
        sim.AdvanceTo(i * dt)
        r = port.Eval(pc)
        f = sum(r.hydroelastic_contact_info(j).F_Ac_W().translational()[2]
                for j in range(r.num_hydroelastic_contacts()))
        best = max(best, abs(f))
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
        print(f"drake {version('drake')} hydroelastic,{dt},{cpu:.6e},{f:.6f}")


if __name__ == "__main__":
    main()
