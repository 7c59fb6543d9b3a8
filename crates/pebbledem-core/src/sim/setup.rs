//! Building a run: walls, rigid bodies and their loads, particle flags and
//! loads, materials, bonds, time step and threads. Every setter validates its
//! input before it changes anything.

use super::params::{check_threads, Sleep};
use super::{dist, Simulation};
use crate::body::{Body, BodyMotion};
use crate::contact::friction::Stribeck;
use crate::contact::{Pair, PairKernel, BOND_INTACT};
use crate::drive::{Axial, AxialParams, Drive, DriveParams, Impact};
use crate::error::{check_finite, check_non_negative, check_positive, Error, Result};
use crate::material::MaterialTable;
use crate::schema;
use crate::wall::{nearest_feature, Anchor, Servo, Wall};

impl Simulation {
    // ------------------------------------------------------------------

    /// Adds a wall segment; returns its index.
    pub fn add_wall(&mut self, a: [f64; 2], b: [f64; 2], vel: [f64; 2], fric: f64) -> Result<usize> {
        let k = self.boundary.walls.len();
        for (name, v) in
            [("a[0]", a[0]), ("a[1]", a[1]), ("b[0]", b[0]), ("b[1]", b[1]), ("vel[0]", vel[0]), ("vel[1]", vel[1])]
        {
            check_finite(format!("walls[{k}].{name}"), v)?;
        }
        check_non_negative(format!("walls[{k}].fric"), fric)?;
        let w = Wall { a, b, vel, fric, force: [0.0; 2], stribeck: None, damp_n: None };
        if !(w.length() > 0.0) {
            return Err(Error::input(
                format!("walls[{k}].length"),
                w.length(),
                "a segment of non-zero length (a != b)",
            ));
        }
        if self.boundary.walls.len() >= 255 {
            return Err(Error::input("walls", self.boundary.walls.len() + 1, "at most 255 walls"));
        }
        self.boundary.walls.push(w);
        self.boundary.wall_ref.push(a);
        self.clock.setup_changed();
        Ok(k)
    }

    /// Adds a translation-only rigid body whose faces are the closed polygon
    /// `vertices` (m, counter-clockwise), each face a wall with friction
    /// `fric` (or a Stribeck law, [`Simulation::set_body_stribeck`]); returns its index.
    pub fn add_body(
        &mut self,
        vertices: &[[f64; 2]],
        mass: f64,
        vel: [f64; 2],
        fric: f64,
        motion: BodyMotion,
    ) -> Result<usize> {
        self.add_body_parts(&[vertices], mass, vel, fric, motion)
    }

    /// Adds one translation-only rigid body made of several closed polygons
    /// (`parts`, each as in [`Simulation::add_body`]): the cutters of one
    /// bit, held rigidly together, so that the forces on all of them drive
    /// one body (its drive chain and axial stage) and the body's motion moves
    /// all of them. The walls of part `p` follow those of part `p − 1`.
    pub fn add_body_parts(
        &mut self,
        parts: &[&[[f64; 2]]],
        mass: f64,
        vel: [f64; 2],
        fric: f64,
        motion: BodyMotion,
    ) -> Result<usize> {
        if parts.is_empty() {
            return Err(Error::input("body.parts", 0, "at least one polygon"));
        }
        if let Some(v) = parts.iter().find(|v| v.len() < 3) {
            return Err(Error::input("body.vertices", v.len(), "at least 3 vertices (a closed polygon)"));
        }
        check_positive("body.mass", mass)?;
        let first = self.boundary.walls.len();
        let mut added = Vec::new();
        let counts = parts.iter().map(|v| v.len()).collect();
        for vertices in parts {
            let n = vertices.len();
            for k in 0..n {
                match self.add_wall(vertices[k], vertices[(k + 1) % n], vel, fric) {
                    Ok(w) => added.push(w),
                    Err(e) => {
                        self.boundary.walls.truncate(first);
                        self.boundary.wall_ref.truncate(first);
                        return Err(e);
                    }
                }
            }
        }
        self.boundary.bodies.push(Body::of_parts(added, counts, mass, vel, motion));
        Ok(self.boundary.bodies.len() - 1)
    }

