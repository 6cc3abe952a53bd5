//! Physical validity of the bodies that enter the dynamics, after fixed joints have merged
//! links: three levels, errors (non-physical), warnings (not realisable), and strict mode.
//!
//! A mass that is negative or not finite, or an inertia about the centre of mass that is not
//! positive semi-definite, is an error: M could lose definiteness. Principal moments that break
//! the triangle inequality belong to no real body but keep M positive definite, so they are a
//! warning unless the description asks for strict mode. The root body and links fixed to it
//! never move, so their inertia cannot matter: a problem there is only a warning.

use super::{symmetric_eigenvalues, Mat3, RobotSpec, PARAMS_PER_BODY};
use crate::error::{Error, Location, Result};

/// Relative tolerance of the checks, times the largest trace of any moving body's inertia
/// about its origin: principal moments of −1e-22 or inertias at the 1e-20 noise level pass.
pub const RELATIVE_TOLERANCE: f64 = 1e-9;

/// One merged body to check: its name, parameters, the links merged into it and where its
/// first inertial was written.
pub(super) struct Merged {
    pub link: String,
    pub params: [f64; PARAMS_PER_BODY],
    pub links: Vec<String>,
    pub mass_at: Option<Location>,
    pub inertia_at: Option<Location>,
}

/// Inertia about the origin from the parameters.
fn inertia_origin(p: &[f64; PARAMS_PER_BODY]) -> Mat3 {
    [[p[4], p[5], p[7]], [p[5], p[6], p[8]], [p[7], p[8], p[9]]]
}

/// Inertia about the centre of mass: I_c = I_o − m (|c|² E − c cᵀ), c = h / m.
fn inertia_com(p: &[f64; PARAMS_PER_BODY]) -> Mat3 {
    let mut ic = inertia_origin(p);
    let m = p[0];
    if m > 0.0 {
        let c = [p[1] / m, p[2] / m, p[3] / m];
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        for (i, row) in ic.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x -= m * (if i == j { cc } else { 0.0 } - c[i] * c[j]);
            }
        }
    }
    ic
}

/// The tolerance for a robot whose moving bodies are `bodies`.
pub(super) fn tolerance(bodies: &[Merged]) -> f64 {
    let scale = bodies
        .iter()
        .map(|b| b.params[4] + b.params[6] + b.params[9])
        .filter(|t| t.is_finite())
        .fold(0.0, f64::max);
    RELATIVE_TOLERANCE * scale.max(f64::MIN_POSITIVE)
}

fn describe(b: &Merged) -> String {
    // Named after its first link with mass: a DH body's joint link is massless.
    match b.links.as_slice() {
        [] => format!("body `{}`", b.link),
        [one] => format!("body `{one}`"),
        [first, rest @ ..] => format!("body `{first}` (with {} merged)", rest.join(", ")),
    }
}

/// A problem with one body: the field, the message, and whether it is only a warning.
fn problem(spec: &RobotSpec, b: &Merged, tol: f64) -> Option<(&'static str, String, bool)> {
    let m = b.params[0];
    if !m.is_finite() || m < 0.0 {
        return Some((
            "mass",
            format!("mass must be finite and ≥ 0, got {m}"),
            false,
        ));
    }
    let ic = inertia_com(&b.params);
    if ic.iter().flatten().any(|x| !x.is_finite()) {
        return Some(("inertia", "inertia is not finite".into(), false));
    }
    let mut e = symmetric_eigenvalues(&ic);
    e.sort_by(f64::total_cmp);
    let moments = format!("[{:.6e}, {:.6e}, {:.6e}]", e[0], e[1], e[2]);
    if e[0] < -tol {
        let msg = format!(
            "inertia about the centre of mass is not positive semi-definite: principal moments {moments}, below the tolerance −{tol:.1e}"
        );
        return Some(("inertia", msg, false));
    }
    let margin = e[2] - (e[0] + e[1]);
    if margin > tol {
        let msg = format!(
            "principal moments {moments} break the triangle inequality by {margin:.6e} kg·m² (largest > sum of the others): no rigid body has them, though M stays positive definite"
        );
        return Some(("inertia", msg, !spec.strict));
    }
    None
}

/// Checks every moving body (errors, or warnings returned) and the root body (warnings only).
pub(super) fn check(spec: &RobotSpec, bodies: &[Merged], root: &Merged) -> Result<Vec<String>> {
    let tol = tolerance(bodies);
    let mut warnings = Vec::new();
    let place = |b: &Merged, field: &str| {
        let loc = if field == "mass" {
            b.mass_at
        } else {
            b.inertia_at
        };
        let mut s = spec.path.display().to_string();
        if let Some(l) = loc {
            s += &format!(":{}:{}", l.line, l.column);
        }
        s
    };
    // A floating base moves: its inertia is checked as a body's, and it must have mass, or
    // nothing resists its linear acceleration.
    if spec.floating && !(root.params[0] > 0.0) {
        let msg = format!(
            "a floating base needs a mass > 0 (the root link and the links fixed to it have {})",
            root.params[0]
        );
        return Err(Error::invalid(
            &spec.path,
            root.mass_at,
            describe(root),
            "mass",
            msg,
        ));
    }
    let base = spec.floating.then_some(root);
    for b in bodies.iter().chain(base) {
        if let Some((field, message, warning)) = problem(spec, b, tol) {
            let item = describe(b);
            if !warning {
                let loc = if field == "mass" {
                    b.mass_at
                } else {
                    b.inertia_at
                };
                return Err(Error::invalid(&spec.path, loc, item, field, message));
            }
            warnings.push(format!(
                "{}: {item}, field `{field}`: {message}",
                place(b, field)
            ));
        }
    }
    if let Some((field, message, _)) = problem(spec, root, tol).filter(|_| !spec.floating) {
        warnings.push(format!(
            "{}: root {}, field `{field}`: ignored, since it never moves: {message}",
            place(root, field),
            describe(root)
        ));
    }
    Ok(warnings)
}
