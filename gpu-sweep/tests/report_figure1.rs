//! `acrl report --figure1-with DIR`: the paper's Fig. 1 (top) layout, the
//! two tasks' learning curves side by side with all five algorithms, from
//! two tiny real sweeps; two sweeps of one task are refused.

use std::fs;
use std::path::{Path, PathBuf};

mod sweep_support;

use sweep_support::acrl;

const PENDULUM: &str = r#"task = "pendulum"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 2
seed = 1
precision = "f32"

[length]
steps = 2000

[grid]
alpha_v = [0.1]
alpha_u = [0.005]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 500
"#;

const MOUNTAIN_CAR: &str = r#"task = "mountain-car"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 2
seed = 1
precision = "f32"

[length]
episodes = 3

[grid]
alpha_v = [0.5]
alpha_u = [0.005]
tau = [1, 4]
"#;

fn sweep(dir: &Path, name: &str, spec: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    fs::write(&path, spec).unwrap();
    let out = dir.join(name);
    let o = acrl(&[
        "sweep",
        path.to_str().unwrap(),
        "--backend",
        "cpu",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--no-progress",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

#[test]
fn figure1_sets_both_tasks_side_by_side_and_refuses_one_task_twice() {
    let tmp = tempfile::tempdir().unwrap();
    let p = sweep(tmp.path(), "pendulum", PENDULUM);
    let mc = sweep(tmp.path(), "mountain-car", MOUNTAIN_CAR);
    let out = tmp.path().join("report");
    let o = acrl(&[
        "report",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--figure1-with",
        mc.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = fs::read_to_string(out.join("figure1.svg")).unwrap();
    assert!(
        svg.starts_with(r#"<svg width="7in" height="3in""#),
        "{}",
        &svg[..80]
    );
    // Mountain car's panel first (left), as in the paper, then the pendulum's.
    let (left, right) = (
        svg.find("mountain car, 2 runs"),
        svg.find("pendulum, 2 runs"),
    );
    assert!(
        left.is_some() && right.is_some() && left < right,
        "panel titles"
    );
    for alg in ["A", "AC", "AC-S", "INAC", "INAC-S"] {
        assert!(
            svg.contains(&format!(">\n{alg}\n</text>")),
            "legend entry {alg}"
        );
    }
    let png = fs::read(out.join("figure1.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let md = fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("![Fig. 1](figure1.png)"), "{md}");

    let o = acrl(&[
        "report",
        p.to_str().unwrap(),
        "--out",
        tmp.path().join("again").to_str().unwrap(),
        "--figure1-with",
        p.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--figure1-with") && e.contains("pendulum"),
        "{e}"
    );
    assert!(!tmp.path().join("again").exists());
}
