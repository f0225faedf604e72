//! `demcal fit` as a user runs it: the paper's tables, JSON output, and every kind of bad input.

use demcal_tests::{data, demcal, stderr, stdout, temp_file};

fn path(p: &std::path::Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[test]
fn fit_prints_design_expert_tables_for_the_paper_repose_table() {
    let t3 = data("table3_repose_bbd.csv");
    let o = demcal(&["fit", path(&t3), "--response", "repose_angle_deg"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in [
        "ANOVA for Quadratic model",
        "Box–Behnken",
        "832.42",
        "1,005.82",
        "Lack of Fit",
        "27.21",
        "Pure Error",
        "Predicted R²",
        "Adeq Precision",
        "Final equation in terms of coded factors",
        "+45.48",
        "Final equation in terms of actual factors",
        "Suggested model: Quadratic",
        "Lack of fit is significant",
    ] {
        assert!(out.contains(needle), "missing {needle:?} in\n{out}");
    }
}

#[test]
fn fit_json_carries_the_whole_analysis() {
    let t4 = data("table4_slide_bbd.csv");
    let o = demcal(&["fit", path(&t4), "--response", "sliding_angle_deg", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["model"], "Quadratic");
    assert_eq!(v["runs"], 17);
    let model = &v["anova"]["rows"][0];
    assert_eq!(model["source"], "Model");
    assert!((model["sum_of_squares"].as_f64().expect("ss") - 1163.83).abs() < 0.005);
    for key in ["statistics", "coefficients", "equation", "diagnostics", "fit_summary", "warnings", "factors"] {
        assert!(v.get(key).is_some(), "no {key}");
    }
    assert_eq!(v["diagnostics"].as_array().expect("diagnostics").len(), 17);
}

#[test]
fn backward_elimination_keeps_hierarchy_and_the_significant_terms() {
    let t4 = data("table4_slide_bbd.csv");
    let o = demcal(&["fit", path(&t4), "--response", "sliding_angle_deg", "--backward", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let terms: Vec<&str> =
        v["terms"].as_array().expect("terms").iter().map(|t| t["name"].as_str().expect("name")).collect();
    // A (static friction) and A² are highly significant and must stay; B² (p = 0.97) must go.
    assert!(terms.contains(&"A") && terms.contains(&"A²"), "{terms:?}");
    assert!(!terms.contains(&"B²"), "{terms:?}");
    // Hierarchy: every interaction's parents remain.
    for t in &terms {
        if t.len() == 2 && !t.contains('²') {
            for c in t.chars() {
                assert!(terms.contains(&c.to_string().as_str()), "{t} without {c}: {terms:?}");
            }
        }
    }
    assert!(!v["elimination"].as_array().expect("steps").is_empty());
}

#[test]
fn reduced_model_given_by_terms_is_fitted() {
    let t3 = data("table3_repose_bbd.csv");
    let o =
        demcal(&["fit", path(&t3), "--response", "repose_angle_deg", "--model", "reduced", "A,C,A^2,C^2", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["terms"].as_array().expect("terms").len(), 5);
    let o = demcal(&["fit", path(&t3), "--response", "repose_angle_deg", "--model", "reduced", "A,AB"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("term AB: needs B in the model too"), "{}", stderr(&o));
}

/// Runs `demcal fit` on `csv` and asserts a clean failure whose message contains `expect`.
fn fails_with(csv: &str, args: &[&str], expect: &str) {
    let f = temp_file("bad.csv", csv);
    let mut all = vec!["fit", path(&f)];
    all.extend_from_slice(args);
    let o = demcal(&all);
    let err = stderr(&o);
    assert!(!o.status.success(), "succeeded on bad input:\n{csv}\n{}", stdout(&o));
    assert!(!err.contains("panicked"), "panic: {err}");
    assert!(err.contains(expect), "expected {expect:?} in: {err}");
}

fn paper_csv() -> String {
    std::fs::read_to_string(data("table3_repose_bbd.csv")).expect("table 3")
}

#[test]
fn bad_input_ends_with_a_message_naming_the_place_and_reason() {
    let r = ["--response", "repose_angle_deg"];
    let good = paper_csv();

    let bad_cell = good.replacen("0.3,1,0.155,0.3,54.6", "0.3,1,0.155,0.3,abc", 1);
    fails_with(&bad_cell, &r, "row 1, column repose_angle_deg: \"abc\" is not a number");

    let nan = good.replacen("0.1,0.66,0.3,0.3,46.5", "0.1,NaN,0.3,0.3,46.5", 1);
    fails_with(&nan, &r, "row 2, column soil_soil_static_friction: \"NaN\" is not a finite number");

    let inf = good.replacen("0.1,0.66,0.3,0.3,46.5", "0.1,0.66,0.3,0.3,inf", 1);
    fails_with(&inf, &r, "row 2, column repose_angle_deg");

    let dup = good.replacen("soil_soil_restitution", "soil_soil_static_friction", 1);
    fails_with(&dup, &r, "column soil_soil_static_friction: appears twice in the header");

    fails_with(&good, &["--response", "angle"], "column angle: not found");
    fails_with(
        &good,
        &["--response", "repose_angle_deg", "--factors", "surface_energy_J_m2,nope"],
        "column nope: not found",
    );

    let few: String = good.lines().take(10).map(|l| format!("{l}\n")).collect();
    fails_with(&few, &r, "9 runs are fewer than the 15 coefficients of the Quadratic model");

    // A factor column that repeats another: the design cannot separate their effects.
    let mut singular = String::from("a,b,c,y\n");
    for (i, (a, c)) in [(-1, -1), (1, -1), (-1, 1), (1, 1), (0, 0), (0, 0)].iter().enumerate() {
        singular.push_str(&format!("{a},{a},{c},{}\n", i as f64 * 1.3 + (*c as f64)));
    }
    fails_with(&singular, &["--response", "y", "--model", "linear"], "singular design: main effect B (b)");

    let constant: String = good
        .lines()
        .enumerate()
        .map(|(i, l)| if i == 0 { format!("{l}\n") } else { format!("{},45\n", l.rsplit_once(',').expect("cells").0) })
        .collect();
    fails_with(&constant, &r, "the response is constant");

    let single = good
        .replace(",0.3,1,", ",0.2,1,")
        .replace(",0.1,", ",0.2,")
        .replace(",0.3,0.66,", ",0.2,0.66,")
        .replace(",0.3,0.32,", ",0.2,0.32,");
    fails_with(&single, &r, "surface_energy_J_m2: has the single level 0.2");

    fails_with("x,y\n1,2\n2,3\n3,5\n", &["--response", "y"], "needs 2 to 7 factors, got 1");

    let mut wide = String::from("a,b,c,d,e,f,g,h,y\n");
    for i in 0..60 {
        let v: Vec<String> = (0..8).map(|j| (((i * (j + 3)) % 3) as i64 - 1).to_string()).collect();
        wide.push_str(&format!("{},{}\n", v.join(","), i));
    }
    fails_with(&wide, &["--response", "y"], "needs 2 to 7 factors, got 8");

    fails_with(&good, &["--response", "repose_angle_deg", "--model", "reduced", "A,Q"], "factor Q does not exist");
    fails_with("", &["--response", "y"], "");
}
