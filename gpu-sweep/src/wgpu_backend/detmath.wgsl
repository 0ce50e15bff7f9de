// detmath.wgsl: the WGSL twin of reference/src/detmath.rs, line for line.
//
// Only + - * /, floor, bit casts, integer arithmetic, comparisons and `if`;
// every float constant is a hexadecimal float literal (exact, no decimal
// rounding; naga cannot evaluate `bitcast` in a const) with its bit pattern. Each expression
// keeps the parentheses (the evaluation order) of the Rust original; the
// SPIR-V pass of spirv.rs marks every float instruction NoContraction so the
// driver may not reassociate or fuse them. The two-iteration `for` of
// `reduce_pio2` is unrolled (it would count against llvmpipe's loop limit).

const DM_NAN_BITS: u32 = 0x7fc00000u;
const DM_INF_BITS: u32 = 0x7f800000u;
const DM_NEG_INF_BITS: u32 = 0xff800000u;
const DM_ABS_MASK: u32 = 0x7fffffffu;
const DM_SIGN_MASK: u32 = 0x80000000u;

const DM_LN2_HI: f32 = 0x1.62e4p-1f /* 0x3f317200 */;
const DM_LN2_LO: f32 = 0x1.7f7d1cp-20f /* 0x35bfbe8e */;
const DM_HALF: f32 = 0x1p-1f /* 0x3f000000 */;
const DM_ONE: f32 = 0x1p0f /* 0x3f800000 */;

fn dm_pow2i(n: i32) -> f32 {
    return bitcast<f32>(u32(n + 127) << 23u);
}

// ---- exp ----
const DM_EXP_OVER_BITS: u32 = 0x42b17217u;
const DM_EXP_UNDER_BITS: u32 = 0xc2cff1b4u;
const DM_LOG2E: f32 = 0x1.715476p0f /* 0x3fb8aa3b */;
const DM_TWO_P127: f32 = 0x1p127f /* 0x7f000000 */;
const DM_TWO: f32 = 0x1p1f /* 0x40000000 */;
const DM_TWO_M24: f32 = 0x1p-24f /* 0x33800000 */;
const DM_EXP_Q0: f32 = 0x1.fffffcp-2f /* 0x3efffffe */;
const DM_EXP_Q1: f32 = 0x1.55548cp-3f /* 0x3e2aaa46 */;
const DM_EXP_Q2: f32 = 0x1.555858p-5f /* 0x3d2aac2c */;
const DM_EXP_Q3: f32 = 0x1.123ddcp-7f /* 0x3c091eee */;
const DM_EXP_Q4: f32 = 0x1.6ac6e4p-10f /* 0x3ab56372 */;

fn det_exp(x: f32) -> f32 {
    let ix = bitcast<u32>(x);
    let ax = ix & DM_ABS_MASK;
    if (ax > DM_INF_BITS) {
        return from_bits(DM_NAN_BITS);
    }
    if (ix < DM_SIGN_MASK && ix > DM_EXP_OVER_BITS) {
        return from_bits(DM_INF_BITS);
    }
    if (ix > DM_EXP_UNDER_BITS) {
        return 0.0;
    }
    let kf = floor((x * DM_LOG2E) + DM_HALF);
    let hi = x - (kf * DM_LN2_HI);
    let lo = kf * DM_LN2_LO;
    let r = hi - lo;
    let rc = (hi - r) - lo;
    let q = DM_EXP_Q0 + (r * (DM_EXP_Q1 + (r * (DM_EXP_Q2 + (r * (DM_EXP_Q3 + (r * DM_EXP_Q4)))))));
    let rr = r * r;
    let small = rc + ((rc * r) + (rr * q));
    let one = DM_ONE + r;
    let one_err = r - (one - DM_ONE);
    let y = one + (one_err + small);
    let k = i32(kf);
    if (k > 127) {
        return (y * DM_TWO_P127) * DM_TWO;
    }
    if (k < -126) {
        return (y * dm_pow2i(k + 24)) * DM_TWO_M24;
    }
    return y * dm_pow2i(k);
}

// ---- ln ----
const DM_TWO_P25: f32 = 0x1p25f /* 0x4c000000 */;
const DM_MIN_NORMAL_BITS: u32 = 0x00800000u;
const DM_SQRT2_MANT: u32 = 0x003504f3u;
const DM_MANT_MASK: u32 = 0x007fffffu;
const DM_ONE_EXP_BITS: u32 = 0x3f800000u;
const DM_HALF_EXP_BITS: u32 = 0x3f000000u;
const DM_LN_P0: f32 = 0x1.555554p-1f /* 0x3f2aaaaa */;
const DM_LN_P1: f32 = 0x1.999c26p-2f /* 0x3eccce13 */;
const DM_LN_P2: f32 = 0x1.23d3ep-2f /* 0x3e91e9f0 */;
const DM_LN_P3: f32 = 0x1.f13b22p-3f /* 0x3e789d91 */;

