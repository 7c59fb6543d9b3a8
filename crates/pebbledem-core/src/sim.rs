//! The simulation: particle state (struct of arrays), contacts, walls and the
//! time-stepping loop.
//!
//! One step (PFC's cycle, central differences / velocity-Verlet):
//! 1. **pairs**: for every candidate pair, geometry → contact law → force on
//!    each side (history updated in place, breaks logged);
//! 2. **gather**: every particle sums the forces of its pairs in a fixed
//!    order (a CSR adjacency built at each neighbour rebuild), plus walls,
//!    body force and applied loads; a non-finite sum stops the run before any
//!    position moves;
//! 3. **integrate**: local damping `−α·|F|·sign(v)` per degree of freedom,
//!    then `v(t+Δt/2) = v(t−Δt/2) + Δt·F/m`, `x(t+Δt) = x(t) + Δt·v(t+Δt/2)`;
//! 4. **serial**: walls move, clocks advance, the neighbour list is rebuilt
//!    when some particle has moved more than half the skin (free particles
//!    that have left the domain box, if one is set, are taken out first).
//!
//! Passes 1–3 run on `threads` threads over contiguous chunks. Every number
//! is computed by exactly one thread and every sum runs in a fixed order, so
//! the result is bit-identical for any thread count.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use crate::contact::{
    bond_law, bond_section, linear_kn, linear_law, BreakEvent, BreakMode, Kin, Pair, PairOut, BOND_INTACT,
};
use crate::error::{check_finite, check_non_negative, check_positive, check_range, Error, Result};
use crate::material::MaterialTable;
use crate::neighbor::candidate_pairs_threads;
use crate::team::{chunk, Shared, SpinBarrier};
use crate::wall::{Wall, WallContact};

/// Run parameters. Every default is the one a quasi-static lab test wants.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Out-of-plane thickness t of the disks (m). Default 1 m (paper Eq. 10).
    pub thickness: f64,
    /// Local (Cundall) damping coefficient α. Default 0.7 (quasi-static).
    pub local_damping: f64,
    /// Body acceleration, e.g. gravity (m/s²). Default zero.
    pub gravity: [f64; 2],
    /// Safety factor on the critical time step. Default 0.8 (as PFC 3).
    pub safety: f64,
    /// User time step (s); `None` picks `safety × critical` automatically.
    /// A user step above that is refused.
    pub dt: Option<f64>,
    /// Verlet skin as a fraction of the smallest radius. Default 0.4.
    pub skin_factor: f64,
    /// Worker threads (1 or more). Default 1. Results do not depend on it.
    pub threads: usize,
    /// Density (mass) scaling factor applied to inertia (not to body
    /// forces). Default 1 (none). Reported in every result.
    pub density_scale: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            thickness: 1.0,
            local_damping: 0.7,
            gravity: [0.0; 2],
            safety: 0.8,
            dt: None,
            skin_factor: 0.4,
            threads: 1,
            density_scale: 1.0,
        }
    }
}

impl Params {
    /// Validates every field.
    pub fn validate(&self) -> Result<()> {
        check_positive("thickness", self.thickness)?;
        check_range("local_damping", self.local_damping, 0.0, 0.99)?;
        check_finite("gravity[0]", self.gravity[0])?;
        check_finite("gravity[1]", self.gravity[1])?;
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return Err(Error::input("safety", self.safety, "a number in (0, 1)"));
        }
        if let Some(dt) = self.dt {
            check_positive("dt", dt)?;
        }
        check_range("skin_factor", self.skin_factor, 0.01, 2.0)?;
        if self.threads == 0 || self.threads > 256 {
            return Err(Error::input("threads", self.threads, "an integer in [1, 256]"));
        }
        check_positive("density_scale", self.density_scale)?;
        Ok(())
    }
}

/// How a rigid body moves.
#[derive(Debug, Clone, PartialEq)]
pub enum BodyMotion {
    /// Velocity prescribed (a scratch test at constant depth and speed).
    Kinematic,
    /// Newton's law under the rock's contact forces, the impact load and the
    /// weight on bit; horizontally through the drive chain when one is given.
    Dynamic,
}

/// A translation-only rigid body (its orientation is held) whose contact
/// geometry is a closed polygon of walls: exact faces, with the disks' own
/// contact law (the cutter of SPEC 4 and 7). The rock's contact forces on
/// its walls are summed into the body's force each step.
#[derive(Debug, Clone)]
pub struct Body {
    /// Indices of the walls that make up the body.
    pub walls: Vec<usize>,
    /// Mass (kg).
    pub mass: f64,
    /// Velocity (m/s).
    pub vel: [f64; 2],
    /// Displacement since the body was added (m).
    pub disp: [f64; 2],
    /// Force of the disks on the body in the last step (N).
    pub contact_force: [f64; 2],
    /// Motion law.
    pub motion: BodyMotion,
    /// Composite impact load and weight on bit (zero for none).
    pub impact: crate::drive::Impact,
    /// Horizontal drive chain (dynamic bodies); `None`: free in x.
    pub drive: Option<crate::drive::Drive>,
}

/// A bonded-particle simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    params: Params,
    mats: MaterialTable,
    // --- particles, struct of arrays ---
    pos: Vec<[f64; 2]>,
    vel: Vec<[f64; 2]>,
    rot: Vec<f64>,
    omega: Vec<f64>,
    force: Vec<[f64; 2]>,
    moment: Vec<f64>,
    radius: Vec<f64>,
    mat: Vec<u8>,
    fixed: Vec<bool>,
    mass: Vec<f64>,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    ext_force: Vec<[f64; 2]>,
    ext_moment: Vec<f64>,
    // --- contacts ---
    pairs: Vec<Pair>,
    out: Vec<PairOut>,
    adj_off: Vec<u32>,
    adj: Vec<u32>,
    walls: Vec<Wall>,
    bodies: Vec<Body>,
    wcs: Vec<WallContact>,
    wc_off: Vec<u32>,
    // --- neighbour-list bookkeeping ---
    pos_ref: Vec<[f64; 2]>,
    wall_ref: Vec<[f64; 2]>,
    skin: f64,
    dirty: bool,
    rebuilds: u64,
    // --- clocks and logs ---
    breaks: Vec<BreakEvent>,
    step: u64,
    time: f64,
    dt: f64,
    stable_dt: f64,
    // --- domain ---
    domain: Option<[f64; 4]>,
    escaped: Vec<u32>,
}

/// Particle count below which extra threads are not worth their barriers.
const MIN_PARTICLES_PER_THREAD: usize = 512;

impl Simulation {
    /// Builds a simulation from positions (m), radii (m) and material ids.
    /// Every input is validated before anything is built.
    pub fn new(
        pos: Vec<[f64; 2]>,
        radius: Vec<f64>,
        mat: Vec<u8>,
        mats: MaterialTable,
        params: Params,
    ) -> Result<Self> {
        params.validate()?;
        let n = pos.len();
        if n == 0 {
            return Err(Error::input("positions", "0 rows", "at least one particle"));
        }
        if n >= (u32::MAX / 2) as usize {
            return Err(Error::input("positions", n, "fewer than 2^31 particles"));
        }
        if radius.len() != n {
            return Err(Error::input(
                "radii",
                format!("length {}", radius.len()),
                format!("length {n} (one per position)"),
            ));
        }
        if mat.len() != n {
            return Err(Error::input(
                "material_ids",
                format!("length {}", mat.len()),
                format!("length {n} (one per position)"),
            ));
        }
        for (k, p) in pos.iter().enumerate() {
            check_finite(format!("positions[{k}][0]"), p[0])?;
            check_finite(format!("positions[{k}][1]"), p[1])?;
        }
        for (k, &r) in radius.iter().enumerate() {
            check_positive(format!("radii[{k}]"), r)?;
        }
        for (k, &m) in mat.iter().enumerate() {
            if m as usize >= mats.len() {
                return Err(Error::input(
                    format!("material_ids[{k}]"),
                    m,
                    format!("an id of the material table, 0..{}", mats.len() - 1),
                ));
            }
        }
        let mut sim = Simulation {
            params,
            mats,
            vel: vec![[0.0; 2]; n],
            rot: vec![0.0; n],
            omega: vec![0.0; n],
            force: vec![[0.0; 2]; n],
            moment: vec![0.0; n],
            fixed: vec![false; n],
            mass: vec![0.0; n],
            inv_mass: vec![0.0; n],
            inv_inertia: vec![0.0; n],
            ext_force: vec![[0.0; 2]; n],
            ext_moment: vec![0.0; n],
            pos_ref: pos.clone(),
            pos,
            radius,
            mat,
            pairs: Vec::new(),
            out: Vec::new(),
            adj_off: vec![0; n + 1],
            adj: Vec::new(),
            walls: Vec::new(),
            bodies: Vec::new(),
            wcs: Vec::new(),
            wc_off: vec![0; n + 1],
            wall_ref: Vec::new(),
            skin: 0.0,
            dirty: true,
            rebuilds: 0,
            breaks: Vec::new(),
            step: 0,
            time: 0.0,
            dt: 0.0,
            stable_dt: 0.0,
            domain: None,
            escaped: Vec::new(),
        };
        sim.update_masses();
        sim.rebuild()?;
        Ok(sim)
    }

