//! Spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 2; Pinocchio's `spatial/`).
//!
//! Every spatial vector is stored `[linear; angular]`. A placement `aMb` ([`Se3`]) maps coordinates of
//! frame *b* into frame *a*: `p_a = R p_b + t`. Motions (twists) and forces (wrenches) are expressed at
//! the origin of the frame whose axes they use.

use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};

/// The skew-symmetric matrix `[a]×` such that `[a]× b = a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation from URDF roll-pitch-yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes x, y, z).
pub fn rpy_to_matrix(rpy: &Vector3<f64>) -> Matrix3<f64> {
    let (sr, cr) = rpy.x.sin_cos();
    let (sp, cp) = rpy.y.sin_cos();
    let (sy, cy) = rpy.z.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// A rigid placement `aMb = (R, t)`: rotation and translation of frame *b* seen from frame *a*.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// Rotation `R` (columns are *b*'s axes in *a*).
    pub rotation: Matrix3<f64>,
    /// Translation `t`: *b*'s origin in *a*.
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity placement.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// Placement from a rotation and a translation.
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// Placement from a unit quaternion and a translation.
    pub fn from_quaternion(q: &UnitQuaternion<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation: q.to_rotation_matrix().into_inner(),
            translation,
        }
    }

    /// Composition `aMc = aMb * bMc`.
    #[inline]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// Inverse `bMa = aMb⁻¹ = (Rᵀ, −Rᵀt)`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.transpose();
        Se3 {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// Transforms a point of *b* into *a*: `R p + t`.
    #[inline]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// Transforms a point of *a* into *b*: `Rᵀ (p − t)`.
    #[inline]
    pub fn act_inv_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.tr_mul(&(p - self.translation))
    }

    /// Motion action `aXb m`: `ω_a = R ω`, `v_a = R v + t × ω_a`.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion {
            linear: self.rotation * m.linear + self.translation.cross(&angular),
            angular,
        }
    }

    /// Inverse motion action `bXa m`: `ω_b = Rᵀ ω`, `v_b = Rᵀ (v − t × ω)`.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self
                .rotation
                .tr_mul(&(m.linear - self.translation.cross(&m.angular))),
            angular: self.rotation.tr_mul(&m.angular),
        }
    }

    /// Force action `aX*b f`: `f_a = R f`, `n_a = R n + t × f_a`.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            linear,
            angular: self.rotation * f.angular + self.translation.cross(&linear),
        }
    }

    /// Inverse force action `bX*a f`: `f_b = Rᵀ f`, `n_b = Rᵀ (n − t × f)`.
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        Force {
            linear: self.rotation.tr_mul(&f.linear),
            angular: self
                .rotation
                .tr_mul(&(f.angular - self.translation.cross(&f.linear))),
        }
    }

    /// The 6×6 motion transform `aXb = [[R, [t]×R], [0, R]]`.
    pub fn to_action_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let r = self.rotation;
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        x.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(skew(&self.translation) * r));
        x
    }

    /// The homogeneous 4×4 matrix `[[R, t], [0, 1]]`.
    pub fn to_homogeneous(&self) -> nalgebra::Matrix4<f64> {
        let mut h = nalgebra::Matrix4::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        h.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        h
    }

    /// The rotation as a unit quaternion.
    pub fn quaternion(&self) -> UnitQuaternion<f64> {
        // Shepperd's method on the (orthonormal) matrix; `from_matrix` iterates to a tolerance.
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
            self.rotation,
        ))
    }
}

impl std::ops::Mul for Se3 {
    type Output = Se3;
    fn mul(self, rhs: Se3) -> Se3 {
        self.compose(&rhs)
    }
}

/// A spatial motion vector (twist or spatial acceleration) `[v; ω]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Linear part: velocity of the point at the frame origin.
    pub linear: Vector3<f64>,
    /// Angular part ω.
    pub angular: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Self {
        Self::default()
    }

    /// From linear and angular parts.
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// From a 6-vector `[v; ω]`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            linear: v.fixed_rows::<3>(0).into(),
            angular: v.fixed_rows::<3>(3).into(),
        }
    }

    /// As a 6-vector `[v; ω]`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }

    /// Motion cross product `m × n = [ω×v_n + v×ω_n; ω×ω_n]` (Featherstone's `crm`).
    #[inline]
    pub fn cross(&self, n: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&n.linear) + self.linear.cross(&n.angular),
            angular: self.angular.cross(&n.angular),
        }
    }

    /// Dual cross product `m ×* f = [ω×f; ω×n + v×f]` (Featherstone's `crf`).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }

    /// The 6×6 matrix of `m ×`.
    pub fn cross_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let w = skew(&self.angular);
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        x.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&skew(&self.linear));
        x
    }

    /// The 6×6 matrix of `m ×*` (equal to `−(m ×)ᵀ`).
    pub fn cross_force_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let w = skew(&self.angular);
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&skew(&self.linear));
        x
    }

    /// Power pairing `m · f = v·f + ω·n`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    fn add(self, o: Motion) -> Motion {
        Motion {
            linear: self.linear + o.linear,
            angular: self.angular + o.angular,
        }
    }
}

