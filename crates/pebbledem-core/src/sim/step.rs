//! The time-stepping loop: a segment of steps between two neighbour-list
//! rebuilds runs inside one `std::thread::scope`, its passes separated by
//! barriers (see the module doc of [`crate::sim`]).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use super::{dist, Simulation};
use crate::contact::disk_disk::{non_finite, pair_kernel, GeoBlock, KernelCtx, GEO_BLOCK};
use crate::contact::disk_wall::wall_kernel;
use crate::contact::BreakEvent;
use crate::error::{Error, Result};
use crate::team::{chunk, Shared, SpinBarrier};

/// Particle count below which extra threads are not worth their barriers.
pub const MIN_PARTICLES_PER_THREAD: usize = 512;

/// sign with sign(0) = 0 (SPEC 3: a particle at rest gets no damping force).
/// Branch-free: velocity signs are random and a branch would mispredict.
#[inline]
fn sign0(x: f64) -> f64 {
    f64::from(u8::from(x > 0.0)) - f64::from(u8::from(x < 0.0))
}

/// The error of a non-finite force or moment: `code` is `particle << 2 |
/// (1 for a moment)`, `overflow` says it appeared in the sum of finite
/// contact forces (the motion pass) rather than in a contact (the pair pass).
fn non_finite_error(step: u64, code: u64, overflow: bool) -> Error {
    let quantity = match (code & 3 == 0, overflow) {
        (true, false) => "force",
        (false, false) => "moment",
        (true, true) => "force (overflow of the sum)",
        (false, true) => "moment (overflow of the sum)",
    };
    Error::NonFinite { step, particle: (code >> 2) as usize, quantity }
}

impl Simulation {
    // ------------------------------------------------------------------

    /// Settles a set-up change now rather than at the next step: rebuilds
    /// a stale neighbour list, else chooses the step again (what
    /// [`Simulation::run`] does first). Afterwards [`Simulation::dt`] is
    /// the step the next step takes; settling twice changes nothing.
    pub fn settle(&mut self) -> Result<()> {
        if self.clock.dirty {
            self.rebuild()
        } else if !self.clock.fixed {
            self.choose_step()
        } else {
            Ok(())
        }
    }

    /// Advances `nsteps` steps.
    pub fn run(&mut self, nsteps: u64) -> Result<()> {
        let mut left = nsteps;
        while left > 0 {
            // A set-up change is settled before the first step: a rebuild
            // when the neighbour list is stale, else the step chosen again
            // (no rebuild: the list and its refresh points stay as they were).
            self.settle()?;
            // Set-up is over: the automatic step is held from here on.
            self.clock.fixed = true;
            let done = self.segment(left)?;
            left -= done;
        }
        Ok(())
    }

