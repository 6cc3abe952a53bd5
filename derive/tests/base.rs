//! Friction, armature and limits in the descriptions, and the exact base parameters: the
//! counts of the literature, formulas with the file's numbers, and β reproducing τ.

use std::path::Path;

use symdyn_derive::__private::{derive, eval};
use symdyn_derive::{base_parameters, load, Model};

fn robot(name: &str) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots");
    let file = ["toml", "urdf"]
        .iter()
        .map(|e| dir.join(format!("{name}.{e}")))
        .find(|p| p.exists())
        .expect("a shipped robot");
    load(&file).unwrap()
}

/// 2R in its plane 6 (the textbook set), PUMA 560 36 (Khalil & Gautier), UR5 36 (six revolute
/// joints, the first vertical: 60 − 3·6 − 6), Panda 43 (70 − 3·7 − 6).
#[test]
fn base_parameter_counts_are_those_of_the_literature() {
    for (name, count) in [
        ("planar_2r", 6),
        ("puma560", 36),
        ("ur5", 36),
        ("panda", 43),
    ] {
        let m = robot(name);
        let base = base_parameters(&m, &derive(&m));
        assert_eq!(base.len(), count, "{name}: {:?}", base.names);
        // All four are serial arms of revolute joints about body axes: the rules group
        // everything, and nothing needs the rank test's numeric coefficients.
        assert_eq!(base.numeric, 0, "{name}: {:?}", base.formulas);
    }
}

/// The grouping coefficients are the geometry as written: l1 = 1 for the 2R arm, a2 = 0.4318
/// and d3 = 0.15005 for the PUMA.
#[test]
fn grouping_formulas_carry_the_files_numbers() {
    let m = robot("planar_2r");
    let base = base_parameters(&m, &derive(&m));
    assert_eq!(base.names[0], "link1.mcxR");
    assert_eq!(base.formulas[0], "link1.mcx + link2.m");
    assert_eq!(base.formulas[2], "link1.izz + link2.m");
    let m = robot("puma560");
    let base = base_parameters(&m, &derive(&m));
    let k = base.names.iter().position(|n| n == "link2.izzR").unwrap();
    assert_eq!(
        base.formulas[k],
        "link2.izz + 0.4318^2·link3.m + 0.4318^2·link4.m + 0.4318^2·link5.m + 0.4318^2·link6.m"
    );
    let k = base.names.iter().position(|n| n == "link2.mcxR").unwrap();
    assert!(base.formulas[k].starts_with("link2.mcx + 0.4318·link3.m"));
}

/// τ = Y_base β for random θ at random states, for every shipped robot (including the SCARA
/// and the spatial 3R, where the rank test groups what no rule covers). Both sides are sums of
/// O(10) terms of O(10): 1e-9 relative to |τ| + 1 is rounding with a wide margin.
#[test]
fn base_regressor_times_beta_is_tau() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    let mut x: u64 = 7;
    let mut next = move || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for f in files {
        let m = load(&f).unwrap();
        // Base parameters are a fixed base's (a floating robot has none generated).
        if m.floating {
            continue;
        }
        let d = derive(&m);
        let n = m.dof();
        for _ in 0..5 {
            let v = |k: usize, s: f64, next: &mut dyn FnMut() -> f64| -> Vec<f64> {
                (0..k).map(|_| s * next()).collect()
            };
            let (q, qd, qdd) = (
                v(n, 3.0, &mut next),
                v(n, 2.0, &mut next),
                v(n, 4.0, &mut next),
            );
            let theta = v(m.param_count(), 1.0, &mut next);
            let state = eval::State {
                q: &q,
                qd: &qd,
                qdd: &qdd,
                va: None,
                theta: &theta,
            };
            let e = eval::evaluate(&m, &d, &state);
            for i in 0..n {
                let yb: f64 = e.y_base[i]
                    .iter()
                    .zip(&e.params_base)
                    .map(|(a, b)| a * b)
                    .sum();
                let tau = e.tau[i];
                assert!(
                    (yb - tau).abs() <= 1e-9 * (tau.abs() + 1.0),
                    "{}: joint {i}: Y_base β = {yb}, τ = {tau}",
                    f.display()
                );
            }
        }
    }
}

const ARM: &str = r#"
name = "arm"
gravity = [0.0, 0.0, -9.81]

[[links]]
name = "base"

[[links]]
name = "l1"
inertial = { mass = 1.0, com = [0.1, 0.0, 0.0], inertia = { ixx = 0.01, iyy = 0.01, izz = 0.01 } }

[[joints]]
name = "j1"
type = "revolute"
parent = "base"
child = "l1"
axis = [0.0, 0.0, 1.0]
dynamics = { viscous = 0.5, coulomb = 1.5, offset = -0.1, armature = 0.02 }
limit = { lower = -2.0, upper = 2.5, velocity = 3.0, acceleration = 12.0, effort = 40.0 }
"#;

#[test]
fn toml_joint_dynamics_and_limits_are_read() {
    let m = symdyn_derive::parse(Path::new("robots/arm.toml"), ARM).unwrap();
    assert_eq!(m.nominal_friction(), [0.5, 1.5, -0.1, 0.02]);
    assert_eq!(
        m.friction_param_names(),
        ["j1.fv", "j1.fc", "j1.fo", "j1.ia"]
    );
    let l = m.limits[0];
    assert_eq!(
        (l.lower, l.upper, l.velocity, l.acceleration, l.effort),
        (-2.0, 2.5, 3.0, 12.0, 40.0)
    );
}

#[test]
fn negative_friction_and_inverted_limits_name_the_line_and_field() {
    let bad = ARM.replace("viscous = 0.5", "viscous = -0.5");
    let e = symdyn_derive::parse(Path::new("robots/arm.toml"), &bad)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("robots/arm.toml:18:12") && e.contains("field `viscous`"),
        "{e}"
    );
    let bad = ARM.replace("upper = 2.5", "upper = -2.5");
    let e = symdyn_derive::parse(Path::new("robots/arm.toml"), &bad)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("robots/arm.toml:19:9") && e.contains("lower limit"),
        "{e}"
    );
}

#[test]
fn urdf_dynamics_and_limits_are_read() {
    let urdf = r#"<robot name="one">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="87" velocity="2.1"/>
    <dynamics damping="0.3" friction="0.7"/>
  </joint>
</robot>"#;
    let m = symdyn_derive::parse(Path::new("robots/one.urdf"), urdf).unwrap();
    assert_eq!(m.nominal_friction(), [0.3, 0.7, 0.0, 0.0]);
    let l = m.limits[0];
    assert_eq!(
        (l.lower, l.upper, l.velocity, l.effort),
        (-1.0, 1.0, 2.1, 87.0)
    );
    assert!(l.acceleration.is_infinite());
    let bad = urdf.replace("damping=\"0.3\"", "damping=\"-0.3\"");
    let e = symdyn_derive::parse(Path::new("robots/one.urdf"), &bad)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("robots/one.urdf:7:") && e.contains("viscous"),
        "{e}"
    );
}
