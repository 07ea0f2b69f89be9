//! The power of `vmath` against the C library's `powf` it ports (GNU libc ≥ 2.28 on an x86-64
//! CPU with FMA, where the first release's results were pinned), bit for bit: the kernels'
//! bases and exponents, random bit patterns, the edges of the covered domain (which fall
//! back), and 4- and 8-lane vectors lane by lane in every instruction set the CPU has.
//!
//! On another platform the reference differs, so the comparison with `powf` runs only where
//! it is that one; the lane-vs-scalar properties run everywhere.

use mms_core::vmath::{pow, pow_lanes_each_in, pow_lanes_in};
use mms_core::{F64x4, F64x8, Isa, Real};
use proptest::prelude::*;

/// Whether `f64::powf` here is the routine the port reproduces.
fn reference_is_here() -> bool {
    cfg!(all(
        target_arch = "x86_64",
        target_os = "linux",
        target_env = "gnu"
    )) && Isa::Avx2.is_supported()
}

fn check(x: f64, y: f64) -> Result<(), TestCaseError> {
    let p = pow(x, y);
    if reference_is_here() {
        let c = x.powf(y);
        prop_assert!(
            p.to_bits() == c.to_bits() || (p.is_nan() && c.is_nan()),
            "pow({:e}, {:e}) = {:e}, powf {:e} (x {:#x}, y {:#x})",
            x,
            y,
            p,
            c,
            x.to_bits(),
            y.to_bits()
        );
    }
    prop_assert_eq!(Real::powf(x, y).to_bits(), p.to_bits());
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        let v = pow_lanes_in(isa, &[x; 8], &[y; 8]);
        prop_assert_eq!(v[3].to_bits(), p.to_bits(), "{:?}", isa);
        let v = pow_lanes_in(isa, &[x; 4], &[y; 4]);
        prop_assert_eq!(v[1].to_bits(), p.to_bits(), "{:?}", isa);
    }
    Ok(())
}

/// The exponents of the laws (α, 1/α, 2 − α, …) and others.
fn exponent() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.5),
        Just(0.6),
        Just(0.75),
        Just(0.8),
        Just(1.0 / 0.6),
        Just(1.0 / 0.75),
        Just(2.0),
        Just(1.0),
        0.01..3.0f64,
        -10.0..10.0f64,
        any::<u64>().prop_map(f64::from_bits),
    ]
}