    /// Sets the impact load and weight on bit of body `b`.
    pub fn set_body_impact(&mut self, b: usize, impact: Impact) -> Result<()> {
        self.check_body(b)?;
        schema::Q_H.check(impact.q_h)?;
        schema::Q_V.check(impact.q_v)?;
        schema::FREQ.check(impact.freq)?;
        schema::F_WOB.check(impact.f_wob)?;
        if impact.freq > 0.0 && impact.freq * self.clock.dt > 0.05 {
            return Err(Error::input(
                "impact.freq",
                impact.freq,
                format!(
                    "at most {:.4e} Hz: the time step {:.3e} s must resolve it with 20 steps a period",
                    0.05 / self.clock.dt,
                    self.clock.dt
                ),
            ));
        }
        self.boundary.bodies[b].impact = impact;
        Ok(())
    }

    /// Attaches the horizontal drive chain to body `b`; the chain pulls the
    /// body's own mass.
    pub fn set_body_drive(&mut self, b: usize, params: DriveParams) -> Result<()> {
        self.check_body(b)?;
        let mut d = Drive::new(params, self.boundary.bodies[b].mass, self.clock.dt)?;
        d.z[3] = self.boundary.bodies[b].vel[0];
        d.z[1] = self.boundary.bodies[b].vel[0];
        self.boundary.bodies[b].drive = Some(d);
        Ok(())
    }

    /// Puts body `b` (dynamic) on an axial drill-string stage
    /// ([`crate::drive::Axial`]): its vertical motion then follows the
    /// stage, integrated exactly, with the body's own mass as the cutter's
    /// (not `vertical_mass`), and the weight on bit of its impact load is
    /// no longer applied to it directly (the stage's hook carries the load;
    /// the impact's extra vertical force still acts, between the stage's mass
    /// and the body). Starts with the stage at the body's vertical velocity
    /// and every spring unstretched.
    pub fn set_body_axial(&mut self, b: usize, params: AxialParams) -> Result<()> {
        self.check_body(b)?;
        let body = &self.boundary.bodies[b];
        if body.motion != BodyMotion::Dynamic {
            return Err(Error::input("body.axial", "a kinematic body", "a dynamic body"));
        }
        let mut a = Axial::new(params, body.mass, self.clock.dt)?;
        a.chain.z[1] = -body.vel[1];
        a.chain.z[3] = -body.vel[1];
        self.boundary.bodies[b].axial = Some(a);
        Ok(())
    }

    /// Sets the Stribeck friction law of every face of body `b`.
    pub fn set_body_stribeck(&mut self, b: usize, law: Stribeck) -> Result<()> {
        self.check_body(b)?;
        schema::MU_S.check(law.mu_s)?;
        schema::MU_D.check(law.mu_d)?;
        schema::V_R.check(law.v_r)?;
        for &w in &self.boundary.bodies[b].walls {
            self.boundary.walls[w].stribeck = Some(law);
        }
        Ok(())
    }

    /// Sets the vertical inertia of body `b` (kg): the mass its vertical
    /// motion answers with (a cutter rides on a bit and a drill string, so
    /// this may differ from the mass the drive chain pulls). Default: the
    /// body's mass.
    pub fn set_body_vertical_mass(&mut self, b: usize, mass_v: f64) -> Result<()> {
        self.check_body(b)?;
        check_positive("body.vertical_mass", mass_v)?;
        self.boundary.bodies[b].mass_v = mass_v;
        Ok(())
    }

    /// Sets the normal dashpot of body `b`'s contacts: critical-damping ratio
    /// β_n in [0, 1) (`F^d = −2β_n·sqrt(m·k_n)·δ̇_n`, m the disk's mass),
    /// in place of the disk material's.
    pub fn set_body_contact_damping(&mut self, b: usize, damp_n: f64) -> Result<()> {
        self.check_body(b)?;
        schema::CONTACT_DAMPING.check(damp_n)?;
        for &w in &self.boundary.bodies[b].walls {
            self.boundary.walls[w].damp_n = Some(damp_n);
        }
        // The system step depends on the dashpots: chosen again.
        self.clock.fixed = false;
        Ok(())
    }

