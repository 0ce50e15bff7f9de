//! The README's pandas example, on a sweep with diverged runs, gives the
//! report's numbers: each algorithm's best configuration, its mean score,
//! standard error and run count. The example is taken from README.md as
//! written (only the path is replaced) and run by a Python with pandas
//! (`ACRL_PYTHON`, else `target/pyenv/bin/python` as `scripts/test.sh`
//! makes it, else `python3`); where none has pandas, that part says so and
//! is skipped, and the same arithmetic (group by configuration, mean,
//! `sem` with n − 1, largest mean with the lowest config on ties) is done
//! here on `scores.csv` with the csv crate, so the file's contents are
//! checked either way. It also shows why the example reads `scores.csv`:
//! the completed-points mean of `instances.csv` flatters diverged runs.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use acrl_gpu_sweep::report;

mod sweep_support;

use sweep_support::acrl_ok;

/// All five algorithms; α_u = 5 diverges.
const SPEC: &str = r#"task = "pendulum"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 5
seed = 3
precision = "f32"

[length]
steps = 2000

[grid]
alpha_v = [0.1, 0.5]
alpha_u = [0.005, 0.05, 5.0]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 500
"#;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The README's example: the ```python block that reads `scores.csv`.
fn readme_example() -> String {
    let readme = fs::read_to_string(workspace().join("README.md")).unwrap();
    readme
        .split("```python\n")
        .skip(1)
        .map(|b| b.split("```").next().unwrap())
        .find(|b| b.contains("scores.csv") && b.contains("idxmax"))
        .expect("README.md has a pandas example over scores.csv")
        .to_string()
}

/// A Python that imports pandas, if there is one.
fn python_with_pandas() -> Option<PathBuf> {
    let mut candidates: Vec<PathBuf> = std::env::var_os("ACRL_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .collect();
    candidates.push(workspace().join("target/pyenv/bin/python"));
    candidates.push("python3".into());
    candidates.into_iter().find(|p| {
        Command::new(p)
            .args(["-c", "import pandas"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// (algorithm, config, mean, sem, count) rows.
type Best = Vec<(String, usize, f64, f64, usize)>;

fn parse_best(csv_text: &str) -> Best {
    let mut r = csv::Reader::from_reader(csv_text.as_bytes());
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (a, c, m, s, n) = (
        col("algorithm"),
        col("config"),
        col("mean"),
        col("sem"),
        col("count"),
    );
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            (
                rec[a].to_string(),
                rec[c].parse().unwrap(),
                // An empty cell (NaN, as pandas writes it) fails the comparison below.
                rec[m].parse().unwrap_or(f64::NAN),
                rec[s].parse().unwrap_or(f64::NAN),
                rec[n].parse().unwrap_or(0),
            )
        })
        .collect()
}

/// The example's arithmetic on `scores.csv`, in Rust.
fn best_by_hand(scores: &Path) -> Best {
    let mut r = csv::Reader::from_path(scores).unwrap();
    let mut per: BTreeMap<usize, (String, Vec<f64>)> = BTreeMap::new();
    for rec in r.records() {
        let rec = rec.unwrap();
        per.entry(rec[0].parse().unwrap())
            .or_insert_with(|| (rec[1].to_string(), Vec::new()))
            .1
            .push(rec[11].parse().unwrap());
    }
    let mut best: Vec<(String, usize, f64, f64, usize)> = Vec::new();
    for (c, (alg, xs)) in per {
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
        let row = (alg.clone(), c, mean, (var / n).sqrt(), xs.len());
        match best.iter_mut().find(|b| b.0 == alg) {
            Some(b) if b.2 >= mean => {}
            Some(b) => *b = row,
            None => best.push(row),
        }
    }
    best
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

fn check_against_report(best: &Best, r: &report::Report, who: &str) {
    assert_eq!(best.len(), r.best.len(), "{who}: {best:?}");
    for b in &r.best {
        let c = b.config.unwrap();
        let row = best
            .iter()
            .find(|x| x.0 == b.algorithm.name())
            .unwrap_or_else(|| panic!("{who}: no row for {}", b.algorithm.name()));
        let st = &r.stats[c];
        assert_eq!(row.1, c, "{who}: best {}", b.algorithm.name());
        assert!(
            close(row.2, st.perf.mean),
            "{who}: mean {row:?} vs {:?}",
            st.perf
        );
        assert!(
            close(row.3, st.perf.se),
            "{who}: se {row:?} vs {:?}",
            st.perf
        );
        assert_eq!(row.4, st.perf.n, "{who}: runs");
    }
}

#[test]
fn the_readme_pandas_example_gives_the_reports_numbers_on_a_sweep_with_diverged_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("tiny.toml");
    fs::write(&spec, SPEC).unwrap();
    let results = tmp.path().join("results");
    let r_dir = results.to_str().unwrap();
    acrl_ok(&[
        "sweep",
        spec.to_str().unwrap(),
        "--backend",
        "cpu",
        "--threads",
        "1",
        "--out",
        r_dir,
        "--no-progress",
    ]);
    acrl_ok(&["report", r_dir]);
    let r = report::analyse(report::read::read(&results).unwrap()).unwrap();
    let diverged: usize = r.stats.iter().map(|s| s.diverged).sum();
    assert!(diverged > 0, "the sweep should have diverged runs");
    let scores = results.join("report/scores.csv");

    // Every run is in scores.csv, diverged ones included.
    let rows = fs::read_to_string(&scores).unwrap().lines().count() - 1;
    assert_eq!(rows, r.results.instances.len());

    check_against_report(&best_by_hand(&scores), &r, "csv arithmetic");

    // The naive recipe over instances.csv (mean of the completed points)
    // gives other numbers for some configuration with diverged runs.
    let mut inst = csv::Reader::from_path(results.join("instances.csv")).unwrap();
    let mut naive: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for rec in inst.records() {
        let rec = rec.unwrap();
        if let Ok(m) = rec[6].parse::<f64>() {
            naive.entry(rec[1].parse().unwrap()).or_default().push(m);
        }
    }
    let flattered = r.stats.iter().filter(|s| s.diverged > 0).any(|s| {
        naive
            .get(&s.config)
            .is_none_or(|v| !close(v.iter().sum::<f64>() / v.len() as f64, s.perf.mean))
    });
    assert!(
        flattered,
        "the naive recipe should differ on a diverged configuration"
    );

    // The README's own code, run by pandas.
    let Some(python) = python_with_pandas() else {
        eprintln!(
            "note: no Python with pandas (set ACRL_PYTHON, or run scripts/test.sh to make \
             target/pyenv): the README example itself was not run"
        );
        return;
    };
    let example = readme_example();
    let path = "sweeps/fig1-pendulum-small/report/scores.csv";
    assert!(example.contains(path), "{example}");
    let code = format!(
        "{}\nimport sys\nprint('--- best as CSV ---')\nbest.to_csv(sys.stdout, index=False)\n",
        example.replace(path, scores.to_str().unwrap())
    );
    let out = Command::new(&python).args(["-c", &code]).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}: {}",
        python.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let csv_part = stdout.split("--- best as CSV ---\n").nth(1).unwrap();
    check_against_report(&parse_best(csv_part), &r, "the README's pandas example");
}
