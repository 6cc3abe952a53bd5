//! Standard inertial parameters: building them from mass, centre of mass and inertia, folding
//! a payload into a body, and keeping an estimate physically consistent.
//!
//! Per body `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, inertia about the body origin.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Parameters per moving body.
pub const PER_BODY: usize = 10;

/// Parameters of a body with `mass` at `com` (body frame) and `inertia_com` about the centre
/// of mass in body axes.
pub fn from_com(mass: f64, com: [f64; 3], inertia_com: [[f64; 3]; 3]) -> [f64; PER_BODY] {
    let c = Vector3::from(com);
    let ic = Matrix3::from_fn(|i, j| inertia_com[i][j]);
    let io = ic + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * mass;
    let h = c * mass;
    [
        mass,
        h.x,
        h.y,
        h.z,
        io[(0, 0)],
        io[(0, 1)],
        io[(1, 1)],
        io[(0, 2)],
        io[(1, 2)],
        io[(2, 2)],
    ]
}

/// The inertia about the body origin of one body's parameters, as a matrix.
pub fn inertia_origin(body: &[f64]) -> Matrix3<f64> {
    Matrix3::new(
        body[4], body[5], body[7], body[5], body[6], body[8], body[7], body[8], body[9],
    )
}

/// Adds a point mass at `point` (body frame) to the parameters of one body.
pub fn add_point_mass(body: &mut [f64], mass: f64, point: [f64; 3]) {
    let p = from_com(mass, point, [[0.0; 3]; 3]);
    for (b, x) in body.iter_mut().zip(p) {
        *b += x;
    }
}

/// Mass, centre of mass and inertia about the centre of mass of one body's parameters
/// (`None` for the centre of mass of a massless body).
pub fn to_com(body: &[f64]) -> (f64, Option<Vector3<f64>>, Matrix3<f64>) {
    let m = body[0];
    let h = Vector3::new(body[1], body[2], body[3]);
    let io = inertia_origin(body);
    if m > 0.0 {
        let c = h / m;
        (
            m,
            Some(c),
            io - (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m,
        )
    } else {
        (m, None, io)
    }
}

/// Whether one body's parameters describe a rigid body: m ≥ 0, inertia about the centre of
/// mass positive semi-definite with principal moments obeying the triangle inequality.
pub fn is_physical(body: &[f64], tol: f64) -> bool {
    let (m, _, ic) = to_com(body);
    if m < 0.0 || body.iter().any(|x| !x.is_finite()) {
        return false;
    }
    let mut e: Vec<f64> = SymmetricEigen::new(ic)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    e.sort_by(f64::total_cmp);
    e[0] >= -tol && e[2] <= e[0] + e[1] + tol
}

/// Projects one body's estimate onto physically consistent parameters: mass at least
/// `min_mass`, and the second moment of the mass distribution about the centre of mass,
/// Σ = ½ tr(I_c) E − I_c, positive semi-definite (its eigenvalues clipped at zero). Σ ⪰ 0 is
/// exactly "I_c ⪰ 0 and its principal moments obey the triangle inequality". The centre of
/// mass is kept.
pub fn project_physical(body: &mut [f64], min_mass: f64) {
    let m = body[0].max(min_mass);
    let h = Vector3::new(body[1], body[2], body[3]);
    let c = h / m;
    let io = inertia_origin(body);
    let ic = io - (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m;
    let sigma = Matrix3::identity() * (0.5 * ic.trace()) - ic;
    let mut eig = SymmetricEigen::new(sigma);
    for x in eig.eigenvalues.iter_mut() {
        *x = x.max(0.0);
    }
    let sigma = eig.recompose();
    let ic = Matrix3::identity() * sigma.trace() - sigma;
    let p = from_com(
        m,
        [c.x, c.y, c.z],
        std::array::from_fn(|i| std::array::from_fn(|j| ic[(i, j)])),
    );
    body.copy_from_slice(&p);
}