    fn update_masses(&mut self) {
        let t = self.params.thickness;
        let s = self.params.density_scale;
        let rmin = self.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        self.skin = self.params.skin_factor * rmin;
        for k in 0..self.pos.len() {
            let r = self.radius[k];
            let m = self.mats.materials()[self.mat[k] as usize].density * std::f64::consts::PI * r * r * t;
            self.mass[k] = m;
            if self.fixed[k] {
                self.inv_mass[k] = 0.0;
                self.inv_inertia[k] = 0.0;
            } else {
                self.inv_mass[k] = 1.0 / (m * s);
                self.inv_inertia[k] = 1.0 / (0.5 * m * s * r * r);
            }
        }
    }

    // ------------------------------------------------------------------
    // Set-up
    // ------------------------------------------------------------------

    /// Adds a wall segment; returns its index.
    pub fn add_wall(&mut self, a: [f64; 2], b: [f64; 2], vel: [f64; 2], fric: f64) -> Result<usize> {
        let k = self.walls.len();
        for (name, v) in
            [("a[0]", a[0]), ("a[1]", a[1]), ("b[0]", b[0]), ("b[1]", b[1]), ("vel[0]", vel[0]), ("vel[1]", vel[1])]
        {
            check_finite(format!("walls[{k}].{name}"), v)?;
        }
        check_non_negative(format!("walls[{k}].fric"), fric)?;
        let w = Wall { a, b, vel, fric, force: [0.0; 2], stribeck: None };
        if !(w.length() > 0.0) {
            return Err(Error::input(
                format!("walls[{k}].length"),
                w.length(),
                "a segment of non-zero length (a != b)",
            ));
        }
        if self.walls.len() >= 255 {
            return Err(Error::input("walls", self.walls.len() + 1, "at most 255 walls"));
        }
        self.walls.push(w);
        self.wall_ref.push(a);
        self.dirty = true;
        Ok(k)
    }

    /// Adds a translation-only rigid body whose faces are the closed polygon
    /// `vertices` (m, counter-clockwise), each face a wall with friction
    /// `fric` (or Stribeck friction, see [`Wall::stribeck`]); returns its index.
    pub fn add_body(
        &mut self,
        vertices: &[[f64; 2]],
        mass: f64,
        vel: [f64; 2],
        fric: f64,
        motion: BodyMotion,
    ) -> Result<usize> {
        if vertices.len() < 3 {
            return Err(Error::input("body.vertices", vertices.len(), "at least 3 vertices (a closed polygon)"));
        }
        check_positive("body.mass", mass)?;
        let first = self.walls.len();
        let n = vertices.len();
        let mut added = Vec::new();
        for k in 0..n {
            match self.add_wall(vertices[k], vertices[(k + 1) % n], vel, fric) {
                Ok(w) => added.push(w),
                Err(e) => {
                    self.walls.truncate(first);
                    self.wall_ref.truncate(first);
                    return Err(e);
                }
            }
        }
        self.bodies.push(Body {
            walls: added,
            mass,
            vel,
            disp: [0.0; 2],
            contact_force: [0.0; 2],
            motion,
            impact: crate::drive::Impact { q_h: 0.0, q_v: 0.0, freq: 0.0, f_wob: 0.0 },
            drive: None,
        });
        Ok(self.bodies.len() - 1)
    }

    /// Sets the impact load and weight on bit of body `b`.
    pub fn set_body_impact(&mut self, b: usize, impact: crate::drive::Impact) -> Result<()> {
        self.check_body(b)?;
        check_non_negative("impact.q_h", impact.q_h)?;
        check_non_negative("impact.q_v", impact.q_v)?;
        check_non_negative("impact.freq", impact.freq)?;
        check_finite("impact.f_wob", impact.f_wob)?;
        if impact.freq > 0.0 && impact.freq * self.dt > 0.05 {
            return Err(Error::input(
                "impact.freq",
                impact.freq,
                format!(
                    "at most {:.4e} Hz: the time step {:.3e} s must resolve it with 20 steps a period",
                    0.05 / self.dt,
                    self.dt
                ),
            ));
        }
        self.bodies[b].impact = impact;
        Ok(())
    }

    /// Attaches the horizontal drive chain to body `b` (its mass becomes the
    /// chain's cutter mass).
    pub fn set_body_drive(&mut self, b: usize, params: crate::drive::DriveParams) -> Result<()> {
        self.check_body(b)?;
        let mut p = params;
        p.m_pdc = self.bodies[b].mass;
        let mut d = crate::drive::Drive::new(p, self.dt)?;
        d.z[3] = self.bodies[b].vel[0];
        d.z[1] = self.bodies[b].vel[0];
        self.bodies[b].drive = Some(d);
        Ok(())
    }

    /// Sets the Stribeck friction law of every face of body `b`.
    pub fn set_body_stribeck(&mut self, b: usize, mu_s: f64, mu_d: f64, v_r: f64) -> Result<()> {
        self.check_body(b)?;
        check_non_negative("stribeck.mu_s", mu_s)?;
        check_non_negative("stribeck.mu_d", mu_d)?;
        check_positive("stribeck.v_r", v_r)?;
        for &w in &self.bodies[b].walls {
            self.walls[w].stribeck = Some([mu_s, mu_d, v_r]);
        }
        Ok(())
    }

    /// Sets the velocity of body `b` (kinematic bodies keep it).
    pub fn set_body_velocity(&mut self, b: usize, vel: [f64; 2]) -> Result<()> {
        self.check_body(b)?;
        check_finite("vel[0]", vel[0])?;
        check_finite("vel[1]", vel[1])?;
        self.bodies[b].vel = vel;
        for &w in &self.bodies[b].walls {
            self.walls[w].vel = vel;
        }
        Ok(())
    }

    fn check_body(&self, b: usize) -> Result<()> {
        if b >= self.bodies.len() {
            Err(Error::input("body", b, format!("a body index < {}", self.bodies.len())))
        } else {
            Ok(())
        }
    }

    /// The rigid bodies.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Removes every wall (e.g. the packing vessel).
    pub fn clear_walls(&mut self) {
        self.bodies.clear();
        self.walls.clear();
        self.wall_ref.clear();
        self.wcs.clear();
        self.dirty = true;
    }

    /// Sets the velocity of wall `w` (m/s).
    pub fn set_wall_velocity(&mut self, w: usize, vel: [f64; 2]) -> Result<()> {
        if w >= self.walls.len() {
            return Err(Error::input("wall", w, format!("a wall index < {}", self.walls.len())));
        }
        check_finite("vel[0]", vel[0])?;
        check_finite("vel[1]", vel[1])?;
        self.walls[w].vel = vel;
        Ok(())
    }

    fn check_index(&self, field: &str, k: usize) -> Result<()> {
        if k >= self.pos.len() {
            Err(Error::input(field, k, format!("a particle index < {}", self.pos.len())))
        } else {
            Ok(())
        }
    }

    /// Fixes (all degrees of freedom held at their current velocity, zero by
    /// default) or frees particle `k`.
    pub fn set_fixed(&mut self, k: usize, fixed: bool) -> Result<()> {
        self.check_index("fixed", k)?;
        self.fixed[k] = fixed;
        self.update_masses();
        Ok(())
    }

