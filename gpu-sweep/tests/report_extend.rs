//! `acrl report RESULTS --extend MORE` and `--confirm-length L` on tiny
//! real sweeps.
//!
//! The pool's expectations come from a third, independent sweep whose grid
//! covers both (the same parameters give the same runs): the pooled
//! report's runs are that sweep's bit for bit, its best configurations are
//! the best of that sweep's configurations restricted to the pool (computed
//! here from its scores), their learning curves (rerun from compact
//! results) are that sweep's, and its confirmation runs equal independent
//! runs of their parameters. Results of another task, seed, run count or
//! length, and a configuration whose runs differ between two sources, are
//! refused with a message naming the field or the configuration and run.
//! Confirmation runs of another length never mix with the spec length's.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::io::Read as _;
use std::path::{Path, PathBuf};

use acrl_gpu_sweep::experiment::{self, Length};
use acrl_gpu_sweep::report::score::pad_and_score;
use acrl_gpu_sweep::sweep::{configs, spec};

mod sweep_support;

use sweep_support::{acrl, acrl_ok, assert_refused, temp};

/// The base grid: A and AC, α_u ∈ {0.005, 5} (5 diverges).
const BASE: &str = r#"task = "pendulum"
algorithms = ["A", "AC"]
runs = 4
seed = 7
precision = "f32"

[length]
steps = 2000

[grid]
alpha_v = [0.1, 0.5]
alpha_u = [0.005, 5.0]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 500
"#;

/// A sub-grid: AC at α_u ∈ {0.001, 0.005} (0.005: the base's too) and
/// INAC, which the base lacks (so its best comes from here).
const EXTENSION: &str = r#"task = "pendulum"
algorithms = ["AC", "INAC"]
runs = 4
seed = 7
precision = "f32"

[length]
steps = 2000

[grid]
alpha_v = [0.1, 0.5]
alpha_u = [0.001, 0.005]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 500
"#;

/// Both grids' axes in one sweep: every pooled configuration is one of its.
const COVER: &str = r#"task = "pendulum"
algorithms = ["A", "AC", "INAC"]
runs = 4
seed = 7
precision = "f32"

[length]
steps = 2000

[grid]
alpha_v = [0.1, 0.5]
alpha_u = [0.001, 0.005, 5.0]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 500
"#;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Sweeps `text` into `tmp/name` (a whole sweep directory).
fn sweep(tmp: &Path, name: &str, text: &str) -> PathBuf {
    let spec = tmp.join(format!("{name}.toml"));
    fs::write(&spec, text).unwrap();
    let dir = tmp.join(name);
    acrl_ok(&[
        "sweep",
        s(&spec),
        "--backend",
        "cpu",
        "--threads",
        "2",
        "--out",
        s(&dir),
        "--no-progress",
    ]);
    dir
}

/// `dir` kept as compact results in `dir-compact`.
fn compacted(dir: &Path) -> PathBuf {
    let into = PathBuf::from(format!("{}-compact", dir.display()));
    acrl_ok(&["compact", s(dir), "--into", s(&into)]);
    into
}

/// A configuration's parameters as `scores.csv` writes them:
/// algorithm, τ, α_v, α_u, α_r, α_w.
type Params = [String; 6];

/// `scores.csv`'s rows: (params, run) → (score, config).
fn scores(path: &Path) -> BTreeMap<(Params, u32), (f64, usize)> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let cols = [
        "algorithm",
        "tau",
        "alpha_v_factor",
        "alpha_u_factor",
        "alpha_r_factor",
        "alpha_w_factor",
    ]
    .map(col);
    let (run, score, config) = (col("run"), col("score"), col("config"));
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            let params = cols.map(|c| rec[c].to_string());
            (
                (params, rec[run].parse().unwrap()),
                (rec[score].parse().unwrap(), rec[config].parse().unwrap()),
            )
        })
        .collect()
}