    /// Sets the velocity of body `b` (kinematic bodies keep it).
    pub fn set_body_velocity(&mut self, b: usize, vel: [f64; 2]) -> Result<()> {
        self.check_body(b)?;
        check_finite("vel[0]", vel[0])?;
        check_finite("vel[1]", vel[1])?;
        self.boundary.bodies[b].vel = vel;
        for &w in &self.boundary.bodies[b].walls {
            self.boundary.walls[w].vel = vel;
        }
        Ok(())
    }

    /// Removes every wall (e.g. the packing vessel).
    pub fn clear_walls(&mut self) {
        self.boundary.bodies.clear();
        self.boundary.walls.clear();
        self.boundary.wall_ref.clear();
        self.boundary.wcs.clear();
        self.boundary.servos.clear();
        self.clock.setup_changed();
    }

    /// Puts plain wall `w` under a stress servo (see [`Servo`]): every step
    /// its velocity becomes `v·dir`, `v = gain·e + I`, `I ← I + rate·gain·e`,
    /// `e = F·dir − target` with `F` the disks' force on the wall. `dir` is
    /// normalised; `target` (N) ≥ 0, `gain` > 0 (m/s per N), `rate` in
    /// [0, 1]. Replaces the wall's servo if it has one; the integral starts
    /// from the wall's current speed along `dir`.
    pub fn set_wall_servo(&mut self, w: usize, dir: [f64; 2], target: f64, gain: f64, rate: f64) -> Result<()> {
        if w >= self.boundary.walls.len() {
            return Err(Error::input("wall", w, format!("a wall index < {}", self.boundary.walls.len())));
        }
        if self.boundary.bodies.iter().any(|b| b.walls.contains(&w)) {
            return Err(Error::input("wall", w, "a plain wall (this one is a face of a rigid body)"));
        }
        check_finite("dir[0]", dir[0])?;
        check_finite("dir[1]", dir[1])?;
        let len = dir[0].hypot(dir[1]);
        if !(len > 0.0) {
            return Err(Error::input("dir", format!("({}, {})", dir[0], dir[1]), "a non-zero direction"));
        }
        check_finite("target", target)?;
        if target < 0.0 {
            return Err(Error::input("target", target, "a force >= 0 (N)"));
        }
        check_positive("gain", gain)?;
        if !(0.0..=1.0).contains(&rate) {
            return Err(Error::input("rate", rate, "a number in [0, 1]"));
        }
        let dir = [dir[0] / len, dir[1] / len];
        let vel = self.boundary.walls[w].vel;
        let sv = Servo {
            wall: w,
            dir,
            target,
            gain,
            rate,
            integral: vel[0] * dir[0] + vel[1] * dir[1],
            sum: 0.0,
            samples: 0,
        };
        match self.boundary.servos.iter_mut().find(|s| s.wall == w) {
            Some(old) => *old = Servo { integral: old.integral, ..sv },
            None => self.boundary.servos.push(sv),
        }
        Ok(())
    }

    /// Changes the target force (N) of wall `w`'s servo, its state kept.
    pub fn set_wall_servo_target(&mut self, w: usize, target: f64) -> Result<()> {
        check_finite("target", target)?;
        if target < 0.0 {
            return Err(Error::input("target", target, "a force >= 0 (N)"));
        }
        let sv = self.boundary.servos.iter_mut().find(|s| s.wall == w);
        match sv {
            Some(sv) => {
                sv.target = target;
                Ok(())
            }
            None => Err(Error::input("wall", w, "a wall under a servo")),
        }
    }

    /// Takes wall `w` off its servo (the wall keeps its last velocity).
    pub fn clear_wall_servo(&mut self, w: usize) {
        self.boundary.servos.retain(|s| s.wall != w);
    }

    /// Wall `w`'s servo: (mean of `F·dir` since the last call (N), steps
    /// averaged, its integral term (m/s)); the mean is reset.
    pub fn take_wall_servo_mean(&mut self, w: usize) -> Result<(f64, u64, f64)> {
        match self.boundary.servos.iter_mut().find(|s| s.wall == w) {
            Some(sv) => {
                let n = sv.samples;
                let mean = if n > 0 { sv.sum / n as f64 } else { f64::NAN };
                sv.sum = 0.0;
                sv.samples = 0;
                Ok((mean, n, sv.integral))
            }
            None => Err(Error::input("wall", w, "a wall under a servo")),
        }
    }