    /// Sets (or clears) the domain box `[x_min, y_min, x_max, y_max]` (m). A
    /// free disk found outside it at a neighbour rebuild is taken out of the
    /// run for good: fixed where it is, at rest (PFC deletes such disks). A
    /// chip flying off a cut otherwise forces a rebuild every few hundred
    /// steps for the rest of the run. Every free disk must be inside the box
    /// when it is set.
    pub fn set_domain(&mut self, domain: Option<[f64; 4]>) -> Result<()> {
        if let Some(b) = domain {
            for (name, v) in
                [("domain.x_min", b[0]), ("domain.y_min", b[1]), ("domain.x_max", b[2]), ("domain.y_max", b[3])]
            {
                check_finite(name, v)?;
            }
            if !(b[0] < b[2]) {
                return Err(Error::input("domain.x_max", b[2], format!("a number > x_min = {}", b[0])));
            }
            if !(b[1] < b[3]) {
                return Err(Error::input("domain.y_max", b[3], format!("a number > y_min = {}", b[1])));
            }
            if let Some(k) = (0..self.pos.len()).find(|&k| !self.fixed[k] && outside(b, self.pos[k])) {
                return Err(Error::input(
                    "domain",
                    format!("{b:?} leaves free particle {k} at {:?} outside", self.pos[k]),
                    "a box that holds every free particle",
                ));
            }
        }
        self.domain = domain;
        Ok(())
    }

    /// The domain box, if one is set.
    pub fn domain(&self) -> Option<[f64; 4]> {
        self.domain
    }

    /// Particles taken out of the run for leaving the domain, in the order
    /// they left.
    pub fn escaped(&self) -> &[u32] {
        &self.escaped
    }

    /// Takes the free particles outside the domain out of the run.
    fn remove_escaped(&mut self) {
        let Some(b) = self.domain else { return };
        let before = self.escaped.len();
        for k in 0..self.pos.len() {
            if !self.fixed[k] && outside(b, self.pos[k]) {
                self.fixed[k] = true;
                self.vel[k] = [0.0; 2];
                self.omega[k] = 0.0;
                self.escaped.push(k as u32);
            }
        }
        if self.escaped.len() > before {
            self.update_masses();
        }
    }

    /// Sets velocities (m/s) and angular velocities (rad/s) of all particles.
    pub fn set_velocities(&mut self, vel: &[[f64; 2]], omega: &[f64]) -> Result<()> {
        let n = self.pos.len();
        if vel.len() != n || omega.len() != n {
            return Err(Error::input(
                "velocities",
                format!("lengths {}/{}", vel.len(), omega.len()),
                format!("length {n}"),
            ));
        }
        for k in 0..n {
            check_finite(format!("velocities[{k}][0]"), vel[k][0])?;
            check_finite(format!("velocities[{k}][1]"), vel[k][1])?;
            check_finite(format!("angular_velocities[{k}]"), omega[k])?;
        }
        self.vel.copy_from_slice(vel);
        self.omega.copy_from_slice(omega);
        Ok(())
    }

    /// Sets the applied (external) force (N) and moment (N·m) on particle `k`.
    pub fn set_external_load(&mut self, k: usize, f: [f64; 2], m: f64) -> Result<()> {
        self.check_index("external_load", k)?;
        check_finite("force[0]", f[0])?;
        check_finite("force[1]", f[1])?;
        check_finite("moment", m)?;
        self.ext_force[k] = f;
        self.ext_moment[k] = m;
        Ok(())
    }

    /// Replaces positions (m), e.g. after a geometric relaxation.
    pub fn set_positions(&mut self, pos: &[[f64; 2]]) -> Result<()> {
        if pos.len() != self.pos.len() {
            return Err(Error::input(
                "positions",
                format!("length {}", pos.len()),
                format!("length {}", self.pos.len()),
            ));
        }
        for (k, p) in pos.iter().enumerate() {
            check_finite(format!("positions[{k}][0]"), p[0])?;
            check_finite(format!("positions[{k}][1]"), p[1])?;
        }
        self.pos.copy_from_slice(pos);
        self.dirty = true;
        Ok(())
    }

    /// Replaces radii (m), e.g. for radius expansion; masses follow.
    pub fn set_radii(&mut self, radius: &[f64]) -> Result<()> {
        if radius.len() != self.pos.len() {
            return Err(Error::input(
                "radii",
                format!("length {}", radius.len()),
                format!("length {}", self.pos.len()),
            ));
        }
        for (k, &r) in radius.iter().enumerate() {
            check_positive(format!("radii[{k}]"), r)?;
        }
        self.radius.copy_from_slice(radius);
        self.update_masses();
        self.dirty = true;
        Ok(())
    }

    /// Replaces the material table (same number of materials or more).
    pub fn set_materials(&mut self, mats: MaterialTable) -> Result<()> {
        if let Some(&m) = self.mat.iter().max() {
            if m as usize >= mats.len() {
                return Err(Error::input(
                    "materials",
                    mats.len(),
                    format!("at least {} materials (ids in use)", m as usize + 1),
                ));
            }
        }
        self.mats = mats;
        self.update_masses();
        self.dirty = true;
        Ok(())
    }

    /// Sets the material id of particle `k`.
    pub fn set_material(&mut self, k: usize, m: u8) -> Result<()> {
        self.check_index("material", k)?;
        if m as usize >= self.mats.len() {
            return Err(Error::input("material_id", m, format!("an id < {}", self.mats.len())));
        }
        self.mat[k] = m;
        self.update_masses();
        self.dirty = true;
        Ok(())
    }

    /// Changes the local damping coefficient α ∈ [0, 0.99].
    pub fn set_local_damping(&mut self, alpha: f64) -> Result<()> {
        check_range("local_damping", alpha, 0.0, 0.99)?;
        self.params.local_damping = alpha;
        Ok(())
    }

