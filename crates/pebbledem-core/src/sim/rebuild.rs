//! The neighbour list (candidate pairs within the skin, wall contacts) and
//! the time step.
//!
//! The time step is chosen once, at the first step after set-up (any set-up
//! change chooses it again), as `safety × Δt_crit`, and then held: the
//! record cadence and the impact-frequency check of a run stay true for the
//! whole run. `Δt_crit` is the per-disk bound of SPEC 3 or, with
//! `Params::system_step`, the critical step of the whole linearised
//! assembly, `2/ω_max` by Lanczos iterations (`sim/critical.rs`; shortened
//! for dashpots), floored at the per-disk bound (without dashpots) and
//! falling back to it (issue 16: the per-disk bound is 0.53–0.55 of the
//! system's on the cutting rocks). Every rebuild
//! recomputes the per-disk bound (cheap) and estimates the system's again
//! when that bound has fallen (new contacts) or every 64 rebuilds; if the held
//! step exceeds `Δt_crit` (0.9 × `Δt_crit` for the system's, which has no
//! hidden margin), the step is lowered to `safety × Δt_crit` and the change
//! counted (`dt_changes`). Velocities live at half steps, so the one
//! step after a change from `h0` to `h1` takes the contacts' incremental
//! displacements as `v·h0` (the motion of the last step), kicks velocities by
//! `a·(h0 + h1)/2` and moves positions by `v·h1` (variable-step leapfrog,
//! second order). A user step is never changed: a rebuild that finds it
//! above `safety × Δt_crit` raises [`Error::UnstableTimeStep`].

use super::step::PARTICLE_CHUNK;
use super::Simulation;
use crate::contact::law::{bond_section, linear_kn, rolling_stiffness};
use crate::contact::{Pair, BOND_INTACT};
use crate::error::{Error, Result};
use crate::neighbor::candidate_pairs_threads;
use crate::wall::{nearest_feature, WallContact};

/// With the system's critical step (exact, no hidden margin) a held step is
/// lowered when it exceeds this share of it; the per-disk bound is itself
/// conservative (0.53–0.55 of the system's on the cutting rocks), so against
/// it a held step is lowered only when it exceeds the bound itself.
pub(crate) const HOLD_SYSTEM: f64 = 0.9;
/// The system step is estimated again when the per-disk bound falls below
/// this share of its value at the last estimate.
pub(crate) const REESTIMATE: f64 = 0.98;
/// ... and every this many rebuilds.
pub(crate) const REESTIMATE_EVERY: u64 = 64;
/// Lanczos iterations of an estimate (the top eigenvalue converges to 1e-6
/// in 40 on the cutting rocks, `benches/studies/timestep.py`).
pub(crate) const LANCZOS_ITERATIONS: usize = 80;

impl Simulation {
    /// Rebuilds the neighbour list within the skin.
    pub(super) fn rebuild(&mut self) -> Result<()> {
        self.rebuild_with(self.clock.skin)
    }

    /// Rebuilds candidate pairs within `reach` (≥ skin) and wall contacts,
    /// keeping history, then recomputes the stable time step.
    pub(super) fn rebuild_with(&mut self, reach: f64) -> Result<()> {
        // Disks leaving the domain take their energy out of the budget.
        if self.energy.is_some() && self.escapes_pending() {
            return self.outside_energy(|s| s.rebuild_now(reach));
        }
        self.rebuild_now(reach)
    }

