//! The spec's fingerprint is of its parsed values
//! (`acrl_gpu_sweep::sweep::fingerprint`): comments, layout, key order and
//! equivalent spellings leave it as it is; every value a result depends on
//! changes it.

use std::collections::BTreeMap;

use acrl_gpu_sweep::sweep::fingerprint::{canonical_form, legacy_fingerprint, spec_fingerprint};
use acrl_gpu_sweep::sweep::spec::parse;

const MOUNTAIN_CAR: &str = include_str!("../../specs/fig1-mountain-car.toml");
const PENDULUM: &str = include_str!("../../specs/fig1-pendulum.toml");
const ROBOT: &str = include_str!("../../specs/robot-transition.toml");

fn fp(text: &str) -> String {
    let spec = parse("test.toml", text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    spec_fingerprint(&spec)
}

fn canonical(text: &str) -> String {
    canonical_form(&parse("test.toml", text).unwrap())
}

/// FNV-1a 64, written out here apart from the crate's.
fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

const AXIS: &str = "[1e-4, 5e-4, 1e-3, 5e-3, 1e-2, 5e-2, 1e-1, 5e-1, 1e0]";

fn by_hand(task_lines: &str, alpha_r: &str) -> String {
    format!(
        "acrl sweep spec, canonical form 1\n\
         {task_lines}\
         grid.alpha_v = {AXIS}\n\
         grid.alpha_u = {AXIS}\n\
         grid.alpha_r = {alpha_r}\n\
         grid.alpha_w = alpha_v\n\
         grid.lambda = [0e0, 5e-1, 7.5e-1, 8.75e-1, 9.375e-1, 9.6875e-1]\n\
         grid.tau = [1e0, 2e0, 4e0, 8e0, 1.6e1, 3.2e1]\n\
         options.gamma = 1e0\n\
         options.sigma_scaling = default\n\
         options.trace_threshold = 0e0\n\
         options.sigma0 = 1e0\n\
         options.sigma_epsilon = 0e0\n\
         options.sigma_min = 0e0\n\
         options.mu0 = 0e0\n"
    )
}

/// The Fig. 1 specs' canonical forms, written out by hand from the files
/// (λ = 1 − 1/τ worked out by hand, every default spelled), and their
/// fingerprints: FNV-1a 64 of those texts, by this file's own FNV-1a and as
/// Python gave them (`h = (h ^ b) * 0x100000001b3 mod 2^64` from
/// `0xcbf29ce484222325` over the UTF-8 bytes; 2026-12-24).
#[test]
fn fig1_specs_canonical_forms_by_hand() {
    let mc = by_hand(
        "task = mountain-car\n\
         algorithms = [A, AC, AC-S, INAC, INAC-S]\n\
         runs = 30\n\
         seed = 1\n\
         precision = f32\n\
         length.episodes = 100\n\
         record.bin_steps = none\n\
         record.curves = true\n",
        "[0e0]",
    );
    assert_eq!(canonical(MOUNTAIN_CAR), mc);
    assert_eq!(fp(MOUNTAIN_CAR), fnv1a64(mc.as_bytes()));
    assert_eq!(fp(MOUNTAIN_CAR), "7d0cf9e58ab5f4cf");

    let pe = by_hand(
        "task = pendulum\n\
         algorithms = [A, AC, AC-S, INAC, INAC-S]\n\
         runs = 30\n\
         seed = 1\n\
         precision = f32\n\
         length.steps = 100000\n\
         record.bin_steps = 10000\n\
         record.curves = true\n",
        AXIS,
    );
    assert_eq!(canonical(PENDULUM), pe);
    assert_eq!(fp(PENDULUM), fnv1a64(pe.as_bytes()));
    assert_eq!(fp(PENDULUM), "4301ae0ece8b3bec");
}

/// The robot's keys, and options given, by hand.
#[test]
fn robot_canonical_form_by_hand() {
    let want = "acrl sweep spec, canonical form 1\n\
        task = robot\n\
        robot.cycle_ms = 10\n\
        robot.contact = suspended\n\
        robot.ground_after = 200\n\
        algorithms = [AC-S]\n\
        runs = 20\n\
        seed = 1\n\
        precision = f32\n\
        length.episodes = 800\n\
        record.bin_steps = none\n\
        record.curves = true\n\
        grid.alpha_v = [1e0]\n\
        grid.alpha_u = [1e-1]\n\
        grid.alpha_r = [0e0]\n\
        grid.alpha_w = alpha_v\n\
        grid.lambda = [7e-1]\n\
        grid.tau = [3.333333333333333e0]\n\
        options.gamma = 9.9e-1\n\
        options.sigma_scaling = mean\n\
        options.trace_threshold = 1e-8\n\
        options.sigma0 = 4e1\n\
        options.sigma_epsilon = 0e0\n\
        options.sigma_min = 1e0\n\
        options.mu0 = 0e0\n";
    // τ = 1/(1 − 0.7) in f64: 1 − 0.7 = 0.30000000000000004, whose
    // reciprocal rounds to 3.333333333333333 (Python's `repr(1/(1-0.7))`).
    assert_eq!(1.0 / (1.0 - 0.7_f64), 3.333_333_333_333_333);
    assert_eq!(canonical(ROBOT), want);
}

/// Replaces `from` (which must occur exactly once) by `to` in `text`.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` in\n{text}");
    text.replacen(from, to, 1)
}