    /// Changes the number of worker threads (results do not depend on it).
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        if threads == 0 || threads > 256 {
            return Err(Error::input("threads", threads, "an integer in [1, 256]"));
        }
        self.params.threads = threads;
        Ok(())
    }

    /// Sets or clears the user time step (s); refused when above the stable one.
    pub fn set_dt(&mut self, dt: Option<f64>) -> Result<()> {
        if let Some(d) = dt {
            check_positive("dt", d)?;
        }
        let old = self.params.dt;
        self.params.dt = dt;
        if let Err(e) = self.rebuild() {
            self.params.dt = old;
            self.rebuild()?;
            return Err(e);
        }
        Ok(())
    }

    /// Installs parallel bonds on every pair whose gap is at most `gap` (m)
    /// and that is not bonded yet; returns how many were installed.
    pub fn install_bonds(&mut self, gap: f64) -> Result<usize> {
        check_non_negative("gap", gap)?;
        if gap > self.skin {
            self.rebuild_with(gap)?;
        } else {
            self.rebuild()?;
        }
        let mut count = 0;
        for p in &mut self.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let g = dist(self.pos[i], self.pos[j]) - self.radius[i] - self.radius[j];
            if g <= gap && p.bond != BOND_INTACT && self.mats.pair(self.mat[i], self.mat[j]).pb_emod > 0.0 {
                *p = Pair { gref: p.gref, fs: p.fs, ..Pair::new(p.i, p.j) };
                p.bond = BOND_INTACT;
                count += 1;
            }
        }
        self.rebuild()?;
        Ok(count)
    }

    /// Bonds the given pairs explicitly; each must be closer than `R_i + R_j`
    /// plus the skin. Returns how many new bonds were installed.
    pub fn bond_pairs(&mut self, pairs: &[(usize, usize)]) -> Result<usize> {
        for (k, &(a, b)) in pairs.iter().enumerate() {
            self.check_index(&format!("pairs[{k}][0]"), a)?;
            self.check_index(&format!("pairs[{k}][1]"), b)?;
            if a == b {
                return Err(Error::input(format!("pairs[{k}]"), format!("({a}, {b})"), "two different particles"));
            }
        }
        self.rebuild()?;
        let mut keys: Vec<u64> = pairs.iter().map(|&(a, b)| ((a.min(b) as u64) << 32) | a.max(b) as u64).collect();
        keys.sort_unstable();
        keys.dedup();
        let mut count = 0;
        for key in keys {
            let Ok(k) = self.pairs.binary_search_by_key(&key, |p| p.key()) else {
                let (a, b) = ((key >> 32) as usize, (key & 0xffff_ffff) as usize);
                return Err(Error::input(
                    "pairs",
                    format!("({a}, {b})"),
                    "pairs within R_a + R_b + skin of each other (bond only near neighbours)",
                ));
            };
            let p = &mut self.pairs[k];
            if p.bond != BOND_INTACT {
                *p = Pair { gref: p.gref, fs: p.fs, ..Pair::new(p.i, p.j) };
                p.bond = BOND_INTACT;
                count += 1;
            }
        }
        self.rebuild()?;
        Ok(count)
    }

    /// Resets contact forces so the current overlaps carry no force (the
    /// packing's genesis state): `gref = min(g, 0)`, shear forces zeroed,
    /// bond forces zeroed.
    pub fn reset_contact_forces(&mut self) {
        for p in &mut self.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let g = dist(self.pos[i], self.pos[j]) - self.radius[i] - self.radius[j];
            p.gref = g.min(0.0);
            p.fs = 0.0;
            p.bond_fn = 0.0;
            p.bond_fs = 0.0;
            p.bond_m = 0.0;
        }
        for c in &mut self.wcs {
            let (_, d) = self.walls[c.w as usize].closest(self.pos[c.p as usize]);
            c.gref = (d - self.radius[c.p as usize]).min(0.0);
            c.fs = 0.0;
        }
    }

    /// Zeroes all velocities and angular velocities.
    pub fn zero_velocities(&mut self) {
        self.vel.iter_mut().for_each(|v| *v = [0.0; 2]);
        self.omega.iter_mut().for_each(|w| *w = 0.0);
    }

    // ------------------------------------------------------------------
    // Neighbour list and time step
    // ------------------------------------------------------------------

    fn rebuild(&mut self) -> Result<()> {
        self.rebuild_with(self.skin)
    }

    /// Rebuilds candidate pairs within `reach` (≥ skin) and wall contacts,
    /// keeping history, then recomputes the stable time step.
    fn rebuild_with(&mut self, reach: f64) -> Result<()> {
        self.rebuilds += 1;
        self.remove_escaped();
        let keys = candidate_pairs_threads(&self.pos, &self.radius, reach.max(self.skin), self.params.threads);
        // Merge: keep history of surviving pairs, and bonded pairs even if far.
        let old = std::mem::take(&mut self.pairs);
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
        self.pairs = merged;
        self.out.clear();
        self.out.resize(self.pairs.len(), PairOut::default());
        self.build_adjacency();
        // Wall contacts, sorted by (particle, wall).
        let old_w = std::mem::take(&mut self.wcs);
        let mut wk = Vec::new();
        for (k, &p) in self.pos.iter().enumerate() {
            for (w, wall) in self.walls.iter().enumerate() {
                let (_, d) = wall.closest(p);
                if d < self.radius[k] + reach.max(self.skin) {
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
        self.wcs = wcs;
        self.build_wall_offsets();
        self.pos_ref.copy_from_slice(&self.pos);
        for (r, w) in self.wall_ref.iter_mut().zip(&self.walls) {
            *r = w.a;
        }
        self.dirty = false;
        self.stable_dt = self.critical_dt() * self.params.safety;
        match self.params.dt {
            Some(dt) if dt > self.stable_dt => Err(Error::UnstableTimeStep { dt, stable: self.stable_dt }),
            Some(dt) => {
                self.dt = dt;
                self.sync_drives();
                Ok(())
            }
            None => {
                self.dt = self.stable_dt;
                self.sync_drives();
                Ok(())
            }
        }
    }

    /// CSR adjacency of the pairs, each particle's entries in pair order.
    fn build_adjacency(&mut self) {
        let n = self.pos.len();
        self.adj_off.iter_mut().for_each(|x| *x = 0);
        for p in &self.pairs {
            self.adj_off[p.i as usize + 1] += 1;
            self.adj_off[p.j as usize + 1] += 1;
        }
        for k in 0..n {
            self.adj_off[k + 1] += self.adj_off[k];
        }
        self.adj.resize(self.adj_off[n] as usize, 0);
        let mut fill: Vec<u32> = self.adj_off[..n].to_vec();
        for (k, p) in self.pairs.iter().enumerate() {
            let e = (k as u32) << 1;
            self.adj[fill[p.i as usize] as usize] = e;
            fill[p.i as usize] += 1;
            self.adj[fill[p.j as usize] as usize] = e | 1;
            fill[p.j as usize] += 1;
        }
    }

    /// Offsets of each particle's wall contacts (sorted by particle).
    fn build_wall_offsets(&mut self) {
        let n = self.pos.len();
        self.wc_off.iter_mut().for_each(|x| *x = 0);
        for c in &self.wcs {
            self.wc_off[c.p as usize + 1] += 1;
        }
        for k in 0..n {
            self.wc_off[k + 1] += self.wc_off[k];
        }
    }

    pub(crate) fn state_parts(&self) -> crate::state::StateView<'_> {
        crate::state::StateView {
            params: &self.params,
            mats: &self.mats,
            pos: &self.pos,
            vel: &self.vel,
            rot: &self.rot,
            omega: &self.omega,
            force: &self.force,
            moment: &self.moment,
            radius: &self.radius,
            mat: &self.mat,
            fixed: &self.fixed,
            ext_force: &self.ext_force,
            ext_moment: &self.ext_moment,
            pos_ref: &self.pos_ref,
            pairs: &self.pairs,
            out: &self.out,
            walls: &self.walls,
            wall_ref: &self.wall_ref,
            wcs: &self.wcs,
            bodies: &self.bodies,
            breaks: &self.breaks,
            skin: self.skin,
            dirty: self.dirty,
            rebuilds: self.rebuilds,
            step: self.step,
            time: self.time,
            dt: self.dt,
            stable_dt: self.stable_dt,
            domain: self.domain,
            escaped: &self.escaped,
        }
    }

    /// Reassembles a simulation from checkpointed parts (no neighbour search:
    /// the pairs and their order are restored as they were).
    pub(crate) fn from_parts(
        pos: Vec<[f64; 2]>,
        mats: MaterialTable,
        params: Params,
        p: crate::state::StateParts,
    ) -> Result<Simulation> {
        let n = pos.len();
        if n == 0 || p.radius.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
            return Err(Error::input("checkpoint.radii", "invalid", "finite radii > 0 for at least one particle"));
        }
        if p.mat.iter().any(|&m| m as usize >= mats.len()) {
            return Err(Error::input("checkpoint.material_ids", "out of range", format!("ids < {}", mats.len())));
        }
        if p.pairs.len() != p.out.len() || p.wall_ref.len() != p.walls.len() {
            return Err(Error::input(
                "checkpoint",
                "inconsistent lengths",
                "pairs/outputs and walls/references of equal length",
            ));
        }
        if p.wcs.windows(2).any(|w| w[0].key() >= w[1].key()) {
            return Err(Error::input("checkpoint.wall_contacts", "not sorted", "sorted by (particle, wall)"));
        }
        let mut sim = Simulation {
            params,
            mats,
            pos,
            vel: p.vel,
            rot: p.rot,
            omega: p.omega,
            force: p.force,
            moment: p.moment,
            radius: p.radius,
            mat: p.mat,
            fixed: p.fixed,
            mass: vec![0.0; n],
            inv_mass: vec![0.0; n],
            inv_inertia: vec![0.0; n],
            ext_force: p.ext_force,
            ext_moment: p.ext_moment,
            pairs: p.pairs,
            out: p.out,
            adj_off: vec![0; n + 1],
            adj: Vec::new(),
            walls: p.walls,
            bodies: p.bodies,
            wcs: p.wcs,
            wc_off: vec![0; n + 1],
            pos_ref: p.pos_ref,
            wall_ref: p.wall_ref,
            skin: 0.0,
            dirty: p.dirty,
            rebuilds: p.rebuilds,
            breaks: p.breaks,
            step: p.step,
            time: p.time,
            dt: p.dt,
            stable_dt: p.stable_dt,
            domain: p.domain,
            escaped: p.escaped,
        };
        if sim.escaped.iter().any(|&k| k as usize >= n) {
            return Err(Error::input("checkpoint.escaped", "index out of range", format!("indices < {n}")));
        }
        for a in [&sim.vel, &sim.force, &sim.ext_force, &sim.pos_ref] {
            if a.len() != n {
                return Err(Error::input("checkpoint", "particle arrays of unequal length", "one entry per particle"));
            }
        }
        sim.update_masses();
        if sim.skin.to_bits() != p.skin.to_bits() {
            return Err(Error::input("checkpoint.skin", p.skin, "the skin implied by the radii and skin_factor"));
        }
        sim.build_adjacency();
        sim.build_wall_offsets();
        Ok(sim)
    }

    fn sync_drives(&mut self) {
        let dt = self.dt;
        for b in &mut self.bodies {
            if let Some(d) = &mut b.drive {
                if d.dt != dt {
                    d.rebuild(dt);
                }
            }
        }
    }

    /// Critical time step without the safety factor: the minimum over free
    /// particles of `sqrt(m/Σk_tran)` and `sqrt(I/Σk_rot)`, summing the
    /// stiffnesses of all candidate pairs and wall contacts (bonds included).
    /// A particle with no candidates counts one contact with its own kind.
    pub fn critical_dt(&self) -> f64 {
        let n = self.pos.len();
        let t = self.params.thickness;
        let mut kt = vec![0.0f64; n];
        let mut kr = vec![0.0f64; n];
        for p in &self.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let props = self.mats.pair(self.mat[i], self.mat[j]);
            let (ri, rj) = (self.radius[i], self.radius[j]);
            let kn = linear_kn(props, ri, rj, t, 1.0 / (ri + rj));
            let ks = kn / props.kratio;
            let (mut ktr, mut ksh, mut krot) = (kn, ks, 0.0);
            if p.bond == BOND_INTACT {
                let (_, area, inertia) = bond_section(props, ri, rj, t);
                let kbn = props.pb_emod / (ri + rj);
                ktr += kbn * area;
                ksh += kbn / props.pb_kratio * area;
                krot += kbn * inertia;
            }
            let ktran = ktr.max(ksh);
            kt[i] += ktran;
            kt[j] += ktran;
            kr[i] += ksh * ri * ri + krot;
            kr[j] += ksh * rj * rj + krot;
        }
        for c in &self.wcs {
            let k = c.p as usize;
            let props = self.mats.pair(self.mat[k], self.mat[k]);
            let kn = 2.0 * t * props.emod;
            kt[k] += kn;
            kr[k] += kn / props.kratio * self.radius[k] * self.radius[k];
        }
        let mut best = f64::INFINITY;
        for k in 0..n {
            if self.fixed[k] {
                continue;
            }
            let (mut a, mut b) = (kt[k], kr[k]);
            if a == 0.0 {
                let props = self.mats.pair(self.mat[k], self.mat[k]);
                a = t * props.emod;
                b = a / props.kratio * self.radius[k] * self.radius[k];
            }
            let m = 1.0 / self.inv_mass[k];
            let i = 1.0 / self.inv_inertia[k];
            best = best.min((m / a).sqrt()).min((i / b).sqrt());
        }
        if best.is_finite() {
            best
        } else {
            // Every particle fixed: any step is stable; use the stiffest estimate.
            1.0
        }
    }

    // ------------------------------------------------------------------
    // Stepping
    // ------------------------------------------------------------------

    /// Advances `nsteps` steps.
    pub fn run(&mut self, nsteps: u64) -> Result<()> {
        let mut left = nsteps;
        while left > 0 {
            if self.dirty {
                self.rebuild()?;
            }
            let done = self.segment(left)?;
            left -= done;
        }
        Ok(())
    }

    /// Runs steps until `max_steps` are done or the neighbour list needs a
    /// rebuild; returns the number of steps done.
    fn segment(&mut self, max_steps: u64) -> Result<u64> {
        let n = self.pos.len();
        let nthr = self.params.threads.min((n / MIN_PARTICLES_PER_THREAD).max(1));
        let dt = self.dt;
        let alpha = self.params.local_damping;
        let thick = self.params.thickness;
        let gravity = self.params.gravity;
        let skin = self.skin;
        let mats = &self.mats;
        let radius = &self.radius[..];
        let mat = &self.mat[..];
        let mass = &self.mass[..];
        let inv_mass = &self.inv_mass[..];
        let inv_inertia = &self.inv_inertia[..];
        let fixed = &self.fixed[..];
        let ext_force = &self.ext_force[..];
        let ext_moment = &self.ext_moment[..];
        let adj_off = &self.adj_off[..];
        let adj = &self.adj[..];
        let wc_off = &self.wc_off[..];
        let pos_ref = &self.pos_ref[..];
        let wall_ref = &self.wall_ref[..];
        let pos = Shared::new(&mut self.pos);
        let vel = Shared::new(&mut self.vel);
        let rot = Shared::new(&mut self.rot);
        let omega = Shared::new(&mut self.omega);
        let force = Shared::new(&mut self.force);
        let moment = Shared::new(&mut self.moment);
        let pairs = Shared::new(&mut self.pairs);
        let outs = Shared::new(&mut self.out);
        let wcs = Shared::new(&mut self.wcs);
        let walls = &mut self.walls;
        let breaks_log = &mut self.breaks;
        let step_ctr = &mut self.step;
        let time_ctr = &mut self.time;
        let npairs = self.pairs.len();

        let barrier = SpinBarrier::new(nthr);
        let disp: Vec<AtomicU64> = (0..nthr).map(|_| AtomicU64::new(0)).collect();
        let bad = AtomicU64::new(u64::MAX);
        // Break events, double-buffered by step parity: thread 0 drains step s
        // while the others already log step s + 1.
        let thread_breaks: [Vec<Mutex<Vec<BreakEvent>>>; 2] =
            [(0..nthr).map(|_| Mutex::new(Vec::new())).collect(), (0..nthr).map(|_| Mutex::new(Vec::new())).collect()];
        // Wall travel since the last rebuild, double-buffered by step parity:
        // thread 0 writes the travel after step k + 1 into slot (k + 1) & 1
        // while the others read the travel after step k from slot k & 1, so
        // every thread takes the same stop decision. The one-step lag is
        // covered by a reserve of 10% of the skin.
        let wall0 = walls.iter().zip(wall_ref).map(|(w, r)| dist(w.a, *r)).fold(0.0, f64::max);
        let travel = [AtomicU64::new(wall0.to_bits()), AtomicU64::new(wall0.to_bits())];
        let must_stop = |done: u64| -> bool {
            let dmax = disp.iter().map(|d| f64::from_bits(d.load(Ordering::Relaxed))).fold(0.0, f64::max).sqrt();
            let wmax = f64::from_bits(travel[((done - 1) & 1) as usize].load(Ordering::Acquire));
            done == max_steps || 2.0 * dmax > skin || dmax + wmax > 0.9 * skin
        };
        let bodies = &mut self.bodies;

        // Pass 1: pair forces over a chunk (history in place, breaks logged).
        let pair_pass =
            |t: usize, step_in_segment: u64| {
                let r = chunk(npairs, nthr, t);
                // SAFETY: pass 1 writes only pairs in this thread's chunk and reads
                // particle state, which no thread writes during pass 1.
                let (pos, vel, omega) = unsafe { (pos.all(), vel.all(), omega.all()) };
                let chunk = unsafe { pairs.chunk_mut(r.clone()) };
                let ochunk = unsafe { outs.chunk_mut(r) };
                let mut local = Vec::new();
                // Blocks of GEO_BLOCK pairs: the square root and the two
                // reciprocals of a whole block first, in one loop that
                // vectorises, then the contact laws. Same operations as one
                // pair at a time, so the same bits; the laws no longer wait
                // on sqrt -> div latency pair after pair.
                let mut geo = GeoBlock::default();
                for (pb, ob) in chunk.chunks_mut(GEO_BLOCK).zip(ochunk.chunks_mut(GEO_BLOCK)) {
                    geo.fill(pb, pos, radius);
                    for (l, (p, o)) in pb.iter_mut().zip(ob.iter_mut()).enumerate() {
                        if let Some(ev) =
                            pair_kernel(p, o, &geo, l, pos, vel, omega, radius, mat, inv_mass, mats, thick, dt)
                        {
                            local.push(ev);
                        }
                    }
                }
                // Finiteness check in a second, branch-free sweep over the
                // outputs just written (still in cache): it vectorises, where
                // the same test inside the kernel loop cost 14% of a step.
                if ochunk.iter().fold(false, |acc, o| acc | non_finite(o)) {
                    // Rare: find the first offending pair of this chunk.
                    if let Some((p, o)) = chunk.iter().zip(ochunk.iter()).find(|(_, o)| {
                        !(o.f[0].is_finite() && o.f[1].is_finite() && o.ti.is_finite() && o.tj.is_finite())
                    }) {
                        let q = u64::from(!(o.f[0].is_finite() && o.f[1].is_finite()));
                        bad.fetch_min(((p.i as u64) << 2) | (1 - q), Ordering::Relaxed);
                    }
                }
                if !local.is_empty() {
                    thread_breaks[(step_in_segment & 1) as usize][t].lock().unwrap().extend(local);
                }
            };
        // Pass 2: gather the forces of a particle chunk in a fixed order, then
        // local damping and the central-difference update of that chunk.
        let motion_pass = |t: usize| {
            let r = chunk(n, nthr, t);
            // SAFETY: pass 2 reads pair and wall-contact outputs (written in
            // pass 1) and writes only this chunk of the particle state.
            let (outs, wcs) = unsafe { (outs.all(), wcs.all()) };
            let (fo, mo) = unsafe { (force.chunk_mut(r.clone()), moment.chunk_mut(r.clone())) };
            let (x, v, th, w) = unsafe {
                (
                    pos.chunk_mut(r.clone()),
                    vel.chunk_mut(r.clone()),
                    rot.chunk_mut(r.clone()),
                    omega.chunk_mut(r.clone()),
                )
            };
            let mut dmax2 = 0.0f64;
            let mut first_bad = u64::MAX;
            for (o, k) in r.enumerate() {
                let mut f = [gravity[0] * mass[k] + ext_force[k][0], gravity[1] * mass[k] + ext_force[k][1]];
                let mut m = ext_moment[k];
                for &e in &adj[adj_off[k] as usize..adj_off[k + 1] as usize] {
                    let p = &outs[(e >> 1) as usize];
                    if e & 1 == 1 {
                        f[0] += p.f[0];
                        f[1] += p.f[1];
                        m += p.tj;
                    } else {
                        f[0] -= p.f[0];
                        f[1] -= p.f[1];
                        m += p.ti;
                    }
                }
                for c in &wcs[wc_off[k] as usize..wc_off[k + 1] as usize] {
                    f[0] += c.f[0];
                    f[1] += c.f[1];
                    m += c.t;
                }
                fo[o] = f;
                mo[o] = m;
                if !(f[0].is_finite() && f[1].is_finite() && m.is_finite()) {
                    // Only an overflow of finite contact forces gets here.
                    first_bad = first_bad.min(((k as u64) << 2) | u64::from(f[0].is_finite() && f[1].is_finite()));
                    continue;
                }
                // Locals, stored once: reading x[o] back right after two scalar
                // stores stalled store-to-load forwarding (23% of this pass).
                let (mut vk, mut wk, mut xk) = (v[o], w[o], x[o]);
                if !fixed[k] {
                    for d in 0..2 {
                        let fd = f[d] - alpha * f[d].abs() * sign0(vk[d]);
                        vk[d] += fd * inv_mass[k] * dt;
                    }
                    let md = m - alpha * m.abs() * sign0(wk);
                    wk += md * inv_inertia[k] * dt;
                }
                xk[0] += vk[0] * dt;
                xk[1] += vk[1] * dt;
                (v[o], w[o], x[o]) = (vk, wk, xk);
                th[o] += wk * dt;
                let (dx, dy) = (xk[0] - pos_ref[k][0], xk[1] - pos_ref[k][1]);
                // Not f64::max: its NaN handling chained a compare and a blend
                // onto every particle. Same result (a NaN never wins either way).
                let d2 = dx * dx + dy * dy;
                dmax2 = if d2 > dmax2 { d2 } else { dmax2 };
            }
            if first_bad != u64::MAX {
                bad.fetch_min(first_bad, Ordering::Relaxed);
            }
            disp[t].store(dmax2.to_bits(), Ordering::Relaxed);
        };

        let mut done = 0u64;
        let mut failure: Option<Error> = None;
        std::thread::scope(|s| {
            // Two barriers per step: after the pair pass and after the motion
            // pass. The stop decision is computed identically by every thread.
            let work = |t: usize| {
                let mut done = 0u64;
                loop {
                    pair_pass(t, done);
                    barrier.wait();
                    if bad.load(Ordering::Relaxed) != u64::MAX {
                        return;
                    }
                    motion_pass(t);
                    barrier.wait();
                    done += 1;
                    if bad.load(Ordering::Relaxed) != u64::MAX || must_stop(done) {
                        return;
                    }
                }
            };
            for t in 1..nthr {
                s.spawn(move || work(t));
            }
            // Thread 0: the same passes, plus wall contacts and the serial work.
            loop {
                pair_pass(0, done);
                {
                    // SAFETY: only thread 0 touches wall contacts in pass 1; the
                    // particle state is read-only during pass 1.
                    let (p, v, w) = unsafe { (pos.all(), vel.all(), omega.all()) };
                    let wc = unsafe { wcs.chunk_mut(0..wcs.all().len()) };
                    for c in wc.iter_mut() {
                        wall_kernel(c, &walls[c.w as usize], p, v, w, radius, mat, inv_mass, mats, thick, dt);
                        if !(c.f[0].is_finite() && c.f[1].is_finite() && c.t.is_finite()) {
                            bad.fetch_min((c.p as u64) << 2, Ordering::Relaxed);
                        }
                    }
                }
                barrier.wait();
                let b = bad.load(Ordering::Relaxed);
                if b != u64::MAX {
                    failure = Some(Error::NonFinite {
                        step: *step_ctr,
                        particle: (b >> 2) as usize,
                        quantity: if b & 3 == 0 { "force" } else { "moment" },
                    });
                    return;
                }
                motion_pass(0);
                barrier.wait();
                let b = bad.load(Ordering::Relaxed);
                if b != u64::MAX {
                    failure = Some(Error::NonFinite {
                        step: *step_ctr,
                        particle: (b >> 2) as usize,
                        quantity: if b & 3 == 0 {
                            "force (overflow of the sum)"
                        } else {
                            "moment (overflow of the sum)"
                        },
                    });
                    return;
                }
                // Serial work of step `done`, while the others start the next.
                for tb in &thread_breaks[(done & 1) as usize] {
                    for mut ev in tb.lock().unwrap().drain(..) {
                        ev.step = *step_ctr;
                        ev.time = *time_ctr;
                        breaks_log.push(ev);
                    }
                }
                for wl in walls.iter_mut() {
                    wl.force = [0.0; 2];
                }
                // SAFETY: wall contacts are written only by thread 0 (pass 1).
                for c in unsafe { wcs.all() } {
                    let wl = &mut walls[c.w as usize];
                    wl.force[0] -= c.f[0];
                    wl.force[1] -= c.f[1];
                }
                for b in bodies.iter_mut() {
                    step_body(b, walls, *time_ctr, dt);
                }
                let mut wmax = 0.0f64;
                for (wl, r) in walls.iter_mut().zip(wall_ref) {
                    for d in 0..2 {
                        wl.a[d] += wl.vel[d] * dt;
                        wl.b[d] += wl.vel[d] * dt;
                    }
                    wmax = wmax.max(dist(wl.a, *r));
                }
                travel[((done + 1) & 1) as usize].store(wmax.to_bits(), Ordering::Release);
                *step_ctr += 1;
                *time_ctr += dt;
                done += 1;
                if must_stop(done) {
                    return;
                }
            }
        });
        if let Some(e) = failure {
            return Err(e);
        }
        if done < max_steps {
            self.dirty = true;
        } else {
            // The segment ended on the step count; still rebuild next time if
            // the skin is used up.
            let dmax = self.pos.iter().zip(&self.pos_ref).map(|(a, b)| dist(*a, *b)).fold(0.0, f64::max);
            let wmax = self.walls.iter().zip(&self.wall_ref).map(|(w, r)| dist(w.a, *r)).fold(0.0, f64::max);
            if 2.0 * dmax > self.skin || dmax + wmax > self.skin {
                self.dirty = true;
            }
        }
        Ok(done)
    }

    // ------------------------------------------------------------------
    // Read-back
    // ------------------------------------------------------------------

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// Never true: a simulation has at least one particle.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Run parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// Material table.
    pub fn materials(&self) -> &MaterialTable {
        &self.mats
    }
    /// Positions (m).
    pub fn positions(&self) -> &[[f64; 2]] {
        &self.pos
    }
    /// Velocities at the last half step (m/s).
    pub fn velocities(&self) -> &[[f64; 2]] {
        &self.vel
    }
    /// Rotations (rad).
    pub fn rotations(&self) -> &[f64] {
        &self.rot
    }
    /// Angular velocities (rad/s).
    pub fn angular_velocities(&self) -> &[f64] {
        &self.omega
    }
    /// Resultant forces of the last step (N), body forces included.
    pub fn forces(&self) -> &[[f64; 2]] {
        &self.force
    }
    /// Resultant moments of the last step (N·m).
    pub fn moments(&self) -> &[f64] {
        &self.moment
    }
    /// Radii (m).
    pub fn radii(&self) -> &[f64] {
        &self.radius
    }
    /// Material ids.
    pub fn material_ids(&self) -> &[u8] {
        &self.mat
    }
    /// Fixed flags.
    pub fn fixed(&self) -> &[bool] {
        &self.fixed
    }
    /// Masses (kg, unscaled).
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }
    /// All candidate pairs with history (sorted by (i, j)).
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }
    /// This step's output of every pair (aligned with [`Simulation::pairs`]).
    pub fn pair_outputs(&self) -> &[PairOut] {
        &self.out
    }
    /// Walls with their measured forces.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }
    /// Wall contacts (candidates) with history.
    pub fn wall_contacts(&self) -> &[WallContact] {
        &self.wcs
    }
    /// The break log, in order.
    pub fn breaks(&self) -> &[BreakEvent] {
        &self.breaks
    }
    /// Neighbour-list rebuilds so far (a diagnostic of the skin).
    pub fn rebuild_count(&self) -> u64 {
        self.rebuilds
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Time step in use (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Stable time step (s), safety factor included.
    pub fn stable_dt(&self) -> f64 {
        self.stable_dt
    }
    /// Gap of pair `p` (m; negative when overlapping).
    pub fn pair_gap(&self, p: &Pair) -> f64 {
        let (i, j) = (p.i as usize, p.j as usize);
        dist(self.pos[i], self.pos[j]) - self.radius[i] - self.radius[j]
    }
    /// Pairs that carry force now: linear part active or bond intact.
    pub fn active_contacts(&self) -> usize {
        self.pairs.iter().filter(|p| p.bond == BOND_INTACT || p.lin_fn > 0.0).count()
    }
    /// Intact bonds.
    pub fn intact_bonds(&self) -> usize {
        self.pairs.iter().filter(|p| p.bond == BOND_INTACT).count()
    }
    /// Contacts per particle (active pairs and wall contacts touching it).
    pub fn coordination(&self) -> Vec<u32> {
        let mut c = vec![0u32; self.pos.len()];
        for p in &self.pairs {
            if p.bond == BOND_INTACT || p.lin_fn > 0.0 {
                c[p.i as usize] += 1;
                c[p.j as usize] += 1;
            }
        }
        for w in &self.wcs {
            if w.lin_fn > 0.0 {
                c[w.p as usize] += 1;
            }
        }
        c
    }
    /// Kinetic energy, translational plus rotational (J, unscaled masses).
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for k in 0..self.pos.len() {
            let m = self.mass[k];
            let r = self.radius[k];
            e += 0.5 * m * (self.vel[k][0].powi(2) + self.vel[k][1].powi(2)) + 0.25 * m * r * r * self.omega[k].powi(2);
        }
        e
    }
    /// FNV-1a hash of the bits of every position and rotation: equal
    /// checksums mean bit-identical states.
    pub fn state_checksum(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: f64| {
            for b in x.to_bits().to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for k in 0..self.pos.len() {
            eat(self.pos[k][0]);
            eat(self.pos[k][1]);
            eat(self.rot[k]);
        }
        h
    }
    /// Bytes held per particle by the state, contacts included.
    pub fn bytes_per_particle(&self) -> f64 {
        use std::mem::size_of;
        let n = self.pos.len();
        let per_particle = 5 * size_of::<[f64; 2]>() // pos, vel, force, ext_force, pos_ref
            + 7 * size_of::<f64>() // rot, omega, moment, radius, mass, inv_mass, inv_inertia
            + size_of::<f64>() // ext_moment
            + 2 // mat, fixed
            + 2 * size_of::<u32>(); // adj_off, wc_off
        let total = per_particle * n
            + self.pairs.capacity() * size_of::<Pair>()
            + self.out.capacity() * size_of::<PairOut>()
            + self.adj.capacity() * size_of::<u32>()
            + self.wcs.capacity() * size_of::<WallContact>();
        total as f64 / n as f64
    }
}

#[inline]
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
}

