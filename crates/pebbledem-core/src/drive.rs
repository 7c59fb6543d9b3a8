//! The horizontal drive chain of a PDC cutter (paper Fig. 10, Eq. 11, SPEC 7)
//! and the composite impact load (Eq. 13).
//!
//! A driving point moves at `v_t`; a spring `k_hp` and damper `c_hp` connect
//! it to a lumped mass `M_eq`; a spring `k_hb` and damper `c_hb` connect the
//! mass to the cutter of mass `m`. The state is
//! `z = [u_1, v_m, u_2, v_c, x_c]` with the spring stretches
//! `u_1 = x_p − x_m`, `u_2 = x_m − x_c` (from the initial, unstretched
//! configuration: the springs' rest lengths x_kp = x_kb = 10 m only shift the
//! origin). Stretches, not positions, are integrated, so that a stretch of a
//! micrometre is never the difference of two positions of 0.16 m:
//!
//! ```text
//! u̇_1 = v_t − v_m
//! M v̇_m = k_hp u_1 + c_hp (v_t − v_m) − k_hb u_2 − c_hb (v_m − v_c)
//! u̇_2 = v_m − v_c
//! m v̇_c = k_hb u_2 + c_hb (v_m − v_c) + F
//! ẋ_c = v_c
//! ```
//!
//! where `F` is the horizontal force of the rock and the impact on the cutter.
//! The paper's c_hb = 5e7 N·s/m on a sub-kilogram cutter makes `c_hb·Δt/m`
//! of order 10 at DEM time steps, far past the explicit limit of 2. We
//! integrate the chain **exactly** for a force held constant over the step:
//! `z(t+Δt) = Φ z(t) + Γ_v v_t + Γ_F F` with `Φ = e^{AΔt}` and the Γ's from
//! the exponential of the augmented matrix `[[A, B], [0, 0]]`. A damped
//! linear system's exact propagator has spectral radius below one for any
//! Δt, so the update is stable at any parameters (tested at Table 3's).

use nalgebra::{SMatrix, SVector};

use crate::error::{check_positive, Result};

/// Drive-chain parameters (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveParams {
    /// Driving-point velocity v_t (m/s).
    pub v_t: f64,
    /// Spring driving point – mass (N/m).
    pub k_hp: f64,
    /// Damper driving point – mass (N·s/m).
    pub c_hp: f64,
    /// Lumped mass M_eq (kg).
    pub m_eq: f64,
    /// Spring mass – cutter (N/m).
    pub k_hb: f64,
    /// Damper mass – cutter (N·s/m).
    pub c_hb: f64,
}

impl DriveParams {
    /// Validates every field (ranges of [`crate::schema`]).
    pub fn validate(&self) -> Result<()> {
        use crate::schema::{C_HB, C_HP, K_HB, K_HP, M_EQ, V_T};
        V_T.check(self.v_t)?;
        K_HP.check(self.k_hp)?;
        C_HP.check(self.c_hp)?;
        M_EQ.check(self.m_eq)?;
        K_HB.check(self.k_hb)?;
        C_HB.check(self.c_hb)
    }

    /// The system matrix for a cutter of mass `m`.
    fn a(&self, m: f64) -> SMatrix<f64, 5, 5> {
        let mm = self.m_eq;
        let mut a = SMatrix::<f64, 5, 5>::zeros();
        a[(0, 1)] = -1.0;
        a[(1, 0)] = self.k_hp / mm;
        a[(1, 1)] = -(self.c_hp + self.c_hb) / mm;
        a[(1, 2)] = -self.k_hb / mm;
        a[(1, 3)] = self.c_hb / mm;
        a[(2, 1)] = 1.0;
        a[(2, 3)] = -1.0;
        a[(3, 1)] = self.c_hb / m;
        a[(3, 2)] = self.k_hb / m;
        a[(3, 3)] = -self.c_hb / m;
        a[(4, 3)] = 1.0;
        a
    }
}

/// The exact one-step propagator of the chain for a fixed Δt.
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    /// Parameters.
    pub params: DriveParams,
    /// Cutter mass m_pdc (kg): the mass of the body the chain pulls.
    pub m_pdc: f64,
    /// Time step the propagator was built for (s).
    pub dt: f64,
    phi: SMatrix<f64, 5, 5>,
    gam_v: SVector<f64, 5>,
    gam_f: SVector<f64, 5>,
    /// State `[u_1, v_m, u_2, v_c, x_c]` (m, m/s, m, m/s, m).
    pub z: SVector<f64, 5>,
    /// Time since the start (s); the driving point is at `v_t·t`.
    pub t: f64,
}

