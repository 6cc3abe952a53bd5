//! What to generate for a robot: which functions, and in which CPU variants and batched forms.
//! A function not asked for is not emitted at all, so calling it is a compile error.

use std::fmt;

/// One generated function (or, for `poses`, the pair of pose functions), by its name in
/// `robot!(.., functions(..))` and [`Builder::functions`](crate::Builder::functions).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Function {
    /// `inverse_dynamics`: τ.
    InverseDynamics,
    /// `mass_matrix`: M.
    MassMatrix,
    /// `coriolis_matrix`: C in Christoffel form.
    CoriolisMatrix,
    /// `gravity`: g.
    Gravity,
    /// `regressor`: Y with τ = Y θ.
    Regressor,
    /// `regressor_sl`: the Slotine–Li regressor.
    RegressorSl,
    /// `forward_dynamics`: q̈ by an unrolled block LDLᵀ.
    ForwardDynamics,
    /// `body_pose_array`, `frame_poses` and the `Kinematics` trait.
    Poses,
    /// `inverse_dynamics_derivatives`: ∂τ/∂q and ∂τ/∂q̇.
    InverseDynamicsDerivatives,
    /// `forward_dynamics_derivatives`: ∂q̈/∂q, ∂q̈/∂q̇ and M⁻¹.
    ForwardDynamicsDerivatives,
    /// `all_terms`: M, C, g and τ from one pass.
    AllTerms,
    /// `base_regressor` and `base_params`, with the base parameters' names and formulas.
    BaseRegressor,
    /// `base_regressor_sl`: the Slotine–Li form of the base regressor.
    BaseRegressorSl,
    /// `friction_regressor`: joint friction and armature.
    FrictionRegressor,
    /// `inverse_dynamics_nominal`: τ with the nominal θ baked in.
    InverseDynamicsNominal,
    /// `mass_matrix_nominal`: M with the nominal θ baked in.
    MassMatrixNominal,
    /// `gravity_nominal`: g with the nominal θ baked in.
    GravityNominal,
    /// `forward_dynamics_nominal`: q̈ with the nominal θ baked in.
    ForwardDynamicsNominal,
    /// `frame_jacobian`, `frame_velocity` and `frame_acceleration_bias` of the frames
    /// [`Options::with_frames`] picks, and the `FrameJacobian` trait.
    FrameJacobian,
}

impl Function {
    /// Every function, in the order they are emitted.
    pub const ALL: [Function; 19] = [
        Function::InverseDynamics,
        Function::MassMatrix,
        Function::CoriolisMatrix,
        Function::Gravity,
        Function::Regressor,
        Function::RegressorSl,
        Function::ForwardDynamics,
        Function::Poses,
        Function::InverseDynamicsDerivatives,
        Function::ForwardDynamicsDerivatives,
        Function::AllTerms,
        Function::BaseRegressor,
        Function::BaseRegressorSl,
        Function::FrictionRegressor,
        Function::InverseDynamicsNominal,
        Function::MassMatrixNominal,
        Function::GravityNominal,
        Function::ForwardDynamicsNominal,
        Function::FrameJacobian,
    ];

    /// The mission's set, what a robot gets when it names none: M, C, g, τ, Y, Y_sl, forward
    /// dynamics and the poses.
    pub const DEFAULT: [Function; 8] = [
        Function::InverseDynamics,
        Function::MassMatrix,
        Function::CoriolisMatrix,
        Function::Gravity,
        Function::Regressor,
        Function::RegressorSl,
        Function::ForwardDynamics,
        Function::Poses,
    ];