impl std::ops::Sub for Motion {
    type Output = Motion;
    fn sub(self, o: Motion) -> Motion {
        Motion {
            linear: self.linear - o.linear,
            angular: self.angular - o.angular,
        }
    }
}

impl std::ops::Mul<f64> for Motion {
    type Output = Motion;
    fn mul(self, s: f64) -> Motion {
        Motion {
            linear: self.linear * s,
            angular: self.angular * s,
        }
    }
}

/// A spatial force vector (wrench) `[f; n]`, the moment taken about the frame origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Linear part: the force.
    pub linear: Vector3<f64>,
    /// Angular part: the moment about the frame origin.
    pub angular: Vector3<f64>,
}

impl Force {
    /// The zero wrench.
    pub fn zero() -> Self {
        Self::default()
    }

    /// From force and moment.
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// From a 6-vector `[f; n]`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            linear: v.fixed_rows::<3>(0).into(),
            angular: v.fixed_rows::<3>(3).into(),
        }
    }

    /// As a 6-vector `[f; n]`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }

    /// The moment about another point `p` of the same frame: `n_p = n − p × f`.
    pub fn moment_about(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.angular - p.cross(&self.linear)
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    fn add(self, o: Force) -> Force {
        Force {
            linear: self.linear + o.linear,
            angular: self.angular + o.angular,
        }
    }
}

impl std::ops::AddAssign for Force {
    fn add_assign(&mut self, o: Force) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    fn sub(self, o: Force) -> Force {
        Force {
            linear: self.linear - o.linear,
            angular: self.angular - o.angular,
        }
    }
}

impl std::ops::Neg for Force {
    type Output = Force;
    fn neg(self) -> Force {
        Force {
            linear: -self.linear,
            angular: -self.angular,
        }
    }
}

/// Spatial inertia of a rigid body: mass `m`, centre of mass `c` and rotational inertia `I_c` about
/// the centre of mass, all in the body frame.
///
/// Applied to a motion: `f = m (v − c × ω)`, `n = I_c ω + c × f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Centre of mass `c` in the body frame (m).
    pub lever: Vector3<f64>,
    /// Rotational inertia `I_c` about the centre of mass, body axes (kg·m²).
    pub rotational: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// The zero inertia (massless body).
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            lever: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass and rotational inertia about the centre of mass.
    pub fn new(mass: f64, lever: Vector3<f64>, rotational: Matrix3<f64>) -> Self {
        Self {
            mass,
            lever,
            rotational,
        }
    }

    /// `I v`: the momentum of a body moving with twist `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        let linear = (v.linear - self.lever.cross(&v.angular)) * self.mass;
        Force {
            linear,
            angular: self.rotational * v.angular + self.lever.cross(&linear),
        }
    }

    /// The inertia expressed in frame *a* given `aMb` (this inertia in *b*): `c_a = R c + t`,
    /// `I_a = R I_c Rᵀ`.
    pub fn transformed(&self, m: &Se3) -> Inertia {
        Inertia {
            mass: self.mass,
            lever: m.act_point(&self.lever),
            rotational: m.rotation * self.rotational * m.rotation.transpose(),
        }
    }

    /// Sum of two inertias in the same frame (combined mass, centre of mass, parallel-axis theorem).
    pub fn add(&self, o: &Inertia) -> Inertia {
        let mass = self.mass + o.mass;
        if mass <= 0.0 {
            return Inertia {
                mass: 0.0,
                lever: Vector3::zeros(),
                rotational: self.rotational + o.rotational,
            };
        }
        let lever = (self.lever * self.mass + o.lever * o.mass) / mass;
        let d1 = self.lever - lever;
        let d2 = o.lever - lever;
        let shift = |m: f64, d: &Vector3<f64>| -> Matrix3<f64> {
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
        };
        Inertia {
            mass,
            lever,
            rotational: self.rotational + o.rotational + shift(self.mass, &d1) + shift(o.mass, &d2),
        }
    }

    /// The 6×6 matrix `[[m E, −m[c]×], [m[c]×, I_c − m[c]×[c]×]]`.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let mut y = Matrix6::zeros();
        let cx = skew(&self.lever);
        let mcx = cx * self.mass;
        y.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        y.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mcx));
        y.fixed_view_mut::<3, 3>(3, 0).copy_from(&mcx);
        y.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(self.rotational - mcx * cx));
        y
    }

    /// Kinetic energy `½ vᵀ I v` of the body moving with twist `v`.
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&self.mul_motion(v))
    }
}

/// A spatial inertia about the world origin in world axes, in the 10-parameter form used for
/// composite inertias: mass `m`, first moment `h = m c`, rotational inertia `I_O` about the origin.
/// Sums of bodies are sums of the parameters; applied to a twist `[v_O; ω]` it gives the momentum
/// `[m v_O − h × ω; h × v_O + I_O ω]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldInertia {
    /// Mass.
    pub mass: f64,
    /// First moment `m c` (c the centre of mass in world).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the world origin, world axes.
    pub rotational: Matrix3<f64>,
}

