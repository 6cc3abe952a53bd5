//! nalgebra views of the generated dynamics. The generated functions return arrays of rows,
//! while nalgebra's `From<[[f64; C]; R]>` reads an array as columns: these build the matrices
//! entry by entry, so that `m[(i, j)]` is M_ij and C is never silently transposed.

use nalgebra::{SMatrix, SVector};

use crate::{FrameJacobian, RobotDynamics};

/// An array of rows as a matrix, entry by entry (see the module's note on orientation).
pub(crate) fn rows<const R: usize, const C: usize>(a: &[[f64; C]; R]) -> SMatrix<f64, R, C> {
    SMatrix::from_fn(|i, j| a[i][j])
}

/// `SMatrix` / `SVector` forms of M, C, g, τ and Y for every robot with the default functions
/// ([`RobotDynamics`]).
pub trait RobotExt<const N: usize, const P: usize>: RobotDynamics<N, P> {
    /// M(q), with `m[(i, j)] = M_ij`.
    fn mass_smatrix(&self, q: &[f64; N], theta: &[f64; P]) -> SMatrix<f64, N, N> {
        rows(&self.mass_matrix(q, theta))
    }
    /// C(q, q̇), with `c[(i, j)] = C_ij`, so that `c * qd` is the Coriolis torque.
    fn coriolis_smatrix(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        theta: &[f64; P],
    ) -> SMatrix<f64, N, N> {
        rows(&self.coriolis_matrix(q, qd, theta))
    }
    /// g(q).
    fn gravity_svector(&self, q: &[f64; N], theta: &[f64; P]) -> SVector<f64, N> {
        SVector::from(self.gravity(q, theta))
    }
    /// τ = M q̈ + C q̇ + g.
    fn inverse_dynamics_svector(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        theta: &[f64; P],
    ) -> SVector<f64, N> {
        SVector::from(self.inverse_dynamics(q, qd, qdd, theta))
    }
    /// Y(q, q̇, q̈), N × P, with `y * theta = τ`.
    fn regressor_smatrix(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> SMatrix<f64, N, P> {
        rows(&self.regressor(q, qd, qdd))
    }
    /// J(q) of `frame`, 6 × N, `j[(k, i)]` the k-th of (v, ω) per unit q̇_i (for robots
    /// generated with `frame_jacobian`).
    fn frame_jacobian_smatrix(&self, frame: usize, q: &[f64; N]) -> SMatrix<f64, 6, N>
    where
        Self: FrameJacobian<N, P>,
    {
        rows(&self.frame_jacobian(frame, q))
    }
    /// J(q) q̇ of `frame`: [v; ω] in world axes.
    fn frame_velocity_svector(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> SVector<f64, 6>
    where
        Self: FrameJacobian<N, P>,
    {
        SVector::from(self.frame_velocity(frame, q, qd))
    }
    /// J̇ q̇ of `frame`.
    fn frame_acceleration_bias_svector(
        &self,
        frame: usize,
        q: &[f64; N],
        qd: &[f64; N],
    ) -> SVector<f64, 6>
    where
        Self: FrameJacobian<N, P>,
    {
        SVector::from(self.frame_acceleration_bias(frame, q, qd))
    }
}

impl<R: RobotDynamics<N, P>, const N: usize, const P: usize> RobotExt<N, P> for R {}
