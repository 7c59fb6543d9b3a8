//! Friction laws of wall and body contacts.
//!
//! A wall's faces use a constant Coulomb coefficient unless a Stribeck law
//! is set (the PDC cutter's faces, paper Eq. 12).

/// The Stribeck friction law (paper Eq. 12):
/// `μ(Δv) = μ_d + (μ_s − μ_d)·exp(−(|Δv|/V_r)²)`, with `Δv` the sliding
/// speed at the contact: `μ_s` at rest, falling to `μ_d` past a few `V_r`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stribeck {
    /// Static coefficient μ_s.
    pub mu_s: f64,
    /// Dynamic (kinetic) coefficient μ_d.
    pub mu_d: f64,
    /// Stribeck velocity V_r (m/s).
    pub v_r: f64,
}

impl Stribeck {
    /// The coefficient at sliding speed `vs` (m/s; the sign does not matter).
    #[inline]
    pub fn coefficient(&self, vs: f64) -> f64 {
        self.mu_d + (self.mu_s - self.mu_d) * (-(vs / self.v_r).powi(2)).exp()
    }

    /// As the state format stores it: `[μ_s, μ_d, V_r]`.
    pub fn to_array(&self) -> [f64; 3] {
        [self.mu_s, self.mu_d, self.v_r]
    }

    /// From `[μ_s, μ_d, V_r]`.
    pub fn from_array(x: [f64; 3]) -> Self {
        Stribeck { mu_s: x[0], mu_d: x[1], v_r: x[2] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_at_rest_dynamic_when_fast_symmetric() {
        let s = Stribeck { mu_s: 0.8, mu_d: 0.56, v_r: 0.2 };
        assert_eq!(s.coefficient(0.0), 0.8);
        assert!((s.coefficient(2.0) - 0.56).abs() < 1e-12);
        assert_eq!(s.coefficient(0.3), s.coefficient(-0.3));
        // One V_r: μ_d + (μ_s − μ_d)/e.
        assert!((s.coefficient(0.2) - (0.56 + 0.24 / std::f64::consts::E)).abs() < 1e-12);
    }
}
