//! Spatial (6-D) algebra as pairs of 3-vectors and 3x3 blocks (Featherstone 2008, *Rigid Body
//! Dynamics Algorithms*, ch. 2).
//!
//! Every spatial quantity is expressed in one body's frame, about that frame's origin. Motion
//! vectors are `(angular, linear)` = `(ω, v)` with `v` the velocity of the point at the frame
//! origin; force vectors are `(moment about the origin, force)` = `(n, f)`. 6x6 matrices are never
//! formed: the pairs and blocks save the zero and skew-symmetric blocks a 6x6 product would
//! multiply out.

use nalgebra::{Matrix3, Vector3};

/// The skew-symmetric cross-product matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub(crate) fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `m v`, written out element by element (nalgebra's generic product is not always inlined
/// in the hot loops).
#[inline(always)]
pub(crate) fn mat_vec(m: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        m[(0, 0)] * v.x + m[(0, 1)] * v.y + m[(0, 2)] * v.z,
        m[(1, 0)] * v.x + m[(1, 1)] * v.y + m[(1, 2)] * v.z,
        m[(2, 0)] * v.x + m[(2, 1)] * v.y + m[(2, 2)] * v.z,
    )
}

/// `mᵀ v`, written out element by element.
#[inline(always)]
pub(crate) fn mat_tr_vec(m: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        m[(0, 0)] * v.x + m[(1, 0)] * v.y + m[(2, 0)] * v.z,
        m[(0, 1)] * v.x + m[(1, 1)] * v.y + m[(2, 1)] * v.z,
        m[(0, 2)] * v.x + m[(1, 2)] * v.y + m[(2, 2)] * v.z,
    )
}

/// `a b`, written out column by column.
#[inline(always)]
pub(crate) fn mat_mul(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    let c0 = mat_vec(a, &Vector3::new(b[(0, 0)], b[(1, 0)], b[(2, 0)]));
    let c1 = mat_vec(a, &Vector3::new(b[(0, 1)], b[(1, 1)], b[(2, 1)]));
    let c2 = mat_vec(a, &Vector3::new(b[(0, 2)], b[(1, 2)], b[(2, 2)]));
    Matrix3::from_columns(&[c0, c1, c2])
}

/// `r s rᵀ` for a symmetric `s` (only the upper triangle of the result is computed).
#[inline(always)]
pub(crate) fn rotate_symmetric(r: &Matrix3<f64>, s: &Matrix3<f64>) -> Matrix3<f64> {
    // t = r s, then (t rᵀ)_ij = t_i · r_j (rows).
    let t = mat_mul(r, s);
    let e =
        |i: usize, j: usize| t[(i, 0)] * r[(j, 0)] + t[(i, 1)] * r[(j, 1)] + t[(i, 2)] * r[(j, 2)];
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// A spatial motion vector (velocity or acceleration) in some body frame.
///
/// `angular` in rad/s (rad/s² for accelerations); `linear` in m/s (m/s²): the velocity of the
/// body-fixed point at the frame origin (for accelerations, its spatial derivative, not the
/// classical acceleration of that point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Angular part ω, rad/s or rad/s².
    pub angular: Vector3<f64>,
    /// Linear part v at the frame origin, m/s or m/s².
    pub linear: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Motion {
        Motion {
            angular: Vector3::zeros(),
            linear: Vector3::zeros(),
        }
    }

    /// Spatial cross product of motions `self ×ₘ m` (Featherstone Eq. 2.31):
    /// `(ω × ω₂, ω × v₂ + v × ω₂)`.
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(&m.angular),
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        }
    }

    /// Spatial cross product of a motion with a force `self ×* f` (Featherstone Eq. 2.32):
    /// `(ω × n + v × f, ω × f)`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            moment: self.angular.cross(&f.moment) + self.linear.cross(&f.force),
            force: self.angular.cross(&f.force),
        }
    }

    /// Component-wise sum.
    #[inline(always)]
    pub fn add(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.angular + m.angular,
            linear: self.linear + m.linear,
        }
    }

    /// Scales both parts by `s`.
    #[inline(always)]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            angular: self.angular * s,
            linear: self.linear * s,
        }
    }

    /// The power pairing `m · f = ω·n + v·f` (W for velocity and force).
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.moment) + self.linear.dot(&f.force)
    }
}

/// A spatial force vector in some body frame: `moment` about the frame origin (N·m) and `force`
/// (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force {
    /// Moment n about the frame origin, N·m.
    pub moment: Vector3<f64>,
    /// Force f, N.
    pub force: Vector3<f64>,
}

impl Force {
    /// The zero force.
    pub fn zero() -> Force {
        Force {
            moment: Vector3::zeros(),
            force: Vector3::zeros(),
        }
    }

    /// Component-wise sum.
    #[inline(always)]
    pub fn add(&self, f: &Force) -> Force {
        Force {
            moment: self.moment + f.moment,
            force: self.force + f.force,
        }
    }

    /// Component-wise difference.
    #[inline(always)]
    pub fn sub(&self, f: &Force) -> Force {
        Force {
            moment: self.moment - f.moment,
            force: self.force - f.force,
        }
    }

