//! The Rayleigh time step: the time a shear (Rayleigh) wave takes to cross a particle.

/// Default time step as a fraction of the Rayleigh time step. EDEM recommends 20–40 %; 20 % is
/// the conservative end and what the peer benchmarks use, for dense packs of soft, sticky soil.
pub const DEFAULT_FRACTION: f64 = 0.2;

/// T_R = π·R·√(ρ/G) / (0.1631·ν + 0.8766), s.
pub fn rayleigh(radius: f64, density: f64, shear_modulus: f64, poisson: f64) -> f64 {
    std::f64::consts::PI * radius * (density / shear_modulus).sqrt() / (0.1631 * poisson + 0.8766)
}

#[cfg(test)]
mod tests {
    #[test]
    fn peer_benchmark_value() {
        // shared/bench/peers: R = 2 mm, the paper's soil → T_R = 1.3502e-4 s.
        let t = super::rayleigh(2e-3, 1061.0, 2.73e6, 0.25);
        assert!((t - 1.3502e-4).abs() < 1e-8, "{t}");
    }
}