impl Default for WorldInertia {
    fn default() -> Self {
        WorldInertia {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }
}

impl WorldInertia {
    /// Body inertia `inertia` (in its body frame) seen from the world through `oMi`:
    /// `c = R c_b + t`, `I_O = R I_c Rᵀ + m (|c|² E − c cᵀ)`.
    pub fn from_body(inertia: &Inertia, o_m_i: &Se3) -> WorldInertia {
        let c = o_m_i.act_point(&inertia.lever);
        let r = &o_m_i.rotation;
        let m = inertia.mass;
        WorldInertia {
            mass: m,
            first_moment: c * m,
            rotational: r * inertia.rotational * r.transpose()
                + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m,
        }
    }

    /// The momentum `[m v − h × ω; h × v + I_O ω]` of twist `[v; ω]` (a 6-vector, world).
    #[inline]
    pub fn mul_vector(&self, t: &[f64]) -> Vector6<f64> {
        let v = Vector3::new(t[0], t[1], t[2]);
        let w = Vector3::new(t[3], t[4], t[5]);
        let f = v * self.mass - self.first_moment.cross(&w);
        let n = self.first_moment.cross(&v) + self.rotational * w;
        Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z)
    }
}

impl std::ops::AddAssign for WorldInertia {
    fn add_assign(&mut self, o: WorldInertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// Applies a 6×6 matrix to a motion, returning a force (used for articulated inertias).
#[inline]
pub fn mat6_mul_motion(y: &Matrix6<f64>, m: &Motion) -> Force {
    Force::from_vector(&(y * m.to_vector()))
}

/// Congruence `X*ᵀ Y X⁻¹` that expresses a 6×6 inertia-like matrix given in frame *b* in frame *a*,
/// for `aMb`: `Y_a = X_f Y_b X_fᵀ` with the force transform `X_f = [[R, 0], [[t]×R, R]]`.
pub fn transform_inertia_matrix(m: &Se3, y: &Matrix6<f64>) -> Matrix6<f64> {
    // Rotate the four blocks, then shift by t.
    let r = m.rotation;
    let a = r * y.fixed_view::<3, 3>(0, 0) * r.transpose();
    let b = r * y.fixed_view::<3, 3>(0, 3) * r.transpose();
    let d = r * y.fixed_view::<3, 3>(3, 3) * r.transpose();
    let tx = skew(&m.translation);
    // X_f = [[E, 0], [tx, E]] applied on both sides of [[a, b], [bᵀ, d]].
    let b2 = b + a * tx.transpose();
    let d2 = d + tx * b + b.transpose() * tx.transpose() + tx * a * tx.transpose();
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&b2);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&b2.transpose());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&d2);
    out
}

/// SO(3) exponential (Rodrigues): `exp([ω]×)`.
pub fn exp3(w: &Vector3<f64>) -> Matrix3<f64> {
    UnitQuaternion::from_scaled_axis(*w)
        .to_rotation_matrix()
        .into_inner()
}

/// SO(3) logarithm `log(R)` as a rotation vector (axis · angle, angle ∈ [0, π]). Robust to a matrix
/// that is orthonormal only to round-off (Shepperd's quaternion extraction, then `2 atan2(‖v‖, w)`).
pub fn log3(r: &Matrix3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r));
    let (w, v) = (q.w, q.imag());
    let (w, v) = if w < 0.0 { (-w, -v) } else { (w, v) };
    let n = v.norm();
    if n < 1e-300 {
        return Vector3::zeros();
    }
    v * (2.0 * n.atan2(w) / n)
}

/// SE(3) exponential of a twist `ν = [v; ω]` integrated over unit time: `(exp([ω]×), V(ω) v)` with
/// `V = E + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²`.
pub fn exp6(nu: &Motion) -> Se3 {
    let w = nu.angular;
    let theta2 = w.norm_squared();
    let wx = skew(&w);
    let (b, c) = if theta2 < 1e-8 {
        // Taylor series to O(θ⁴).
        (0.5 - theta2 / 24.0, 1.0 / 6.0 - theta2 / 120.0)
    } else {
        let theta = theta2.sqrt();
        (
            (1.0 - theta.cos()) / theta2,
            (theta - theta.sin()) / (theta2 * theta),
        )
    };
    let v_mat = Matrix3::identity() + wx * b + wx * wx * c;
    Se3 {
        rotation: exp3(&w),
        translation: v_mat * nu.linear,
    }
}

/// SE(3) logarithm: the twist `ν` with `exp6(ν) = M`.
pub fn log6(m: &Se3) -> Motion {
    let w = log3(&m.rotation);
    let theta2 = w.norm_squared();
    let wx = skew(&w);
    // V⁻¹ = E − ½[ω]× + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [ω]×²
    let k = if theta2 < 1e-8 {
        1.0 / 12.0 + theta2 / 720.0
    } else {
        let theta = theta2.sqrt();
        1.0 / theta2 - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    let v_inv = Matrix3::identity() - wx * 0.5 + wx * wx * k;
    Motion {
        linear: v_inv * m.translation,
        angular: w,
    }
}