    fn rebuild_now(&mut self, reach: f64) -> Result<()> {
        self.clock.rebuilds += 1;
        self.remove_escaped();
        let keys = candidate_pairs_threads(
            &self.particles.pos,
            &self.particles.radius,
            reach.max(self.clock.skin),
            self.params.threads,
        );
        // Merge: keep history of surviving pairs, and bonded pairs even if far.
        let old = std::mem::take(&mut self.contacts.pairs);
        let mut merged = Vec::with_capacity(keys.len() + 16);
        let (mut a, mut b) = (0, 0);
        while a < old.len() || b < keys.len() {
            let ko = old.get(a).map_or(u64::MAX, |p| p.key());
            let kn = keys.get(b).copied().unwrap_or(u64::MAX);
            if ko == kn {
                merged.push(old[a]);
                a += 1;
                b += 1;
            } else if ko < kn {
                if old[a].bond == BOND_INTACT {
                    merged.push(old[a]);
                }
                a += 1;
            } else {
                merged.push(Pair::new((kn >> 32) as u32, (kn & 0xffff_ffff) as u32));
                b += 1;
            }
        }
        // Removed disks (they left the domain) are deleted from the mechanics:
        // no pair, no bond, no wall contact.
        let none_removed = self.domain.escaped.is_empty();
        if !none_removed {
            merged.retain(|p| !self.domain.touches_removed(p.i, p.j));
        }
        self.contacts.pairs = merged;
        self.contacts.reset_outputs();
        self.contacts.build_adjacency(self.particles.len(), PARTICLE_CHUNK);
        // Wall contacts, sorted by (particle, wall).
        // A body's faces make one contact per disk, keyed by its first wall.
        self.boundary.build_spans();
        let old_w = std::mem::take(&mut self.boundary.wcs);
        let mut wk = Vec::new();
        // Each contact-holding wall with its faces' bounding box: a disk
        // farther than its reach from the box cannot be a candidate, so the
        // nearest-feature search is skipped for it (the same candidates; a
        // bit's many cutters would otherwise cost every disk × every face).
        let holders: Vec<(usize, [f64; 4])> = (0..self.boundary.walls.len())
            .filter_map(|w| {
                let faces = self.boundary.faces(w);
                (!faces.is_empty()).then(|| {
                    let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
                    for f in faces {
                        for q in [f.a, f.b] {
                            b = [b[0].min(q[0]), b[1].min(q[1]), b[2].max(q[0]), b[3].max(q[1])];
                        }
                    }
                    (w, b)
                })
            })
            .collect();
        for (k, &p) in self.particles.pos.iter().enumerate() {
            if !none_removed && self.domain.removed[k] {
                continue;
            }
            let cut = self.particles.radius[k] + reach.max(self.clock.skin);
            // (a margin over the reach for the rounding of the closest point)
            let m = cut * (1.0 + 1e-9) + 1e-12;
            for &(w, b) in &holders {
                if p[0] < b[0] - m || p[0] > b[2] + m || p[1] < b[1] - m || p[1] > b[3] + m {
                    continue;
                }
                let (_, d) = nearest_feature(self.boundary.faces(w), p);
                if d < cut {
                    wk.push(((k as u64) << 32) | w as u64);
                }
            }
        }
        let mut wcs = Vec::with_capacity(wk.len());
        let mut a = 0;
        for key in wk {
            while a < old_w.len() && old_w[a].key() < key {
                a += 1;
            }
            if a < old_w.len() && old_w[a].key() == key {
                wcs.push(old_w[a]);
            } else {
                wcs.push(WallContact::new((key >> 32) as u32, (key & 0xffff_ffff) as u32));
            }
        }
        self.boundary.wcs = wcs;
        self.boundary.build_wall_offsets(self.particles.len());
        self.particles.pos_ref.copy_from_slice(&self.particles.pos);
        for (r, w) in self.boundary.wall_ref.iter_mut().zip(&self.boundary.walls) {
            *r = w.a;
        }
        self.clock.dirty = false;
        self.choose_step()
    }

    /// The time step after a rebuild or a set-up change (module doc): the
    /// critical step recomputed, the automatic step chosen (not yet held) or
    /// checked (held), a user step checked.
    pub(super) fn choose_step(&mut self) -> Result<()> {
        let critical = self.system_step();
        self.clock.stable_dt = critical * self.params.safety;
        let h0 = self.clock.dt;
        let h1 = match self.params.dt {
            // (every disk fixed: no dynamics to go unstable, any user step runs)
            Some(dt) if dt > self.clock.stable_dt && self.particles.fixed.iter().any(|f| !f) => {
                return Err(Error::UnstableTimeStep { dt, stable: self.clock.stable_dt })
            }
            Some(dt) => dt,
            None if !self.clock.fixed => self.clock.stable_dt,
            None if h0 > if self.params.system_step { HOLD_SYSTEM } else { 1.0 } * critical => {
                self.clock.dt_changes += 1;
                self.clock.stable_dt
            }
            None => h0,
        };
        // Variable-step leapfrog across a change once steps have been taken
        // (velocities then live at half steps of h0, see the step loop);
        // before the first step the run starts plainly.
        if self.clock.step == 0 || !(h0 > 0.0) {
            self.clock.dt_prev = h1;
        }
        self.clock.dt = h1;
        self.sync_drives();
        Ok(())
    }