/// Each configuration's parameters from `scores.csv` rows.
fn params_of(rows: &BTreeMap<(Params, u32), (f64, usize)>) -> BTreeMap<usize, Params> {
    rows.iter()
        .map(|((p, _), &(_, c))| (c, p.clone()))
        .collect()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap()
}

/// `padded_curves.csv`'s rows of configuration `config`, without the
/// configuration's number: `run,point,x,value,padded`.
fn curve_rows(dir: &Path, config: usize) -> Vec<String> {
    fs::read_to_string(dir.join("padded_curves.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .filter_map(|l| {
            let (c, rest) = l.split_once(',').unwrap();
            (c == config.to_string()).then(|| rest.to_string())
        })
        .collect()
}

/// Whether `p` is in the pool of BASE and EXTENSION: A at α_u ∈ {0.005, 5};
/// AC at any α_u; INAC at α_u ∈ {0.001, 0.005}.
fn pooled(p: &Params) -> bool {
    match p[0].as_str() {
        "A" => p[3] != "0.001",
        "AC" => true,
        "INAC" => p[3] != "5",
        other => panic!("{other}"),
    }
}

#[test]
fn the_pool_selects_tests_and_confirms_as_one_sweep_of_its_configurations_would() {
    let tmp = temp();
    let base = compacted(&sweep(tmp.path(), "base", BASE));
    let ext_dir = sweep(tmp.path(), "ext", EXTENSION);
    let ext = compacted(&ext_dir);
    let cover = sweep(tmp.path(), "cover", COVER);
    let cover_out = tmp.path().join("cover-report");
    acrl_ok(&["report", s(&cover), "--out", s(&cover_out)]);
    let out = tmp.path().join("pooled");
    acrl_ok(&[
        "report",
        s(&base),
        "--extend",
        s(&ext),
        "--out",
        s(&out),
        "--confirm",
        "2",
        "--confirm-seed",
        "99",
        "--threads",
        "2",
        "--no-progress",
        "--source-label",
        "BASE",
    ]);

    // Every pooled run is the covering sweep's, bit for bit; the pool holds
    // exactly the configurations of both grids (4 A, 12 AC, 8 INAC).
    let cover_rows = scores(&cover_out.join("scores.csv"));
    let rows = scores(&out.join("scores.csv"));
    let want: BTreeSet<&(Params, u32)> = cover_rows.keys().filter(|(p, _)| pooled(p)).collect();
    assert_eq!(rows.keys().collect::<BTreeSet<_>>(), want);
    assert_eq!(rows.len(), (4 + 12 + 8) * 4);
    for (k, (score, _)) in &rows {
        assert_eq!(score.to_bits(), cover_rows[k].0.to_bits(), "{k:?}");
    }

    // Each algorithm's best is the best pooled configuration of the
    // covering sweep, by mean score over its runs (computed here).
    let mut sums: BTreeMap<Params, Vec<f64>> = BTreeMap::new();
    for ((p, _), (score, _)) in cover_rows.iter().filter(|((p, _), _)| pooled(p)) {
        sums.entry(p.clone()).or_default().push(*score);
    }
    let mean = |v: &Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
    let params = params_of(&rows);
    let findings = json(&out.join("findings.json"));
    let best = findings["best"].as_array().unwrap();
    assert_eq!(best.len(), 3, "A, AC and INAC: {best:?}");
    for b in best {
        let alg = b["algorithm"].as_str().unwrap();
        let (want, m) = sums
            .iter()
            .filter(|(p, _)| p[0] == alg)
            .map(|(p, v)| (p, mean(v)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let ties = sums
            .iter()
            .filter(|(p, v)| p[0] == alg && mean(v) == m)
            .count();
        assert_eq!(
            ties, 1,
            "{alg}: a tie at the top would make this test vacuous"
        );
        let c = b["config"].as_u64().unwrap() as usize;
        assert_eq!(&params[&c], want, "{alg}");
        let got = b["in_sample"]["mean"].as_f64().unwrap();
        assert!(
            (got - m).abs() <= 1e-12 * m.abs().max(1.0),
            "{alg}: {got} vs {m}"
        );

        // Its learning curve (rerun from the compact results, from either
        // source) is the covering sweep's.
        let cover_c = params_of(&cover_rows)
            .into_iter()
            .find(|(_, p)| p == want)
            .unwrap()
            .0;
        let curve = curve_rows(&out, c);
        assert_eq!(curve.len(), 4 * 4, "{alg}: 4 runs of 4 bins");
        assert_eq!(curve, curve_rows(&cover_out, cover_c), "{alg}");
    }

    // findings.json names each compared configuration's source, and its
    // number there is that source's configuration of the same parameters.
    let sources = &findings["sources"];
    let results = sources["results"].as_array().unwrap();
    assert_eq!(results[0]["label"], "BASE");
    assert_eq!(results[1]["label"], s(&ext));
    assert_eq!(results[0]["new_configs"], 12);
    assert_eq!(results[1]["new_configs"], 16 - 4);
    let ext_configs = {
        let mut r = csv::Reader::from_path(ext_dir.join("configs.csv")).unwrap();
        let h = r.headers().unwrap().clone();
        let col = |n: &str| h.iter().position(|c| c == n).unwrap();
        let (id, alg, u) = (col("config"), col("algorithm"), col("alpha_u_factor"));
        r.records()
            .map(|rec| {
                let rec = rec.unwrap();
                (
                    rec[id].parse::<usize>().unwrap(),
                    (rec[alg].to_string(), rec[u].to_string()),
                )
            })
            .collect::<BTreeMap<_, _>>()
    };
    let compared = sources["compared_configs"].as_array().unwrap();
    assert!(!compared.is_empty());
    for e in compared {
        let c = e["config"].as_u64().unwrap() as usize;
        let p = &params[&c];
        let from_ext = p[0] == "INAC" || p[3] == "0.001";
        let source = e["source"].as_str().unwrap();
        assert_eq!(source, if from_ext { s(&ext) } else { "BASE" }, "{p:?}");
        if from_ext {
            let k = e["source_config"].as_u64().unwrap() as usize;
            assert_eq!(ext_configs[&k], (p[0].clone(), p[3].clone()), "{p:?}");
        }
        // AC at α_u = 0.005 is in both.
        let shared = p[0] == "AC" && p[3] == "0.005";
        assert_eq!(
            e["also_in"].as_array().unwrap().len(),
            usize::from(shared),
            "{p:?}"
        );
    }
    let md = fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Sources (`--extend`)"), "{md}");

    // The confirmation runs (runs 0 and 1 of seed 99 of the compared
    // configurations, those of the extension included) equal independent
    // runs of their parameters.
    let mut cover_spec = spec::parse("cover", COVER).unwrap();
    cover_spec.seed = 99;
    let all = configs::enumerate(&cover_spec).unwrap();
    let cover_params = params_of(&cover_rows);
    let conf = scores(&out.join("confirm").join("scores.csv"));
    assert!(conf.keys().any(|(p, _)| p[0] == "INAC"));
    for ((p, run), (score, _)) in &conf {
        assert!([0, 1].contains(run), "{run}");
        let k = cover_params.iter().find(|(_, q)| *q == p).unwrap().0;
        let result = experiment::run(&all[*k].run_spec::<f32>(&cover_spec, *run)).unwrap();
        let (_, want) = pad_and_score(&result.reward_bins, 4, -1.0);
        assert_eq!(score.to_bits(), want.to_bits(), "{p:?} run {run}");
    }
    // Its journal key names the extension (the pool's numbering depends on it).
    let summary = json(&out.join("confirm").join("summary.json"));
    let fp = |dir: &Path| {
        acrl_gpu_sweep::sweep::fingerprint::spec_fingerprint(
            &acrl_gpu_sweep::sweep::spec::parse(
                "spec.toml",
                &fs::read_to_string(dir.join("spec.toml")).unwrap(),
            )
            .unwrap(),
        )
    };
    assert_eq!(
        summary["sweep"],
        format!("{}+{}-confirm-seed-99", fp(&base), fp(&ext))
    );
}

/// `acrl report BASE --extend MORE --out OUT` must refuse, with `needles`
/// in its message, exit status 2 and no report.md.
fn refused(base: &Path, more: &Path, out: &Path, needles: &[&str]) {
    let o = acrl(&["report", s(base), "--extend", s(more), "--out", s(out)]);
    let msg = assert_refused(&o, needles[0]);
    for n in needles {
        assert!(msg.contains(n), "no `{n}` in: {msg}");
    }
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(!out.join("report.md").exists());
}

#[test]
fn results_of_another_task_seed_run_count_or_length_are_refused_naming_the_field() {
    let tmp = temp();
    let base = sweep(tmp.path(), "base", BASE);
    let out = tmp.path().join("out");
    let variant = |name: &str, from: &str, to: &str| {
        assert!(EXTENSION.contains(from));
        sweep(tmp.path(), name, &EXTENSION.replacen(from, to, 1))
    };
    let seed = variant("seed", "seed = 7", "seed = 8");
    refused(&base, &seed, &out, &["its `seed` is 8", "is 7"]);
    let runs = variant("runs", "runs = 4", "runs = 3");
    refused(&base, &runs, &out, &["its `runs` is 3", "is 4"]);
    let length = variant("length", "steps = 2000", "steps = 1500");
    refused(
        &base,
        &length,
        &out,
        &["its `length` is 1500 steps", "is 2000 steps"],
    );
    let task = sweep(
        tmp.path(),
        "task",
        r#"task = "mountain-car"
algorithms = ["AC"]
runs = 4
seed = 7
precision = "f32"

[length]
episodes = 1

[grid]
alpha_v = [0.5]
alpha_u = [5.0]
tau = [1]
"#,
    );
    refused(
        &base,
        &task,
        &out,
        &["its `task` is mountain-car", "is pendulum"],
    );
    // The same spec again adds nothing.
    refused(&base, &base, &out, &["holds results of the same spec"]);
    // Unchanged, it goes through.
    let ok = variant("ok", "seed = 7", "seed = 7");
    acrl_ok(&["report", s(&base), "--extend", s(&ok), "--out", s(&out)]);
    assert!(out.join("report.md").exists());
}

fn gunzip(path: &Path) -> String {
    let mut t = String::new();
    flate2::read::GzDecoder::new(fs::File::open(path).unwrap())
        .read_to_string(&mut t)
        .unwrap();
    t
}

#[test]
fn a_configuration_whose_runs_differ_between_two_sources_is_refused_naming_it() {
    let tmp = temp();
    let base = sweep(tmp.path(), "base", BASE);
    let ext = compacted(&sweep(tmp.path(), "ext", EXTENSION));
    let out = tmp.path().join("out");
    // The extension's config 1 (AC, τ 1, α_v 0.1, α_u 0.005; canonical
    // order: τ, then α_v, then α_u) is the base's config 4 (A's 4 first).
    // Its run 2's score, edited, digest recomputed: the file alone is fine.
    let file = ext.join("shard-0-of-1.csv.gz");
    let text = gunzip(&file);
    let mut edited = 0;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            let mut cells: Vec<String> = l.split(',').map(String::from).collect();
            if cells[2] == "1" && cells[3] == "2" {
                let v: f64 = cells[8].parse().unwrap();
                cells[8] = format!("{}", v * 0.5);
                edited += 1;
            }
            cells.join(",")
        })
        .collect();
    assert_eq!(edited, 1);
    fs::write(
        &file,
        acrl_gpu_sweep::report::compact::gzip(&(lines.join("\n") + "\n")),
    )
    .unwrap();
    refused(
        &base,
        &ext,
        &out,
        &[
            "config 1 of",
            "AC: τ 1, α_v 0.1, α_u 0.005",
            "is config 4 of",
            "its run 2 differs",
        ],
    );
}

