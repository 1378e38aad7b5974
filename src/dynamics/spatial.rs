//! Spatial algebra (Featherstone's 6-D vectors) on nalgebra's fixed-size 3-D types.
//!
//! Conventions, used everywhere in the crate:
//! - a motion vector is `(w, v)`: angular velocity, then the linear velocity of the body-fixed
//!   point at the frame's origin; a force vector is `(n, f)`: moment about the origin, then force;
//! - a [`Pose`] `(rot, trans)` is the placement of a child frame in its parent frame:
//!   `x_parent = rot * x_child + trans`.
//!
//! Everything is stored as 3x3 blocks rather than 6x6 matrices: the blocks have structure
//! (rotations, skew products) that generic 6x6 products would waste flops on.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

pub type Vec3 = Vector3<f64>;
pub type Mat3 = Matrix3<f64>;

/// Skew-symmetric matrix: `skew(a) * b == a.cross(b)`.
#[inline]
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rigid placement of a child frame in its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub rot: Mat3,
    pub trans: Vec3,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        rot: Mat3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        trans: Vec3::new(0.0, 0.0, 0.0),
    };

    pub fn new(rot: Mat3, trans: Vec3) -> Self {
        Self { rot, trans }
    }

    /// URDF `<origin xyz rpy>`: fixed-axis roll about x, then pitch about y, then yaw about z.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self::new(*r.matrix(), Vec3::from(xyz))
    }

    pub fn from_quaternion(q: &UnitQuaternion<f64>, trans: Vec3) -> Self {
        Self::new(*q.to_rotation_matrix().matrix(), trans)
    }

    /// `self * other`: placement of other's child in self's parent.
    #[inline]
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            rot: self.rot * other.rot,
            trans: self.rot * other.trans + self.trans,
        }
    }

    #[inline]
    pub fn inverse(&self) -> Pose {
        let rt = self.rot.transpose();
        Pose {
            rot: rt,
            trans: -(rt * self.trans),
        }
    }

    #[inline]
    pub fn transform_point(&self, p: &Vec3) -> Vec3 {
        self.rot * p + self.trans
    }

    /// Motion vector from child coordinates to parent coordinates.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rot * m.w;
        Motion {
            w,
            v: self.rot * m.v + self.trans.cross(&w),
        }
    }

    /// Motion vector from parent coordinates to child coordinates.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        Motion {
            w: self.rot.tr_mul(&m.w),
            v: self.rot.tr_mul(&(m.v - self.trans.cross(&m.w))),
        }
    }

    /// Force vector from child coordinates to parent coordinates.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let fl = self.rot * f.f;
        Force {
            n: self.rot * f.n + self.trans.cross(&fl),
            f: fl,
        }
    }

    /// Force vector from parent coordinates to child coordinates.
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        Force {
            n: self.rot.tr_mul(&(f.n - self.trans.cross(&f.f))),
            f: self.rot.tr_mul(&f.f),
        }
    }
}

/// Spatial motion vector (velocity, acceleration, motion subspace column).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    pub w: Vec3,
    pub v: Vec3,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        w: Vec3::new(0.0, 0.0, 0.0),
        v: Vec3::new(0.0, 0.0, 0.0),
    };

    pub fn new(w: Vec3, v: Vec3) -> Self {
        Self { w, v }
    }

    /// Motion cross product `self x m` (derivative of a motion vector in a moving frame).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&m.w),
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
        }
    }

    /// Force cross product `self x* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            w: self.w * s,
            v: self.v * s,
        }
    }

    /// Power pairing `self . f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }
}

impl std::ops::AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.w += o.w;
        self.v += o.v;
    }
}

/// Spatial force vector (wrench, momentum).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    pub n: Vec3,
    pub f: Vec3,
}

impl Force {
    pub const ZERO: Force = Force {
        n: Vec3::new(0.0, 0.0, 0.0),
        f: Vec3::new(0.0, 0.0, 0.0),
    };

    pub fn new(n: Vec3, f: Vec3) -> Self {
        Self { n, f }
    }

    #[inline]
    pub fn scale(&self, s: f64) -> Force {
        Force {
            n: self.n * s,
            f: self.f * s,
        }
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force {
            n: self.n + o.n,
            f: self.f + o.f,
        }
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force {
            n: self.n - o.n,
            f: self.f - o.f,
        }
    }
}

impl std::ops::Neg for Force {
    type Output = Force;
    #[inline]
    fn neg(self) -> Force {
        Force {
            n: -self.n,
            f: -self.f,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.n += o.n;
        self.f += o.f;
    }
}

impl std::ops::SubAssign for Force {
    #[inline]
    fn sub_assign(&mut self, o: Force) {
        self.n -= o.n;
        self.f -= o.f;
    }
}

/// Inertia of one rigid body: mass, centre of mass and rotational inertia about the CoM,
/// all in the body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia {
    pub mass: f64,
    pub com: Vec3,
    pub inertia_com: Mat3,
}

