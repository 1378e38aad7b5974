//! Composite-rigid-body algorithm: the joint-space inertia matrix `M(q)`.

use super::{dof_motion, joint_pose, Scratch};
use crate::model::Model;
use nalgebra::DVector;

/// Fills `scratch.mass_matrix` (both triangles) for configuration `q`.
pub fn crba(model: &Model, q: &DVector<f64>, s: &mut Scratch) {
    let q = q.as_slice();
    let n = model.bodies.len();
    for (i, b) in model.bodies.iter().enumerate() {
        s.pose_up[i] = b
            .tree
            .compose(&joint_pose(&b.motion, &q[b.idx_q..b.idx_q + b.nq()]));
        s.ia[i] = b.inertia.to_articulated();
    }
    // Composite inertias, leaves to root.
    for i in (0..n).rev() {
        if let Some(p) = model.bodies[i].parent {
            let c = s.ia[i].to_parent(&s.pose_up[i]);
            s.ia[p].add_assign(&c);
        }
    }
    let m = &mut s.mass_matrix;
    for i in 0..n {
        let bi = &model.bodies[i];
        for k in 0..bi.nv() {
            let row = bi.idx_v + k;
            let mut f = s.ia[i].mul_motion(&dof_motion(&bi.motion, k));
            for kk in 0..bi.nv() {
                m[(row, bi.idx_v + kk)] = dof_motion(&bi.motion, kk).dot(&f);
            }
            // Walk up to the root, carrying the force column into each ancestor's frame.
            let mut j = i;
            while let Some(p) = model.bodies[j].parent {
                f = s.pose_up[j].act_force(&f);
                j = p;
                let bj = &model.bodies[j];
                for kk in 0..bj.nv() {
                    let col = bj.idx_v + kk;
                    let val = dof_motion(&bj.motion, kk).dot(&f);
                    m[(row, col)] = val;
                    m[(col, row)] = val;
                }
            }
        }
    }
}
