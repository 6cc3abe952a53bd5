//! Every description in `generated/robots/`, generated into this test binary by `robot!` with
//! every function, so that the proofs run on all of them while the runtime (and `cargo run`'s
//! build of it) compiles only the robots its features name: the tests share that build rather
//! than compiling the runtime again with every robot in it.

/// One `robot!` per description, with the variants of the runtime's features.
macro_rules! shipped {
    ($($ty:ident $file:tt),* $(,)?) => {$(
        #[cfg(all(not(feature = "x8"), not(feature = "avx512")))]
        symdyn::robot!($ty, $file, functions(all));
        #[cfg(all(feature = "x8", not(feature = "avx512")))]
        symdyn::robot!($ty, $file, functions(all), variants(avx2, x8));
        #[cfg(all(not(feature = "x8"), feature = "avx512"))]
        symdyn::robot!($ty, $file, functions(all), variants(avx2, avx512));
        #[cfg(all(feature = "x8", feature = "avx512"))]
        symdyn::robot!($ty, $file, functions(all), variants(avx2, avx512, x8));
    )*};
}

shipped! {
    Panda "generated/robots/panda.toml",
    Planar2r "generated/robots/planar_2r.toml",
    Planar3r "generated/robots/planar_3r.toml",
    Puma560 "generated/robots/puma560.toml",
    Rrbot "generated/robots/rrbot.urdf",
    Scara "generated/robots/scara.toml",
    Spatial3r "generated/robots/spatial_3r.toml",
    Ur5 "generated/robots/ur5.toml",
}

/// `$m!(name, Type, N, P)` for every shipped robot, as the runtime's `for_each_robot!` does for
/// the ones compiled into it.
macro_rules! for_each_robot {
    ($m:ident) => {
        $m!(panda, $crate::shipped::Panda, 7, 70);
        $m!(planar_2r, $crate::shipped::Planar2r, 2, 20);
        $m!(planar_3r, $crate::shipped::Planar3r, 3, 30);
        $m!(puma560, $crate::shipped::Puma560, 6, 60);
        $m!(rrbot, $crate::shipped::Rrbot, 2, 20);
        $m!(scara, $crate::shipped::Scara, 4, 40);
        $m!(spatial_3r, $crate::shipped::Spatial3r, 3, 30);
        $m!(ur5, $crate::shipped::Ur5, 6, 60);
    };
}
pub(crate) use for_each_robot;

/// A description dropped into `generated/robots/` fails here until it is listed above, so that
/// no shipped robot goes untested.
#[test]
fn every_shipped_description_is_tested() {
    let mut listed = Vec::new();
    macro_rules! name {
        ($name:ident, $r:ty, $n:expr, $p:expr) => {
            listed.push(stringify!($name));
        };
    }
    for_each_robot!(name);
    let shipped: Vec<&str> = symdyn::robots::SHIPPED.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        listed, shipped,
        "list the new description in tests/shipped.rs"
    );
}