    /// Scales both parts by `s`.
    #[inline(always)]
    pub fn scale(&self, s: f64) -> Force {
        Force {
            moment: self.moment * s,
            force: self.force * s,
        }
    }
}

/// A rigid transform `X` from a child frame to its parent: `x_parent = rotation · x_child +
/// translation` (rotation unitless, translation in m: the child origin in the parent frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotation matrix, child axes in parent coordinates.
    pub rotation: Matrix3<f64>,
    /// Child origin in parent coordinates, m.
    pub translation: Vector3<f64>,
}

impl Transform {
    /// The identity transform.
    pub fn identity() -> Transform {
        Transform {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// Composition `self ∘ other` (other maps c→b, self maps b→a; result maps c→a).
    #[inline(always)]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: mat_vec(&self.rotation, &other.translation) + self.translation,
        }
    }

    /// Maps a point from child to parent coordinates.
    #[inline(always)]
    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        mat_vec(&self.rotation, p) + self.translation
    }

    /// Motion from child to parent coordinates: `ω_p = R ω`, `v_p = R v + p × ω_p`.
    #[inline(always)]
    pub fn motion_to_parent(&self, m: &Motion) -> Motion {
        let angular = mat_vec(&self.rotation, &m.angular);
        Motion {
            angular,
            linear: mat_vec(&self.rotation, &m.linear) + self.translation.cross(&angular),
        }
    }

    /// Motion from parent to child coordinates: `ω = Rᵀ ω_p`, `v = Rᵀ (v_p − p × ω_p)`.
    #[inline(always)]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            angular: mat_tr_vec(&self.rotation, &m.angular),
            linear: mat_tr_vec(
                &self.rotation,
                &(m.linear - self.translation.cross(&m.angular)),
            ),
        }
    }

    /// Force from child to parent coordinates: `f_p = R f`, `n_p = R n + p × f_p`.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let force = mat_vec(&self.rotation, &f.force);
        Force {
            moment: mat_vec(&self.rotation, &f.moment) + self.translation.cross(&force),
            force,
        }
    }

    /// Force from parent to child coordinates: `f = Rᵀ f_p`, `n = Rᵀ (n_p − p × f_p)`.
    #[inline(always)]
    pub fn force_to_child(&self, f: &Force) -> Force {
        Force {
            moment: mat_tr_vec(
                &self.rotation,
                &(f.moment - self.translation.cross(&f.force)),
            ),
            force: mat_tr_vec(&self.rotation, &f.force),
        }
    }
}

/// A symmetric spatial inertia (rigid or articulated) about a frame origin, as 3x3 blocks:
/// it maps a motion `(ω, v)` to the force `(n, f) = (A ω + B v, Bᵀ ω + C v)`.
///
/// For a rigid body of mass m, centre of mass c and inertia `I_c` about the centre of mass:
/// `A = I_c − m [c]×²` (kg·m²), `B = m [c]×` (kg·m), `C = m 1` (kg). Articulated-body inertias have
/// a general symmetric `C` and a general `B`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia {
    /// Angular-angular block `A`, kg·m² (symmetric).
    pub angular: Matrix3<f64>,
    /// Coupling block `B` (moment per unit linear velocity), kg·m.
    pub coupling: Matrix3<f64>,
    /// Linear-linear block `C`, kg (symmetric).
    pub linear: Matrix3<f64>,
}

impl SpatialInertia {
    /// The zero inertia.
    pub fn zero() -> SpatialInertia {
        SpatialInertia {
            angular: Matrix3::zeros(),
            coupling: Matrix3::zeros(),
            linear: Matrix3::zeros(),
        }
    }

    /// The inertia of a rigid body of `mass` (kg) with centre of mass `com` (m, frame
    /// coordinates) and `inertia_com` (kg·m², about the com, frame axes).
    pub fn rigid(mass: f64, com: &Vector3<f64>, inertia_com: &Matrix3<f64>) -> SpatialInertia {
        let c = skew(com);
        SpatialInertia {
            angular: inertia_com - c * c * mass,
            coupling: c * mass,
            linear: Matrix3::identity() * mass,
        }
    }