    /// The name a user writes.
    pub fn name(self) -> &'static str {
        match self {
            Function::InverseDynamics => "inverse_dynamics",
            Function::MassMatrix => "mass_matrix",
            Function::CoriolisMatrix => "coriolis_matrix",
            Function::Gravity => "gravity",
            Function::Regressor => "regressor",
            Function::RegressorSl => "regressor_sl",
            Function::ForwardDynamics => "forward_dynamics",
            Function::Poses => "poses",
            Function::InverseDynamicsDerivatives => "inverse_dynamics_derivatives",
            Function::ForwardDynamicsDerivatives => "forward_dynamics_derivatives",
            Function::AllTerms => "all_terms",
            Function::BaseRegressor => "base_regressor",
            Function::BaseRegressorSl => "base_regressor_sl",
            Function::FrictionRegressor => "friction_regressor",
            Function::InverseDynamicsNominal => "inverse_dynamics_nominal",
            Function::MassMatrixNominal => "mass_matrix_nominal",
            Function::GravityNominal => "gravity_nominal",
            Function::ForwardDynamicsNominal => "forward_dynamics_nominal",
            Function::FrameJacobian => "frame_jacobian",
        }
    }

    /// What else the generated function calls, so must be generated with it.
    fn needs(self) -> &'static [Function] {
        match self {
            Function::BaseRegressorSl => &[Function::BaseRegressor],
            _ => &[],
        }
    }
}

/// A CPU variant or form, by its name in `robot!(.., variants(..))` and
/// [`Builder::variants`](crate::Builder::variants).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Variant {
    /// A second compilation of each function with AVX2 and FMA, taken at run time where the
    /// CPU has them, beside the one for the compile target (the default; where the target
    /// enables AVX2 and FMA itself, its own code is this variant and nothing is compiled twice).
    Avx2,
    /// A third compilation of τ (and of the batched forms), with AVX-512, taken where the CPU
    /// has it. Implies `avx2`.
    Avx512,
    /// The batched forms, eight states a call: `inverse_dynamics_x8`, `mass_matrix_x8`,
    /// `gravity_x8`, `regressor_x8` and `forward_dynamics_x8`, for those functions generated.
    X8,
}

impl Variant {
    /// Every variant.
    pub const ALL: [Variant; 3] = [Variant::Avx2, Variant::Avx512, Variant::X8];

    /// The variant's name in `variants(..)`.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Avx2 => "avx2",
            Variant::Avx512 => "avx512",
            Variant::X8 => "x8",
        }
    }
}

/// A name that is not a function or a variant.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// What was named: `function` or `variant`.
    pub kind: &'static str,
    /// The name given.
    pub name: String,
    /// The names there are.
    pub known: Vec<&'static str>,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} `{}`: expected one of {}",
            self.kind,
            self.name,
            self.known.join(", ")
        )
    }
}

impl std::error::Error for UnknownName {}

/// The functions and variants of one robot's code.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Options {
    functions: Vec<Function>,
    variants: Vec<Variant>,
    /// The frames of the task-space functions by name; `None`: [`Options::frames_of`]'s default.
    frames: Option<Vec<String>>,
}

impl Default for Options {
    /// The default set of functions with the `avx2` variant, no batched forms. Measured on a
    /// Zen 3 (AVX2, no AVX-512), AVX2 + FMA ran the UR5's and the Panda's functions 1.25-4.2x
    /// faster than the portable code (C and the derivatives most), for about twice a robot's
    /// own compile time; where the target itself enables AVX2 and FMA it is compiled once.
    fn default() -> Self {
        Options {
            functions: Function::DEFAULT.to_vec(),
            variants: vec![Variant::Avx2],
            frames: None,
        }
    }
}

impl Options {
    /// Every function and variant.
    pub fn everything() -> Self {
        Options {
            functions: Function::ALL.to_vec(),
            variants: Variant::ALL.to_vec(),
            frames: None,
        }
    }