    /// Sets the velocity of wall `w` (m/s).
    pub fn set_wall_velocity(&mut self, w: usize, vel: [f64; 2]) -> Result<()> {
        if w >= self.boundary.walls.len() {
            return Err(Error::input("wall", w, format!("a wall index < {}", self.boundary.walls.len())));
        }
        check_finite("vel[0]", vel[0])?;
        check_finite("vel[1]", vel[1])?;
        self.boundary.walls[w].vel = vel;
        Ok(())
    }

    /// Fixes (all degrees of freedom held at their current velocity, zero by
    /// default) or frees particle `k`.
    pub fn set_fixed(&mut self, k: usize, fixed: bool) -> Result<()> {
        self.check_index("fixed", k)?;
        self.check_not_removed("fixed", k, fixed)?;
        self.particles.fixed[k] = fixed;
        self.update_masses();
        self.clock.fixed = false;
        Ok(())
    }

    /// A particle that left the domain cannot be freed again.
    fn check_not_removed(&self, field: &str, k: usize, fixed: bool) -> Result<()> {
        if !fixed && self.domain.removed[k] {
            return Err(Error::input(
                field,
                k,
                "a particle still in the run (this one left the domain and was removed)",
            ));
        }
        Ok(())
    }

    /// Replaces the anchors (springs and dashpots holding disks to places:
    /// [`Anchor`]; an empty list removes them). Each is checked first: a disk
    /// in range and still in the run, one anchor a disk, finite `x0`, finite
    /// `k`, `c` ≥ 0, and with the step in use (when one has been chosen)
    /// `c·Δt/m` ≤ 0.5 and `k·Δt²/m` ≤ 0.25 along each axis, `m` the disk's
    /// (scaled) mass: the anchor must not bound the step, as the critical-step
    /// estimates leave it out. The run checks the same at its step (naming
    /// the row of [`Simulation::anchors`], sorted by disk).
    pub fn set_anchors(&mut self, anchors: &[Anchor]) -> Result<()> {
        let n = self.particles.len();
        for (q, a) in anchors.iter().enumerate() {
            let k = a.p as usize;
            if k >= n {
                return Err(Error::input(format!("anchors[{q}].p"), k, format!("a particle index < {n}")));
            }
            self.check_not_removed(&format!("anchors[{q}].p"), k, false)?;
            for ax in 0..2 {
                check_finite(format!("anchors[{q}].x0"), a.x0[ax])?;
                check_non_negative(format!("anchors[{q}].k"), a.k[ax])?;
                check_non_negative(format!("anchors[{q}].c"), a.c[ax])?;
            }
        }
        let dt = self.clock.dt;
        if dt.is_finite() && dt > 0.0 {
            check_anchors(anchors, &self.particles.inv_mass, dt)?;
        }
        let mut sorted = anchors.to_vec();
        sorted.sort_by_key(|a| a.p);
        if let Some(w) = sorted.windows(2).find(|w| w[0].p == w[1].p) {
            return Err(Error::input("anchors.p", w[0].p, "one anchor a particle (this one is anchored twice)"));
        }
        self.boundary.anchors = sorted;
        Ok(())
    }

    /// Fixes or frees every particle of `indices`; all are checked first.
    pub fn set_fixed_many(&mut self, indices: &[usize], fixed: bool) -> Result<()> {
        for (k, &i) in indices.iter().enumerate() {
            self.check_index(&format!("indices[{k}]"), i)?;
            self.check_not_removed(&format!("indices[{k}]"), i, fixed)?;
        }
        for &i in indices {
            self.particles.fixed[i] = fixed;
        }
        self.update_masses();
        self.clock.fixed = false;
        Ok(())
    }

    /// Sets the applied forces (N) and moments (N·m) of all particles; every
    /// value is checked before any is set.
    pub fn set_external_loads(&mut self, f: &[[f64; 2]], m: &[f64]) -> Result<()> {
        self.check_vectors_and_scalars(("forces/moments", "forces", "moments"), f, m)?;
        self.particles.ext_force.copy_from_slice(f);
        self.particles.ext_moment.copy_from_slice(m);
        Ok(())
    }

