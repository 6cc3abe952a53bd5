//! Times two forms of one robot's generated code (`SYMDYN_AB_A`, `SYMDYN_AB_B`) in one binary,
//! alternating, each compiled `SYMDYN_AB_COPIES` times over: on the Zen 3 this project runs on,
//! the same code at another address ran up to 1.5x slower, more than most changes it judges.
//! A function's time at one copy is the median over 32 placements of its output modulo 4 KiB of
//! the minimum over 7 repetitions of the mean over 1000 seeded states (125 batches of eight for
//! the batched forms, per state), and the minimum of that over `AB_ROUNDS` rounds (default 4).
//! B over A compares the two forms' best copies and their medians; the line also gives how far
//! B's results are from A's. `AB_ONLY=f,g` times those functions alone.

use std::hint::black_box;
use std::mem::MaybeUninit;
use std::time::Instant;

#[allow(unused_imports)]
use symdyn::prelude::*;

mod ab {
    include!(concat!(env!("OUT_DIR"), "/ab.rs"));
}

#[path = "../../common/states.rs"]
mod common;

/// 1000 seeded states, as `benches/pinocchio/symdyn-side` draws them.
fn states<const N: usize>(seed: u64) -> Vec<[f64; N]> {
    common::states(seed, 1000)
}

use common::lanes;

/// [`states`] with a unit quaternion in q[3..7].
#[allow(dead_code)]
fn floating_states<const NQ: usize>(seed: u64) -> Vec<[f64; NQ]> {
    common::floating_states(seed, 1000)
}

/// ns per state of `f`, writing its result at 32 placements in a page: the median of them.
fn sweep<T>(per: f64, calls: usize, mut f: impl FnMut(&mut MaybeUninit<T>, usize)) -> f64 {
    let mut buf: Vec<u8> = vec![0; std::mem::size_of::<T>() + 8192];
    let base = (buf.as_mut_ptr() as usize + 4095) & !4095;
    let mut at: Vec<f64> = (0..4096)
        .step_by(128)
        .map(|off| {
            // SAFETY: `buf` holds size_of::<T>() bytes past base + off (< base + 4096), and
            // every T here is made of f64, so 8-byte alignment is enough.
            let out = unsafe { &mut *((base + off) as *mut MaybeUninit<T>) };
            let mut best = f64::INFINITY;
            for _ in 0..7 {
                let t0 = Instant::now();
                for k in 0..calls {
                    f(out, black_box(k));
                    black_box(&*out);
                }
                best = best.min(t0.elapsed().as_nanos() as f64 / calls as f64 / per);
            }
            best
        })
        .collect();
    drop(buf);
    at.sort_by(f64::total_cmp);
    at[at.len() / 2]
}

/// The largest difference between A's and B's results over the first 16 states, relative to
/// the largest entry: the two forms should compute the same function.
fn difference<T>(mut fa: impl FnMut(usize) -> T, mut fb: impl FnMut(usize) -> T) -> f64 {
    let words = std::mem::size_of::<T>() / 8;
    let (mut diff, mut scale) = (0.0f64, 0.0f64);
    for k in 0..16 {
        let (a, b) = (fa(k), fb(k));
        // SAFETY: every result here (arrays, tuples of arrays, `AllTerms`) is made of f64
        // alone, so its bytes are `words` f64.
        let (a, b) = unsafe {
            (
                std::slice::from_raw_parts(&a as *const T as *const f64, words),
                std::slice::from_raw_parts(&b as *const T as *const f64, words),
            )
        };
        for (x, y) in a.iter().zip(b) {
            // A NaN on one side only counts as the largest difference (f64::max would skip it).
            let d = if x.is_nan() != y.is_nan() {
                f64::INFINITY
            } else {
                (x - y).abs()
            };
            diff = diff.max(d);
            scale = scale.max(x.abs());
        }
    }
    diff / scale.max(f64::MIN_POSITIVE)
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    (s[(n - 1) / 2] + s[n / 2]) / 2.0
}

fn show(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.1}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Prints one function's line: each copy's time for A and for B, B over A by their best
/// copies and by their medians, and how far B's results are from A's. The copies of one form
/// can fall into two groups (the UR5's g, the same code four times: 46 ns twice and 59
/// twice), so both ratios count.
fn report(label: &str, a: &[f64], b: &[f64], diff: f64) {
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "{label:30} A {:>30}   B {:>30}   B/A best {:.3} median {:.3}   |B - A| {diff:.1e}",
        show(a),
        show(b),
        best(b) / best(a),
        median(b) / median(a)
    );
}

/// The first of a list of types.
#[macro_export]
macro_rules! first {
    ($t:ty $(, $rest:ty)*) => {
        $t
    };
}

/// Times `$call` once on each of the copies `$ty`, keeping in `$v` each copy's minimum over
/// the rounds so far (`$round` the round).
#[macro_export]
macro_rules! time_copies {
    ($v:ident, $round:ident, $per:expr, $calls:expr, [$($ty:ty),*],
     |$r:ident, $t:ident, $k:ident| $call:expr) => {{
        let mut i = 0;
        $(
            let $r = <$ty>::default();
            #[allow(unused_variables)]
            let $t = $r.nominal_params();
            let x = $crate::sweep($per, $calls, |o, $k| { o.write($call); });
            if $round == 0 { $v.push(x) } else { $v[i] = $v[i].min(x) }
            i += 1;
        )*
        let _ = i;
    }};
}

/// Times `$call` (with `r` the robot, `t` its nominal θ, `k` the state) on every copy of each
/// form, the copies of A then those of B in each round, and checks B's results against A's.
#[macro_export]
macro_rules! ab {
    ($label:expr, $per:expr, $calls:expr, $rounds:expr, [$($ta:ty),*], [$($tb:ty),*],
     |$r:ident, $t:ident, $k:ident| $call:expr) => {{
        let (mut a, mut b): (Vec<f64>, Vec<f64>) = (vec![], vec![]);
        for round in 0..$rounds {
            $crate::time_copies!(a, round, $per, $calls, [$($ta),*], |$r, $t, $k| $call);
            $crate::time_copies!(b, round, $per, $calls, [$($tb),*], |$r, $t, $k| $call);
        }
        let (ra, rb) = (<$crate::first!($($ta),*)>::default(), <$crate::first!($($tb),*)>::default());
        let (ta, tb) = (ra.nominal_params(), rb.nominal_params());
        #[allow(unused_variables)]
        let diff = $crate::difference(
            |$k| { let ($r, $t) = (&ra, ta); $call },
            |$k| { let ($r, $t) = (&rb, tb); $call },
        );
        $crate::report($label, &a, &b, diff);
    }};
}

fn main() {
    let rounds = std::env::var("AB_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(4);
    let only = std::env::var("AB_ONLY").ok();
    let want = |f: &str| only.as_deref().is_none_or(|o| o.split(',').any(|x| x == f));
    println!(
        "{}: ns per state, each copy's (A, then B), and B over A",
        ab::ROBOT
    );
    ab::run(rounds, &want);
}
