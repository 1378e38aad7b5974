//! A link's geometry as groups of parts apart from each other (a foot's four contact spheres,
//! a gripper's two jaws on one link), for coating each group with its own tube where one tube
//! around one axis would span the empty space between them.

use super::surface::{find_root as root, local_mesh};
use super::{Geometry, PVec};
use crate::dynamics::spatial::Vec3;

impl Geometry {
    /// The parts' surfaces as one triangle soup in the link frame (primitives tessellated).
    pub fn triangles(&self) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let (mut v, mut t) = (Vec::new(), Vec::new());
        for (pose, shape) in &self.shapes {
            let Some((pv, pt)) = local_mesh(shape) else {
                continue;
            };
            let base = v.len() as u32;
            v.extend(pv.iter().map(|p| {
                let w: PVec = pose.transform_point(*p);
                Vec3::new(w.x, w.y, w.z)
            }));
            t.extend(pt.iter().map(|tri| tri.map(|i| i + base)));
        }
        (v, t)
    }

    /// The parts in groups whose boxes, grown by `margin` on every side, overlap (directly or
    /// through other parts of the group), each group in part order and the groups in the order
    /// of their first part: one group when every part touches the rest.
    pub fn groups(&self, margin: f64) -> Vec<Geometry> {
        let boxes: Vec<_> = self
            .shapes
            .iter()
            .map(|(pose, s)| s.compute_aabb(pose))
            .collect();
        let n = self.shapes.len();
        let mut group: Vec<usize> = (0..n).collect();
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (&boxes[i], &boxes[j]);
                let apart = (0..3).any(|k| {
                    a.mins[k] - margin > b.maxs[k] + margin
                        || b.mins[k] - margin > a.maxs[k] + margin
                });
                if !apart {
                    let (ri, rj) = (root(&mut group, i), root(&mut group, j));
                    group[ri.max(rj)] = ri.min(rj);
                }
            }
        }
        let mut out: Vec<(usize, Geometry)> = Vec::new();
        for k in 0..n {
            let r = root(&mut group, k);
            match out.iter_mut().find(|(g, _)| *g == r) {
                Some((_, g)) => g.shapes.push(self.shapes[k].clone()),
                None => out.push((
                    r,
                    Geometry {
                        shapes: vec![self.shapes[k].clone()],
                    },
                )),
            }
        }
        out.into_iter().map(|(_, g)| g).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Solid;
    use crate::dynamics::spatial::{Mat3, Pose};

    /// A foot's four spheres at the corners of a 20 × 10 cm sole are four groups (two, front and
    /// back, with a 5 cm margin; one with 10 cm); a capsule
    /// made of a cylinder and two spheres is one.
    #[test]
    fn parts_apart_are_grouped_apart_and_touching_parts_together() {
        let at = |x: f64, y: f64, z: f64| Pose::new(Mat3::identity(), Vec3::new(x, y, z));
        let ball = Solid::Sphere { radius: 0.01 };
        let mut foot = Geometry::new();
        for (x, y) in [(0.1, 0.05), (0.1, -0.05), (-0.1, 0.05), (-0.1, -0.05)] {
            foot.add(&at(x, y, 0.0), &ball).unwrap();
        }
        assert_eq!(foot.groups(0.0).len(), 4);
        assert_eq!(foot.groups(0.05).len(), 2);
        assert_eq!(foot.groups(0.1).len(), 1);
        let mut capsule = Geometry::new();
        capsule
            .add(
                &at(0.0, 0.0, 0.0),
                &Solid::Cylinder {
                    radius: 0.02,
                    length: 0.1,
                },
            )
            .unwrap();
        let end = Solid::Sphere { radius: 0.02 };
        capsule.add(&at(0.0, 0.0, 0.05), &end).unwrap();
        capsule.add(&at(0.0, 0.0, -0.05), &end).unwrap();
        let groups = capsule.groups(0.0);
        assert_eq!(groups.len(), 1);
        assert_eq!(groups[0].triangles().1.len(), capsule.triangles().1.len());
    }
}