/// sign with sign(0) = 0 (SPEC 3: a particle at rest gets no damping force).
/// Branch-free: velocity signs are random and a branch would mispredict.
#[inline]
fn sign0(x: f64) -> f64 {
    f64::from(u8::from(x > 0.0)) - f64::from(u8::from(x < 0.0))
}

/// Disk–disk kernel: geometry, linear law, bond law; writes the pair's output.
#[inline]
fn pair_kernel(
    p: &mut Pair,
    o: &mut PairOut,
    geo: &GeoBlock,
    l: usize,
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    omega: &[f64],
    radius: &[f64],
    mat: &[u8],
    inv_mass: &[f64],
    mats: &MaterialTable,
    thick: f64,
    dt: f64,
) -> Option<BreakEvent> {
    let (i, j) = (p.i as usize, p.j as usize);
    let (ri, rj) = (radius[i], radius[j]);
    let (d, d2) = (geo.d[l], geo.d2[l]);
    let bonded = p.bond == BOND_INTACT;
    let rsum = ri + rj;
    if !bonded && d2 >= rsum * rsum {
        p.gref = 0.0;
        p.fs = 0.0;
        p.lin_fn = 0.0;
        *o = PairOut::default();
        return None;
    }
    let (dist, inv_d) = (geo.dist[l], geo.inv_d[l]);
    let n = [d[0] * inv_d, d[1] * inv_d];
    let t = [-n[1], n[0]];
    let g = dist - rsum;
    let ai = ri + 0.5 * g;
    let aj = rj + 0.5 * g;
    let dv = [vel[j][0] - vel[i][0], vel[j][1] - vel[i][1]];
    let kin =
        Kin { g, vn: dv[0] * n[0] + dv[1] * n[1], vs: dv[0] * t[0] + dv[1] * t[1] - (ai * omega[i] + aj * omega[j]) };
    let (mi, mj) = (mat[i], mat[j]);
    let props = mats.pair(mi, mj);
    let der = mats.pair_derived(mi, mj);
    let inv_l = geo.inv_l[l];
    let kn = linear_kn(props, ri, rj, thick, inv_l);
    let imsum = inv_mass[i] + inv_mass[j];
    let mc = if imsum > 0.0 && (props.damp_n > 0.0 || props.damp_s > 0.0) { 1.0 / imsum } else { 0.0 };
    let (lin_fn, mut fnt, mut fst) = linear_law(&mut p.gref, &mut p.fs, &kin, dt, kn, props, der, mc, bonded);
    p.lin_fn = lin_fn;
    let mut m = 0.0;
    let mut event = None;
    if bonded {
        if let Some(mode) = bond_law(p, &kin, omega[j] - omega[i], dt, props, der, ri, rj, thick, inv_l) {
            event = Some(BreakEvent {
                step: 0,
                time: 0.0,
                pos: [pos[i][0] + ai * n[0], pos[i][1] + ai * n[1]],
                mode,
                i: p.i,
                j: p.j,
                mat_i: mi,
                mat_j: mj,
            });
        } else {
            fnt -= p.bond_fn;
            fst += p.bond_fs;
            m = p.bond_m;
        }
    }
    o.f = [fnt * n[0] + fst * t[0], fnt * n[1] + fst * t[1]];
    o.ti = -ai * fst - m;
    o.tj = -aj * fst + m;
    event
}