#[test]
fn confirmation_runs_of_another_length_never_mix_with_the_specs() {
    let tmp = temp();
    let base = sweep(tmp.path(), "base", BASE);
    let confirm = |out: &Path, length: Option<&str>| {
        let mut args = vec![
            "report",
            s(&base),
            "--out",
            s(out),
            "--confirm",
            "2",
            "--confirm-seed",
            "99",
            "--threads",
            "1",
            "--no-progress",
        ];
        if let Some(l) = length {
            args.extend(["--confirm-length", l]);
        }
        acrl(&args)
    };
    let short = tmp.path().join("short");
    let o = confirm(&short, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // At twice the length into the same directory: the spec length's lines
    // are another sweep's, refused, never taken for runs of 4,000 steps.
    let o = confirm(&short, Some("4000"));
    let msg = assert_refused(&o, "a record of another sweep");
    assert!(msg.contains("-confirm-seed-99-steps4000"), "{msg}");
    assert!(!short.join("report.md").exists());

    // Into a fresh directory: runs of 4,000 steps (8 bins), each an
    // independent run of that length.
    let long = tmp.path().join("long");
    let o = confirm(&long, Some("4000"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let spec = spec::parse("base", BASE).unwrap();
    let mut at_4000 = spec.clone();
    at_4000.length = Length::Steps(4000);
    at_4000.seed = 99;
    let all = configs::enumerate(&spec).unwrap();
    let long_rows = scores(&long.join("confirm").join("scores.csv"));
    let short_rows = scores(&short.join("confirm").join("scores.csv"));
    assert_eq!(
        long_rows.keys().collect::<Vec<_>>(),
        short_rows.keys().collect::<Vec<_>>()
    );
    let mut differ = 0;
    for (k, &(score, c)) in &long_rows {
        let result = experiment::run(&all[c].run_spec::<f32>(&at_4000, k.1)).unwrap();
        let (_, want) = pad_and_score(&result.reward_bins, 8, -1.0);
        assert_eq!(score.to_bits(), want.to_bits(), "{k:?}");
        differ += usize::from(score.to_bits() != short_rows[k].0.to_bits());
    }
    assert!(differ > 0, "the longer runs scored as the short ones");
    let text = fs::read_to_string(long.join("confirm").join("scores.csv")).unwrap();
    assert!(
        text.lines().skip(1).all(|l| l.contains(",8,")),
        "8 planned points"
    );
    let summary = json(&long.join("confirm").join("summary.json"));
    assert!(
        summary["sweep"]
            .as_str()
            .unwrap()
            .ends_with("-confirm-seed-99-steps4000")
    );
    assert_eq!(summary["length"], "4000 steps");
    let findings = json(&long.join("findings.json"));
    assert_eq!(findings["confirmation"]["length"], "4000 steps");
    let md = fs::read_to_string(long.join("report.md")).unwrap();
    assert!(md.contains("**Confirmation length**: the confirmation runs last 4000 steps"));

    // The long lines, copied where the spec length's runs go, are refused
    // there too.
    let copied = tmp.path().join("copied");
    fs::create_dir_all(copied.join("confirm")).unwrap();
    fs::copy(
        long.join("confirm").join("journal.jsonl"),
        copied.join("confirm").join("journal.jsonl"),
    )
    .unwrap();
    let o = confirm(&copied, None);
    assert_refused(&o, "a record of another sweep");

    // The spec's own length is the spec's runs: the same key, resumed.
    let o = confirm(&short, Some("2000"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Bad lengths are refused naming the flag.
    for (l, needle) in [
        ("0", "--confirm-length: must be in 1..="),
        ("1234", "not a whole number of the spec's 500-step bins"),
    ] {
        let o = confirm(&tmp.path().join("bad"), Some(l));
        assert_refused(&o, needle);
        assert_eq!(o.status.code(), Some(2));
    }
    let o = acrl(&["report", s(&base), "--confirm-length", "4000"]);
    assert_refused(&o, "--confirm");
    assert_eq!(o.status.code(), Some(2));
}
