//! Snapshot tests of wide text output: the full `demcal fit` and `demcal optimize` reports on the
//! paper's tables. A deliberate change of layout is accepted by rerunning with `DEMCAL_BLESS=1`,
//! which rewrites the files in `tests/snapshots/`; review the diff before committing it.

use demcal_tests::{data, demcal, stderr, stdout};
use std::path::PathBuf;

fn check(name: &str, args: &[&str]) {
    let o = demcal(args);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = stdout(&o);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("snapshots").join(name);
    if std::env::var_os("DEMCAL_BLESS").is_some() {
        std::fs::write(&path, &got).expect("write snapshot");
        return;
    }
    let want = std::fs::read_to_string(&path)
        .unwrap_or_else(|_| panic!("no snapshot {}; run with DEMCAL_BLESS=1", path.display()));
    if got != want {
        let first = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(got.lines().count().min(want.lines().count()));
        panic!(
            "{name} changed at line {}:\n  now:  {}\n  was:  {}\n(rerun with DEMCAL_BLESS=1 to accept)",
            first + 1,
            got.lines().nth(first).unwrap_or("<end>"),
            want.lines().nth(first).unwrap_or("<end>")
        );
    }
}

#[test]
fn fit_report_of_table4_is_unchanged() {
    let t = data("table4_slide_bbd.csv");
    check("fit_table4.txt", &["fit", t.to_str().expect("path"), "--response", "sliding_angle_deg"]);
}

#[test]
fn optimize_report_of_table4_is_unchanged() {
    let t = data("table4_slide_bbd.csv");
    check(
        "optimize_table4.txt",
        &[
            "optimize",
            t.to_str().expect("path"),
            "--response",
            "sliding_angle_deg",
            "--target",
            "31.5",
            "--solutions",
            "5",
        ],
    );
}