    /// One finite 2-vector and one finite scalar per particle, or an error
    /// naming the array (`names`: the pair's label, the vectors', the scalars').
    fn check_vectors_and_scalars(&self, names: (&str, &str, &str), v: &[[f64; 2]], s: &[f64]) -> Result<()> {
        let n = self.particles.len();
        if v.len() != n || s.len() != n {
            return Err(Error::input(names.0, format!("lengths {}/{}", v.len(), s.len()), format!("length {n}")));
        }
        for k in 0..n {
            check_finite(format!("{}[{k}][0]", names.1), v[k][0])?;
            check_finite(format!("{}[{k}][1]", names.1), v[k][1])?;
            check_finite(format!("{}[{k}]", names.2), s[k])?;
        }
        Ok(())
    }

    /// Sets the material id of every particle; all are checked first.
    pub fn set_material_ids(&mut self, ids: &[u8]) -> Result<()> {
        let n = self.particles.len();
        if ids.len() != n {
            return Err(Error::input("material_ids", format!("length {}", ids.len()), format!("length {n}")));
        }
        for (k, &m) in ids.iter().enumerate() {
            if m as usize >= self.mats.len() {
                return Err(Error::input(format!("material_ids[{k}]"), m, format!("an id < {}", self.mats.len())));
            }
        }
        self.particles.mat.copy_from_slice(ids);
        self.update_masses();
        self.clock.setup_changed();
        Ok(())
    }

    /// Sets velocities (m/s) and angular velocities (rad/s) of all particles.
    pub fn set_velocities(&mut self, vel: &[[f64; 2]], omega: &[f64]) -> Result<()> {
        self.check_vectors_and_scalars(("velocities", "velocities", "angular_velocities"), vel, omega)?;
        self.outside_energy(|s| {
            s.particles.vel.copy_from_slice(vel);
            s.particles.omega.copy_from_slice(omega);
        });
        Ok(())
    }

    /// Sets the applied (external) force (N) and moment (N·m) on particle `k`.
    pub fn set_external_load(&mut self, k: usize, f: [f64; 2], m: f64) -> Result<()> {
        self.check_index("external_load", k)?;
        check_finite("force[0]", f[0])?;
        check_finite("force[1]", f[1])?;
        check_finite("moment", m)?;
        self.particles.ext_force[k] = f;
        self.particles.ext_moment[k] = m;
        Ok(())
    }

    /// Replaces positions (m), e.g. after a geometric relaxation.
    pub fn set_positions(&mut self, pos: &[[f64; 2]]) -> Result<()> {
        if pos.len() != self.particles.pos.len() {
            return Err(Error::input(
                "positions",
                format!("length {}", pos.len()),
                format!("length {}", self.particles.pos.len()),
            ));
        }
        for (k, p) in pos.iter().enumerate() {
            check_finite(format!("positions[{k}][0]"), p[0])?;
            check_finite(format!("positions[{k}][1]"), p[1])?;
        }
        self.particles.pos.copy_from_slice(pos);
        self.clock.setup_changed();
        Ok(())
    }

    /// Replaces radii (m), e.g. for radius expansion; masses follow.
    pub fn set_radii(&mut self, radius: &[f64]) -> Result<()> {
        if radius.len() != self.particles.pos.len() {
            return Err(Error::input(
                "radii",
                format!("length {}", radius.len()),
                format!("length {}", self.particles.pos.len()),
            ));
        }
        for (k, &r) in radius.iter().enumerate() {
            check_positive(format!("radii[{k}]"), r)?;
        }
        self.particles.radius.copy_from_slice(radius);
        self.update_masses();
        self.clock.setup_changed();
        Ok(())
    }