const SMALL: &str = r#"task = "pendulum"
algorithms = ["AC", "INAC"]
runs = 3
seed = 7
precision = "f32"

[length]
steps = 20000

[grid]
alpha_v = [0.1, 0.5]
alpha_u = [0.01]
alpha_r = [0.001]
tau = [1, 2]

[record]
bin_steps = 10000
"#;

/// The same spec written differently: every variant has the fingerprint of
/// the original.
#[test]
fn comments_layout_order_and_spellings_leave_it() {
    let base = fp(SMALL);
    let variants: Vec<(&str, String)> = vec![
        ("a comment", format!("# a comment\n{SMALL}# and another\n")),
        (
            "trailing comment",
            edit(SMALL, "runs = 3", "runs = 3   # three"),
        ),
        (
            "whitespace",
            SMALL
                .replace(" = ", "   =   ")
                .replace(", ", ",")
                .replace('\n', "\n\n"),
        ),
        (
            "key order",
            edit(
                SMALL,
                "task = \"pendulum\"\nalgorithms = [\"AC\", \"INAC\"]\nruns = 3\nseed = 7\n",
                "seed = 7\nruns = 3\nalgorithms = [\"AC\", \"INAC\"]\ntask = \"pendulum\"\n",
            ),
        ),
        (
            "table order",
            edit(SMALL, "[record]\nbin_steps = 10000\n", "")
                .replace("[length]", "[record]\nbin_steps = 10000\n\n[length]"),
        ),
        (
            "keys within a table",
            edit(
                SMALL,
                "alpha_v = [0.1, 0.5]\nalpha_u = [0.01]",
                "alpha_u = [0.01]\nalpha_v = [0.1, 0.5]",
            ),
        ),
        ("1e-1 for 0.1", edit(SMALL, "[0.1, 0.5]", "[1e-1, 5E-1]")),
        ("1.0 for 1", edit(SMALL, "tau = [1, 2]", "tau = [1.0, 2.0]")),
        (
            "lambda for tau",
            edit(SMALL, "tau = [1, 2]", "lambda = [0, 0.5]"),
        ),
        (
            "dotted keys",
            edit(SMALL, "[length]\nsteps = 20000\n", "length.steps = 20000\n"),
        ),
        ("20_000", edit(SMALL, "steps = 20000", "steps = 20_000")),
        (
            "default precision",
            edit(SMALL, "precision = \"f32\"\n", ""),
        ),
        (
            "default bin",
            edit(SMALL, "\n[record]\nbin_steps = 10000\n", ""),
        ),
        (
            "defaults written out",
            format!(
                "{SMALL}curves = true\n\n[options]\ngamma = 1.0\nsigma_scaling = \"default\"\n\
                 trace_threshold = 0\nsigma0 = 1\nsigma_epsilon = 0.0\nsigma_min = 0\nmu0 = 0\n"
            )
            .replace(
                "alpha_r = [0.001]",
                "alpha_r = [0.001]\nalpha_w = \"alpha_v\"",
            ),
        ),
        (
            "a literal string",
            edit(SMALL, "task = \"pendulum\"", "task = 'pendulum'"),
        ),
    ];
    for (what, text) in &variants {
        assert_eq!(fp(text), base, "{what}:\n{text}");
    }
    // λ = 0.6 and τ = 2.5 name each other exactly in f64 (Python:
    // `1/(1 - 0.6)` is 2.5, `1 - 1/2.5` is 0.6): one spec, two spellings.
    let tau = fp(&edit(SMALL, "tau = [1, 2]", "tau = [1, 2.5]"));
    assert_eq!(tau, fp(&edit(SMALL, "tau = [1, 2]", "lambda = [0, 0.6]")));
    assert_ne!(tau, base);
    // Mountain car's α_r: omitted, or the only value it may have.
    let mc = fp(MOUNTAIN_CAR);
    let with_r = edit(
        MOUNTAIN_CAR,
        "alpha_w = \"alpha_v\"",
        "alpha_r = [0]\nalpha_w = \"alpha_v\"",
    );
    assert_eq!(fp(&with_r), mc);
}

