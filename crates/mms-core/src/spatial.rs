//! Rigid-body building blocks for the serial arm and the URDF reader: poses from
//! (xyz, roll-pitch-yaw), rigid-body inertias that can be re-expressed in another frame and
//! added, and the few spatial-vector operations (Featherstone's notation) the recursive
//! algorithms use.
//!
//! Conventions. A [`Pose`] `(R, p)` of frame B in frame A maps B coordinates to A
//! coordinates, x_A = R x_B + p: R's columns are B's axes in A, p is B's origin in A. This is
//! how URDF writes a joint `origin`, with R = Rz(yaw) Ry(pitch) Rx(roll). Featherstone's
//! coordinate transform ᴮX_A from A to B coordinates is (E, r) = (Rᵀ, p).
//!
//! Spatial motion vectors are (ω, v) and force vectors (n, f), angular part first, both at
//! the frame's origin. A spatial inertia is stored as Featherstone's (m, h, Ī): mass, first
//! moment h = m c (c the centre of mass) and rotational inertia Ī about the frame's origin,
//! so that I·(ω, v) = (Ī ω + h × v, m v − h × ω). Nothing here allocates.

use crate::lanes::Real;
use nalgebra::{Matrix3, Vector3};

// The 3 × 3 products and sums of the recursive algorithms, written out entry by entry in
// the very operations and order of nalgebra's own (`a * b` sums a_ik b_kj over k = 0, 1, 2,
// adding each product to the sum so far, `a.tr_mul(v)` is the dot product
// (a_0j v_0 + a_1j v_1) + a_2j v_2, sums go entry by entry), so the same bits (`tests`
// below); nalgebra's generic routines are not inlined into the vectorised period and run
// there in the baseline instruction set, these are.

/// a · b.
#[inline(always)]
pub(crate) fn mul_mat<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let (a, b) = (&a.data.0, &b.data.0);
    // Column-major: a[k][i] is a_ik.
    let entry = |i: usize, j: usize| {
        let mut acc = a[0][i] * b[j][0];
        acc = a[1][i] * b[j][1] + acc;
        a[2][i] * b[j][2] + acc
    };
    let column = |j: usize| [entry(0, j), entry(1, j), entry(2, j)];
    Matrix3::from_array_storage(nalgebra::ArrayStorage([column(0), column(1), column(2)]))
}

/// a · v.
#[inline(always)]
pub(crate) fn mul_vec<T: Real>(a: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    let a = &a.data.0;
    let entry = |i: usize| {
        let mut acc = a[0][i] * v.x;
        acc = a[1][i] * v.y + acc;
        a[2][i] * v.z + acc
    };
    Vector3::new(entry(0), entry(1), entry(2))
}

/// aᵀ · v.
#[inline(always)]
pub(crate) fn tr_mul_vec<T: Real>(a: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    let a = &a.data.0;
    let entry = |j: usize| a[j][0] * v.x + a[j][1] * v.y + a[j][2] * v.z;
    Vector3::new(entry(0), entry(1), entry(2))
}

/// a + b, entry by entry.
#[inline(always)]
pub(crate) fn add_mat<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let (a, b) = (&a.data.0, &b.data.0);
    let column = |j: usize| [a[j][0] + b[j][0], a[j][1] + b[j][1], a[j][2] + b[j][2]];
    Matrix3::from_array_storage(nalgebra::ArrayStorage([column(0), column(1), column(2)]))
}

/// a − b, entry by entry.
#[inline(always)]
pub(crate) fn sub_mat<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let (a, b) = (&a.data.0, &b.data.0);
    let column = |j: usize| [a[j][0] - b[j][0], a[j][1] - b[j][1], a[j][2] - b[j][2]];
    Matrix3::from_array_storage(nalgebra::ArrayStorage([column(0), column(1), column(2)]))
}

/// aᵀ.
#[inline(always)]
pub(crate) fn transpose<T: Real>(a: &Matrix3<T>) -> Matrix3<T> {
    let a = &a.data.0;
    let column = |j: usize| [a[0][j], a[1][j], a[2][j]];
    Matrix3::from_array_storage(nalgebra::ArrayStorage([column(0), column(1), column(2)]))
}

/// The cross-product matrix v× (v× w = v × w).
#[inline(always)]
pub(crate) fn skew<T: Real>(v: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -v.z, v.y, v.z, z, -v.x, -v.y, v.x, z)
}

/// The pose of a child frame in its parent: x_parent = `rotation` · x_child + `translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<T> {
    /// R: the child's axes as columns, in parent coordinates.
    pub rotation: Matrix3<T>,
    /// p: the child's origin in parent coordinates.
    pub translation: Vector3<T>,
}

