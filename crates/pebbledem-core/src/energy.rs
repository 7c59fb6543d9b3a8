//! The energy budget: where the work done on the disks goes.
//!
//! Once started ([`Simulation::start_energy`]), every step adds up, in a
//! fixed order (the same bits on any thread count and either kernel build):
//!
//! - **work in**: by plain walls and by the faces of rigid bodies on the
//!   disks they touch, `−F_wall·Δx_wall` with the wall's displacement taken
//!   at the step's middle (the mean of the moves before and after the
//!   contact forces, as the disks' velocities are); by applied loads
//!   (gravity, applied forces and moments), `F·v̄·Δt`; by anchors, the same
//!   with the anchor's force; and by fixed disks on their contacts, `−F·v·Δt`;
//! - **dissipated**: local damping `α|F|·sign0(v)·v̄·Δt` per degree of
//!   freedom; friction slip, the shear force's work over the step's
//!   increment less the spring's change of stored energy,
//!   `(F_s0 + F_s)·(F* − F_s)/(2k_s)` with the trial force `F*` (zero while
//!   the cap is not reached); the dashpots, `(c_n·δ̇_n² + c_s·δ̇_s²)·Δt`; the kinetic energy
//!   sleeping takes away;
//!   softening bonds, `ΔD·W̄` for a bond whose damage grew by `ΔD` with the
//!   strain energy `W̄` of its undamaged forces, and what it still held,
//!   `(1 − D)·W̄`, when it broke;
//! - **released**: the strain energy each brittle bond held when it broke;
//!
//! with `v̄ = (v(t − Δt/2) + v(t + Δt/2))/2`, for which the leapfrog step gives
//! `ΔE_k = (F + F_d)·v̄·Δt` exactly. Stored energy is read from the state when
//! asked: strain energy `F_n²/(2k_n) + F_s²/(2k_s)` of every contact (disk and
//! wall) and `(1 − D)·(F̄_n²/(2k̄_nĀ) + F̄_s²/(2k̄_sĀ) + M̄²/(2k̄_nĪ))` of
//! every intact bond (`F̄` its undamaged forces, `D` its damage); kinetic energy `½mv² + ½Iω²` of the free disks with their inertial
//! (scaled) masses. The balance
//!
//! `W_in = ΔE_strain + ΔE_k + D + E_released + E_outside`
//!
//! closes to the time-integration error (second order in Δt); its residue is
//! [`Budget::closure`]. `E_outside` is the stored and kinetic energy that
//! set-up changes took out (a force reset, velocities zeroed or set, disks
//! leaving the domain): no work, so it is booked on its own.

use crate::codec::{R, W};
use crate::contact::law::{
    bond_const, bond_strain, bond_strengths, damage, linear_kn, linear_strain, rolling_stiffness, soft_ratio,
};
use crate::contact::{PairGeom, BOND_INTACT};
use crate::error::Result;
use crate::sim::Simulation;

/// The terms a run adds up step by step (J), since the budget started.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ledger {
    /// Work by plain walls on the disks.
    pub work_walls: f64,
    /// Work by the faces of rigid bodies on the disks.
    pub work_bodies: f64,
    /// Work by gravity and the applied forces and moments.
    pub work_applied: f64,
    /// Work by the anchors' springs and dashpots.
    pub work_anchors: f64,
    /// Work by fixed disks (moved at a set velocity) on their contacts.
    pub work_fixed: f64,
    /// Dissipated by local damping.
    pub damping: f64,
    /// Dissipated by friction slip (disk and wall contacts).
    pub friction: f64,
    /// Dissipated by contact dashpots (disk and wall contacts).
    pub dashpots: f64,
    /// Kinetic energy taken away by sleeping.
    pub sleep: f64,
    /// Dissipated by softening bonds (their damage, and what a softened
    /// bond still held when it broke).
    pub softening: f64,
    /// Strain energy bonds held when they broke.
    pub released: f64,
    /// Stored and kinetic energy taken out by set-up changes between runs
    /// (a force reset, velocities zeroed or set, disks leaving the domain).
    pub outside: f64,
    /// Strain energy when the budget started.
    pub strain0: f64,
    /// Kinetic energy when the budget started.
    pub kinetic0: f64,
    /// Steps counted.
    pub steps: u64,
    /// Each wall's displacement in the last step (m): the first half of
    /// the next step's mid-step move.
    pub(crate) wall_move: Vec<[f64; 2]>,
}

impl Ledger {
    /// Every scalar term, in the order of [`Ledger::KEYS`].
    pub fn to_array(&self) -> [f64; 14] {
        [
            self.work_walls,
            self.work_bodies,
            self.work_applied,
            self.work_anchors,
            self.work_fixed,
            self.damping,
            self.friction,
            self.dashpots,
            self.sleep,
            self.softening,
            self.released,
            self.outside,
            self.strain0,
            self.kinetic0,
        ]
    }

