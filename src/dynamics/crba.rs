//! Composite-rigid-body algorithm: the joint-space inertia matrix `M(q)`.

use super::spatial::{CompositeInertia, Force};
use super::{dof_motion, joint_pose, Scratch};
use crate::model::{JointMotion, Model};
use nalgebra::DVector;

/// Fills `scratch.mass_matrix` (both triangles) for configuration `q`.
pub fn crba(model: &Model, q: &DVector<f64>, s: &mut Scratch) {
    let q = q.as_slice();
    let n = model.bodies.len();
    for (i, b) in model.bodies.iter().enumerate() {
        s.pose_up[i] = b
            .tree
            .compose(&joint_pose(&b.motion, &q[b.idx_q..b.idx_q + b.nq()]));
        s.composite[i] = CompositeInertia::from_rigid(&b.inertia);
    }
    // Composite inertias, leaves to root.
    for i in (0..n).rev() {
        if let Some(p) = model.bodies[i].parent {
            let c = s.composite[i].to_parent(&s.pose_up[i]);
            s.composite[p].add_assign(&c);
        }
    }
    let nv = model.nv;
    let m = s.mass_matrix.as_mut_slice();
    for i in 0..n {
        let bi = &model.bodies[i];
        for k in 0..bi.nv() {
            let row = bi.idx_v + k;
            let mut f = s.composite[i].mul_motion(&dof_motion(&bi.motion, k));
            for kk in 0..bi.nv() {
                m[row * nv + bi.idx_v + kk] = project(&bi.motion, kk, &f);
            }
            if bi.nv() == 1 {
                m[row * nv + row] += bi.armature;
            }
            // Walk up to the root, carrying the force column into each ancestor's frame.
            let mut j = i;
            while let Some(p) = model.bodies[j].parent {
                f = s.pose_up[j].act_force(&f);
                j = p;
                let bj = &model.bodies[j];
                for kk in 0..bj.nv() {
                    let col = bj.idx_v + kk;
                    let val = project(&bj.motion, kk, &f);
                    // Column-major storage; M is symmetric, so write both triangles.
                    m[row * nv + col] = val;
                    m[col * nv + row] = val;
                }
            }
        }
    }
}

/// `S_k . f`: component `k` of a force along a joint's motion subspace.
#[inline(always)]
fn project(motion: &JointMotion, k: usize, f: &Force) -> f64 {
    match *motion {
        JointMotion::Revolute { axis } => axis.dot(&f.n),
        JointMotion::Prismatic { axis } => axis.dot(&f.f),
        JointMotion::Free => {
            if k < 3 {
                f.f[k]
            } else {
                f.n[k - 3]
            }
        }
    }
}
