//! Numbers as Design-Expert prints them, so that output can be compared with published tables.

/// Design-Expert's rule: magnitudes of 1 and above get two decimals (with thousands separators),
/// smaller ones four decimals. Table 5 of the paper is printed this way (832.42, 0.5462, 18,892.85).
pub fn de(x: f64) -> String {
    if !x.is_finite() {
        return "N/A".into();
    }
    if x.abs() >= 1.0 {
        let s = format!("{:.2}", round_half_up(x.abs(), 2));
        let (int, frac) = s.split_once('.').unwrap_or((&s, "00"));
        let mut grouped = String::new();
        for (i, ch) in int.chars().enumerate() {
            if i > 0 && (int.len() - i) % 3 == 0 {
                grouped.push(',');
            }
            grouped.push(ch);
        }
        format!("{}{grouped}.{frac}", if x < 0.0 { "-" } else { "" })
    } else {
        let s = format!("{:.4}", round_half_up(x, 4));
        if s == "-0.0000" { "0.0000".into() } else { s }
    }
}

/// Rounds half away from zero at `decimals`, after clearing floating-point noise far below the
/// last digit: 8 × 0.1375² is exactly 0.15125 but computes as 0.15124999…, and Design-Expert, like a
/// person, prints 0.1513.
fn round_half_up(x: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    let scaled = x * scale;
    let cleaned = (scaled * 1e6).round() / 1e6;
    cleaned.round() / scale
}

/// A p-value as Design-Expert prints it: "< 0.0001" below 10⁻⁴, four decimals otherwise.
pub fn p_value(p: f64) -> String {
    if p < 1e-4 { "< 0.0001".into() } else { format!("{p:.4}") }
}

/// The digits a table shows, without thousands separators and trailing zeros ("0.0600" → "0.06",
/// "18,892.85" → "18892.85"), for comparing computed values with printed ones.
pub fn digits(s: &str) -> String {
    let s = s.replace([',', ' '], "").replace('−', "-");
    if s.contains('.') && !s.starts_with('<') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_expert_number_format() {
        assert_eq!(de(832.4243), "832.42");
        assert_eq!(de(18892.849), "18,892.85");
        assert_eq!(de(0.54616), "0.5462");
        assert_eq!(de(-1.2533), "-1.25");
        assert_eq!(de(-0.00001), "0.0000");
        assert_eq!(de(0.151_249_999_999_999_5), "0.1513");
        assert_eq!(de(2.345), "2.35");
        assert_eq!(de(1_234_567.0), "1,234,567.00");
        assert_eq!(p_value(3.6e-11), "< 0.0001");
        assert_eq!(p_value(0.0029339), "0.0029");
        assert_eq!(digits("0.0600"), "0.06");
        assert_eq!(digits("18,892.85"), "18892.85");
        assert_eq!(digits("-0.955"), "-0.955");
    }
}