    /// Runs steps until `max_steps` are done or the neighbour list needs a
    /// rebuild; returns the number of steps done.
    fn segment(&mut self, max_steps: u64) -> Result<u64> {
        let Simulation { params, mats, particles: ps, contacts: cs, boundary: bd, clock, .. } = self;
        let n = ps.pos.len();
        let nthr = params.threads.min((n / MIN_PARTICLES_PER_THREAD).max(1));
        let dt = clock.dt;
        // Across a step change from h0 to h1 (variable-step leapfrog): on the
        // first step the contact increments are the motion of the last step
        // (v·h0), the velocities are kicked by a·(h0 + h1)/2, positions move
        // by v·h1. Without a change all three are dt (0.5·(h + h) = h).
        let dt_prev = clock.dt_prev;
        clock.dt_prev = dt;
        let kick0 = 0.5 * (dt_prev + dt);
        let kernel_dt = |done: u64| if done == 0 { dt_prev } else { dt };
        let kick = |done: u64| if done == 0 { kick0 } else { dt };
        let alpha = params.local_damping;
        let thick = params.thickness;
        let gravity = params.gravity;
        let skin = clock.skin;
        let mats = &*mats;
        let radius = &ps.radius[..];
        let mat = &ps.mat[..];
        let mass = &ps.mass[..];
        let inv_mass = &ps.inv_mass[..];
        let inv_inertia = &ps.inv_inertia[..];
        let fixed = &ps.fixed[..];
        let ext_force = &ps.ext_force[..];
        let ext_moment = &ps.ext_moment[..];
        let adj_off = &cs.adj_off[..];
        let adj = &cs.adj[..];
        let wc_off = &bd.wc_off[..];
        let pos_ref = &ps.pos_ref[..];
        let wall_ref = &bd.wall_ref[..];
        let spans = &bd.spans[..];
        let pos = Shared::new(&mut ps.pos);
        let vel = Shared::new(&mut ps.vel);
        let rot = Shared::new(&mut ps.rot);
        let omega = Shared::new(&mut ps.omega);
        let force = Shared::new(&mut ps.force);
        let moment = Shared::new(&mut ps.moment);
        let npairs = cs.pairs.len();
        let pairs = Shared::new(&mut cs.pairs);
        let outs = Shared::new(&mut cs.out);
        let wcs = Shared::new(&mut bd.wcs);
        let walls = &mut bd.walls;
        let servos = &mut bd.servos;
        let breaks_log = &mut cs.breaks;
        let step_ctr = &mut clock.step;
        let time_ctr = &mut clock.time;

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
        let bodies = &mut bd.bodies;

        // Pass 1: pair forces over a chunk (history in place, breaks logged).
        let pair_pass = |t: usize, step_in_segment: u64| {
            let r = chunk(npairs, nthr, t);
            // SAFETY: pass 1 writes only pairs in this thread's chunk and reads
            // particle state, which no thread writes during pass 1.
            let (pos, vel, omega) = unsafe { (pos.all(), vel.all(), omega.all()) };
            let cx = KernelCtx { pos, vel, omega, radius, mat, inv_mass, mats, thick, dt: kernel_dt(step_in_segment) };
            let chunk = unsafe { pairs.chunk_mut(r.clone()) };
            let ochunk = unsafe { outs.chunk_mut(r) };
            let mut local = Vec::new();
            // Blocks of GEO_BLOCK pairs (see contact::disk_disk).
            let mut geo = GeoBlock::default();
            for (pb, ob) in chunk.chunks_mut(GEO_BLOCK).zip(ochunk.chunks_mut(GEO_BLOCK)) {
                geo.fill(pb, cx.pos, radius);
                for (l, (p, o)) in pb.iter_mut().zip(ob.iter_mut()).enumerate() {
                    if let Some(ev) = pair_kernel(p, o, &geo, l, &cx) {
                        local.push(ev);
                    }
                }
            }
            // Finiteness check in a second, branch-free sweep over the
            // outputs just written (still in cache): it vectorises, where
            // the same test inside the kernel loop cost 14% of a step.
            if ochunk.iter().fold(false, |acc, o| acc | non_finite(o)) {
                // Rare: find the first offending pair of this chunk.
                if let Some((p, o)) = chunk
                    .iter()
                    .zip(ochunk.iter())
                    .find(|(_, o)| !(o.f[0].is_finite() && o.f[1].is_finite() && o.ti.is_finite() && o.tj.is_finite()))
                {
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
        let motion_pass = |t: usize, dtv: f64| {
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
                        vk[d] += fd * inv_mass[k] * dtv;
                    }
                    let md = m - alpha * m.abs() * sign0(wk);
                    wk += md * inv_inertia[k] * dtv;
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
                    motion_pass(t, kick(done));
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
                    let (pos, vel, omega) = unsafe { (pos.all(), vel.all(), omega.all()) };
                    let cx = KernelCtx { pos, vel, omega, radius, mat, inv_mass, mats, thick, dt: kernel_dt(done) };
                    let wc = unsafe { wcs.chunk_mut(0..wcs.all().len()) };
                    for c in wc.iter_mut() {
                        let (a, nf) = spans[c.w as usize];
                        wall_kernel(c, &walls[a as usize..(a + nf) as usize], &cx);
                        if !(c.f[0].is_finite() && c.f[1].is_finite() && c.t.is_finite()) {
                            bad.fetch_min((c.p as u64) << 2, Ordering::Relaxed);
                        }
                    }
                }
                barrier.wait();
                let b = bad.load(Ordering::Relaxed);
                if b != u64::MAX {
                    failure = Some(non_finite_error(*step_ctr, b, false));
                    return;
                }
                motion_pass(0, kick(done));
                barrier.wait();
                let b = bad.load(Ordering::Relaxed);
                if b != u64::MAX {
                    failure = Some(non_finite_error(*step_ctr, b, true));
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
                for sv in servos.iter_mut() {
                    let wl = &mut walls[sv.wall];
                    wl.vel = sv.update(wl.force);
                }
                for b in bodies.iter_mut() {
                    b.step(walls, *time_ctr, dt, kick(done));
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
            self.clock.dirty = true;
        } else {
            // The segment ended on the step count; still rebuild next time if
            // the skin is used up.
            let ps = &self.particles;
            let dmax = ps.pos.iter().zip(&ps.pos_ref).map(|(a, b)| dist(*a, *b)).fold(0.0, f64::max);
            let bd = &self.boundary;
            let wmax = bd.walls.iter().zip(&bd.wall_ref).map(|(w, r)| dist(w.a, *r)).fold(0.0, f64::max);
            if 2.0 * dmax > self.clock.skin || dmax + wmax > self.clock.skin {
                self.clock.dirty = true;
            }
        }
        Ok(done)
    }
}