impl Default for RigidInertia {
    fn default() -> Self {
        Self::ZERO
    }
}

impl RigidInertia {
    pub const ZERO: RigidInertia = RigidInertia {
        mass: 0.0,
        com: Vec3::new(0.0, 0.0, 0.0),
        inertia_com: Mat3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// Momentum `I v`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        let lin = (m.v - self.com.cross(&m.w)) * self.mass;
        Force {
            n: self.inertia_com * m.w + self.com.cross(&lin),
            f: lin,
        }
    }

    /// The same inertia expressed in a parent frame, given the body frame's placement there.
    pub fn transformed(&self, pose: &Pose) -> RigidInertia {
        RigidInertia {
            mass: self.mass,
            com: pose.transform_point(&self.com),
            inertia_com: pose.rot * self.inertia_com * pose.rot.transpose(),
        }
    }

    /// Sum of two inertias in the same frame (parallel-axis theorem).
    pub fn add(&self, o: &RigidInertia) -> RigidInertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return RigidInertia {
                mass: 0.0,
                com: Vec3::zeros(),
                inertia_com: self.inertia_com + o.inertia_com,
            };
        }
        let com = (self.com * self.mass + o.com * o.mass) / m;
        let shift = |i: &RigidInertia| {
            let d = skew(&(i.com - com));
            i.inertia_com - d * d * i.mass
        };
        RigidInertia {
            mass: m,
            com,
            inertia_com: shift(self) + shift(o),
        }
    }

    /// The 6x6 matrix as three 3x3 blocks (used to seed articulated inertias).
    pub fn to_articulated(&self) -> ArticulatedInertia {
        let c = skew(&self.com);
        ArticulatedInertia {
            a: self.inertia_com - c * c * self.mass,
            b: c * self.mass,
            c: Mat3::identity() * self.mass,
        }
    }
}

/// A rigid (or composite-rigid) inertia in additive form: mass, first moment `h = m c` and
/// rotational inertia about the frame origin. Sums of rigid bodies stay in this form, which
/// makes CRBA's composite inertias cheap to move to a parent frame (about 90 flops, against
/// about 250 for a general articulated inertia).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompositeInertia {
    pub mass: f64,
    pub h: Vec3,
    pub inertia_origin: Mat3,
}

/// `skew(a) * skew(b) = b a^T - (a . b) I`, without forming the skews.
#[inline]
fn skew_mul(a: &Vec3, b: &Vec3) -> Mat3 {
    b * a.transpose() - Mat3::identity() * a.dot(b)
}

impl CompositeInertia {
    pub fn from_rigid(r: &RigidInertia) -> Self {
        let c = skew(&r.com);
        Self {
            mass: r.mass,
            h: r.com * r.mass,
            inertia_origin: r.inertia_com - c * c * r.mass,
        }
    }

    #[inline]
    pub fn add_assign(&mut self, o: &CompositeInertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.inertia_origin += o.inertia_origin;
    }

    /// The same inertia seen from the parent frame (pose: this frame's placement there).
    #[inline]
    pub fn to_parent(&self, pose: &Pose) -> CompositeInertia {
        let r = &pose.rot;
        let p = &pose.trans;
        let rh = r * self.h;
        CompositeInertia {
            mass: self.mass,
            h: rh + p * self.mass,
            inertia_origin: r * self.inertia_origin * r.transpose()
                - skew_mul(&rh, p)
                - skew_mul(p, &rh)
                - skew_mul(p, p) * self.mass,
        }
    }

    /// Momentum `I m`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            n: self.inertia_origin * m.w + self.h.cross(&m.v),
            f: m.v * self.mass - self.h.cross(&m.w),
        }
    }
}

/// A symmetric 6x6 inertia `[[a, b], [b^T, c]]` (articulated or composite), `a`, `c` symmetric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia {
    pub a: Mat3,
    pub b: Mat3,
    pub c: Mat3,
}

impl Default for ArticulatedInertia {
    fn default() -> Self {
        Self::ZERO
    }
}