    /// `I · m`: the momentum (or force) of motion `m`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            moment: mat_vec(&self.angular, &m.angular) + mat_vec(&self.coupling, &m.linear),
            force: mat_tr_vec(&self.coupling, &m.angular) + mat_vec(&self.linear, &m.linear),
        }
    }

    /// Component-wise sum.
    #[inline(always)]
    pub fn add_assign(&mut self, o: &SpatialInertia) {
        self.angular += o.angular;
        self.coupling += o.coupling;
        self.linear += o.linear;
    }

    /// Subtracts the rank-one term `u uᵀ / d` for a force-like `u` (ABA Eq. 7.43 update
    /// `Iᵃ = I − U D⁻¹ Uᵀ`).
    #[inline(always)]
    pub fn sub_rank_one(&mut self, u: &Force, inv_d: f64) {
        let un = u.moment * inv_d;
        let uf = u.force * inv_d;
        self.angular -= un * u.moment.transpose();
        self.coupling -= un * u.force.transpose();
        self.linear -= uf * u.force.transpose();
    }

    /// The inertia expressed in the parent frame of transform `x` (child → parent):
    /// `X* I X⁻¹`, first rotating every block, then shifting the origin by `p`:
    /// `A' = A − B[p] + [p]Bᵀ − [p]C[p]` (and `[p]Bᵀ = −(B[p])ᵀ`), `B' = B + [p]C`, `C' = C`.
    #[inline(always)]
    pub fn to_parent(&self, x: &Transform) -> SpatialInertia {
        let r = &x.rotation;
        let a = rotate_symmetric(r, &self.angular);
        let b = mat_mul(&mat_mul(r, &self.coupling), &r.transpose());
        let c = rotate_symmetric(r, &self.linear);
        let p = skew(&x.translation);
        let pc = p * c;
        let bp = b * p;
        SpatialInertia {
            angular: a - bp - bp.transpose() - pc * p,
            coupling: b + pc,
            linear: c,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector6};

    fn sample_transform() -> Transform {
        Transform {
            rotation: *Rotation3::from_euler_angles(0.3, -0.7, 1.1).matrix(),
            translation: Vector3::new(0.2, -0.5, 0.9),
        }
    }

    fn motion() -> Motion {
        Motion {
            angular: Vector3::new(0.4, -1.2, 0.7),
            linear: Vector3::new(-0.3, 0.8, 2.0),
        }
    }

    #[test]
    fn power_is_frame_invariant() {
        let x = sample_transform();
        let m = motion();
        let f = Force {
            moment: Vector3::new(1.0, 2.0, -3.0),
            force: Vector3::new(-0.5, 0.25, 4.0),
        };
        let p_child = m.dot(&f);
        let p_parent = x.motion_to_parent(&m).dot(&x.force_to_parent(&f));
        assert!((p_child - p_parent).abs() < 1e-12);
    }

    #[test]
    fn round_trips() {
        let x = sample_transform();
        let m = motion();
        let back = x.motion_to_child(&x.motion_to_parent(&m));
        assert!((back.angular - m.angular).norm() < 1e-14);
        assert!((back.linear - m.linear).norm() < 1e-14);
        let f = Force {
            moment: m.linear,
            force: m.angular,
        };
        let back = x.force_to_child(&x.force_to_parent(&f));
        assert!((back.moment - f.moment).norm() < 1e-14);
        assert!((back.force - f.force).norm() < 1e-14);
    }

    #[test]
    fn inertia_transform_matches_momentum_transform() {
        // X* (I (X⁻¹ m_p)) must equal (X* I X⁻¹) m_p for any parent-frame motion m_p.
        let x = sample_transform();
        let inertia = SpatialInertia::rigid(
            2.5,
            &Vector3::new(0.1, 0.2, -0.3),
            &Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.5),
        );
        let mp = motion();
        let direct = x.force_to_parent(&inertia.mul_motion(&x.motion_to_child(&mp)));
        let moved = inertia.to_parent(&x).mul_motion(&mp);
        assert!((direct.moment - moved.moment).norm() < 1e-12);
        assert!((direct.force - moved.force).norm() < 1e-12);
    }

    #[test]
    fn rigid_inertia_kinetic_energy() {
        // Point mass 2 kg at c = (1,0,0), spinning at ω = (0,0,3) about the origin: v_com = 3 m/s,
        // kinetic energy = ½ m v² = 9 J.
        let inertia = SpatialInertia::rigid(2.0, &Vector3::new(1.0, 0.0, 0.0), &Matrix3::zeros());
        let m = Motion {
            angular: Vector3::new(0.0, 0.0, 3.0),
            linear: Vector3::zeros(),
        };
        assert!((0.5 * m.dot(&inertia.mul_motion(&m)) - 9.0).abs() < 1e-12);
        // The 6x6 matrix is symmetric.
        let mut full = nalgebra::Matrix6::zeros();
        for k in 0..6 {
            let mut e = Vector6::zeros();
            e[k] = 1.0;
            let f = inertia.mul_motion(&Motion {
                angular: Vector3::new(e[0], e[1], e[2]),
                linear: Vector3::new(e[3], e[4], e[5]),
            });
            for r in 0..3 {
                full[(r, k)] = f.moment[r];
                full[(r + 3, k)] = f.force[r];
            }
        }
        assert!((full - full.transpose()).norm() < 1e-14);
    }

    #[test]
    fn cross_products_are_derivatives_of_transforms() {
        // d/dt (X(t)⁻¹ m) at X = identity with body velocity u equals −u ×ₘ m; check the dual
        // identity (u ×ₘ m) · f = −m · (u ×* f).
        let u = motion();
        let m = Motion {
            angular: Vector3::new(1.0, 0.5, -0.2),
            linear: Vector3::new(0.0, 2.0, 1.0),
        };
        let f = Force {
            moment: Vector3::new(0.3, -0.1, 0.6),
            force: Vector3::new(1.5, 0.2, -0.9),
        };
        let lhs = u.cross_motion(&m).dot(&f);
        let rhs = -m.dot(&u.cross_force(&f));
        assert!((lhs - rhs).abs() < 1e-12);
    }
}
