//! `demcal bench` as a user runs it: the peer benchmark at a small size, its table, its phase
//! breakdown and its CSV.

use demcal_tests::{demcal, stderr, stdout, temp_file};

#[test]
fn bench_prints_rates_and_phases_and_writes_the_same_contacts_for_one_and_two_threads() {
    let csv = temp_file("bench.csv", "");
    let o =
        demcal(&["bench", "--sizes", "5000", "--threads", "1,2", "--steps", "300,100", "--csv", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("total p·s/s") && out.contains("time per phase"), "{out}");
    let mut rows = csv::Reader::from_path(&csv).expect("CSV");
    let header = rows.headers().expect("header").clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no {name} in {header:?}"));
    let records: Vec<csv::StringRecord> = rows.records().map(|r| r.expect("row")).collect();
    assert_eq!(records.len(), 2, "one row per thread count");
    let num = |r: &csv::StringRecord, name: &str| r[col(name)].parse::<f64>().expect(name);
    for r in &records {
        assert_eq!(&r[col("outcome")], "finished");
        assert_eq!(num(r, "n"), 5000.0);
        assert!(num(r, "total_psteps") > 0.0);
        for phase in ["integrate_s", "pairs_s", "bodies_s", "other_s"] {
            assert!(num(r, phase) > 0.0, "{phase} is not positive: {r:?}");
        }
        let phases: f64 =
            ["integrate_s", "neighbor_s", "pairs_s", "bodies_s", "other_s"].iter().map(|p| num(r, p)).sum();
        assert!(phases <= num(r, "settle_s") + num(r, "lift_s"), "phases exceed the loop: {r:?}");
    }
    // The same case on 1 and 2 threads ends with the same contacts: determinism, from outside.
    assert_eq!(records[0][col("contacts_end")], records[1][col("contacts_end")]);
    assert!(num(&records[0], "contacts_end") > 0.0, "the poured spheres touch");
}
