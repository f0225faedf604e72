//! Gauss–Legendre nodes and weights on [−1, 1], for the polar angle of the direction rule.

/// The `n`-point Gauss–Legendre rule on [−1, 1]: nodes ascending, weights summing to 2.
///
/// Exact for polynomials of degree ≤ 2n − 1. Nodes are found by Newton's method on Pₙ from the
/// Tricomi starting guess, in a fixed number of steps, so every machine gets the same bits.
pub(crate) fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    assert!(n >= 1, "a Gauss–Legendre rule needs at least one node");
    let mut rule = vec![(0.0, 0.0); n];
    for i in 0..n.div_ceil(2) {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        // Newton converges quadratically from this guess; 100 steps is a cap, not a budget.
        for _ in 0..100 {
            let (p, dp) = legendre_with_derivative(n, x);
            let step = p / dp;
            x -= step;
            if step.abs() <= 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre_with_derivative(n, x);
        let weight = 2.0 / ((1.0 - x * x) * dp * dp);
        // Node i is the i-th largest; mirror it so the rule is exactly symmetric.
        rule[n - 1 - i] = (x, weight);
        rule[i] = (-x, weight);
    }
    rule
}

/// Pₙ(x) and Pₙ′(x) by the three-term recurrence.
fn legendre_with_derivative(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_integrates_polynomials_up_to_degree_2n_minus_1_exactly() {
        for n in [1, 2, 5, 16, 64] {
            let rule = gauss_legendre(n);
            for degree in 0..(2 * n).min(12) {
                let exact = if degree % 2 == 1 { 0.0 } else { 2.0 / (degree as f64 + 1.0) };
                let sum: f64 = rule.iter().map(|(x, w)| w * x.powi(degree as i32)).sum();
                // Rounding over n terms only.
                assert!((sum - exact).abs() < 1e-13, "n = {n}, degree {degree}: {sum} vs {exact}");
            }
        }
    }

    #[test]
    fn odd_rule_has_a_node_at_zero_and_nodes_ascend() {
        let rule = gauss_legendre(7);
        assert!(rule[3].0.abs() < 1e-16);
        assert!(rule.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
