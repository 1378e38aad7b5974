"""Reference for a floating-base robot in free fall (no contact), computed with Pinocchio.

Talos (../shared/urdf/talos/talos_reduced.urdf) with a free-flyer root, gravity (0, 0, -9.81),
no damping, friction or armature (Pinocchio's aba uses none), joint limits ignored, from a
tumbling initial state. Integrated with classic RK4 on the embedding R^3 x S^3 x R^n
(p' = R v_lin, quat' = quat * (0, w) / 2; the quaternion renormalised after each step) at
dt = 1e-5 s for 1 s, which is independent of soft_skin's Munthe-Kaas RK4. The global error
is estimated against the same run at 2e-5 s and printed.

Usage (with pin 4.1.0, e.g. the venv that ../shared/anchors/pin_bench.sh makes):
    python make_talos_freefall.py OUTDIR
Writes OUTDIR/talos_freefall.csv (soft_skin's CSV layout: base first, joints in URDF file
order, one row every 10 ms) and OUTDIR/talos_freefall.json (the case, shaped like
../shared/refs/cases.json, initial state by soft_skin name).
"""
import json, os, sys, math
import xml.etree.ElementTree as ET
import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
URDF = os.path.normpath(os.path.join(HERE, '../../../shared/urdf/talos/talos_reduced.urdf'))
T, DT, EVERY = 1.0, 1e-5, 0.01

model = pin.buildModelFromUrdf(URDF, pin.JointModelFreeFlyer())
model.gravity.linear = np.array([0.0, 0.0, -9.81])
data = model.createData()

# URDF file order of movable joints (soft_skin's column order).
urdf_joints = [j.get('name') for j in ET.parse(URDF).getroot().findall('joint')
               if j.get('type') in ('revolute', 'continuous', 'prismatic')]
jid = {model.names[i]: i for i in range(1, model.njoints)}

# Initial state.
q0 = pin.neutral(model)
v0 = np.zeros(model.nv)
rot = pin.rpy.rpyToMatrix(0.1, -0.2, 0.3)
quat = pin.Quaternion(rot).coeffs()  # x y z w
q0[0:3] = [0.0, 0.0, 1.0]
q0[3:7] = quat
v0[0:6] = [0.3, -0.2, 1.0, 0.5, -0.4, 0.8]
for k, name in enumerate(urdf_joints):
    j = model.joints[jid[name]]
    q0[j.idx_q] = 0.2 * math.sin(1.0 + k)
    v0[j.idx_v] = 0.5 * math.cos(1.0 + 2 * k)


def split(x):
    return x[0:3], x[3:7], x[7:7 + model.nv - 6], x[7 + model.nv - 6:]


def deriv(x):
    p, qu, qj, v = split(x)
    qu = qu / np.linalg.norm(qu)
    q = np.concatenate([p, qu, qj])
    a = pin.aba(model, data, q, v, np.zeros(model.nv))
    R = pin.Quaternion(qu[3], qu[0], qu[1], qu[2]).toRotationMatrix()
    pd = R @ v[0:3]
    w = v[3:6]
    x_, y_, z_, w_ = qu
    # quat' = 0.5 * quat (x) (w, 0): Hamilton product, coefficients x y z w.
    qd = 0.5 * np.array([
        w_ * w[0] + y_ * w[2] - z_ * w[1],
        w_ * w[1] + z_ * w[0] - x_ * w[2],
        w_ * w[2] + x_ * w[1] - y_ * w[0],
        -x_ * w[0] - y_ * w[1] - z_ * w[2],
    ])
    return np.concatenate([pd, qd, v[6:], a])


def run(dt):
    x = np.concatenate([q0, v0])
    n = round(T / dt)
    every = round(EVERY / dt)
    rows = []
    for k in range(n + 1):
        if k % every == 0:
            rows.append((k * dt, x.copy()))
        if k == n:
            break
        k1 = deriv(x)
        k2 = deriv(x + 0.5 * dt * k1)
        k3 = deriv(x + 0.5 * dt * k2)
        k4 = deriv(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        x[3:7] /= np.linalg.norm(x[3:7])
        if x[6] < 0:  # canonical sign, as soft_skin writes it
            x[3:7] = -x[3:7]
    return rows


def energy(x):
    q = x[:model.nq]
    v = x[model.nq:]
    ke = pin.computeKineticEnergy(model, data, q, v)
    pe = pin.computePotentialEnergy(model, data, q)
    return ke, pe


out = sys.argv[1]
fine = run(DT)
coarse = run(2 * DT)
err = max(np.abs(a[1] - b[1]).max() for a, b in zip(fine, coarse))
print(f'max |x(dt) - x(2 dt)| = {err:.3e} (RK4: the dt run is ~16x closer to exact)')

cols = ['t'] + ['q_base_' + s for s in ('x', 'y', 'z', 'qx', 'qy', 'qz', 'qw')]
cols += ['q_' + n for n in urdf_joints]
cols += ['v_base_' + s for s in ('vx', 'vy', 'vz', 'wx', 'wy', 'wz')]
cols += ['v_' + n for n in urdf_joints]
cols += ['kinetic_energy', 'potential_energy', 'mechanical_energy']
with open(os.path.join(out, 'talos_freefall.csv'), 'w') as fh:
    fh.write(','.join(cols) + '\n')
    for t, x in fine:
        q, v = x[:model.nq], x[model.nq:]
        vals = [t] + list(q[0:7])
        vals += [q[model.joints[jid[n]].idx_q] for n in urdf_joints]
        vals += list(v[0:6])
        vals += [v[model.joints[jid[n]].idx_v] for n in urdf_joints]
        ke, pe = energy(x)
        vals += [ke, pe, ke + pe]
        fh.write(','.join('%.17g' % z for z in vals) + '\n')

names_q = {('base_' + s): float(q0[i]) for i, s in enumerate(('x', 'y', 'z', 'qx', 'qy', 'qz', 'qw'))}
names_q.update({n: float(q0[model.joints[jid[n]].idx_q]) for n in urdf_joints})
names_v = {('base_' + s): float(v0[i]) for i, s in enumerate(('vx', 'vy', 'vz', 'wx', 'wy', 'wz'))}
names_v.update({n: float(v0[model.joints[jid[n]].idx_v]) for n in urdf_joints})
# Same shape as ../shared/refs/cases.json (one entry per case; the CSV is <case>.csv beside
# it), with the initial state given by soft_skin name instead of Pinocchio index.
with open(os.path.join(out, 'talos_freefall.json'), 'w') as fh:
    json.dump({'talos_freefall': {
        'urdf': '../../../shared/urdf/talos/talos_reduced.urdf', 'floating_base': True,
        'note': 'Talos, free-flyer base, free fall from a tumbling state (no contact)',
        'gravity': [0, 0, -9.81], 'dt': DT, 'T': T, 'output_every_s': EVERY,
        'integrator': 'RK4 on R^3 x S^3 x R^n, quaternion renormalised each step',
        'pinocchio_version': pin.__version__, 'dt_vs_2dt_max_diff': err,
        'q0': names_q, 'v0': names_v}}, fh, indent=1)