impl ArticulatedInertia {
    pub const ZERO: ArticulatedInertia = ArticulatedInertia {
        a: Mat3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        b: Mat3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        c: Mat3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            n: self.a * m.w + self.b * m.v,
            f: self.b.tr_mul(&m.w) + self.c * m.v,
        }
    }

    /// `self -= u u^T / d` with `u` a force-like column (ABA's projection of one joint DOF).
    #[inline]
    pub fn sub_rank1(&mut self, u: &Force, inv_d: f64) {
        let un = u.n * inv_d;
        let uf = u.f * inv_d;
        self.a -= un * u.n.transpose();
        self.b -= un * u.f.transpose();
        self.c -= uf * u.f.transpose();
    }

    #[inline]
    pub fn add_assign(&mut self, o: &ArticulatedInertia) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }

    /// `X^T self X` where X maps parent motion to child motion (the pose is the child's
    /// placement in the parent): the same inertia seen from the parent frame.
    #[inline]
    pub fn to_parent(&self, pose: &Pose) -> ArticulatedInertia {
        let r = &pose.rot;
        // Rotate the blocks into parent axes, then shift the reference point by `trans`.
        let a = r * self.a * r.transpose();
        let b = r * self.b * r.transpose();
        let c = r * self.c * r.transpose();
        let p = skew(&pose.trans);
        let pc = p * c;
        let bp = b * p;
        ArticulatedInertia {
            a: a - bp - bp.transpose() - pc * p,
            b: b + pc,
            c,
        }
    }

    /// The full 6x6 matrix, for tests and for the floating base's 6x6 solve.
    pub fn to_matrix6(&self) -> nalgebra::Matrix6<f64> {
        let mut m = nalgebra::Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.b);
        m.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&self.b.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.c);
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose() -> Pose {
        Pose::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0])
    }

    #[test]
    fn motion_transforms_are_inverse() {
        let x = pose();
        let m = Motion::new(Vec3::new(1.0, 2.0, 3.0), Vec3::new(-0.5, 0.1, 0.7));
        let back = x.inv_act_motion(&x.act_motion(&m));
        assert!((back.w - m.w).norm() < 1e-14 && (back.v - m.v).norm() < 1e-14);
        let f = Force::new(Vec3::new(0.3, 2.0, -1.0), Vec3::new(4.0, 0.1, 0.2));
        let back = x.inv_act_force(&x.act_force(&f));
        assert!((back.n - f.n).norm() < 1e-14 && (back.f - f.f).norm() < 1e-14);
        // Power is frame independent.
        let p1 = m.dot(&f);
        let p2 = x.act_motion(&m).dot(&x.act_force(&f));
        assert!((p1 - p2).abs() < 1e-13);
    }

    #[test]
    fn articulated_to_parent_matches_6x6_product() {
        let x = pose();
        let ri = RigidInertia {
            mass: 2.5,
            com: Vec3::new(0.1, -0.3, 0.2),
            inertia_com: Mat3::new(0.3, 0.01, 0.02, 0.01, 0.2, -0.03, 0.02, -0.03, 0.25),
        };
        let ia = ri.to_articulated();
        // X (parent -> child) as a 6x6 matrix, built from inv_act_motion on unit vectors.
        let mut xm = nalgebra::Matrix6::zeros();
        for k in 0..6 {
            let mut e = [0.0; 6];
            e[k] = 1.0;
            let m = Motion::new(Vec3::new(e[0], e[1], e[2]), Vec3::new(e[3], e[4], e[5]));
            let c = x.inv_act_motion(&m);
            for r in 0..3 {
                xm[(r, k)] = c.w[r];
                xm[(r + 3, k)] = c.v[r];
            }
        }
        let expect = xm.transpose() * ia.to_matrix6() * xm;
        let got = ia.to_parent(&x).to_matrix6();
        assert!((expect - got).abs().max() < 1e-13);
        // And it equals the rigid inertia transformed directly.
        let direct = ri.transformed(&x).to_articulated().to_matrix6();
        assert!((direct - got).abs().max() < 1e-13);
    }

    #[test]
    fn composite_matches_articulated() {
        let x = pose();
        let ri = RigidInertia {
            mass: 1.7,
            com: Vec3::new(-0.2, 0.3, 0.1),
            inertia_com: Mat3::new(0.2, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.25),
        };
        let c = CompositeInertia::from_rigid(&ri).to_parent(&x);
        let a = ri.to_articulated().to_parent(&x);
        assert!((c.inertia_origin - a.a).abs().max() < 1e-13);
        assert!((skew(&c.h) - a.b).abs().max() < 1e-13);
        let m = Motion::new(Vec3::new(0.3, -1.0, 2.0), Vec3::new(1.0, 0.5, -0.2));
        let (f1, f2) = (c.mul_motion(&m), a.mul_motion(&m));
        assert!((f1.n - f2.n).norm() < 1e-13 && (f1.f - f2.f).norm() < 1e-13);
    }

    #[test]
    fn rigid_mul_matches_matrix() {
        let ri = RigidInertia {
            mass: 1.5,
            com: Vec3::new(0.2, 0.1, -0.4),
            inertia_com: Mat3::new(0.1, 0.0, 0.01, 0.0, 0.2, 0.0, 0.01, 0.0, 0.15),
        };
        let m = Motion::new(Vec3::new(0.3, -1.0, 2.0), Vec3::new(1.0, 0.5, -0.2));
        let a = ri.mul_motion(&m);
        let b = ri.to_articulated().mul_motion(&m);
        assert!((a.n - b.n).norm() < 1e-14 && (a.f - b.f).norm() < 1e-14);
    }
}