impl Drive {
    /// Builds the propagator of a chain pulling a cutter of mass `m_pdc`
    /// (kg) for step `dt`, starting at rest with every spring unstretched.
    pub fn new(params: DriveParams, m_pdc: f64, dt: f64) -> Result<Self> {
        params.validate()?;
        check_positive("drive.m_pdc", m_pdc)?;
        check_positive("dt", dt)?;
        let mut d = Drive {
            params,
            m_pdc,
            dt,
            phi: SMatrix::identity(),
            gam_v: SVector::zeros(),
            gam_f: SVector::zeros(),
            z: SVector::zeros(),
            t: 0.0,
        };
        d.rebuild(dt);
        Ok(d)
    }

    /// Recomputes the propagator for a new time step (state kept).
    pub fn rebuild(&mut self, dt: f64) {
        let a = self.params.a(self.m_pdc);
        let mut aug = SMatrix::<f64, 7, 7>::zeros();
        for r in 0..5 {
            for c in 0..5 {
                aug[(r, c)] = a[(r, c)] * dt;
            }
        }
        // Input 0: v_t drives u_1' and the c_hp term of the mass.
        aug[(0, 5)] = dt;
        aug[(1, 5)] = self.params.c_hp / self.params.m_eq * dt;
        // Input 1: a force F on the cutter.
        aug[(3, 6)] = dt / self.m_pdc;
        let e = aug.exp();
        self.phi = e.fixed_view::<5, 5>(0, 0).into_owned();
        self.gam_v = e.fixed_view::<5, 1>(0, 5).into_owned();
        self.gam_f = e.fixed_view::<5, 1>(0, 6).into_owned();
        self.dt = dt;
    }

    /// Advances one step with the horizontal force `f` on the cutter held
    /// constant over it.
    pub fn step(&mut self, f: f64) {
        self.z = self.phi * self.z + self.gam_v * self.params.v_t + self.gam_f * f;
        self.t += self.dt;
    }

    /// Driving-point position (m).
    pub fn x_p(&self) -> f64 {
        self.params.v_t * self.t
    }
    /// Mass position (m).
    pub fn x_m(&self) -> f64 {
        self.z[4] + self.z[2]
    }
    /// Mass velocity (m/s).
    pub fn v_m(&self) -> f64 {
        self.z[1]
    }
    /// Cutter displacement (m).
    pub fn x_c(&self) -> f64 {
        self.z[4]
    }
    /// Cutter velocity (m/s).
    pub fn v_c(&self) -> f64 {
        self.z[3]
    }

    /// Spectral radius of Φ (below 1: stable).
    pub fn spectral_radius(&self) -> f64 {
        self.phi.complex_eigenvalues().iter().map(|c| c.norm()).fold(0.0, f64::max)
    }

    /// Thrust of the mass unit on the cutter, `k_hb (x_m − x_c) + c_hb (v_m − v_c)` (N).
    pub fn thrust(&self) -> f64 {
        self.params.k_hb * self.z[2] + self.params.c_hb * (self.z[1] - self.z[3])
    }
}

/// Parameters of the axial (vertical) drill-string stage of a cutter (SI),
/// in downward coordinates: a hook that feeds down at `feed_rate` or holds
/// the hookload `hook_force`; the string's spring `k_axial` and damper
/// `c_axial` from the hook to the axial mass `m_axial` (the bottom-hole
/// assembly's share); the bit stage's `k_bit_axial` and `c_bit_axial` from
/// that mass to the cutter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxialParams {
    /// Downward speed of the hook (m/s); 0 when it holds the hookload.
    pub feed_rate: f64,
    /// Constant downward force on the axial mass (N): the set weight on bit
    /// the hook holds (the string's spring then transmits it unchanged, so
    /// `k_axial` and `c_axial` are 0 in that mode); 0 when the hook feeds.
    pub hook_force: f64,
    /// Spring hook – axial mass (N/m).
    pub k_axial: f64,
    /// Damper hook – axial mass (N·s/m).
    pub c_axial: f64,
    /// Axial mass (kg).
    pub m_axial: f64,
    /// Spring axial mass – cutter (N/m).
    pub k_bit_axial: f64,
    /// Damper axial mass – cutter (N·s/m).
    pub c_bit_axial: f64,
}