/// True when `p` lies outside the box `[x_min, y_min, x_max, y_max]`.
#[inline]
fn outside(b: [f64; 4], p: [f64; 2]) -> bool {
    !(p[0] >= b[0] && p[0] <= b[2] && p[1] >= b[1] && p[1] <= b[3])
}

/// Pairs per block of [`GeoBlock`].
const GEO_BLOCK: usize = 16;

/// Geometry of a block of pairs: centre offset `d` (j − i), `|d|²`, `|d|`,
/// `1/|d|` and `1/(R_i + R_j)`, exactly as the kernel would compute them.
struct GeoBlock {
    d: [[f64; 2]; GEO_BLOCK],
    d2: [f64; GEO_BLOCK],
    dist: [f64; GEO_BLOCK],
    inv_d: [f64; GEO_BLOCK],
    rsum: [f64; GEO_BLOCK],
    inv_l: [f64; GEO_BLOCK],
}

impl Default for GeoBlock {
    fn default() -> Self {
        GeoBlock {
            d: [[0.0; 2]; GEO_BLOCK],
            d2: [1.0; GEO_BLOCK],
            dist: [1.0; GEO_BLOCK],
            inv_d: [1.0; GEO_BLOCK],
            rsum: [1.0; GEO_BLOCK],
            inv_l: [1.0; GEO_BLOCK],
        }
    }
}