    /// Names of [`Ledger::to_array`].
    pub const KEYS: [&'static str; 14] = [
        "work_walls",
        "work_bodies",
        "work_applied",
        "work_anchors",
        "work_fixed",
        "damping",
        "friction",
        "dashpots",
        "sleep",
        "softening",
        "released",
        "outside",
        "strain0",
        "kinetic0",
    ];

    fn from_array(x: [f64; 14], steps: u64, wall_move: Vec<[f64; 2]>) -> Ledger {
        Ledger {
            work_walls: x[0],
            work_bodies: x[1],
            work_applied: x[2],
            work_anchors: x[3],
            work_fixed: x[4],
            damping: x[5],
            friction: x[6],
            dashpots: x[7],
            sleep: x[8],
            softening: x[9],
            released: x[10],
            outside: x[11],
            strain0: x[12],
            kinetic0: x[13],
            steps,
            wall_move,
        }
    }

    /// Writes the ledger (inside the clock section of the state format).
    pub(crate) fn encode(&self, w: &mut W) {
        for x in self.to_array() {
            w.f64(x);
        }
        w.u64(self.steps);
        w.len(self.wall_move.len());
        for d in &self.wall_move {
            w.v2(*d);
        }
    }

    /// Reads what [`Ledger::encode`] wrote.
    pub(crate) fn decode(r: &mut R<'_>) -> Result<Ledger> {
        let x = r.f64s::<14>("energy ledger")?;
        let steps = r.u64("energy ledger")?;
        let nw = r.len("energy ledger", 16)?;
        let mut moves = Vec::with_capacity(nw);
        for _ in 0..nw {
            moves.push(r.v2("energy ledger")?);
        }
        Ok(Ledger::from_array(x, steps, moves))
    }
}

/// The energy budget now (J): the ledger with the stored energies.
#[derive(Debug, Clone, PartialEq)]
pub struct Budget {
    /// The integrated terms.
    pub ledger: Ledger,
    /// Strain energy of the linear contacts (disk–disk and disk–wall).
    pub strain_contacts: f64,
    /// Strain energy of the intact bonds.
    pub strain_bonds: f64,
    /// Kinetic energy of translation (free disks, inertial masses).
    pub kinetic_translation: f64,
    /// Kinetic energy of rotation.
    pub kinetic_rotation: f64,
}

impl Budget {
    /// Work done on the disks since the start.
    pub fn work_in(&self) -> f64 {
        let l = &self.ledger;
        l.work_walls + l.work_bodies + l.work_applied + l.work_anchors + l.work_fixed
    }

    /// Energy dissipated since the start.
    pub fn dissipated(&self) -> f64 {
        let l = &self.ledger;
        l.damping + l.friction + l.dashpots + l.sleep + l.softening
    }

    /// Strain energy now.
    pub fn strain(&self) -> f64 {
        self.strain_contacts + self.strain_bonds
    }

    /// Kinetic energy now.
    pub fn kinetic(&self) -> f64 {
        self.kinetic_translation + self.kinetic_rotation
    }

    /// `W_in − (ΔE_strain + ΔE_k + D + E_released + E_outside)`: zero but
    /// for the time-integration error.
    pub fn closure(&self) -> f64 {
        let l = &self.ledger;
        self.work_in()
            - (self.strain() - l.strain0 + self.kinetic() - l.kinetic0 + self.dissipated() + l.released + l.outside)
    }

    /// |closure| over the budget's scale: the largest of the work in, the
    /// energy dissipated plus released, and the stored energy at either end
    /// (0 when all are zero).
    pub fn closure_error(&self) -> f64 {
        let l = &self.ledger;
        let scale = [
            self.work_in().abs(),
            self.dissipated() + l.released,
            self.strain() + self.kinetic(),
            l.strain0 + l.kinetic0,
        ]
        .into_iter()
        .fold(0.0, f64::max);
        if scale > 0.0 {
            self.closure().abs() / scale
        } else {
            0.0
        }
    }
}

impl Simulation {
    /// Starts (or restarts) the energy budget from the state now: every
    /// later step adds its work and losses up (see the module doc), at a
    /// cost of a few per cent of a step.
    pub fn start_energy(&mut self) {
        let (strain0, kinetic0) = (self.strain_energy().iter().sum(), self.budget_kinetic().iter().sum());
        let dt = self.clock.dt;
        let wall_move = self.boundary.walls.iter().map(|w| [w.vel[0] * dt, w.vel[1] * dt]).collect();
        self.energy = Some(Box::new(Ledger { strain0, kinetic0, wall_move, ..Ledger::default() }));
    }