    /// Picks the functions by name; `default` stands for [`Function::DEFAULT`] and `all` for
    /// every function. What a function calls comes with it.
    pub fn with_functions<S: AsRef<str>>(mut self, names: &[S]) -> Result<Self, UnknownName> {
        let mut picked = Vec::new();
        for name in names {
            match name.as_ref() {
                "default" => picked.extend(Function::DEFAULT),
                "all" => picked.extend(Function::ALL),
                other => picked.push(
                    Function::ALL
                        .into_iter()
                        .find(|f| f.name() == other)
                        .ok_or_else(|| UnknownName {
                            kind: "function",
                            name: other.to_owned(),
                            known: ["default", "all"]
                                .into_iter()
                                .chain(Function::ALL.map(Function::name))
                                .collect(),
                        })?,
                ),
            }
        }
        let needed: Vec<Function> = picked.iter().flat_map(|f| f.needs()).copied().collect();
        picked.extend(needed);
        picked.sort();
        picked.dedup();
        self.functions = picked;
        Ok(self)
    }

    /// Picks the variants by name (`avx2`, `avx512`, `x8`), in place of the default `avx2`;
    /// none is the compile target's code alone.
    pub fn with_variants<S: AsRef<str>>(mut self, names: &[S]) -> Result<Self, UnknownName> {
        let mut picked = Vec::new();
        for name in names {
            let v = Variant::ALL
                .into_iter()
                .find(|v| v.name() == name.as_ref())
                .ok_or_else(|| UnknownName {
                    kind: "variant",
                    name: name.as_ref().to_owned(),
                    known: Variant::ALL.map(Variant::name).to_vec(),
                })?;
            picked.push(v);
            if v == Variant::Avx512 {
                picked.push(Variant::Avx2);
            }
        }
        picked.sort();
        picked.dedup();
        self.variants = picked;
        Ok(self)
    }

    /// Picks the frames (named frames or links) whose task-space functions are generated, and
    /// so generates `frame_jacobian`. Names are checked against the description when the code
    /// is generated.
    pub fn with_frames<S: AsRef<str>>(mut self, names: &[S]) -> Self {
        self.frames = Some(names.iter().map(|s| s.as_ref().to_owned()).collect());
        if !self.has(Function::FrameJacobian) {
            self.functions.push(Function::FrameJacobian);
            self.functions.sort();
        }
        self
    }

    /// The frames picked by name, if any were.
    pub fn frames(&self) -> Option<&[String]> {
        self.frames.as_deref()
    }

    /// Whether `f` is generated.
    pub fn has(&self, f: Function) -> bool {
        self.functions.contains(&f)
    }

    /// Whether variant `v` is generated.
    pub fn variant(&self, v: Variant) -> bool {
        self.variants.contains(&v)
    }

    /// The functions picked, in emission order.
    pub fn functions(&self) -> &[Function] {
        &self.functions
    }

    /// The variants picked.
    pub fn variants(&self) -> &[Variant] {
        &self.variants
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_known_ones() {
        for f in Function::ALL {
            let o = Options::default().with_functions(&[f.name()]).unwrap();
            assert!(o.has(f), "{}", f.name());
        }
        let e = Options::default()
            .with_functions(&["mass_matrx"])
            .unwrap_err();
        assert!(e.to_string().contains("`mass_matrx`") && e.to_string().contains("mass_matrix"));
        let e = Options::default().with_variants(&["sse9"]).unwrap_err();
        assert!(e.to_string().contains("avx512"));
    }

    #[test]
    fn groups_and_implied_choices() {
        let o = Options::default().with_functions(&["default"]).unwrap();
        assert_eq!(o.functions(), Function::DEFAULT);
        let o = Options::default()
            .with_functions(&["base_regressor_sl"])
            .unwrap();
        assert!(o.has(Function::BaseRegressor));
        let o = Options::default().with_variants(&["avx512"]).unwrap();
        assert!(o.variant(Variant::Avx2));
        assert!(!o.variant(Variant::X8));
        let none: [&str; 0] = [];
        let o = Options::default().with_variants(&none).unwrap();
        assert!(o.variants().is_empty());
        assert!(Options::default().variant(Variant::Avx2));
    }
}