fn det_ln(x: f32) -> f32 {
    var ix = bitcast<u32>(x);
    if ((ix & DM_ABS_MASK) == 0u) {
        return from_bits(DM_NEG_INF_BITS);
    }
    if (ix > DM_INF_BITS) {
        return from_bits(DM_NAN_BITS);
    }
    if (ix == DM_INF_BITS) {
        return from_bits(DM_INF_BITS);
    }
    var e: i32 = 0;
    if (ix < DM_MIN_NORMAL_BITS) {
        ix = bitcast<u32>(x * DM_TWO_P25);
        e = -25;
    }
    e = e + (i32(ix >> 23u) - 127);
    let mant = ix & DM_MANT_MASK;
    var m: f32;
    if (mant > DM_SQRT2_MANT) {
        e = e + 1;
        m = bitcast<f32>(mant | DM_HALF_EXP_BITS);
    } else {
        m = bitcast<f32>(mant | DM_ONE_EXP_BITS);
    }
    let f = m - DM_ONE;
    let s = f / (DM_TWO + f);
    let z = s * s;
    let rz = z * (DM_LN_P0 + (z * (DM_LN_P1 + (z * (DM_LN_P2 + (z * DM_LN_P3))))));
    let hfsq = (DM_HALF * f) * f;
    let dk = f32(e);
    let tail = (s * (hfsq + rz)) + (dk * DM_LN2_LO);
    let low = (hfsq - tail) - f;
    return (dk * DM_LN2_HI) - low;
}

// ---- sin, cos ----
const DM_FRAC_2_PI: f32 = 0x1.45f306p-1f /* 0x3f22f983 */;
const DM_QUARTER: f32 = 0x1p-2f /* 0x3e800000 */;
const DM_FOUR: f32 = 0x1p2f /* 0x40800000 */;
const DM_PIO2_1: f32 = 0x1.92p0f /* 0x3fc90000 */;
const DM_PIO2_2: f32 = 0x1.ep-12f /* 0x39f00000 */;
const DM_PIO2_3: f32 = 0x1.b4p-16f /* 0x37da0000 */;
const DM_PIO2_4: f32 = 0x1.44p-24f /* 0x33a20000 */;
const DM_PIO2_5: f32 = 0x1.08p-34f /* 0x2e840000 */;
const DM_PIO2_6: f32 = 0x1.ap-41f /* 0x2b500000 */;
const DM_PIO2_7: f32 = 0x1.84p-48f /* 0x27c20000 */;
const DM_PIO2_8: f32 = 0x1.ap-58f /* 0x22d00000 */;
const DM_PIO2_9: f32 = 0x1.88p-64f /* 0x1fc40000 */;
const DM_PIO2_HI: f32 = 0x1.921fb6p0f /* 0x3fc90fdb */;
const DM_PIO2_LO: f32 = (-0x1.777a5cp-25f) /* 0xb33bbd2e */;
const DM_K_HIGH_MASK: u32 = 0xffffff00u;
const DM_KERNEL_MAX: f32 = 0x1.99999ap-1f /* 0x3f4ccccd */;
const DM_SIN_S0: f32 = (-0x1.555556p-3f) /* 0xbe2aaaab */;
const DM_SIN_S1: f32 = 0x1.11117p-7f /* 0x3c0888b8 */;
const DM_SIN_S2: f32 = (-0x1.a053fap-13f) /* 0xb95029fd */;
const DM_SIN_S3: f32 = 0x1.7a8aa6p-19f /* 0x363d4553 */;
const DM_COS_C0: f32 = 0x1.555556p-5f /* 0x3d2aaaab */;
const DM_COS_C1: f32 = (-0x1.6c1758p-10f) /* 0xbab60bac */;
const DM_COS_C2: f32 = 0x1.a06adap-16f /* 0x37d0356d */;
const DM_COS_C3: f32 = (-0x1.3435dp-22f) /* 0xb49a1ae8 */;

// A double-f32 value (h, lo), the tuples of the Rust helpers.
struct DmPair {
    h: f32,
    lo: f32,
}

fn dm_two_sum(a: f32, b: f32) -> DmPair {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    return DmPair(s, e);
}

fn dm_sub_carry(x: DmPair, p: f32) -> DmPair {
    let t = dm_two_sum(x.h, -p);
    return DmPair(t.h, x.lo + t.lo);
}

// The reduced argument r + rlo and the quadrant q & 3.
struct DmReduced {
    r: f32,
    rlo: f32,
    q: i32,
}

// One pass of the final correction loop of `reduce_pio2`.
fn dm_fold(x: DmReduced) -> DmReduced {
    var o = x;
    if (o.r > DM_KERNEL_MAX) {
        let t = dm_two_sum(o.r, -DM_PIO2_HI);
        o.r = t.h;
        o.rlo = (o.rlo + t.lo) - DM_PIO2_LO;
        o.q = o.q + 1;
    } else if (o.r < -DM_KERNEL_MAX) {
        let t = dm_two_sum(o.r, DM_PIO2_HI);
        o.r = t.h;
        o.rlo = (o.rlo + t.lo) + DM_PIO2_LO;
        o.q = o.q - 1;
    }
    return o;
}