    /// Replaces the material table (same number of materials or more).
    pub fn set_materials(&mut self, mats: MaterialTable) -> Result<()> {
        if let Some(&m) = self.particles.mat.iter().max() {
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
        self.clock.setup_changed();
        Ok(())
    }

    /// Sets the material id of particle `k`.
    pub fn set_material(&mut self, k: usize, m: u8) -> Result<()> {
        self.check_index("material", k)?;
        if m as usize >= self.mats.len() {
            return Err(Error::input("material_id", m, format!("an id < {}", self.mats.len())));
        }
        self.particles.mat[k] = m;
        self.update_masses();
        self.clock.setup_changed();
        Ok(())
    }

    /// Chooses the critical step the automatic step follows: the whole
    /// assembly's (`true`, Lanczos) or the per-disk bound (`false`); a set-up
    /// change (the step is chosen again at the next step).
    pub fn set_system_step(&mut self, on: bool) {
        self.params.system_step = on;
        self.clock.fixed = false;
    }

    /// Turns sleeping of quiet disks on (`Some`, validated) or off
    /// (`None`, the default: every disk integrated at every step); see
    /// [`Sleep`]. Takes effect at the next step (a
    /// segment of steps starts by evaluating every pair).
    pub fn set_sleep(&mut self, sleep: Option<Sleep>) -> Result<()> {
        if let Some(s) = &sleep {
            s.validate()?;
        }
        self.params.sleep = sleep;
        Ok(())
    }

    /// Changes the local damping coefficient α ([`schema::LOCAL_DAMPING`]: [0, 1)).
    pub fn set_local_damping(&mut self, alpha: f64) -> Result<()> {
        schema::LOCAL_DAMPING.check(alpha)?;
        self.params.local_damping = alpha;
        Ok(())
    }

    /// Changes the number of worker threads (results do not depend on it).
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        check_threads(threads)?;
        self.params.threads = threads;
        Ok(())
    }

    /// Sets the build of the pair kernel (refused when this CPU cannot run
    /// it). Every build gives the same bits: this only changes the speed.
    pub fn set_pair_kernel(&mut self, kernel: PairKernel) -> Result<()> {
        self.kernel = kernel.check()?;
        Ok(())
    }

    /// The build of the pair kernel the steps run.
    pub fn pair_kernel(&self) -> PairKernel {
        self.kernel
    }

    /// Sets or clears the user time step (s); refused when above the stable one.
    pub fn set_dt(&mut self, dt: Option<f64>) -> Result<()> {
        if let Some(d) = dt {
            schema::DT.check(d)?;
        }
        let old = self.params.dt;
        self.params.dt = dt;
        self.clock.fixed = false;
        if let Err(e) = self.rebuild() {
            self.params.dt = old;
            self.rebuild()?;
            return Err(e);
        }
        Ok(())
    }

    /// Sets the seed of the bonds' strength draws: the bonds made from now
    /// on (by [`Simulation::install_bonds`], [`Simulation::bond_pairs`]) get
    /// their pair's factors under it, when their materials have a spread
    /// (`pb_ten_cv`, `pb_coh_cv`). Default 0.
    pub fn set_bond_seed(&mut self, seed: u64) {
        self.contacts.bond_seed = seed;
    }

    /// The seed of the bonds' strength draws ([`Simulation::set_bond_seed`]).
    pub fn bond_seed(&self) -> u64 {
        self.contacts.bond_seed
    }