/// Every value a result depends on, changed one at a time: each change
/// gives a fingerprint of its own, unlike the original's and every other's.
#[test]
fn every_result_affecting_value_changes_it() {
    let changes: Vec<(&str, String)> = vec![
        (
            "algorithm order",
            edit(SMALL, "[\"AC\", \"INAC\"]", "[\"INAC\", \"AC\"]"),
        ),
        (
            "an algorithm more",
            edit(SMALL, "[\"AC\", \"INAC\"]", "[\"AC\", \"INAC\", \"A\"]"),
        ),
        (
            "an algorithm less",
            edit(SMALL, "[\"AC\", \"INAC\"]", "[\"AC\"]"),
        ),
        ("runs", edit(SMALL, "runs = 3", "runs = 4")),
        ("seed", edit(SMALL, "seed = 7", "seed = 8")),
        (
            "precision",
            edit(SMALL, "precision = \"f32\"", "precision = \"f64\""),
        ),
        ("length", edit(SMALL, "steps = 20000", "steps = 30000")),
        ("bin", edit(SMALL, "bin_steps = 10000", "bin_steps = 5000")),
        ("curves", format!("{SMALL}curves = false\n")),
        ("alpha_v order", edit(SMALL, "[0.1, 0.5]", "[0.5, 0.1]")),
        // One ulp: the next f64 above 0.1.
        (
            "alpha_v by an ulp",
            edit(SMALL, "[0.1, 0.5]", "[0.10000000000000002, 0.5]"),
        ),
        (
            "alpha_v value more",
            edit(SMALL, "[0.1, 0.5]", "[0.1, 0.5, 1]"),
        ),
        (
            "alpha_u",
            edit(SMALL, "alpha_u = [0.01]", "alpha_u = [0.02]"),
        ),
        (
            "alpha_r",
            edit(SMALL, "alpha_r = [0.001]", "alpha_r = [0.002]"),
        ),
        (
            "-0 in alpha_r",
            edit(SMALL, "alpha_r = [0.001]", "alpha_r = [-0.0]"),
        ),
        (
            "0 in alpha_r",
            edit(SMALL, "alpha_r = [0.001]", "alpha_r = [0.0]"),
        ),
        (
            "alpha_w own axis",
            edit(
                SMALL,
                "alpha_r = [0.001]",
                "alpha_r = [0.001]\nalpha_w = [0.1, 0.5]",
            ),
        ),
        ("tau", edit(SMALL, "tau = [1, 2]", "tau = [1, 4]")),
        ("tau order", edit(SMALL, "tau = [1, 2]", "tau = [2, 1]")),
        // λ = 0.6 is τ = 2.5, not the base's τ = 2 (λ = 0.75 would be the
        // "tau = [1, 4]" above, spelled otherwise).
        ("lambda", edit(SMALL, "tau = [1, 2]", "lambda = [0, 0.6]")),
        // τ = 3 gives λ = 0.6666666666666667, whose τ is 3.000000000000001
        // (Python: `1 - 1/3`, `1/(1 - (1 - 1/3))`): the same λ but another τ,
        // which configs.csv records, so another fingerprint.
        ("tau 3", edit(SMALL, "tau = [1, 2]", "tau = [1, 3]")),
        (
            "lambda of tau 3",
            edit(SMALL, "tau = [1, 2]", "lambda = [0, 0.6666666666666667]"),
        ),
        ("gamma", format!("{SMALL}\n[options]\ngamma = 0.99\n")),
        (
            "sigma_scaling none",
            format!("{SMALL}\n[options]\nsigma_scaling = \"none\"\n"),
        ),
        (
            "sigma_scaling both",
            format!("{SMALL}\n[options]\nsigma_scaling = \"both\"\n"),
        ),
        (
            "sigma_scaling mean",
            format!("{SMALL}\n[options]\nsigma_scaling = \"mean\"\n"),
        ),
        (
            "trace_threshold",
            format!("{SMALL}\n[options]\ntrace_threshold = 1e-8\n"),
        ),
        ("sigma0", format!("{SMALL}\n[options]\nsigma0 = 2\n")),
        (
            "sigma_epsilon",
            format!("{SMALL}\n[options]\nsigma_epsilon = 0.01\n"),
        ),
        (
            "sigma_min",
            format!("{SMALL}\n[options]\nsigma_min = 0.1\n"),
        ),
        ("mu0", format!("{SMALL}\n[options]\nmu0 = 0.5\n")),
        ("mu0 -0", format!("{SMALL}\n[options]\nmu0 = -0.0\n")),
        (
            "task",
            edit(
                &edit(SMALL, "task = \"pendulum\"", "task = \"mountain-car\""),
                "\n[record]\nbin_steps = 10000\n",
                "",
            )
            .replace("alpha_r = [0.001]\n", "")
            .replace("steps = 20000", "episodes = 4"),
        ),
    ];
    let base = fp(SMALL);
    let mut seen: BTreeMap<String, &str> = BTreeMap::new();
    seen.insert(base, "the original");
    for (what, text) in &changes {
        let f = fp(text);
        if let Some(other) = seen.insert(f.clone(), what) {
            panic!("{what} gives {f}, as {other} does:\n{text}");
        }
    }
    // The robot's own keys.
    let robot = fp(ROBOT);
    for (from, to) in [
        ("cycle_ms = 10", "cycle_ms = 20"),
        ("ground_after = 200", "ground_after = 100"),
        (
            "contact = \"suspended\"         # the first episode's contact mode\nground_after = 200",
            "contact = \"ground\"",
        ),
        (
            "ground_after = 200            # put on the ground after this many episodes\n",
            "",
        ),
    ] {
        let changed = edit(ROBOT, from, to);
        assert_ne!(fp(&changed), robot, "{from} -> {to}");
    }
}

