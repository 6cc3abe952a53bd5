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