impl GeoBlock {
    /// Loads the block's pairs (at most [`GEO_BLOCK`]); lanes past the end
    /// keep earlier values, computed on but never read.
    #[inline]
    fn fill(&mut self, pairs: &[Pair], pos: &[[f64; 2]], radius: &[f64]) {
        for (l, p) in pairs.iter().enumerate() {
            let (i, j) = (p.i as usize, p.j as usize);
            let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
            self.d[l] = d;
            self.d2[l] = d[0] * d[0] + d[1] * d[1];
            self.rsum[l] = radius[i] + radius[j];
        }
        for l in 0..GEO_BLOCK {
            self.dist[l] = self.d2[l].sqrt();
            self.inv_d[l] = 1.0 / self.dist[l];
            self.inv_l[l] = 1.0 / self.rsum[l];
        }
    }
}

/// True when any output of a pair is infinite or NaN (exponent bits all set).
#[inline]
fn non_finite(o: &PairOut) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    let e = |x: f64| x.to_bits() & EXP == EXP;
    e(o.f[0]) | e(o.f[1]) | e(o.ti) | e(o.tj)
}

/// Wall–disk kernel (wall = body i, disk = body j, no bond).
#[inline]
fn wall_kernel(
    c: &mut WallContact,
    wall: &Wall,
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    omega: &[f64],
    radius: &[f64],
    mat: &[u8],
    inv_mass: &[f64],
    mats: &MaterialTable,
    thick: f64,
    dt: f64,
) {
    let k = c.p as usize;
    let r = radius[k];
    let (cp, dist) = wall.closest(pos[k]);
    let g = dist - r;
    if g >= 0.0 || dist == 0.0 {
        c.gref = 0.0;
        c.fs = 0.0;
        c.lin_fn = 0.0;
        c.f = [0.0; 2];
        c.t = 0.0;
        return;
    }
    let n = [(pos[k][0] - cp[0]) / dist, (pos[k][1] - cp[1]) / dist];
    let t = [-n[1], n[0]];
    let aj = r + 0.5 * g;
    let dv = [vel[k][0] - wall.vel[0], vel[k][1] - wall.vel[1]];
    let kin = Kin { g, vn: dv[0] * n[0] + dv[1] * n[1], vs: dv[0] * t[0] + dv[1] * t[1] - aj * omega[k] };
    let mut props = *mats.pair(mat[k], mat[k]);
    props.fric = match wall.stribeck {
        // Stribeck (paper Eq. 12): μ = μ_d + (μ_s − μ_d)·exp(−(|Δv|/V_r)²).
        Some([mu_s, mu_d, v_r]) => mu_d + (mu_s - mu_d) * (-(kin.vs / v_r).powi(2)).exp(),
        None => wall.fric,
    };
    let kn = 2.0 * thick * props.emod;
    let mc = if inv_mass[k] > 0.0 { 1.0 / inv_mass[k] } else { 0.0 };
    let der = *mats.pair_derived(mat[k], mat[k]);
    let (lin_fn, fnt, fst) = linear_law(&mut c.gref, &mut c.fs, &kin, dt, kn, &props, &der, mc, false);
    c.lin_fn = lin_fn;
    c.f = [fnt * n[0] + fst * t[0], fnt * n[1] + fst * t[1]];
    c.t = -aj * fst;
}

