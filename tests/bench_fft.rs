//! `thinning bench fft --json`: the timings parse, one row per strategy (and step), size and
//! thread count, with positive, ordered times.

use std::collections::BTreeSet;

use crate::common::json;

#[test]
fn json_has_one_row_per_strategy_size_and_thread_count() {
    let v = json(&[
        "bench",
        "fft",
        "--json",
        "--n",
        "8,16,12",
        "--threads",
        "1,2",
        "--strategies",
        "strided,transposed/serial",
        "--steps",
        "euler",
        "--rounds",
        "3",
        "--sample-ms",
        "0.2",
    ]);
    assert_eq!(v["rounds"], 3);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3 * 2 * 3, "{v}");
    let mut cases = BTreeSet::new();
    for r in rows {
        let n = r["n"].as_u64().unwrap();
        let threads = r["threads"].as_u64().unwrap();
        let subject = r["subject"].as_str().unwrap().to_string();
        let (least, q1, median, q3) = (
            r["least"].as_f64().unwrap(),
            r["q1"].as_f64().unwrap(),
            r["median"].as_f64().unwrap(),
            r["q3"].as_f64().unwrap(),
        );
        assert!(0.0 < least && least <= q1 && q1 <= median && median <= q3, "{r}");
        assert!(r["reps"].as_u64().unwrap() >= 1, "{r}");
        assert!(cases.insert((n, threads, subject)), "duplicate row {r}");
    }
    let sizes: BTreeSet<u64> = cases.iter().map(|c| c.0).collect();
    let threads: BTreeSet<u64> = cases.iter().map(|c| c.1).collect();
    let subjects: BTreeSet<&str> = cases.iter().map(|c| c.2.as_str()).collect();
    assert_eq!(sizes, BTreeSet::from([8, 12, 16]));
    assert_eq!(threads, BTreeSet::from([1, 2]));
    assert_eq!(subjects.len(), 3, "{subjects:?}");
    assert!(subjects.iter().any(|s| s.starts_with("strided")), "{subjects:?}");
    // a step does three transform pairs and a pointwise pass: slower than any pair beside it
    for (n, threads, subject) in &cases {
        let median = |s: &str| {
            rows.iter()
                .find(|r| r["n"] == *n && r["threads"] == *threads && r["subject"] == s)
                .unwrap()["median"]
                .as_f64()
                .unwrap()
        };
        if subject != "euler step" {
            assert!(
                median("euler step") > median(subject),
                "N {n}, {threads} threads: {subject}"
            );
        }
    }
}

#[test]
fn an_unknown_step_scheme_is_a_usage_error_naming_it() {
    crate::common::fails(
        2,
        &["bench", "fft", "--n", "8", "--steps", "euler,rk45"],
        &["--steps", "rk45"],
    );
}
