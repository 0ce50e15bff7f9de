//! Bit-exact checks of single library functions, kernel against Rust, on the
//! fallback adapter (lavapipe): detmath on dense inputs, Threefry and the
//! Gaussian on many keys, the tile coder on edge cases, both environments.

mod wgpu_support;
use wgpu_support as common;

use acrl_gpu_sweep::wgpu_backend::probe::{Probe, Prober, reference};

/// A small deterministic generator for test inputs.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 32) as u32
    }
    fn float(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * (self.next() as f32 / 4_294_967_296.0)
    }
}

/// Runs `probe` on `input` on the device and in Rust; panics at the first
/// difference, naming the item.
fn check(
    prober: &Prober,
    ctx: &acrl_gpu_sweep::wgpu_backend::GpuContext,
    probe: Probe,
    input: &[u32],
) {
    let got = prober.run(ctx, probe, input).expect("probe ran");
    let want = reference(probe, input);
    assert_eq!(got.len(), want.len());
    let (iw, ow) = (probe.in_words(), probe.out_words());
    for (i, (g, w)) in got.chunks(ow).zip(want.chunks(ow)).enumerate() {
        assert_eq!(
            g,
            w,
            "{probe:?} item {i}, input {:08x?}: kernel {g:08x?}, reference {w:08x?}",
            &input[i * iw..(i + 1) * iw]
        );
    }
    println!("{probe:?}: {} items bit-identical", got.len() / ow);
}

/// Every `stride`-th bit pattern in `[lo, hi]`.
fn sweep(lo: u32, hi: u32, stride: usize) -> Vec<u32> {
    (lo..=hi).step_by(stride).collect()
}

#[test]
fn detmath_matches_bit_for_bit_on_dense_inputs() {
    let Some(ctx) = common::test_device() else {
        return;
    };
    let prober = Prober::new(&ctx).unwrap();
    let mut g = Lcg(7);
    let specials = [
        0u32,
        0x8000_0000,
        0x7f80_0000,
        0xff80_0000,
        0x7fc0_0000,
        0xffc0_0001,
        1,
        0x8000_0001,
        0x007f_ffff,
        0x0080_0000,
        0x7f7f_ffff,
        0xff7f_ffff,
        0x3f80_0000,
        0xbf80_0000,
    ];
    // exp: its whole finite-result domain every 101st pattern, plus randoms.
    let mut exp_in = sweep(0, 0x42b1_7217, 101);
    exp_in.extend(sweep(0x8000_0000, 0xc2cf_f1b4, 101));
    exp_in.extend((0..100_000).map(|_| g.float(-110.0, 90.0).to_bits()));
    exp_in.extend(specials);
    check(&prober, &ctx, Probe::Exp, &exp_in);
    // ln: every positive finite pattern every 211th (subnormals included).
    let mut ln_in = sweep(1, 0x7f7f_ffff, 211);
    ln_in.extend(sweep(0.99f32.to_bits(), 1.01f32.to_bits(), 3));
    ln_in.extend(specials);
    check(&prober, &ctx, Probe::Ln, &ln_in);
    // sin, cos: dense on [−4π, 4π], the reduction range up to 1e5, beyond.
    for probe in [Probe::Sin, Probe::Cos] {
        let mut input: Vec<u32> = (0..200_000)
            .map(|_| g.float(-12.6, 12.6).to_bits())
            .collect();
        input.extend((0..200_000).map(|_| g.float(-1e5, 1e5).to_bits()));
        input.extend(sweep(0, 0x4c00_0000, 397));
        input.extend(sweep(0x8000_0000, 0xcc00_0000, 397));
        input.extend(specials);
        check(&prober, &ctx, probe, &input);
    }
}

#[test]
fn threefry_and_gaussian_match_on_many_keys() {
    let Some(ctx) = common::test_device() else {
        return;
    };
    let prober = Prober::new(&ctx).unwrap();
    let mut g = Lcg(11);
    let mut keys: Vec<u32> = (0..4 * 200_000).map(|_| g.next()).collect();
    // Structured keys: small seeds and runs, consecutive steps, both streams.
    for seed in [0u32, 1, 0xffff_ffff] {
        for run in 0..4u32 {
            for step in 0..2000u32 {
                keys.extend([seed, run, step, step & 1]);
            }
        }
    }
    keys.extend([
        0,
        0,
        0,
        0,
        !0,
        !0,
        !0,
        !0,
        0x243f_6a88,
        0x85a3_08d3,
        0x1319_8a2e,
        0x0370_7344,
    ]);
    check(&prober, &ctx, Probe::Threefry, &keys);
    check(&prober, &ctx, Probe::Gaussian, &keys);
}