    /// Stops counting (the budget is dropped).
    pub fn stop_energy(&mut self) {
        self.energy = None;
    }

    /// The energy budget now, `None` unless started.
    pub fn energy(&self) -> Option<Budget> {
        let ledger = self.energy.as_deref()?.clone();
        let [strain_contacts, strain_bonds] = self.strain_energy();
        let [kinetic_translation, kinetic_rotation] = self.budget_kinetic();
        Some(Budget { ledger, strain_contacts, strain_bonds, kinetic_translation, kinetic_rotation })
    }

    /// Strain energy now, (linear contacts, intact bonds) in J.
    pub fn strain_energy(&self) -> [f64; 2] {
        let ps = &self.particles;
        let t = self.params.thickness;
        let (mut lin, mut bonds) = (0.0, 0.0);
        for p in &self.contacts.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let (ri, rj) = (ps.radius[i], ps.radius[j]);
            let (mi, mj) = (ps.mat[i], ps.mat[j]);
            let (props, der) = (self.mats.pair(mi, mj), self.mats.pair_derived(mi, mj));
            let inv_l = 1.0 / (ri + rj);
            if p.lin_fn != 0.0 || p.fs != 0.0 {
                let kn = linear_kn::<f64>(props.emod, ri, rj, t, inv_l);
                lin += linear_strain(p.lin_fn, p.fs, kn, der.inv_kratio);
            }
            // (a pair without an intact bond keeps its rolling moment in `bond_m`)
            if p.bond != BOND_INTACT && p.bond_m != 0.0 {
                let kn = linear_kn::<f64>(props.emod, ri, rj, t, inv_l);
                let (kr, _) = rolling_stiffness::<f64>(kn * der.inv_kratio, ri, rj, inv_l);
                lin += p.bond_m * p.bond_m / (2.0 * kr);
            }
            if p.bond == BOND_INTACT {
                let g = PairGeom { ri, rj, t, inv_l };
                let (ten, coh) = bond_strengths(p, props);
                let c = bond_const(
                    props.pb_rmul,
                    props.pb_emod,
                    der.inv_pb_kratio,
                    ten,
                    coh,
                    props.pb_mcf,
                    der.tan_fa,
                    &g,
                    0.0,
                );
                let w = bond_strain::<f64>(&c, p.bond_fn, p.bond_fs, p.bond_m);
                let rf = soft_ratio(props.pb_gf, c.kbn, c.ten);
                bonds += if rf > 1.0 { (1.0 - damage(f64::from(p.kappa), rf)) * w } else { w };
            }
        }
        for c in &self.boundary.wcs {
            if c.lin_fn != 0.0 || c.fs != 0.0 {
                let m = ps.mat[c.p as usize];
                let kn = 2.0 * t * self.mats.pair(m, m).emod;
                lin += linear_strain(c.lin_fn, c.fs, kn, self.mats.pair_derived(m, m).inv_kratio);
            }
            if c.mr != 0.0 {
                let m = ps.mat[c.p as usize];
                let r = ps.radius[c.p as usize];
                let kr = 2.0 * t * self.mats.pair(m, m).emod * self.mats.pair_derived(m, m).inv_kratio * r * r;
                lin += c.mr * c.mr / (2.0 * kr);
            }
        }
        [lin, bonds]
    }

    /// Kinetic energy of the free disks with their inertial (scaled)
    /// masses, (translation, rotation) in J: the budget's kinetic energy.
    pub fn budget_kinetic(&self) -> [f64; 2] {
        let ps = &self.particles;
        let (mut tr, mut rot) = (0.0, 0.0);
        for k in 0..ps.len() {
            if ps.fixed[k] || ps.inv_mass[k] == 0.0 {
                continue;
            }
            let v = ps.vel[k];
            tr += 0.5 * (v[0] * v[0] + v[1] * v[1]) / ps.inv_mass[k];
            if ps.inv_inertia[k] > 0.0 {
                rot += 0.5 * ps.omega[k] * ps.omega[k] / ps.inv_inertia[k];
            }
        }
        [tr, rot]
    }

    /// Runs a set-up change `f` and books the stored and kinetic energy it
    /// took out as [`Ledger::outside`] (when a budget is running).
    pub(crate) fn outside_energy<T>(&mut self, f: impl FnOnce(&mut Simulation) -> T) -> T {
        if self.energy.is_none() {
            return f(self);
        }
        let before: f64 = self.strain_energy().iter().chain(self.budget_kinetic().iter()).sum();
        let out = f(self);
        let after: f64 = self.strain_energy().iter().chain(self.budget_kinetic().iter()).sum();
        if let Some(l) = self.energy.as_deref_mut() {
            l.outside += before - after;
        }
        out
    }
}