    /// The critical step the run uses (no safety factor): the system's, by
    /// Lanczos ([`Simulation::system_critical_dt`]), floored at the per-disk
    /// bound and falling back to it; estimated when the step is chosen, when
    /// the per-disk bound has fallen below [`REESTIMATE`] of its value at the
    /// last estimate (new contacts stiffen the assembly), and every
    /// [`REESTIMATE_EVERY`] rebuilds; otherwise the last estimate holds (a
    /// softer assembly, bonds broken, only raises the true critical step).
    fn system_step(&mut self) -> f64 {
        let per_disk = self.critical_dt();
        if !self.params.system_step {
            return per_disk;
        }
        let c = &self.clock;
        let stale = !c.fixed
            || !(c.sys_dt > 0.0)
            || per_disk < REESTIMATE * c.sys_per_disk
            || c.rebuilds >= c.sys_rebuild + REESTIMATE_EVERY;
        if stale {
            let s = self.system_estimate(per_disk, LANCZOS_ITERATIONS);
            // 2/sqrt(θ + r): the Ritz value θ is a lower bound of ω_max²; its
            // residual r widens it; dashpots shorten it (SystemStep::bound).
            let sys = s.bound().unwrap_or(per_disk);
            self.clock.sys_dt = sys;
            self.clock.sys_per_disk = per_disk;
            self.clock.sys_rebuild = self.clock.rebuilds;
        }
        // The per-disk bound knows nothing of dashpots: no floor with them.
        let dashpots =
            self.mats.has_dashpots() || self.boundary.walls.iter().any(|w| w.damp_n.is_some_and(|b| b > 0.0));
        if dashpots {
            self.clock.sys_dt
        } else {
            self.clock.sys_dt.max(per_disk)
        }
    }

    fn sync_drives(&mut self) {
        let dt = self.clock.dt;
        for b in &mut self.boundary.bodies {
            if let Some(d) = &mut b.drive {
                if d.dt != dt {
                    d.rebuild(dt);
                }
            }
            if let Some(a) = &mut b.axial {
                if a.chain.dt != dt {
                    a.rebuild(dt);
                }
            }
        }
    }

    /// Critical time step without the safety factor: the minimum over free
    /// particles of `sqrt(m/Σk_tran)` and `sqrt(I/Σk_rot)`, summing the
    /// stiffnesses of all candidate pairs and wall contacts (bonds included).
    /// A particle with no candidates counts one contact with its own kind.
    pub fn critical_dt(&self) -> f64 {
        let n = self.particles.pos.len();
        let t = self.params.thickness;
        let mut kt = vec![0.0f64; n];
        let mut kr = vec![0.0f64; n];
        for p in &self.contacts.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let props = self.mats.pair(self.particles.mat[i], self.particles.mat[j]);
            let (ri, rj) = (self.particles.radius[i], self.particles.radius[j]);
            let kn = linear_kn(props.emod, ri, rj, t, 1.0 / (ri + rj));
            let ks = kn / props.kratio;
            let (mut ktr, mut ksh, mut krot) = (kn, ks, 0.0);
            if p.bond == BOND_INTACT {
                let (_, area, inertia) = bond_section(props.pb_rmul, ri, rj, t);
                let kbn = props.pb_emod / (ri + rj);
                ktr += kbn * area;
                ksh += kbn / props.pb_kratio * area;
                krot += kbn * inertia;
            } else if props.rr_fric > 0.0 {
                krot += rolling_stiffness::<f64>(ks, ri, rj, 1.0 / (ri + rj)).0;
            }
            let ktran = ktr.max(ksh);
            kt[i] += ktran;
            kt[j] += ktran;
            kr[i] += ksh * ri * ri + krot;
            kr[j] += ksh * rj * rj + krot;
        }
        for c in &self.boundary.wcs {
            let k = c.p as usize;
            let props = self.mats.pair(self.particles.mat[k], self.particles.mat[k]);
            let kn = 2.0 * t * props.emod;
            kt[k] += kn;
            let rot = kn / props.kratio * self.particles.radius[k] * self.particles.radius[k];
            kr[k] += if props.rr_fric > 0.0 { 2.0 * rot } else { rot };
        }
        let bound = |k: usize| {
            let (mut a, mut b) = (kt[k], kr[k]);
            if a == 0.0 {
                let props = self.mats.pair(self.particles.mat[k], self.particles.mat[k]);
                a = t * props.emod;
                b = a / props.kratio * self.particles.radius[k] * self.particles.radius[k];
            }
            // The (density-scaled) mass and inertia as the motion uses them;
            // a fixed disk has zero inverses, so its own for the fallback.
            let (m, i) = if self.particles.fixed[k] {
                let m = self.particles.mass[k] * self.params.density_scale;
                (m, 0.5 * m * self.particles.radius[k] * self.particles.radius[k])
            } else {
                (1.0 / self.particles.inv_mass[k], 1.0 / self.particles.inv_inertia[k])
            };
            (m / a).sqrt().min((i / b).sqrt())
        };
        let best = (0..n).filter(|&k| !self.particles.fixed[k]).map(bound).fold(f64::INFINITY, f64::min);
        if best.is_finite() {
            best
        } else {
            // Every particle fixed (driven kinematically): no dynamics to keep
            // stable, but the contacts' increments still want a step of the
            // disks' own scale: the bound as if they were free.
            (0..n).map(bound).fold(f64::INFINITY, f64::min)
        }
    }
}