    /// Installs parallel bonds on every pair whose gap is at most `gap` (m)
    /// and that is not bonded yet; returns how many were installed.
    pub fn install_bonds(&mut self, gap: f64) -> Result<usize> {
        check_non_negative("gap", gap)?;
        self.clock.fixed = false;
        if gap > self.clock.skin {
            self.rebuild_with(gap)?;
        } else {
            self.rebuild()?;
        }
        let mut count = 0;
        for p in &mut self.contacts.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let g = dist(self.particles.pos[i], self.particles.pos[j])
                - self.particles.radius[i]
                - self.particles.radius[j];
            let props = self.mats.pair(self.particles.mat[i], self.particles.mat[j]);
            if g <= gap && p.bond != BOND_INTACT && props.pb_emod > 0.0 {
                *p = Pair { gref: p.gref, fs: p.fs, ..Pair::new(p.i, p.j) };
                p.bond = BOND_INTACT;
                p.strength = drawn_codes(props, self.contacts.bond_seed, p.key());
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
        self.clock.fixed = false;
        self.rebuild()?;
        let mut keys: Vec<u64> = pairs.iter().map(|&(a, b)| ((a.min(b) as u64) << 32) | a.max(b) as u64).collect();
        keys.sort_unstable();
        keys.dedup();
        let mut count = 0;
        for key in keys {
            let Ok(k) = self.contacts.pairs.binary_search_by_key(&key, |p| p.key()) else {
                let (a, b) = ((key >> 32) as usize, (key & 0xffff_ffff) as usize);
                return Err(Error::input(
                    "pairs",
                    format!("({a}, {b})"),
                    "pairs within R_a + R_b + skin of each other (bond only near neighbours)",
                ));
            };
            let p = &mut self.contacts.pairs[k];
            if p.bond != BOND_INTACT {
                let props = self.mats.pair(self.particles.mat[p.i as usize], self.particles.mat[p.j as usize]);
                *p = Pair { gref: p.gref, fs: p.fs, ..Pair::new(p.i, p.j) };
                p.bond = BOND_INTACT;
                p.strength = drawn_codes(props, self.contacts.bond_seed, p.key());
                count += 1;
            }
        }
        self.rebuild()?;
        Ok(count)
    }

    /// Resets contact forces so the current overlaps carry no force (the
    /// packing's genesis state): `gref = min(g, 0)`, normal, shear and bond
    /// forces zeroed.
    pub fn reset_contact_forces(&mut self) {
        self.outside_energy(Simulation::reset_contact_forces_now);
    }

    fn reset_contact_forces_now(&mut self) {
        for p in &mut self.contacts.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let g = dist(self.particles.pos[i], self.particles.pos[j])
                - self.particles.radius[i]
                - self.particles.radius[j];
            p.gref = g.min(0.0);
            p.fs = 0.0;
            p.lin_fn = 0.0;
            p.bond_fn = 0.0;
            p.bond_fs = 0.0;
            p.bond_m = 0.0;
        }
        for c in &mut self.boundary.wcs {
            // (`Boundary::faces` by hand: `wcs` is borrowed mutably here)
            let (a, n) = self.boundary.spans[c.w as usize];
            let (_, d) =
                nearest_feature(&self.boundary.walls[a as usize..(a + n) as usize], self.particles.pos[c.p as usize]);
            c.gref = (d - self.particles.radius[c.p as usize]).min(0.0);
            c.fs = 0.0;
            c.lin_fn = 0.0;
        }
    }

    /// Zeroes all velocities and angular velocities.
    pub fn zero_velocities(&mut self) {
        self.outside_energy(|s| {
            s.particles.vel.iter_mut().for_each(|v| *v = [0.0; 2]);
            s.particles.omega.iter_mut().for_each(|w| *w = 0.0);
        });
    }
}

/// Refuses an anchor whose dashpot or spring would bound the step `dt`:
/// `c·Δt/m` ≤ 0.5 and `k·Δt²/m` ≤ 0.25 along each axis (`inv_mass` the
/// particles' inverse scaled masses; a fixed disk's anchor does nothing).
pub(crate) fn check_anchors(anchors: &[Anchor], inv_mass: &[f64], dt: f64) -> Result<()> {
    for (q, a) in anchors.iter().enumerate() {
        let im = inv_mass[a.p as usize];
        for ax in 0..2 {
            if !(a.c[ax] * dt * im <= 0.5) {
                return Err(Error::input(
                    format!("anchors[{q}].c"),
                    a.c[ax],
                    format!("at most 0.5·m/Δt = {:.6e} N·s/m for particle {} at Δt = {dt:e} s", 0.5 / (dt * im), a.p),
                ));
            }
            if !(a.k[ax] * dt * dt * im <= 0.25) {
                return Err(Error::input(
                    format!("anchors[{q}].k"),
                    a.k[ax],
                    format!(
                        "at most 0.25·m/Δt² = {:.6e} N/m for particle {} at Δt = {dt:e} s",
                        0.25 / (dt * dt * im),
                        a.p
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The strength codes of a bond made now on the pair `key` with the pair
/// parameters `props`: drawn under `seed` when they have a spread, 1 and 1
/// otherwise.
fn drawn_codes(props: &crate::material::ContactProps, seed: u64, key: u64) -> [u8; 3] {
    if props.has_spread() {
        crate::contact::draw_strength(seed, key, props.pb_ten_cv, props.pb_coh_cv)
    } else {
        Pair::UNIT_STRENGTH
    }
}
