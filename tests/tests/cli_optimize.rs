//! `demcal optimize` on the paper's tables: the optimum for the measured 35.5° and 31.5°, Table 6,
//! and the solution sets that say which parameters the tests determine.

use demcal_tests::{data, demcal, stderr, stdout};
use serde_json::Value;

fn optimize_json(table: &str, args: &[&str]) -> Value {
    let t = data(table);
    let mut all = vec!["optimize", t.to_str().expect("path")];
    all.extend_from_slice(args);
    all.push("--json");
    let o = demcal(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

fn natural(sol: &Value) -> Vec<f64> {
    sol["natural"].as_array().expect("natural").iter().map(|v| v.as_f64().expect("number")).collect()
}

/// Table 6 of the paper, soil–soil: 0.2, 0.596, 0.01, 0.207; soil–steel: 0.589, 0.146, 0.369.
const TABLE6_SOIL: [f64; 4] = [0.2, 0.596, 0.01, 0.207];
const TABLE6_STEEL: [f64; 3] = [0.589, 0.146, 0.369];

/// Within the rounding of the printed digits (half a unit in the last printed place), plus the
/// rounding of Eq. 13's own coefficients, which moves the level set by a few 10⁻⁴.
fn within_rounding(got: &[f64], printed: &[f64]) -> bool {
    got.iter().zip(printed).all(|(g, p)| (g - p).abs() <= 0.0015)
}

#[test]
fn repose_optimum_for_35_5_degrees_contains_table_6() {
    let v = optimize_json(
        "table3_repose_bbd.csv",
        &[
            "--response",
            "repose_angle_deg",
            "--target",
            "35.5",
            "--prefer",
            "surface_energy_J_m2=0.2,soil_soil_static_friction=0.596,soil_soil_rolling_friction=0.01,soil_soil_restitution=0.207",
        ],
    );
    let best = &v["solutions"][0];
    assert!(best["desirability"].as_f64().expect("D") > 0.999);
    let x = natural(best);
    assert!(within_rounding(&x, &TABLE6_SOIL), "{x:?} vs Table 6 {TABLE6_SOIL:?}");
    let y = best["responses"][0]["predicted"].as_f64().expect("prediction");
    assert!((y - 35.5).abs() < 0.05, "{y}");
    // The prediction interval is that of one new run: wider than the confidence interval.
    let iv = &best["responses"][0]["intervals"];
    assert!(iv["pi_low"].as_f64() < iv["ci_low"].as_f64() && iv["pi_high"].as_f64() > iv["ci_high"].as_f64());
}

#[test]
fn repose_solution_set_pins_rolling_friction_near_its_lower_bound() {
    let v = optimize_json("table3_repose_bbd.csv", &["--response", "repose_angle_deg", "--target", "35.5"]);
    let set = v["solution_set"].as_array().expect("set");
    let rolling = set.iter().find(|r| r["factor"] == "soil_soil_rolling_friction").expect("rolling friction");
    assert_eq!(rolling["determined"], true);
    assert!((rolling["min"].as_f64().expect("min") - 0.01).abs() < 1e-6);
    assert!(rolling["max"].as_f64().expect("max") < 0.05, "{rolling}");
    // Every listed solution meets the target within the default 1 % tolerance.
    for s in v["solutions"].as_array().expect("solutions") {
        let y = s["responses"][0]["predicted"].as_f64().expect("y");
        assert!((y - 35.5).abs() <= 0.355, "{y}");
    }
    // The paper's choice is inside the set on every factor.
    for (r, x) in set.iter().zip(TABLE6_SOIL) {
        assert!(r["min"].as_f64().expect("min") <= x && x <= r["max"].as_f64().expect("max"), "{r} excludes {x}");
    }
}

#[test]
fn slide_optimum_for_31_5_degrees_leaves_steel_rolling_friction_and_restitution_open() {
    let v = optimize_json("table4_slide_bbd.csv", &["--response", "sliding_angle_deg", "--target", "31.5"]);
    let set = v["solution_set"].as_array().expect("set");
    let det: Vec<bool> = set.iter().map(|r| r["determined"].as_bool().expect("bool")).collect();
    assert_eq!(det, [true, false, false], "{set:?}");
    let warnings: Vec<&str> = v["warnings"].as_array().expect("warnings").iter().filter_map(Value::as_str).collect();
    assert!(warnings.iter().any(|w| w.contains("soil_steel_rolling_friction") && w.contains("does not determine")));
    assert!(warnings.iter().any(|w| w.contains("soil_steel_restitution") && w.contains("does not determine")));
    for (r, x) in set.iter().zip(TABLE6_STEEL) {
        assert!(r["min"].as_f64().expect("min") <= x && x <= r["max"].as_f64().expect("max"), "{r} excludes {x}");
    }
    let v = optimize_json(
        "table4_slide_bbd.csv",
        &[
            "--response",
            "sliding_angle_deg",
            "--target",
            "31.5",
            "--prefer",
            "soil_steel_static_friction=0.589,soil_steel_rolling_friction=0.146,soil_steel_restitution=0.369",
        ],
    );
    let x = natural(&v["solutions"][0]);
    assert!(within_rounding(&x, &TABLE6_STEEL), "{x:?} vs Table 6 {TABLE6_STEEL:?}");
}

#[test]
fn same_seed_gives_the_same_solutions() {
    let args = ["--response", "repose_angle_deg", "--target", "35.5", "--seed", "7"];
    let a = optimize_json("table3_repose_bbd.csv", &args);
    let b = optimize_json("table3_repose_bbd.csv", &args);
    assert_eq!(a, b);
}

#[test]
fn text_report_lists_goals_solutions_and_the_solution_set() {
    let t = data("table4_slide_bbd.csv");
    let o = demcal(&["optimize", t.to_str().expect("path"), "--response", "sliding_angle_deg", "--target", "31.5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in ["Goals", "target 31.5", "Solutions (natural units)", "95% PI", "Solution set", "Warnings"] {
        assert!(out.contains(needle), "no {needle:?} in\n{out}");
    }
}

#[test]
fn bad_optimize_arguments_name_the_option() {
    let t = data("table4_slide_bbd.csv");
    let p = t.to_str().expect("path");
    for (args, expect) in [
        (
            vec!["--response", "sliding_angle_deg", "--target", "abc"],
            "--target for sliding_angle_deg: \"abc\" is not a number",
        ),
        (
            vec!["--response", "sliding_angle_deg", "--target", "31.5", "--prefer", "nope=1"],
            "--prefer: no factor named \"nope\"",
        ),
        (vec!["--response", "sliding_angle_deg", "--target", "31.5", "--importance", "9"], "importance"),
        (
            vec!["--response", "sliding_angle_deg", "--target", "31.5", "--lower", "40", "--upper", "30"],
            "sliding_angle_deg",
        ),
        (
            vec!["--response", "sliding_angle_deg", "--target", "31.5", "--target", "20"],
            "--target is given 2 times for 1 responses",
        ),
        (vec!["--response", "nope", "--target", "1"], "column nope: not found"),
    ] {
        let mut all = vec!["optimize", p];
        all.extend_from_slice(&args);
        let o = demcal(&all);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains(expect), "{args:?}: expected {expect:?} in {err}");
    }
}
