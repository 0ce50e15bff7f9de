// probe.wgsl: single functions of the library on many inputs, for the
// kernel-versus-Rust checks (probe.rs) and the backend's self-check.
//
// Workgroup size 64, one item per invocation; the only loop is the tile
// coder's (10 iterations), far below llvmpipe's loop limit.

// What to compute and on how many items.
struct ProbeParams {
    op: u32,
    n: u32,
    _pad0: u32,
    _pad1: u32,
}

// Binding 0: the operation and the item count.
@group(0) @binding(0) var<uniform> probe: ProbeParams;
// Binding 1: the inputs, IN_WORDS[op] words per item.
@group(0) @binding(1) var<storage, read> input: array<u32>;
// Binding 2: the outputs, OUT_WORDS[op] words per item.
@group(0) @binding(2) var<storage, read_write> output: array<u32>;
// Binding 3: [mountain car, pendulum] tile partitions.
@group(0) @binding(3) var<storage, read> probe_tasks: array<ProbeTask, 2>;

// The leading part of kernel.wgsl's TaskConsts.
struct ProbeTask {
    parts: array<Partition, 20>,
    start0: f32,
    start1: f32,
    start_x: array<u32, 11>,
    _pad: u32,
}

fn f(i: u32) -> f32 {
    return bitcast<f32>(input[i]);
}

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= probe.n) {
        return;
    }
    switch probe.op {
        // 0–3: exp, ln, sin, cos; one word in, one out.
        case 0u: { output[i] = bitcast<u32>(det_exp(f(i))); }
        case 1u: { output[i] = bitcast<u32>(det_ln(f(i))); }
        case 2u: { output[i] = bitcast<u32>(det_sin(f(i))); }
        case 3u: { output[i] = bitcast<u32>(det_cos(f(i))); }
        // 4: threefry2x32(ctr, key); (ctr0, ctr1, key0, key1) in, 2 words out.
        case 4u: {
            let o = threefry2x32(vec2<u32>(input[4u * i], input[4u * i + 1u]),
                                 vec2<u32>(input[4u * i + 2u], input[4u * i + 3u]));
            output[2u * i] = o.x;
            output[2u * i + 1u] = o.y;
        }
        // 5: gaussian(seed, run, step, stream); 4 words in, 1 out.
        case 5u: {
            output[i] = bitcast<u32>(gaussian(input[4u * i], input[4u * i + 1u],
                                              input[4u * i + 2u], input[4u * i + 3u]));
        }
        // 6: the active features of (task, o0, o1); 3 words in, 11 out.
        case 6u: {
            let task = input[3u * i];
            for (var k = 0u; k < TILINGS; k = k + 1u) {
                output[11u * i + k] = tile_index(probe_tasks[task].parts[2u * k],
                                                 probe_tasks[task].parts[2u * k + 1u],
                                                 k, f(3u * i + 1u), f(3u * i + 2u));
            }
            output[11u * i + 10u] = BIAS_FEATURE;
        }
        // 7: one environment step of (task, s0, s1, a, counter); 5 words in,
        // 4 out: s0′, s1′, reward, terminal | truncated << 1 | counter′ << 2.
        case 7u: {
            let e = env_step(input[5u * i], f(5u * i + 1u), f(5u * i + 2u), f(5u * i + 3u),
                             input[5u * i + 4u]);
            output[4u * i] = bitcast<u32>(e.s0);
            output[4u * i + 1u] = bitcast<u32>(e.s1);
            output[4u * i + 2u] = bitcast<u32>(e.reward);
            output[4u * i + 3u] = select(0u, 1u, e.terminal) | (select(0u, 1u, e.truncated) << 1u)
                | (e.counter << 2u);
        }
        // 8: the arithmetic a real driver may change (probe.rs
        // `named_arith`): (a, b, c) in, (a·b, a·b − c, a / b, sqrt(|a|),
        // (a + b) − a) out. With c = fl(a·b), a·b − c is 0 unless the
        // driver fuses it into a multiply-add; a·b of two small normals is
        // subnormal unless the driver flushes it to 0; (a + b) − a is b
        // only if the driver reassociates it.
        case 8u: {
            let a = f(3u * i);
            let b = f(3u * i + 1u);
            let c = f(3u * i + 2u);
            output[5u * i] = bitcast<u32>(a * b);
            output[5u * i + 1u] = bitcast<u32>((a * b) - c);
            output[5u * i + 2u] = bitcast<u32>(a / b);
            output[5u * i + 3u] = bitcast<u32>(sqrt(abs(a)));
            output[5u * i + 4u] = bitcast<u32>((a + b) - a);
        }
        default: {}
    }
}
