//! Small 3-D linear algebra on plain arrays for reading descriptions: transforms, URDF's
//! roll-pitch-yaw, and symmetric eigenvalues for inertia checks.

pub type Vec3 = [f64; 3];
pub type Mat3 = [[f64; 3]; 3];

/// A rigid transform: `x_parent = rotation · x_child + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub rotation: Mat3,
    pub translation: Vec3,
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// URDF's origin: translation `xyz`, then fixed-axis roll, pitch, yaw (R = Rz(y) Ry(p) Rx(r)).
    pub fn from_xyz_rpy(xyz: Vec3, rpy: Vec3) -> Self {
        Transform {
            rotation: rpy_matrix(rpy),
            translation: xyz,
        }
    }

    /// `self ∘ other`: first `other`, then `self`.
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: add(self.apply_rotation(other.translation), self.translation),
        }
    }

    pub fn apply_rotation(&self, v: Vec3) -> Vec3 {
        mat_vec(&self.rotation, v)
    }

    pub fn apply(&self, p: Vec3) -> Vec3 {
        add(self.apply_rotation(p), self.translation)
    }

    /// Snaps entries within 1e-15 of 0 or ±1 to the exact value, so that origins written with
    /// rounded π/2 still give the structural zeros that keep the generated code small.
    pub fn snapped(mut self) -> Self {
        for row in &mut self.rotation {
            for x in row.iter_mut() {
                *x = snap(*x);
            }
        }
        for x in &mut self.translation {
            *x = snap(*x);
        }
        self
    }
}

pub(crate) fn snap(x: f64) -> f64 {
    for target in [0.0, 1.0, -1.0] {
        if (x - target).abs() < 1e-15 {
            return target;
        }
    }
    x
}

/// Angles within this of a multiple of π/2 are taken as that multiple. Descriptions print π/2
/// to 10–12 digits (the UR5's URDF has 1.570796326795), which leaves entries of 1e-13 to 1e-9
/// where the author meant 0: each a product in every function, for no physical effect (1e-9
/// rad is a nanometre at a metre).
pub const RIGHT_ANGLE_TOLERANCE: f64 = 1e-9;

/// (sin a, cos a), exact when a is a multiple of π/2 to [`RIGHT_ANGLE_TOLERANCE`].
fn sin_cos_snapped(a: f64) -> (f64, f64) {
    let k = (a / std::f64::consts::FRAC_PI_2).round();
    if (a - k * std::f64::consts::FRAC_PI_2).abs() < RIGHT_ANGLE_TOLERANCE {
        match (k as i64).rem_euclid(4) {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        a.sin_cos()
    }
}

pub fn rpy_matrix([r, p, y]: Vec3) -> Mat3 {
    let (sr, cr) = sin_cos_snapped(r);
    let (sp, cp) = sin_cos_snapped(p);
    let (sy, cy) = sin_cos_snapped(y);
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

pub fn transpose(a: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

pub fn mat_vec(a: &Mat3, v: Vec3) -> Vec3 {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

pub(crate) fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn norm(v: Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Eigenvalues of a symmetric 3×3 matrix (cyclic Jacobi; exact enough for validation).
pub fn symmetric_eigenvalues(a: &Mat3) -> Vec3 {
    let mut m = *a;
    for _ in 0..50 {
        let off = m[0][1].powi(2) + m[0][2].powi(2) + m[1][2].powi(2);
        if off < 1e-30 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if m[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let mut r = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
            r[p][p] = c;
            r[q][q] = c;
            r[p][q] = s;
            r[q][p] = -s;
            m = mat_mul(&transpose(&r), &mat_mul(&m, &r));
        }
    }
    [m[0][0], m[1][1], m[2][2]]
}