/// Bases |z| of every size, and the values outside the port.
fn base() -> impl Strategy<Value = f64> {
    prop_oneof![
        0.0..10.0f64,
        0.0..1e-6f64,
        0.999_999..1.000_001f64,
        (0x0010_0000_0000_0000u64..0x7ff0_0000_0000_0000).prop_map(f64::from_bits),
        (0u64..(1 << 52)).prop_map(f64::from_bits),
        Just(0.0),
        Just(-0.0),
        Just(1.0),
        Just(f64::INFINITY),
        Just(f64::NAN),
        any::<u64>().prop_map(f64::from_bits),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn kernel_powers_are_the_c_library(x in 0.0..100.0f64, y in exponent()) {
        check(x, y)?;
    }

    #[test]
    fn all_bases_are_the_c_library(x in base(), y in exponent()) {
        check(x, y)?;
    }

    #[test]
    fn random_bits_are_the_c_library(x in any::<u64>(), y in any::<u64>()) {
        check(f64::from_bits(x), f64::from_bits(y))?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4_000))]

    #[test]
    fn lanes_are_the_scalar_pow(
        xs in prop::array::uniform8(base()),
        ys in prop::array::uniform8(exponent()),
    ) {
        let p8 = Real::powf(<F64x8>::new(xs), <F64x8>::new(ys));
        let p4 = Real::powf(<F64x4>::new([xs[0], xs[1], xs[2], xs[3]]), <F64x4>::new([ys[0], ys[1], ys[2], ys[3]]));
        for i in 0..8 {
            let s = pow(xs[i], ys[i]);
            prop_assert_eq!(p8.0[i].to_bits(), s.to_bits(), "lane {} pow({:e}, {:e})", i, xs[i], ys[i]);
            if i < 4 {
                prop_assert_eq!(p4.0[i].to_bits(), s.to_bits(), "lane {} pow({:e}, {:e})", i, xs[i], ys[i]);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// K pairs of vectors computed together are each pair's power, in every instruction
    /// set, with lanes outside the port among them.
    #[test]
    fn pairs_computed_together_are_each_alone(
        xs in prop::array::uniform3(prop::array::uniform8(prop_oneof![4 => base(), 1 => any::<f64>()])),
        ys in prop::array::uniform3(prop::array::uniform8(exponent())),
    ) {
        for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
            let together = pow_lanes_each_in(isa, &xs, &ys);
            for k in 0..3 {
                for i in 0..8 {
                    let s = pow(xs[k][i], ys[k][i]);
                    let t = together[k][i];
                    prop_assert!(
                        t.to_bits() == s.to_bits() || (t.is_nan() && s.is_nan()),
                        "{} pair {} lane {}: pow({:e}, {:e}) = {:e}, alone {:e}",
                        isa.name(), k, i, xs[k][i], ys[k][i], t, s
                    );
                }
            }
        }
    }
}

/// Near the edges of the covered domain: y log x close to 2^-54 and to ±512, x at the
/// subnormal boundary, and powers of two.
#[test]
fn domain_edges_are_the_c_library() {
    let mut cases = vec![];
    for e in [-54.0f64, -53.5, -60.0, 9.0, 9.5, 10.0] {
        let target = e.exp2();
        for x in [0.5, 1.5, 2.0, 1e-300, 1e300, 3.7] {
            let y = target / f64::ln(x);
            cases.push((x, y));
            cases.push((x, -y));
            cases.push((x, y * (1.0 + 1e-15)));
        }
    }
    for n in -1080..1030 {
        cases.push((2.0, n as f64));
        cases.push((2.0, n as f64 + 0.5));
        cases.push((f64::MIN_POSITIVE, n as f64 / 1000.0));
    }
    for &(x, y) in &cases {
        check(x, y).unwrap();
    }
}

/// Bases whose log falls in each of the 128 subintervals of the log table (x = 2^k z with
/// z's top mantissa bits the row), and exponents that put y log x in each of the 128 rows
/// of the exp table, in every lane position of 4- and 8-lane vectors next to other rows:
/// the vector fetches of the tables' rows (loads and transposes in AVX-512 and AVX2) give
/// each lane its own row, in every instruction set.
#[test]
fn every_table_row_in_every_lane() {
    const OFF: u64 = 0x3fe6_9555_0000_0000;
    let base = |row: usize| f64::from_bits(OFF + ((row as u64) << 45) + (1 << 44));
    // log 2 · (3 + (j + 1/2)/128) = y log x for x = 2: j's row of 2^(j/128).
    let exponent = |row: usize| 3.0 + (row as f64 + 0.5) / 128.0;
    let cases: Vec<(f64, f64)> = (0..128)
        .map(|r| (base(r), 0.75))
        .chain((0..128).map(|r| (2.0, exponent(r))))
        .collect();
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        for shift in 0..cases.len() {
            // Lane l of the vector takes case (shift + 37 l): every case in every lane, its
            // neighbours far from it in the tables.
            let case = |l: usize| cases[(shift + 37 * l) % cases.len()];
            let x8: [f64; 8] = std::array::from_fn(|l| case(l).0);
            let y8: [f64; 8] = std::array::from_fn(|l| case(l).1);
            let v8 = pow_lanes_in(isa, &x8, &y8);
            let v4 = pow_lanes_in(
                isa,
                &[x8[0], x8[1], x8[2], x8[3]],
                &[y8[0], y8[1], y8[2], y8[3]],
            );
            for l in 0..8 {
                let alone = pow(x8[l], y8[l]);
                assert_eq!(
                    v8[l].to_bits(),
                    alone.to_bits(),
                    "{} lane {l} of 8: pow({:e}, {})",
                    isa.name(),
                    x8[l],
                    y8[l]
                );
                if l < 4 {
                    assert_eq!(
                        v4[l].to_bits(),
                        alone.to_bits(),
                        "{} lane {l} of 4",
                        isa.name()
                    );
                }
            }
        }
    }
}
