"""Drake on `soft_skin bench slope`'s peer case, as tests/py/peer_slope.py does for MuJoCo: a
0.5 kg brick (0.1 x 0.06 x 0.04 m) flat on a plane tilted 20 deg, friction 0.8 (static and
dynamic) on both, dropped from 1 mm. Prints CSV rows `engine,dt_s,cpu_s_per_sim_s,creep_m`: how
far it moves downhill from 0.5 s to 2 s.

Matching (docs/benchmarks.md): Drake's hydroelastic contact, the brick compliant (hydroelastic
modulus 1e6 Pa, Drake's own order for rubber-like parts; the creep is friction's, not the
stiffness's) and the ground rigid; SAP's friction, its default regularisation; gravity tilted
instead of the plane. A discrete MultibodyPlant at each step size.

Usage: python tests/py/peer_slope_drake.py [--dt 2e-3,1e-3,5e-4,2.5e-4]
"""

import argparse
import math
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


def creep(dt, tilt_deg=20.0, mu=0.8):
    t = math.radians(tilt_deg)
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=dt)
    plant.set_contact_model(ContactModel.kHydroelastic)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    plant.mutable_gravity_field().set_gravity_vector([9.81 * math.sin(t), 0, -9.81 * math.cos(t)])
    body = plant.AddRigidBody("brick", SpatialInertia.SolidBoxWithMass(0.5, 0.1, 0.06, 0.04))
    grip = CoulombFriction(mu, mu)
    soft = ProximityProperties()
    AddCompliantHydroelasticProperties(0.01, 1e6, soft)
    AddContactMaterial(dissipation=1.0, friction=grip, properties=soft)
    plant.RegisterCollisionGeometry(body, RigidTransform(), Box(0.1, 0.06, 0.04), "brick", soft)
    hard = ProximityProperties()
    AddRigidHydroelasticProperties(hard)
    AddContactMaterial(friction=grip, properties=hard)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground",
                                    hard)
    plant.Finalize()
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetFreeBodyPose(pc, body, RigidTransform([0.0, 0.0, 0.021]))
    sim.Initialize()
    t0 = time.process_time()
    sim.AdvanceTo(0.5)
    x0 = plant.EvalBodyPoseInWorld(pc, body).translation()[0]
    sim.AdvanceTo(2.0)
    x1 = plant.EvalBodyPoseInWorld(pc, body).translation()[0]
    return abs(x1 - x0), (time.process_time() - t0) / 2.0


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--dt", default="2e-3,1e-3,5e-4,2.5e-4")
    a = p.parse_args()
    print("engine,dt_s,cpu_s_per_sim_s,creep_m")
    for dt in [float(x) for x in a.dt.split(",")]:
        c, cpu = creep(dt)
        print(f"drake {version('drake')} hydroelastic,{dt},{cpu:.6e},{c:.6e}")


if __name__ == "__main__":
    main()