impl<T: Real> Pose<T> {
    /// The identity pose.
    pub fn identity() -> Self {
        Pose {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A pose from a rotation matrix and a translation (the rotation is taken as given: it
    /// should be orthonormal with determinant 1).
    pub fn new(rotation: Matrix3<T>, translation: Vector3<T>) -> Self {
        Pose {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vector3<T>) -> Self {
        Pose {
            rotation: Matrix3::identity(),
            translation,
        }
    }

    /// URDF's `origin`: translation `xyz` and fixed-axis roll, pitch, yaw `rpy`, so that
    /// R = Rz(yaw) · Ry(pitch) · Rx(roll).
    pub fn from_xyz_rpy(xyz: [T; 3], rpy: [T; 3]) -> Self {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        #[rustfmt::skip]
        let rotation = Matrix3::new(
            cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp,     cp * sr,                cp * cr,
        );
        Pose {
            rotation,
            translation: Vector3::new(xyz[0], xyz[1], xyz[2]),
        }
    }

    /// The rotation by `angle` about the unit vector `axis` (Rodrigues' formula).
    pub fn from_axis_angle(axis: &Vector3<T>, angle: T) -> Self {
        let (s, c) = angle.sin_cos();
        let k = skew(axis);
        Pose {
            rotation: Matrix3::identity() + k * s + k * k * (T::one() - c),
            translation: Vector3::zeros(),
        }
    }

    /// `self ∘ child`: the pose of a grandchild frame whose pose in this pose's child frame is
    /// `child`.
    pub fn compose(&self, child: &Pose<T>) -> Pose<T> {
        Pose {
            rotation: self.rotation * child.rotation,
            translation: self.rotation * child.translation + self.translation,
        }
    }

    /// The pose of the parent in the child.
    pub fn inverse(&self) -> Pose<T> {
        let rt = self.rotation.transpose();
        Pose {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// A point given in child coordinates, in parent coordinates.
    pub fn transform_point(&self, point: &Vector3<T>) -> Vector3<T> {
        self.rotation * point + self.translation
    }

    /// A direction given in child coordinates, in parent coordinates.
    pub fn transform_vector(&self, vector: &Vector3<T>) -> Vector3<T> {
        self.rotation * vector
    }
}

/// The inertia of one rigid body in some frame: mass m, centre of mass c and rotational
/// inertia about the centre of mass, both in that frame's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia<T> {
    /// m (kg).
    pub mass: T,
    /// c: the centre of mass (m).
    pub com: Vector3<T>,
    /// I_c: the rotational inertia about the centre of mass, in the frame's axes (kg·m²).
    pub inertia: Matrix3<T>,
}

impl<T: Real> RigidInertia<T> {
    /// Nothing: zero mass and inertia.
    pub fn zero() -> Self {
        RigidInertia {
            mass: T::zero(),
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// A body of mass `mass` with its centre of mass at `com` and rotational inertia
    /// `inertia` about it.
    pub fn new(mass: T, com: Vector3<T>, inertia: Matrix3<T>) -> Self {
        RigidInertia { mass, com, inertia }
    }

    /// URDF's `inertial`: the inertia tensor is given about the centre of mass in the axes of
    /// the frame `origin` (whose origin is the centre of mass); the result is in the frame
    /// `origin` is given in: c = p, I_c = R I Rᵀ.
    pub fn from_inertial(origin: &Pose<T>, mass: T, inertia: Matrix3<T>) -> Self {
        RigidInertia {
            mass,
            com: origin.translation,
            inertia: origin.rotation * inertia * origin.rotation.transpose(),
        }
    }

    /// The symmetric tensor from URDF's six numbers.
    pub fn tensor(ixx: T, ixy: T, ixz: T, iyy: T, iyz: T, izz: T) -> Matrix3<T> {
        Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
    }

    /// The same body in the parent frame of `pose` (this inertia being given in the child
    /// frame): c' = R c + p, I_c' = R I_c Rᵀ.
    pub fn expressed_in_parent(&self, pose: &Pose<T>) -> Self {
        RigidInertia {
            mass: self.mass,
            com: pose.transform_point(&self.com),
            inertia: pose.rotation * self.inertia * pose.rotation.transpose(),
        }
    }

    /// The spatial inertia (m, h = m c, Ī about the frame's origin).
    pub(crate) fn spatial(&self) -> SpatialInertia<T> {
        let cx = skew(&self.com);
        SpatialInertia {
            m: self.mass,
            h: self.com * self.mass,
            i: self.inertia - cx * cx * self.mass,
        }
    }
}

impl RigidInertia<f64> {
    /// The two bodies welded together (both in the same frame): masses add, the centre of
    /// mass is the mass-weighted mean, inertias add about it (parallel-axis theorem). Two
    /// massless bodies give a massless body with its centre of mass at the origin.
    pub fn merged(&self, other: &Self) -> Self {
        let mass = self.mass + other.mass;
        if mass == 0.0 {
            return RigidInertia {
                mass,
                com: Vector3::zeros(),
                inertia: self.inertia + other.inertia,
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |body: &Self| {
            let d = body.com - com;
            let dx = skew(&d);
            body.inertia - dx * dx * body.mass
        };
        RigidInertia {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }

    /// Whether I_c is symmetric (to 1000 machine epsilons relative: 2e-13 in `f64`),
    /// finite and positive semi-definite (no eigenvalue below −1000 machine epsilons of its
    /// largest entry): what a body of point masses has, a single point mass (I_c = 0) and a
    /// thin rod (one principal moment 0) included.
    pub fn inertia_is_positive_semidefinite(&self) -> bool {
        let i = &self.inertia;
        let largest = |m: &Matrix3<f64>| m.iter().fold(0.0, |acc, x| acc.max(x.abs()));
        let tol = largest(i) * f64::EPSILON * 1000.0;
        let finite = i.iter().all(|x| x.is_finite());
        let symmetric = finite && largest(&(i - i.transpose())) <= tol;
        symmetric
            && ((i + i.transpose()) * 0.5)
                .symmetric_eigenvalues()
                .iter()
                .all(|&e| e >= -tol)
    }

    /// Whether I_c is symmetric (to 1000 machine epsilons relative: 2e-13 in `f64`) and
    /// positive definite (a Cholesky factorisation exists).
    pub fn inertia_is_positive_definite(&self) -> bool {
        let i = &self.inertia;
        let largest = |m: &Matrix3<f64>| m.iter().fold(0.0, |acc, x| acc.max(x.abs()));
        let tol = largest(i) * f64::EPSILON * 1000.0;
        let symmetric = largest(&(i - i.transpose())) <= tol;
        symmetric && i.iter().all(|x| x.is_finite()) && i.cholesky().is_some()
    }
}

impl core::ops::Add for RigidInertia<f64> {
    type Output = Self;
    fn add(self, other: Self) -> Self {
        self.merged(&other)
    }
}

/// Featherstone's spatial inertia (m, h, Ī) in a body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SpatialInertia<T> {
    pub m: T,
    pub h: Vector3<T>,
    pub i: Matrix3<T>,
}

impl<T: Real> SpatialInertia<T> {
    /// I · (ω, v) = (Ī ω + h × v, m v − h × ω).
    #[inline(always)]
    pub fn mul_motion(&self, w: &Vector3<T>, v: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
        (
            mul_vec(&self.i, w) + self.h.cross(v),
            v * self.m - self.h.cross(w),
        )
    }

    /// The same inertia in the parent frame, given Featherstone's (E, r) from parent to this
    /// frame (Xᵀ* I X): h' = Eᵀ h + m r, Ī' = Eᵀ Ī E − r× (Eᵀh)× − (Eᵀh + m r)× r×.
    #[inline(always)]
    pub fn in_parent(&self, e: &Matrix3<T>, r: &Vector3<T>) -> Self {
        let et = transpose(e);
        let h_rot = mul_vec(&et, &self.h);
        let h = h_rot + r * self.m;
        let rx = skew(r);
        let i = sub_mat(
            &sub_mat(
                &mul_mat(&mul_mat(&et, &self.i), e),
                &mul_mat(&rx, &skew(&h_rot)),
            ),
            &mul_mat(&skew(&h), &rx),
        );
        SpatialInertia { m: self.m, h, i }
    }

    #[inline(always)]
    pub fn add(&self, other: &Self) -> Self {
        SpatialInertia {
            m: self.m + other.m,
            h: self.h + other.h,
            i: add_mat(&self.i, &other.i),
        }
    }
}

/// Featherstone's X·m for a motion vector (ω, v) with X = (E, r): (E ω, E (v − r × ω)).
#[inline(always)]
pub(crate) fn motion_to_child<T: Real>(
    e: &Matrix3<T>,
    r: &Vector3<T>,
    w: &Vector3<T>,
    v: &Vector3<T>,
) -> (Vector3<T>, Vector3<T>) {
    (mul_vec(e, w), mul_vec(e, &(v - r.cross(w))))
}

/// Featherstone's Xᵀ·f for a force vector (n, f) in the child frame, with X = (E, r) from
/// parent to child: (Eᵀ n + r × Eᵀ f, Eᵀ f) in the parent frame.
#[inline(always)]
pub(crate) fn force_to_parent<T: Real>(
    e: &Matrix3<T>,
    r: &Vector3<T>,
    n: &Vector3<T>,
    f: &Vector3<T>,
) -> (Vector3<T>, Vector3<T>) {
    let fp = tr_mul_vec(e, f);
    (tr_mul_vec(e, n) + r.cross(&fp), fp)
}

/// Featherstone's v ×* f: (ω × n + v × f, ω × f).
#[inline(always)]
pub(crate) fn cross_force<T: Real>(
    w: &Vector3<T>,
    v: &Vector3<T>,
    n: &Vector3<T>,
    f: &Vector3<T>,
) -> (Vector3<T>, Vector3<T>) {
    (w.cross(n) + v.cross(f), w.cross(f))
}

/// Solves A x = b for a symmetric positive definite A by an LDLᵀ factorisation with fixed
/// loop counts, no pivoting and no tests on the data (so that the same code runs lane-wise
/// over several runs). Only the lower triangle of A is read.
#[inline(always)]
pub(crate) fn solve_spd<T: Real, const M: usize>(
    a: &nalgebra::SMatrix<T, M, M>,
    b: &nalgebra::SVector<T, M>,
) -> nalgebra::SVector<T, M> {
    let (mut l, mut x) = (*a, *b);
    solve_spd_in_place(M, &mut l, &mut x);
    x
}

/// [`solve_spd`] of the leading `n` × `n` block in place (the rest of `l` and `x` is
/// neither read nor written): `l` holds A on entry, and its diagonal and strict lower
/// triangle are overwritten by the factors (the upper triangle is left as it was); `x`
/// holds b on entry and the solution on return. For a caller that has no more use for A:
/// in lanes the copy of an M × M matrix is a call to `memcpy`.
#[inline(always)]
pub(crate) fn solve_spd_in_place<T: Real, const M: usize>(
    n: usize,
    l: &mut nalgebra::SMatrix<T, M, M>,
    x: &mut nalgebra::SVector<T, M>,
) {
    // `dinv` holds 1 / D.
    let mut dinv = [T::zero(); M];
    for j in 0..n {
        let mut d = l[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)] * l[(k, k)];
        }
        l[(j, j)] = d;
        dinv[j] = T::one() / d;
        for i in j + 1..n {
            let mut s = l[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)] * l[(k, k)];
            }
            l[(i, j)] = s * dinv[j];
        }
    }
    for i in 0..n {
        for k in 0..i {
            x[i] = x[i] - l[(i, k)] * x[k];
        }
    }
    for i in 0..n {
        x[i] *= dinv[i];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            x[i] = x[i] - l[(k, i)] * x[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A number from the bits of any finite f64 of moderate size, zeros and units included.
    fn entry() -> impl Strategy<Value = f64> {
        prop_oneof![
            -1e3..1e3_f64,
            Just(0.0),
            Just(-0.0),
            Just(1.0),
            (-60i32..60, -1.0..1.0_f64).prop_map(|(e, m)| m * 2f64.powi(e)),
        ]
    }

    fn matrix() -> impl Strategy<Value = Matrix3<f64>> {
        proptest::array::uniform9(entry()).prop_map(|e| Matrix3::from_column_slice(&e))
    }

    fn vector() -> impl Strategy<Value = Vector3<f64>> {
        proptest::array::uniform3(entry()).prop_map(|e| Vector3::from_column_slice(&e))
    }

    fn bits(m: &[f64]) -> Vec<u64> {
        m.iter().map(|x| x.to_bits()).collect()
    }

    proptest! {
        /// The written-out products and sums are nalgebra's, bit for bit.
        #[test]
        fn products_are_nalgebras(a in matrix(), b in matrix(), v in vector()) {
            prop_assert_eq!(bits(mul_mat(&a, &b).as_slice()), bits((a * b).as_slice()));
            prop_assert_eq!(bits(mul_vec(&a, &v).as_slice()), bits((a * v).as_slice()));
            prop_assert_eq!(bits(tr_mul_vec(&a, &v).as_slice()), bits(a.tr_mul(&v).as_slice()));
            prop_assert_eq!(bits(transpose(&a).as_slice()), bits(a.transpose().as_slice()));
            prop_assert_eq!(bits(add_mat(&a, &b).as_slice()), bits((a + b).as_slice()));
            prop_assert_eq!(bits(sub_mat(&a, &b).as_slice()), bits((a - b).as_slice()));
            // Eᵀ v as a product with the transpose, as the inertia's change of frame writes it.
            prop_assert_eq!(
                bits(mul_vec(&transpose(&a), &v).as_slice()),
                bits((a.transpose() * v).as_slice())
            );
        }
    }
}
