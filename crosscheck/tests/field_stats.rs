//! What a cross-check report says of each field, against the definitions
//! in `compare`'s docs written out here: the allowance rtol·max(|theirs|,
//! |S|), or rtol·|theirs| + atol with `--atol`; and, over the steps
//! compared, the largest |ours − theirs|, the largest relative error
//! (|ours − theirs| / |theirs|, ∞ where theirs is 0 and ours is not, 0 where
//! both are), the largest error over allowance (∞ past a zero allowance),
//! the failures, and whether a set of fields holds.

use acrl_crosscheck::compare::{FieldSet, FieldStats, Tolerance};

#[test]
fn the_allowance_is_relative_to_the_larger_of_the_value_and_its_scale() {
    let scaled = Tolerance {
        rtol: 1e-3,
        atol: None,
    };
    assert_eq!(scaled.allowance(-2.0, 100.0), 1e-3 * 100.0);
    assert_eq!(scaled.allowance(-200.0, -100.0), 1e-3 * 200.0);
    assert_eq!(scaled.allowance(0.5, -4.0), 1e-3 * 4.0);
    let fixed = Tolerance {
        rtol: 1e-3,
        atol: Some(0.5),
    };
    assert_eq!(
        fixed.allowance(-2.0, 100.0),
        1e-3 * 2.0 + 0.5,
        "the scale is not used"
    );
    assert_eq!(fixed.allowance(4.0, 0.0), 1e-3 * 4.0 + 0.5);
}

#[test]
fn each_fields_largest_errors_are_those_of_its_worst_steps() {
    let mut f = FieldStats::new("delta");
    // (ours, theirs, allowance): |e| 0.5, rel 0.5, ratio 0.25; passes.
    f.number(0, 1, 1.5, 1.0, 2.0, None);
    assert_eq!((f.max_abs, f.max_rel, f.max_err_over_tol), (0.5, 0.5, 0.25));
    assert!(f.holds());
    // Both 0 with no allowance: no error at all.
    f.number(1, 2, 0.0, 0.0, 0.0, None);
    assert_eq!((f.max_abs, f.max_rel, f.max_err_over_tol), (0.5, 0.5, 0.25));
    assert!(f.holds());
    // theirs negative: rel over |theirs| = 1/4; ratio 1/0.5 = 2: fails.
    f.number(2, 3, -3.0, -4.0, 0.5, None);
    assert_eq!((f.max_abs, f.max_rel, f.max_err_over_tol), (1.0, 0.5, 2.0));
    assert_eq!(f.failures, 1);
    assert!(!f.holds());
    // theirs 0, ours not: relative error ∞; allowance 0: ratio ∞.
    f.number(3, 4, 0.25, 0.0, 0.0, None);
    assert_eq!(f.max_rel, f64::INFINITY);
    assert_eq!(f.max_err_over_tol, f64::INFINITY);
    assert_eq!(f.max_abs, 1.0);
    // NaN on our side is an infinite error, a failure.
    let mut g = FieldStats::new("v");
    g.number(0, 1, f64::NAN, 1.0, 10.0, None);
    assert_eq!((g.max_abs, g.failures), (f64::INFINITY, 1));
    // Exactly on the allowance passes.
    let mut h = FieldStats::new("r_bar");
    h.number(0, 1, 1.25, 1.0, 0.25, None);
    assert_eq!((h.failures, h.max_err_over_tol), (0, 1.0));
    assert_eq!(f.compared, 4);
    // A set holds when every field does.
    let mut set = FieldSet::new(["delta", "v"]);
    assert!(set.holds());
    set.at(1).number(0, 1, 1.0, 1.0, 0.0, None);
    assert!(set.holds());
    set.at(0).number(0, 1, 2.0, 1.0, 0.5, None);
    assert!(!set.holds());
}
