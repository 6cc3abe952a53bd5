//! Mutation testing of the front ends: inputs derived from valid files by byte and token
//! mutations go through the TOML, DH and URDF description readers, the scenario reader and the
//! CSV reader. Any panic fails (proptest reports the smallest input), and so does any call
//! slower than a second (a hang, or an allocation blow-up doing work). Cases per reader:
//! `SYMDYN_MUTATION_CASES` (default 300; the documented long run is
//! `SYMDYN_MUTATION_CASES=20000 cargo test --release --test lib mutation`, 5 readers × 20 000 =
//! 100 000 cases).

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;
use symdyn::identification::Measurements;
use symdyn::simulation::Scenario;

fn cases() -> u32 {
    std::env::var("SYMDYN_MUTATION_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300)
}

fn root(p: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(p)).unwrap()
}

/// Replacements that stress number and name handling.
const TOKENS: [&str; 12] = [
    "nan",
    "-1",
    "1e308",
    "1e400",
    "-0",
    "\"\"",
    "[]",
    "{}",
    "\"x\"",
    "0",
    "inf",
    "9999999999999999999999",
];

#[derive(Clone, Debug)]
enum Mutation {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, Vec<u8>),
    Duplicate(usize, usize),
    /// Replace the k-th number-like run of characters by a token.
    Token(usize, usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Flip(p, b)),
        (any::<usize>(), 1usize..40).prop_map(|(p, n)| Mutation::Delete(p, n)),
        (
            any::<usize>(),
            proptest::collection::vec(any::<u8>(), 1..12)
        )
            .prop_map(|(p, v)| Mutation::Insert(p, v)),
        (any::<usize>(), 1usize..80).prop_map(|(p, n)| Mutation::Duplicate(p, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(k, t)| Mutation::Token(k, t)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut b = text.as_bytes().to_vec();
    for m in muts {
        let n = b.len().max(1);
        match m {
            Mutation::Flip(p, x) => {
                if !b.is_empty() {
                    let i = p % n;
                    b[i] ^= x | 1;
                }
            }
            Mutation::Delete(p, len) => {
                let i = p % n;
                let j = (i + len).min(b.len());
                b.drain(i.min(b.len())..j);
            }
            Mutation::Insert(p, v) => {
                let i = (p % n).min(b.len());
                b.splice(i..i, v.iter().copied());
            }
            Mutation::Duplicate(p, len) => {
                let i = (p % n).min(b.len());
                let j = (i + len).min(b.len());
                let part = b[i..j].to_vec();
                b.splice(j..j, part);
            }
            Mutation::Token(k, t) => {
                // On the text as the readers see it, so that spans index the same bytes.
                let s = String::from_utf8_lossy(&b).into_owned();
                b = s.clone().into_bytes();
                let spans: Vec<(usize, usize)> = number_spans(&s);
                if !spans.is_empty() {
                    let (i, j) = spans[k % spans.len()];
                    b.splice(i..j, TOKENS[*t].bytes());
                }
            }
            Mutation::Truncate(p) => b.truncate(p % n),
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Byte ranges of runs of digits, '.', '-', 'e' that start with a digit or '-'.
fn number_spans(s: &str) -> Vec<(usize, usize)> {
    let bytes = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() || bytes[i] == b'-' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || b".-e".contains(&bytes[i])) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Runs `f` and fails if it takes over a second.
fn timed<T>(what: &str, input: &str, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    let took = start.elapsed();
    assert!(
        took < Duration::from_secs(1),
        "{what} took {took:?} on:\n{input}"
    );
    out
}

fn run(seed: &str, name: &str, read: impl Fn(&str)) {
    let config = ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let mut runner = proptest::test_runner::TestRunner::new(config);
    runner
        .run(&proptest::collection::vec(mutation(), 1..6), |muts| {
            let text = apply(seed, &muts);
            timed(name, &text, || read(&text));
            Ok(())
        })
        .unwrap();
}

#[test]
fn toml_description_reader_survives_mutations() {
    let seed = root("generated/robots/planar_2r.toml");
    run(&seed, "TOML", |t| {
        let _ = symdyn_derive::parse(Path::new("mutated.toml"), t);
    });
}

#[test]
fn dh_description_reader_survives_mutations() {
    let seed = root("generated/robots/puma560.toml");
    run(&seed, "DH", |t| {
        let _ = symdyn_derive::parse(Path::new("mutated.toml"), t);
    });
}

#[test]
fn urdf_reader_survives_mutations() {
    let seed = root("tests/robots/gripper.urdf");
    run(&seed, "URDF", |t| {
        let _ = symdyn_derive::parse(Path::new("mutated.urdf"), t);
    });
}

#[test]
fn scenario_reader_survives_mutations() {
    let seed = root("scenarios/paper_realistic.toml");
    // Parsed and checked against the robot (setup and controllers), not simulated.
    run(&seed, "scenario", |t| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/mutated.toml");
        if let Ok(s) = Scenario::parse(&path, t) {
            if s.robot == "planar_2r" {
                let _ = s
                    .setup(&symdyn_shipped::Planar2r)
                    .and_then(|_| s.controllers(&symdyn_shipped::Planar2r, None));
            }
        }
    });
}

#[test]
fn csv_reader_survives_mutations() {
    let mut seed = String::from("t,q_joint1,q_joint2,qd_joint1,qd_joint2,tau_joint1,tau_joint2\n");
    for k in 0..12 {
        seed += &format!("{},0.{k},-0.{k},0.5,-0.5,1.{k},2.{k}\n", k as f64 * 0.01);
    }
    run(&seed, "CSV", |t| {
        let r = Measurements::<2>::from_reader(
            Path::new("mutated.csv"),
            t.as_bytes(),
            &["joint1", "joint2"],
        );
        if let Ok(m) = r {
            let _ = symdyn::identification::filter::estimate_derivatives(&m, 5.0);
        }
    });
}
