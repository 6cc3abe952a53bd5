//! Numeric evaluation of a derivation by interpreting its graph: what `symdyn-derive eval`
//! prints, and an oracle for the generated code that shares none of its emission.

use serde::Serialize;

use crate::derivation::Derivation;
use crate::expr::{Id, Var};
use crate::model::Model;

/// A state at which to evaluate; `v` and `a` only for the Slotine–Li regressor.
pub struct State<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub va: Option<(&'a [f64], &'a [f64])>,
    pub theta: &'a [f64],
}

#[derive(Serialize, Debug, Clone)]
pub struct Evaluation {
    pub dof: usize,
    pub joint_names: Vec<String>,
    pub param_names: Vec<String>,
    pub params: Vec<f64>,
    #[serde(rename = "M")]
    pub m: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    pub g: Vec<f64>,
    pub tau: Vec<f64>,
    #[serde(rename = "Y")]
    pub y: Vec<Vec<f64>>,
    #[serde(rename = "Y_sl", skip_serializing_if = "Option::is_none")]
    pub y_sl: Option<Vec<Vec<f64>>>,
    /// Y's columns of the base parameters: τ = Y_base β.
    #[serde(rename = "Y_base")]
    pub y_base: Vec<Vec<f64>>,
    /// β of `params`.
    pub params_base: Vec<f64>,
    pub param_base_names: Vec<String>,
    /// Each β as a combination of standard parameters.
    pub param_base_formulas: Vec<String>,
    /// φ of the description and its names (`<joint>.fv`, `.fc`, `.fo`, `.ia`).
    pub friction_params: Vec<f64>,
    pub friction_param_names: Vec<String>,
}

/// Evaluates everything at `state`; `tau` is M q̈ + C q̇ + g computed by the graph's own τ.
pub fn evaluate(model: &Model, d: &Derivation, state: &State) -> Evaluation {
    let n = d.dof;
    let value = |v: Var| match v {
        Var::Q(i) => state.q[i as usize],
        Var::Qd(i) => state.qd[i as usize],
        Var::Qdd(i) => state.qdd[i as usize],
        Var::V(i) => state.va.map_or(0.0, |(v, _)| v[i as usize]),
        Var::A(i) => state.va.map_or(0.0, |(_, a)| a[i as usize]),
        Var::Theta(i) => state.theta[i as usize],
        // Only the generated code's all-direction derivatives have seeds; none is evaluated here.
        Var::Dir(_) => 0.0,
    };
    let mut roots: Vec<Id> = Vec::new();
    roots.extend(d.mass.iter().flatten());
    roots.extend(d.coriolis.iter().flatten());
    roots.extend(&d.gravity);
    roots.extend(&d.tau);
    roots.extend(d.regressor.iter().flatten());
    if state.va.is_some() {
        roots.extend(d.regressor_sl.iter().flatten());
    }
    let vals = d.graph.eval(&roots, value);
    let mut it = vals.into_iter();
    let mut take = |rows: usize, cols: usize| -> Vec<Vec<f64>> {
        (0..rows)
            .map(|_| (0..cols).map(|_| it.next().unwrap()).collect())
            .collect()
    };
    let m = take(n, n);
    let c = take(n, n);
    let g = take(1, n).remove(0);
    let tau = take(1, n).remove(0);
    let y = take(n, d.params);
    let y_sl = state.va.map(|_| take(n, d.params));
    let base = crate::base::base_parameters(model, d);
    let y_base = y
        .iter()
        .map(|row| base.columns.iter().map(|&c| row[c]).collect())
        .collect();
    Evaluation {
        y_base,
        params_base: base.project(state.theta),
        param_base_names: base.names.clone(),
        param_base_formulas: base.formulas.clone(),
        friction_params: model.nominal_friction(),
        friction_param_names: model.friction_param_names(),
        dof: n,
        joint_names: model.joint_names(),
        param_names: model.param_names(),
        params: state.theta.to_vec(),
        m,
        c,
        g,
        tau,
        y,
        y_sl,
    }
}
