//! The benchmarks' seeded states, shared by `benches/pinocchio/symdyn-side` and `benches/ab`.

/// `count` states with every entry uniform in [−2, 2), from a small LCG: reproducible, and no
/// dependency for a benchmark helper.
pub fn states<const N: usize>(seed: u64, count: usize) -> Vec<[f64; N]> {
    let mut s = seed;
    (0..count)
        .map(|_| {
            std::array::from_fn(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
            })
        })
        .collect()
}

/// [`states`] with q[3..7] normalised: a floating base's unit quaternion.
#[allow(dead_code)]
pub fn floating_states<const NQ: usize>(seed: u64, count: usize) -> Vec<[f64; NQ]> {
    let mut q = states::<NQ>(seed, count);
    for x in &mut q {
        let n = x[3..7].iter().map(|c| c * c).sum::<f64>().sqrt();
        x[3..7].iter_mut().for_each(|c| *c /= n);
    }
    q
}

/// The states in batches of eight, structure of arrays (lane l of batch b is state 8b + l), as
/// the batched forms take them.
#[allow(dead_code)]
pub fn lanes<const N: usize>(v: &[[f64; N]]) -> Vec<[[f64; 8]; N]> {
    (0..v.len() / 8)
        .map(|b| std::array::from_fn(|i| std::array::from_fn(|l| v[b * 8 + l][i])))
        .collect()
}