impl AxialParams {
    /// Validates every field (ranges of [`crate::schema`]).
    pub fn validate(&self) -> Result<()> {
        use crate::schema::{C_AXIAL, C_BIT_AXIAL, FEED_RATE, HOOK_FORCE, K_AXIAL, K_BIT_AXIAL, M_AXIAL};
        FEED_RATE.check(self.feed_rate)?;
        HOOK_FORCE.check(self.hook_force)?;
        K_AXIAL.check(self.k_axial)?;
        C_AXIAL.check(self.c_axial)?;
        M_AXIAL.check(self.m_axial)?;
        K_BIT_AXIAL.check(self.k_bit_axial)?;
        C_BIT_AXIAL.check(self.c_bit_axial)?;
        if self.hook_force > 0.0 && (self.feed_rate > 0.0 || self.k_axial > 0.0 || self.c_axial > 0.0) {
            return Err(crate::error::Error::input(
                "axial.hook_force",
                self.hook_force,
                "0 while the hook feeds or the string has a spring or damper (a hook that holds its load transmits \
                 it unchanged: feed_rate, k_axial and c_axial are then 0)",
            ));
        }
        Ok(())
    }

    /// The same two-stage chain as the horizontal drive, its driving point
    /// the hook.
    fn chain(&self) -> DriveParams {
        DriveParams {
            v_t: self.feed_rate,
            k_hp: self.k_axial,
            c_hp: self.c_axial,
            m_eq: self.m_axial,
            k_hb: self.k_bit_axial,
            c_hb: self.c_bit_axial,
        }
    }
}

/// The axial stage's exact one-step propagator: the horizontal chain's
/// ([`Drive`], with the hook as its driving point and downward positive)
/// plus a third input, the force `f_m` on the axial mass held constant over
/// the step (the hookload, less the impactor's reaction):
/// `z(t+Δt) = Φ z + Γ_v v_feed + Γ_F F + Γ_m f_m`. The state is
/// `[u_1, v_m, u_2, v_c, x_c]` as the drive's (stretches, the mass's and the
/// cutter's downward velocities, the cutter's downward displacement).
#[derive(Debug, Clone, PartialEq)]
pub struct Axial {
    /// The hookload (N): [`AxialParams::hook_force`].
    pub hook_force: f64,
    /// The chain: the other parameters (hook speed, string, mass, bit
    /// stage) are its [`DriveParams`]; its `z`, `t` and propagator.
    pub chain: Drive,
    gam_m: SVector<f64, 5>,
}

impl Axial {
    /// Builds the stage of a cutter of mass `m` (kg, its own vertical
    /// inertia) for step `dt`, at rest with every spring unstretched.
    pub fn new(params: AxialParams, m: f64, dt: f64) -> Result<Self> {
        params.validate()?;
        Ok(Self::on_chain(params.hook_force, Drive::new(params.chain(), m, dt)?))
    }

    /// The stage of hookload `hook_force` on the chain `chain` (its state
    /// kept): how a checkpoint restores it.
    pub fn on_chain(hook_force: f64, chain: Drive) -> Self {
        let dt = chain.dt;
        let mut a = Axial { hook_force, chain, gam_m: SVector::zeros() };
        a.rebuild(dt);
        a
    }

    /// The stage's parameters.
    pub fn params(&self) -> AxialParams {
        let d = self.chain.params;
        AxialParams {
            feed_rate: d.v_t,
            hook_force: self.hook_force,
            k_axial: d.k_hp,
            c_axial: d.c_hp,
            m_axial: d.m_eq,
            k_bit_axial: d.k_hb,
            c_bit_axial: d.c_hb,
        }
    }

    /// Recomputes the propagator for a new time step (state kept).
    pub fn rebuild(&mut self, dt: f64) {
        if self.chain.dt != dt {
            self.chain.rebuild(dt);
        }
        let a = self.chain.params.a(self.chain.m_pdc);
        let mut aug = SMatrix::<f64, 6, 6>::zeros();
        for r in 0..5 {
            for c in 0..5 {
                aug[(r, c)] = a[(r, c)] * dt;
            }
        }
        aug[(1, 5)] = dt / self.chain.params.m_eq; // a force on the mass
        self.gam_m = aug.exp().fixed_view::<5, 1>(0, 5).into_owned();
    }

