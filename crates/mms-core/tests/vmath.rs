//! The lane-wise sine-cosine of `vmath` (`sin_cos_lanes`, here also over one lane) against
//! `libm::sincos`, which it ports, bit for bit: random x in growing ranges, random bit
//! patterns, the reduction's edges, lanes beyond the ported range (which fall back), and 4-
//! and 8-lane vectors lane by lane, each lane in a different regime.

use mms_core::Isa;
use mms_core::vmath::{sin_cos_lanes, sin_cos_lanes_in};
use mms_core::{F64x4, F64x8, Real};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// `x` moved by `d` ulps (through its bit pattern; stays finite for the values used).
fn ulps(x: f64, d: i64) -> f64 {
    f64::from_bits((x.to_bits() as i64 + d) as u64)
}

fn check_sin_cos(x: f64) -> Result<(), TestCaseError> {
    let ([s], [c]) = sin_cos_lanes(&[x]);
    let (ls, lc) = libm::sincos(x);
    prop_assert_eq!(
        s.to_bits(),
        ls.to_bits(),
        "sin {:e} ({:#x})",
        x,
        x.to_bits()
    );
    prop_assert_eq!(
        c.to_bits(),
        lc.to_bits(),
        "cos {:e} ({:#x})",
        x,
        x.to_bits()
    );
    // The `Real` methods of f64 and of a lane vector.
    let (rs, rc) = Real::sin_cos(x);
    prop_assert_eq!((rs.to_bits(), rc.to_bits()), (s.to_bits(), c.to_bits()));
    let (vs, vc) = Real::sin_cos(<F64x4>::new([x; 4]));
    prop_assert_eq!(
        (vs.0[3].to_bits(), vc.0[3].to_bits()),
        (s.to_bits(), c.to_bits())
    );
    // Every instruction set this CPU has (the portable one always).
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        let [(is, ic), (js, jc)] = sin_cos_lanes_in(isa, &[[x; 8], [-x; 8]]);
        prop_assert_eq!(
            (is[5].to_bits(), ic[5].to_bits()),
            (s.to_bits(), c.to_bits()),
            "{:?}",
            isa
        );
        let (ns, nc) = libm::sincos(-x);
        prop_assert_eq!(
            (js[1].to_bits(), jc[1].to_bits()),
            (ns.to_bits(), nc.to_bits()),
            "{:?}",
            isa
        );
    }
    Ok(())
}

/// x across the regimes of sin_cos: tiny, |x| ≤ π/4, the k·π/2 reductions, the medium range,
/// beyond it, and the non-finite values.
fn sin_cos_argument() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e-8..1e-8f64,
        -FRAC_PI_4..FRAC_PI_4,
        -10.0..10.0f64,
        -1e3..1e3f64,
        -1.6e6..1.6e6f64,
        -1e300..1e300f64,
        any::<u64>().prop_map(f64::from_bits),
        (-40i64..40, -4i64..=4).prop_map(|(k, d)| ulps(k as f64 * FRAC_PI_4, d)),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn sin_cos_small_range_is_libm(x in -10.0..10.0f64) {
        check_sin_cos(x)?;
    }

    #[test]
    fn sin_cos_thousands_is_libm(x in -1e3..1e3f64) {
        check_sin_cos(x)?;
    }

    #[test]
    fn sin_cos_medium_range_is_libm(x in -1.6e6..1.6e6f64) {
        check_sin_cos(x)?;
    }

    #[test]
    fn sin_cos_random_bits_is_libm(bits in any::<u64>()) {
        check_sin_cos(f64::from_bits(bits))?;
    }

}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4_000))]

    #[test]
    fn lanes_are_the_scalar_sin_cos(xs in prop::array::uniform8(sin_cos_argument())) {
        let (s8, c8) = sin_cos_lanes(&xs);
        let (s4, c4) = sin_cos_lanes(&[xs[0], xs[1], xs[2], xs[3]]);
        let (r8, q8) = Real::sin_cos(<F64x8>::new(xs));
        for (i, &x) in xs.iter().enumerate() {
            let (s, c) = libm::sincos(x);
            prop_assert_eq!(s8[i].to_bits(), s.to_bits(), "lane {} x {:e}", i, x);
            prop_assert_eq!(c8[i].to_bits(), c.to_bits(), "lane {} x {:e}", i, x);
            prop_assert_eq!(r8.0[i].to_bits(), s.to_bits());
            prop_assert_eq!(q8.0[i].to_bits(), c.to_bits());
            if i < 4 {
                prop_assert_eq!(s4[i].to_bits(), s.to_bits(), "lane {} x {:e}", i, x);
                prop_assert_eq!(c4[i].to_bits(), c.to_bits(), "lane {} x {:e}", i, x);
            }
        }
    }

}