#[test]
fn tile_coder_matches_on_edge_cases() {
    let Some(ctx) = common::test_device() else {
        return;
    };
    let prober = Prober::new(&ctx).unwrap();
    let mut g = Lcg(13);
    let mut input = Vec::new();
    let ranges = [
        [(-1.2f32, 0.6f32), (-0.07, 0.07)],
        [
            (-std::f32::consts::PI, std::f32::consts::PI),
            (-78.539_82, 78.539_82),
        ],
    ];
    for (task, r) in ranges.iter().enumerate() {
        let edge = |lo: f32, hi: f32| {
            let mut v = vec![
                lo,
                hi,
                0.0,
                -0.0,
                f32::NAN,
                f32::INFINITY,
                f32::NEG_INFINITY,
                1e30,
                -1e30,
            ];
            // Every tile boundary of every tiling, and its neighbours.
            let offset = (hi - lo) / 91.0;
            for k in 0..10 {
                for c in 0..=10 {
                    let b = lo - k as f32 * offset + c as f32 * offset * 10.0;
                    for d in -2i32..=2 {
                        v.push(f32::from_bits((b.to_bits() as i32 + d) as u32));
                    }
                }
            }
            v
        };
        let (e0, e1) = (edge(r[0].0, r[0].1), edge(r[1].0, r[1].1));
        for &a in &e0 {
            for &b in e1.iter().step_by(7) {
                input.extend([task as u32, a.to_bits(), b.to_bits()]);
            }
        }
        for _ in 0..50_000 {
            let a = g.float(r[0].0 * 1.1, r[0].1 * 1.1);
            let b = g.float(r[1].0 * 1.1, r[1].1 * 1.1);
            input.extend([task as u32, a.to_bits(), b.to_bits()]);
        }
    }
    check(&prober, &ctx, Probe::Tiles, &input);
}

#[test]
fn environment_dynamics_match() {
    let Some(ctx) = common::test_device() else {
        return;
    };
    let prober = Prober::new(&ctx).unwrap();
    let mut g = Lcg(17);
    let mut input = Vec::new();
    // Pendulum: states over and beyond the range, actions beyond the clip,
    // counters on and off the reset period.
    for i in 0..100_000u32 {
        let counter = if i % 97 == 0 {
            1000 * (i % 5)
        } else {
            g.next() % 1_000_000
        };
        input.extend([
            1,
            g.float(-3.2, 3.2).to_bits(),
            g.float(-90.0, 90.0).to_bits(),
            g.float(-5.0, 5.0).to_bits(),
            counter,
        ]);
    }
    // Mountain car: over the whole state space (the goal and the left wall
    // included); the time limit at counters 4998–4999.
    for i in 0..50_000u32 {
        let counter = if i % 1000 == 0 {
            4998 + (i / 1000) % 2
        } else {
            g.next() % 3
        };
        input.extend([
            0,
            g.float(-1.3, 0.7).to_bits(),
            g.float(-0.08, 0.08).to_bits(),
            g.float(-3.0, 3.0).to_bits(),
            counter,
        ]);
    }
    check(&prober, &ctx, Probe::EnvStep, &input);
}

/// The self-check (`acrl devices`, the backend's guarantee) runs every named
/// check, and on the test adapter (lavapipe with passthrough) finds each
/// equal to the reference: subnormal products kept, no contraction, no
/// reassociation, division and sqrt correctly rounded, detmath and the
/// Gaussian. (With `ACRL_WGPU_NO_PASSTHROUGH=1` it fails on lavapipe:
/// Mesa rewrites `(a + b) − a` to `b`, and detmath differs by 1 ULP.)
#[test]
fn the_self_check_names_each_check_and_finds_all_equal() {
    let Some(ctx) = common::test_device() else {
        return;
    };
    let checks = acrl_gpu_sweep::wgpu_backend::probe::self_check_report(&ctx).expect("self-check");
    for c in &checks {
        println!("{}: {:?}", c.name, c.difference);
    }
    for name in [
        "subnormals",
        "contraction",
        "reassociation",
        "division",
        "sqrt",
        "exp",
        "Gaussian",
        "tile coder",
        "environment steps",
    ] {
        assert!(
            checks.iter().any(|c| c.name.contains(name)),
            "no self-check names `{name}`"
        );
    }
    let differ: Vec<_> = checks.iter().filter(|c| c.difference.is_some()).collect();
    assert!(differ.is_empty(), "{}: {differ:#?}", ctx.info.name);
}

/// The arithmetic probe's inputs of the self-check are what it says: the
/// products of the subnormal check are subnormal in Rust, and the
/// contraction check's a·b − fl(a·b) is 0 unfused and not 0 fused.
#[test]
fn the_arithmetic_probe_inputs_show_what_they_name() {
    let mut g = Lcg(11);
    for _ in 0..1000 {
        let a = (1.0 + (g.next() >> 8) as f32 / 16_777_216.0) * 2f32.powi(-70);
        let b = (1.0 + (g.next() >> 8) as f32 / 16_777_216.0) * 2f32.powi(-60);
        assert!((a * b).is_subnormal() && (a * b) != 0.0, "{a:e} × {b:e}");
    }
    // a = b = 1 + 2⁻¹²: fl(a·b) = 1 + 2⁻¹¹, the fused a·b − fl(a·b) = 2⁻²⁴.
    let a = 1.0f32 + 2f32.powi(-12);
    let c = a * a;
    assert_eq!(a * a - c, 0.0);
    assert_eq!(a.mul_add(a, -c), 2f32.powi(-24));
}