    /// Advances one step with the downward force `f` on the cutter (the
    /// rock's and the impactor's) and `f_m` on the axial mass, both held
    /// constant over it.
    pub fn step(&mut self, f: f64, f_m: f64) {
        self.chain.step(f);
        self.chain.z += self.gam_m * f_m;
    }

    /// The bit stage's force on the cutter, downward (N): the weight on bit.
    pub fn wob(&self) -> f64 {
        self.chain.thrust()
    }
}

/// The composite impact load (Eq. 13): extra horizontal and vertical forces
/// `(q·F_wob/2)(1 + sin 2πft)` with the same frequency and phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// Horizontal amplitude coefficient q_h (≥ 0).
    pub q_h: f64,
    /// Vertical amplitude coefficient q_v (≥ 0).
    pub q_v: f64,
    /// Frequency f (Hz).
    pub freq: f64,
    /// Weight on bit F_wob (N), pressing the cutter down.
    pub f_wob: f64,
}

impl Impact {
    /// `(extra x force, total downward force)` at time `t` (N).
    pub fn at(&self, t: f64) -> (f64, f64) {
        let s = 1.0 + (2.0 * std::f64::consts::PI * self.freq * t).sin();
        (0.5 * self.q_h * self.f_wob * s, self.f_wob + 0.5 * self.q_v * self.f_wob * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Paper Table 3 as read in SPEC 7 (k_hb = 1e9 N/m, c_hp = 5e4 N·s/m,
    /// α = 0.005, β = 0.01, γ = 0.001) for a 0.41 kg cutter, written out:
    /// the one derivation of these from α, β, γ is `CutConfig.drive_params()`.
    const M_PDC: f64 = 0.41;
    fn table3() -> DriveParams {
        DriveParams { v_t: 1.0, k_hp: 1e7, c_hp: 5e4, m_eq: M_PDC / 0.005, k_hb: 1e9, c_hb: 5e7 }
    }

    /// The chain alone, no rock, a constant resisting force −R on the cutter:
    /// compare with the closed form of the linear system (eigen-decomposition
    /// of the same ODE solved independently by an adaptive RK45 would be
    /// circular; the steady state and energy balance are closed-form).
    #[test]
    fn steady_state_of_the_chain_under_a_known_resisting_force() {
        let p = table3();
        let dt = 5e-8;
        let mut d = Drive::new(p, M_PDC, dt).unwrap();
        let r = 500.0;
        // Long enough for the slow mode (ω = sqrt(k_hp/M) ≈ 110 rad/s, damped).
        for _ in 0..(0.5 / dt) as usize {
            d.step(-r);
        }
        // Steady sliding at v_t: both springs carry R plus the viscous terms.
        let (vm, vc) = (d.v_m(), d.v_c());
        assert!((vm - 1.0).abs() < 1e-7 && (vc - 1.0).abs() < 1e-7, "{vm} {vc}");
        // k_hp (x_p − x_m) + c_hp (v_t − v_m) = R and k_hb (x_m − x_c) = R.
        // 1e7 exact steps: rounding accumulates to a few 1e-9; tolerance 1e-7.
        assert!(((p.k_hp * d.z[0]) / r - 1.0).abs() < 1e-7, "{}", p.k_hp * d.z[0]);
        // The split between k_hb and c_hb = 5e7 amplifies a 1e-10 m/s velocity
        // rounding; the thrust itself is exact to 1e-7.
        assert!(((p.k_hb * d.z[2]) / r - 1.0).abs() < 1e-4);
        // Positions: the cutter trails the driving point by both stretches.
        assert!(((d.x_p() - d.x_c()) - (d.z[0] + d.z[2])).abs() < 1e-9);
        assert!((d.thrust() / r - 1.0).abs() < 1e-7);
    }

    #[test]
    fn stable_at_table3_where_explicit_is_not() {
        let p = table3();
        for dt in [1e-8, 5e-8, 1e-6, 1e-4] {
            let d = Drive::new(p, M_PDC, dt).unwrap();
            assert!(d.spectral_radius() < 1.0 + 1e-12, "dt {dt}: {}", d.spectral_radius());
        }
        // Explicit Euler on the cutter's damper alone: |1 − c_hb·dt/m| > 1.
        assert!((1.0f64 - p.c_hb * 5e-8 / M_PDC).abs() > 1.0);
    }

    #[test]
    fn undamped_two_mass_oscillation_matches_closed_form() {
        // No dampers, k_hp = 0: the mass and the cutter oscillate about their
        // centre of mass with ω² = k (1/M + 1/m); start with v_c = 1, v_m = 0.
        let p = DriveParams { v_t: 0.0, k_hp: 0.0, c_hp: 0.0, m_eq: 2.0, k_hb: 1e4, c_hb: 0.0 };
        let m_pdc = 0.5;
        let dt = 1e-4;
        let mut d = Drive::new(p, m_pdc, dt).unwrap();
        d.z[3] = 1.0;
        let w = (p.k_hb * (1.0 / p.m_eq + 1.0 / m_pdc)).sqrt();
        let vcm = m_pdc / (p.m_eq + m_pdc);
        for n in 1..=2000 {
            d.step(0.0);
            let t = n as f64 * dt;
            let vc = vcm + (1.0 - vcm) * (w * t).cos();
            assert!((d.v_c() - vc).abs() < 1e-9, "t {t}: {} vs {vc}", d.v_c());
        }
    }

    /// The table-b reading of the same table: the absolute damper is the bit
    /// stage's, c_hb = 5e4 and c_hp = γ c_hb = 50 (drill-string stage ζ ≈ 0.0009).
    fn table_b() -> DriveParams {
        DriveParams { c_hp: 50.0, c_hb: 5e4, ..table3() }
    }

    #[test]
    fn a_start_from_rest_rings_at_the_driving_speed_and_a_steady_start_does_not() {
        // Off the rock, from rest: the driving point's velocity step makes the
        // barely damped mass stage ring. With the bit stage nearly rigid the
        // chain is one oscillator of mass M + m on k_hp, c_hp, whose relative
        // motion u = x_p − x obeys (M+m) ü + c_hp u̇ + k_hp u = 0, u(0) = 0,
        // u̇(0) = v_t, so v = v_t − u̇ = v_t [1 − e^{−ζωt} (cos ω_d t −
        // (ζω/ω_d) sin ω_d t)]: v_m swings between ~0 and ~2 v_t every period.
        let p = table_b();
        let dt = 2e-8;
        let m = p.m_eq + M_PDC;
        let w = (p.k_hp / m).sqrt();
        let zeta = p.c_hp / (2.0 * (p.k_hp * m).sqrt());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let mut d = Drive::new(p, M_PDC, dt).unwrap();
        let (mut vmin, mut vmax) = (f64::MAX, f64::MIN);
        let steps = (2.0 * std::f64::consts::TAU / w / dt) as usize; // two periods
        for n in 1..=steps {
            d.step(0.0);
            let t = n as f64 * dt;
            let v = 1.0 - (-zeta * w * t).exp() * ((wd * t).cos() - zeta * w / wd * (wd * t).sin());
            // The bit stage's own fast mode and the m/M coupling: 0.5% of v_t.
            assert!((d.v_m() - v).abs() < 5e-3, "t {t}: v_m {} vs {v}", d.v_m());
            if n > steps / 4 {
                vmin = vmin.min(d.v_c());
                vmax = vmax.max(d.v_c());
            }
        }
        assert!(vmin < 0.02 && vmax > 1.98, "the cutter swings from {vmin} to {vmax} m/s");
        // Steady: the whole chain at v_t, springs unstretched: nothing rings.
        let mut d = Drive::new(p, M_PDC, dt).unwrap();
        d.z[1] = p.v_t;
        d.z[3] = p.v_t;
        for _ in 0..steps {
            d.step(0.0);
            assert!((d.v_c() - p.v_t).abs() < 1e-9 && (d.v_m() - p.v_t).abs() < 1e-9, "{} {}", d.v_m(), d.v_c());
        }
        assert!(((d.x_p() - d.x_c()) - (d.z[0] + d.z[2])).abs() < 1e-9);
    }

    /// An axial stage after Table 3's proportions: a 0.41 kg cutter, an
    /// axial mass 200 times it, a stiff bit stage.
    fn axial(feed_rate: f64, hook_force: f64, k_axial: f64, c_axial: f64) -> AxialParams {
        AxialParams { feed_rate, hook_force, k_axial, c_axial, m_axial: 82.0, k_bit_axial: 1e9, c_bit_axial: 5e4 }
    }

    #[test]
    fn axial_static_settlement_under_the_hookload() {
        // The hook holds 2 kN; the rock pushes the cutter back with the same
        // force: the chain settles at rest with the bit stage compressed by
        // F/k_bit and carrying the hookload to the cutter.
        let f = 2000.0;
        let p = axial(0.0, f, 0.0, 0.0);
        let dt = 5e-8;
        let mut a = Axial::new(p, M_PDC, dt).unwrap();
        // (the bit stage's ζ = c/(2√(k m_pdc)) ≈ 1.2: it settles in microseconds)
        for _ in 0..(2e-3 / dt) as usize {
            a.step(-f, f);
        }
        let z = a.chain.z;
        assert!((z[2] * p.k_bit_axial / f - 1.0).abs() < 1e-6, "settlement {} m", z[2]);
        assert!((a.wob() / f - 1.0).abs() < 1e-6, "{}", a.wob());
        assert!(z[1].abs() < 1e-9 && z[3].abs() < 1e-9, "{} {}", z[1], z[3]);
    }

    #[test]
    fn axial_free_frequency_and_damping_ratio() {
        // The hook held still (feed 0, no hookload), the cutter off the rock,
        // the mass struck down at 1 m/s: with the bit stage stiff the mass and
        // the cutter move together on the string, an oscillator of
        // ω = √(k/(M + m)) and ζ = c/(2√(k (M + m))); its velocity is
        // e^{−ζωt} (cos ω_d t − (ζω/ω_d) sin ω_d t).
        let (k, c) = (1e6, 500.0);
        let p = axial(0.0, 0.0, k, c);
        let dt = 1e-6;
        let mut a = Axial::new(p, M_PDC, dt).unwrap();
        let m = p.m_axial + M_PDC;
        let w = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        // both at 1 m/s (the bit stage unstretched: no fast mode excited)
        a.chain.z[1] = 1.0;
        a.chain.z[3] = 1.0;
        let steps = (3.0 * std::f64::consts::TAU / w / dt) as usize;
        for n in 1..=steps {
            a.step(0.0, 0.0);
            let t = n as f64 * dt;
            let v = (-zeta * w * t).exp() * ((wd * t).cos() - zeta * w / wd * (wd * t).sin());
            assert!((a.chain.v_m() - v).abs() < 1e-3, "t {t}: {} vs {v}", a.chain.v_m());
        }
    }

    #[test]
    fn axial_hook_feed_steady_state() {
        // The hook feeds at 0.01 m/s against a constant resisting force R on
        // the cutter: in the steady state everything moves at the feed rate,
        // the string carries R + nothing viscous (k u_1 + c (v_f − v_m) = R
        // with v_m = v_f) and the bit stage R.
        let r = 1500.0;
        let (k, c) = (1e6, 2e4);
        let p = axial(0.01, 0.0, k, c);
        let dt = 1e-6;
        let mut a = Axial::new(p, M_PDC, dt).unwrap();
        for _ in 0..(3.0 / dt) as usize {
            a.step(-r, 0.0);
        }
        assert!((a.chain.v_m() - 0.01).abs() < 1e-8 && (a.chain.v_c() - 0.01).abs() < 1e-8);
        assert!((a.chain.z[0] * k / r - 1.0).abs() < 1e-6, "string {}", a.chain.z[0] * k);
        assert!((a.wob() / r - 1.0).abs() < 1e-6, "bit {}", a.wob());
    }

    #[test]
    fn impact_waveform_and_phase() {
        let i = Impact { q_h: 0.4, q_v: 0.2, freq: 200.0, f_wob: 2000.0 };
        let (x0, y0) = i.at(0.0);
        assert!((x0 - 400.0).abs() < 1e-9 && (y0 - 2200.0).abs() < 1e-9);
        let (xq, yq) = i.at(1.0 / 800.0); // a quarter period: sin = 1
        assert!((xq - 800.0).abs() < 1e-9 && (yq - 2400.0).abs() < 1e-9);
        let (x3, y3) = i.at(3.0 / 800.0); // three quarters: sin = −1
        assert!(x3.abs() < 1e-9 && (y3 - 2000.0).abs() < 1e-9);
    }
}
