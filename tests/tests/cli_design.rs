//! `demcal design` as a user runs it: build a design, run it (here: a known response surface
//! stands in for the DEM runs), fit it, and check the paper's tables.

use demcal_tests::{data, demcal, stderr, stdout, temp_file};

#[test]
fn design_sheet_with_responses_added_is_fitted_as_written() {
    let sheet = temp_file("sheet.csv", "");
    let o = demcal(&[
        "design",
        "bbd",
        "--factors",
        "3",
        "--names",
        "mu_s,mu_r,e",
        "--low",
        "0.1,0.02,0.1",
        "--high",
        "0.6,0.4,0.5",
        "--seed",
        "11",
        "--out",
        sheet.to_str().expect("path"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&sheet).expect("sheet");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header, ["std", "run", "type", "mu_s_coded", "mu_r_coded", "e_coded", "mu_s", "mu_r", "e"]);
    // y = 10 + 3a − 2b + ab + 4a² in coded units, exactly: the fit must recover it.
    let mut out = format!("{},y\n", header.join(","));
    let mut rows = 0;
    for l in lines {
        let c: Vec<f64> = l.split(',').skip(3).take(3).map(|v| v.parse().expect("coded")).collect();
        let y = 10.0 + 3.0 * c[0] - 2.0 * c[1] + c[0] * c[1] + 4.0 * c[0] * c[0] + 0.01 * (rows % 3) as f64;
        out.push_str(&format!("{l},{y}\n"));
        rows += 1;
    }
    assert_eq!(rows, 17);
    let filled = temp_file("filled.csv", &out);
    let o = demcal(&["fit", filled.to_str().expect("path"), "--response", "y", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let names: Vec<&str> =
        v["factors"].as_array().expect("factors").iter().map(|f| f["name"].as_str().expect("n")).collect();
    assert_eq!(names, ["mu_s", "mu_r", "e"], "coded copies and the type column are not factors");
    let coef = |name: &str| {
        v["coefficients"].as_array().expect("c").iter().find(|c| c["term"]["name"] == name).expect(name)["estimate"]
            .as_f64()
            .expect("estimate")
    };
    for (term, want) in [("A", 3.0), ("B", -2.0), ("AB", 1.0), ("A²", 4.0)] {
        assert!((coef(term) - want).abs() < 0.02, "{term}: {}", coef(term));
    }
}

#[test]
fn paper_tables_check_as_valid_box_behnken_designs() {
    for (file, name) in [
        ("table3_repose_bbd.csv", "Box–Behnken, 4 factors, 24 edge + 5 centre = 29 runs"),
        ("table4_slide_bbd.csv", "Box–Behnken, 3 factors, 12 edge + 5 centre = 17 runs"),
    ] {
        let o = demcal(&["design", "check", data(file).to_str().expect("path")]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stdout(&o).contains(name), "{}", stdout(&o));
    }
}

#[test]
fn broken_table_is_reported_and_exits_non_zero() {
    let text = std::fs::read_to_string(data("table3_repose_bbd.csv")).expect("table");
    // Drop run 4 and move run 7's static friction off the levels.
    let broken: String = text
        .lines()
        .filter(|l| !l.starts_with("4,"))
        .map(|l| if l.starts_with("7,") { l.replacen(",0.32,", ",0.5,", 1) } else { l.to_string() })
        .map(|l| l + "\n")
        .collect();
    let f = temp_file("broken.csv", &broken);
    let o = demcal(&["design", "check", f.to_str().expect("path")]);
    assert!(!o.status.success());
    let all = format!("{}{}", stdout(&o), stderr(&o));
    assert!(all.contains("soil_soil_static_friction = 0.5 is off the levels 0.32, 0.66, 1"), "{all}");
    assert!(all.contains("missing edge run"), "{all}");
    assert!(!all.contains("panicked"));
}

#[test]
fn design_refuses_eight_factors_and_mismatched_limits() {
    let o = demcal(&["design", "bbd", "--factors", "8"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("needs 3 to 7 factors, got 8"), "{}", stderr(&o));
    let o = demcal(&["design", "bbd", "--factors", "3", "--low", "0,0", "--high", "1,1,1"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--low"), "{}", stderr(&o));
}