#[test]
fn sin_cos_edges_are_libm() {
    let mut xs = vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        f64::from_bits(1),
        f64::from_bits(0x8000_0000_0000_0001),
        1e-300,
        1.4901161193847656e-8,
        2.1073424255447017e-8,
        f64::NAN,
        -f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        f64::MIN,
        // rem_pio2's test values near π.
        3.141592025756836,
        3.141592033207416,
        3.141592144966125,
        3.141592979431152,
        -3054214.5490637687,
        917340800458.2274,
    ];
    // The limit of the medium range and the tiny threshold, ± a few ulps.
    for edge in [
        f64::from_bits(0x4139_21fb_0000_0000),
        f64::from_bits(0x3e46_a09e_0000_0000),
        f64::from_bits(0x3fe9_21fb_ffff_ffff),
        f64::from_bits(0x400f_6a7a_ffff_ffff),
        f64::from_bits(0x4002_d97c_ffff_ffff),
        f64::from_bits(0x401c_463b_ffff_ffff),
        f64::from_bits(0x4015_fdbc_ffff_ffff),
    ] {
        for d in -8..=8 {
            xs.push(ulps(edge, d));
            xs.push(-ulps(edge, d));
        }
    }
    // Multiples of π/4 and π/2, near and far, ± a few ulps.
    for k in -64i64..=64 {
        for base in [
            FRAC_PI_4,
            FRAC_PI_2,
            FRAC_PI_2 * 1024.0,
            FRAC_PI_2 * 65536.0,
        ] {
            let m = k as f64 * base;
            for d in -6..=6 {
                xs.push(ulps(m, d));
            }
        }
    }
    // Every high word with the low word 0x921fb (the cancellation test of rem_pio2).
    for e in 0x3fe..0x414 {
        xs.push(f64::from_bits(((e << 20 | 0x921fb) as u64) << 32));
        xs.push(f64::from_bits(
            (((e << 20 | 0x921fb) as u64) << 32) | 0xffff_ffff,
        ));
    }
    for &x in &xs {
        check_sin_cos(x).unwrap();
    }
}

/// At the high word of 9π/4, where the cases by range end: vectors whose lanes all lie
/// above it (the cases are then skipped), all at or below it, and mixed, each next to
/// another of either kind, in every instruction set.
#[test]
fn sin_cos_around_nine_pi_over_four_is_libm() {
    let edge = [
        0x401c_463a_ffff_ffff_u64,
        0x401c_463b_0000_0000,
        0x401c_463b_ffff_ffff,
        0x401c_463c_0000_0000,
        0x401c_463c_0000_0001,
    ]
    .map(f64::from_bits);
    let mut vectors = vec![];
    for &x in &edge {
        vectors.push([x; 8]);
        vectors.push([-x; 8]);
    }
    vectors.push([edge[3], edge[4], -edge[3], 30.0, -31.5, 1e5, 7.5, -8.0]);
    vectors.push([edge[3], edge[4], -edge[3], 30.0, edge[2], 1e5, 7.5, -8.0]);
    vectors.push([edge[1], 0.1, 1e-9, 3.0, -edge[4], 1e5, 7.5, -8.0]);
    // Lanes beyond the port (huge, infinite, NaN, a multiple of π/2 that needs more than
    // one round) in a vector above 9π/4 next to one below it, both ways round.
    let beyond = [
        ulps(FRAC_PI_2 * 1024.0, 1),
        1e7,
        f64::INFINITY,
        -40.0,
        f64::NAN,
        12.0,
        -1e9,
        20.0,
    ];
    vectors.push(beyond);
    vectors.push([0.5, -1.0, 2.0, edge[0], 1e7, -0.25, 3.5, 6.0]);
    vectors.push(beyond);
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        for pair in vectors.windows(2) {
            let out = sin_cos_lanes_in(isa, &[pair[0], pair[1]]);
            for (k, xs) in pair.iter().enumerate() {
                for (i, &x) in xs.iter().enumerate() {
                    let (s, c) = libm::sincos(x);
                    assert_eq!(
                        (out[k].0[i].to_bits(), out[k].1[i].to_bits()),
                        (s.to_bits(), c.to_bits()),
                        "{isa:?}: x = {x:e} ({:#x}) in lane {i}",
                        x.to_bits()
                    );
                }
            }
        }
    }
}