/// The old form is FNV-1a 64 of the bytes, as it always was (the value of
/// `a` from the FNV authors' test vectors).
#[test]
fn legacy_fingerprint_is_of_the_bytes() {
    assert_eq!(legacy_fingerprint("a"), "af63dc4c8601ec8c");
    assert_eq!(legacy_fingerprint(SMALL), fnv1a64(SMALL.as_bytes()));
    assert_ne!(
        legacy_fingerprint(&format!("#\n{SMALL}")),
        legacy_fingerprint(SMALL)
    );
}

/// Every float in the canonical form reads back as the bits it came from.
#[test]
fn canonical_floats_name_their_bits() {
    let values: [f64; 8] = [
        0.1,
        0.10000000000000002,
        1e-300,
        5e-324,
        1.7976931348623157e308,
        1.0 / 3.0,
        0.0,
        123456789.0,
    ];
    let list: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    let text = edit(SMALL, "[0.1, 0.5]", &format!("[{}]", list.join(", ")));
    let c = canonical(&text);
    let line = c
        .lines()
        .find(|l| l.starts_with("grid.alpha_v = "))
        .unwrap();
    let items = line
        .trim_start_matches("grid.alpha_v = [")
        .trim_end_matches(']');
    let back: Vec<u64> = items
        .split(", ")
        .map(|s| s.parse::<f64>().unwrap().to_bits())
        .collect();
    let want: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
    assert_eq!(back, want, "{line}");
}