fn dm_reduce_pio2(a: f32) -> DmReduced {
    let kf = floor((a * DM_FRAC_2_PI) + DM_HALF);
    let qf = kf - (DM_FOUR * floor(kf * DM_QUARTER));
    let q = i32(qf);
    let kh = bitcast<f32>(bitcast<u32>(kf) & DM_K_HIGH_MASK);
    let kl = kf - kh;
    var x = DmPair(a - (kh * DM_PIO2_1), 0.0);
    x = dm_sub_carry(x, kh * DM_PIO2_2);
    x = dm_sub_carry(x, kh * DM_PIO2_3);
    x = dm_sub_carry(x, kl * DM_PIO2_1);
    x = dm_sub_carry(x, kh * DM_PIO2_4);
    x = dm_sub_carry(x, kl * DM_PIO2_2);
    x = dm_sub_carry(x, kl * DM_PIO2_3);
    x = dm_sub_carry(x, kh * DM_PIO2_5);
    x = dm_sub_carry(x, kl * DM_PIO2_4);
    x = dm_sub_carry(x, kh * DM_PIO2_6);
    x = dm_sub_carry(x, kl * DM_PIO2_5);
    x = dm_sub_carry(x, kh * DM_PIO2_7);
    x = dm_sub_carry(x, kl * DM_PIO2_6);
    x = dm_sub_carry(x, kh * DM_PIO2_8);
    x = dm_sub_carry(x, kl * DM_PIO2_7);
    x = dm_sub_carry(x, kh * DM_PIO2_9);
    x = dm_sub_carry(x, kl * DM_PIO2_8);
    x = dm_sub_carry(x, kl * DM_PIO2_9);
    let r = x.h + x.lo;
    var o = DmReduced(r, x.lo - (r - x.h), q);
    o = dm_fold(o);
    o = dm_fold(o);
    if (o.r > DM_KERNEL_MAX) {
        o.r = DM_KERNEL_MAX;
        o.rlo = 0.0;
    } else if (o.r < -DM_KERNEL_MAX) {
        o.r = -DM_KERNEL_MAX;
        o.rlo = 0.0;
    }
    o.q = o.q & 3;
    return o;
}

fn dm_sin_kernel(r: f32, rlo: f32) -> f32 {
    let z = r * r;
    let s = DM_SIN_S0 + (z * (DM_SIN_S1 + (z * (DM_SIN_S2 + (z * DM_SIN_S3)))));
    let r3 = z * r;
    let corr = rlo * (DM_ONE - (DM_HALF * z));
    return r + ((r3 * s) + corr);
}

fn dm_cos_kernel(r: f32, rlo: f32) -> f32 {
    let z = r * r;
    let c = DM_COS_C0 + (z * (DM_COS_C1 + (z * (DM_COS_C2 + (z * DM_COS_C3)))));
    let hz = DM_HALF * z;
    let w = DM_ONE - hz;
    let werr = (DM_ONE - w) - hz;
    let tail = ((z * z) * c) - (r * rlo);
    return w + (werr + tail);
}

fn det_sin(x: f32) -> f32 {
    let ix = bitcast<u32>(x);
    let ia = ix & DM_ABS_MASK;
    if (ia >= DM_INF_BITS) {
        return from_bits(DM_NAN_BITS);
    }
    let sign = ix & DM_SIGN_MASK;
    let a = bitcast<f32>(ia);
    let o = dm_reduce_pio2(a);
    var v: f32;
    if (o.q == 0) {
        v = dm_sin_kernel(o.r, o.rlo);
    } else if (o.q == 1) {
        v = dm_cos_kernel(o.r, o.rlo);
    } else if (o.q == 2) {
        v = -dm_sin_kernel(o.r, o.rlo);
    } else {
        v = -dm_cos_kernel(o.r, o.rlo);
    }
    return bitcast<f32>(bitcast<u32>(v) ^ sign);
}

fn det_cos(x: f32) -> f32 {
    let ix = bitcast<u32>(x);
    let ia = ix & DM_ABS_MASK;
    if (ia >= DM_INF_BITS) {
        return from_bits(DM_NAN_BITS);
    }
    let a = bitcast<f32>(ia);
    let o = dm_reduce_pio2(a);
    if (o.q == 0) {
        return dm_cos_kernel(o.r, o.rlo);
    } else if (o.q == 1) {
        return -dm_sin_kernel(o.r, o.rlo);
    } else if (o.q == 2) {
        return -dm_cos_kernel(o.r, o.rlo);
    }
    return dm_sin_kernel(o.r, o.rlo);
}