/// Advances a rigid body by one step (serial phase, thread 0): sums the
/// forces of the disks on its faces, applies the weight on bit and the impact
/// load, integrates (drive chain exactly, the rest by the same central
/// differences as the disks) and sets its faces' velocity to the step's mean
/// velocity, so that the faces move by exactly the body's displacement.
fn step_body(b: &mut Body, walls: &mut [Wall], time: f64, dt: f64) {
    let mut f = [0.0; 2];
    for &w in &b.walls {
        f[0] += walls[w].force[0];
        f[1] += walls[w].force[1];
    }
    b.contact_force = f;
    let mut d = [b.vel[0] * dt, b.vel[1] * dt];
    if b.motion == BodyMotion::Dynamic {
        let (fx_imp, f_down) = b.impact.at(time);
        b.vel[1] += (f[1] - f_down) / b.mass * dt;
        d[1] = b.vel[1] * dt;
        match &mut b.drive {
            Some(dr) => {
                let x0 = dr.x_c();
                dr.step(f[0] + fx_imp);
                d[0] = dr.x_c() - x0;
                b.vel[0] = dr.v_c();
            }
            None => {
                b.vel[0] += (f[0] + fx_imp) / b.mass * dt;
                d[0] = b.vel[0] * dt;
            }
        }
    }
    b.disp[0] += d[0];
    b.disp[1] += d[1];
    for &w in &b.walls {
        walls[w].vel = [d[0] / dt, d[1] / dt];
    }
}

/// Mode of a break, as a small integer for arrays (0 tension, 1 shear).
pub fn break_mode_code(m: BreakMode) -> u8 {
    match m {
        BreakMode::Tension => 0,
        BreakMode::Shear => 1,
    }
}

impl Simulation {
    /// Average stress tensor of the contact forces over a region of `area`
    /// (m², in the plane): `σ = −Σ f ⊗ l / (area·t)`, tension positive,
    /// returned as `[σ_xx, σ_xy, σ_yy]` (Pa). `l` is the branch vector from i
    /// to j (walls: from the contact point to the centre).
    pub fn average_stress(&self, area: f64) -> [f64; 3] {
        let mut s = [0.0; 3];
        for (p, o) in self.pairs.iter().zip(&self.out) {
            let (i, j) = (p.i as usize, p.j as usize);
            let l = [self.pos[j][0] - self.pos[i][0], self.pos[j][1] - self.pos[i][1]];
            s[0] += o.f[0] * l[0];
            s[1] += 0.5 * (o.f[0] * l[1] + o.f[1] * l[0]);
            s[2] += o.f[1] * l[1];
        }
        for c in &self.wcs {
            let (cp, _) = self.walls[c.w as usize].closest(self.pos[c.p as usize]);
            let l = [self.pos[c.p as usize][0] - cp[0], self.pos[c.p as usize][1] - cp[1]];
            s[0] += c.f[0] * l[0];
            s[1] += 0.5 * (c.f[0] * l[1] + c.f[1] * l[0]);
            s[2] += c.f[1] * l[1];
        }
        let v = area * self.params.thickness;
        [-s[0] / v, -s[1] / v, -s[2] / v]
    }

    /// Mean pressure of the contact forces (Pa, compression positive).
    pub fn mean_pressure(&self, area: f64) -> f64 {
        let s = self.average_stress(area);
        -(s[0] + s[2]) / 2.0
    }
}
