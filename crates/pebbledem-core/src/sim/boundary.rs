//! The boundary group: wall segments, their disk contacts (with history),
//! and the rigid bodies made of walls; with their sections of the state
//! format.

use crate::body::{Body, BodyMotion};
use crate::codec::{corrupt, R, W};
use crate::contact::friction::Stribeck;
use crate::drive::{Axial, Drive, DriveParams, Impact};
use crate::error::{Error, Result};
use crate::wall::{Anchor, Servo, Wall, WallContact};

/// Walls, wall contacts and bodies.
#[derive(Debug, Clone, Default)]
pub(crate) struct Boundary {
    /// Wall segments.
    pub walls: Vec<Wall>,
    /// Each wall's first end point at the last neighbour rebuild (m).
    pub wall_ref: Vec<[f64; 2]>,
    /// Candidate wall contacts, sorted by (particle, wall).
    pub wcs: Vec<WallContact>,
    /// Offsets of each particle's wall contacts; derived.
    pub wc_off: Vec<u32>,
    /// Rigid bodies (each a closed polygon of walls).
    pub bodies: Vec<Body>,
    /// For each wall, the faces its contacts act on, as `(first, count)`:
    /// `(w, 1)` for a plain wall, the whole polygon for the first wall of
    /// each of a body's parts, `(w, 0)` for a body's other walls (no contact
    /// of their own); derived.
    pub spans: Vec<(u32, u32)>,
    /// Stress servos on plain walls, in the order they were set.
    pub servos: Vec<Servo>,
    /// Disks held by springs and dashpots (an absorbing boundary), sorted by
    /// disk, one each at most.
    pub anchors: Vec<Anchor>,
}

impl Boundary {
    /// No walls, for `n` particles.
    pub fn new(n: usize) -> Self {
        Boundary { wc_off: vec![0; n + 1], ..Default::default() }
    }

    /// Rebuilds [`Boundary::spans`] from the walls and bodies.
    pub fn build_spans(&mut self) {
        self.spans = (0..self.walls.len() as u32).map(|w| (w, 1)).collect();
        for b in &self.bodies {
            for &w in &b.walls {
                self.spans[w] = (w as u32, 0);
            }
            let mut at = 0;
            for &n in &b.parts {
                let first = b.walls[at];
                self.spans[first] = (first as u32, n as u32);
                at += n;
            }
        }
    }

    /// The faces the contacts of wall `w` act on (empty for a body's
    /// non-first walls).
    #[inline]
    pub fn faces(&self, w: usize) -> &[Wall] {
        let (a, n) = self.spans[w];
        &self.walls[a as usize..(a + n) as usize]
    }

    /// Offsets of each particle's wall contacts (sorted by particle).
    pub fn build_wall_offsets(&mut self, n: usize) {
        self.wc_off.clear();
        self.wc_off.resize(n + 1, 0);
        for c in &self.wcs {
            self.wc_off[c.p as usize + 1] += 1;
        }
        for k in 0..n {
            self.wc_off[k + 1] += self.wc_off[k];
        }
    }

    /// Writes the wall, wall-contact and body sections.
    pub fn encode(&self, w: &mut W) {
        w.len(self.walls.len());
        for (wl, r) in self.walls.iter().zip(&self.wall_ref) {
            w.v2(wl.a);
            w.v2(wl.b);
            w.v2(wl.vel);
            w.f64(wl.fric);
            w.v2(wl.force);
            w.u8(wl.stribeck.is_some() as u8);
            for x in wl.stribeck.map_or([0.0; 3], |s| s.to_array()) {
                w.f64(x);
            }
            w.u8(wl.damp_n.is_some() as u8);
            w.f64(wl.damp_n.unwrap_or(0.0));
            w.v2(*r);
        }
        w.len(self.wcs.len());
        for c in &self.wcs {
            w.u32(c.p);
            w.u32(c.w);
            for x in [c.gref, c.fs, c.lin_fn, c.f[0], c.f[1], c.t, c.mr] {
                w.f64(x);
            }
        }
        w.len(self.bodies.len());
        for b in &self.bodies {
            w.len(b.walls.len());
            for &x in &b.walls {
                w.u64(x as u64);
            }
            w.len(b.parts.len());
            for &x in &b.parts {
                w.u64(x as u64);
            }
            w.f64(b.mass);
            w.f64(b.mass_v);
            w.v2(b.vel);
            w.v2(b.disp);
            w.v2(b.contact_force);
            w.f64(b.work);
            w.u8(matches!(b.motion, BodyMotion::Dynamic) as u8);
            for x in [b.impact.q_h, b.impact.q_v, b.impact.freq, b.impact.f_wob] {
                w.f64(x);
            }
            match &b.drive {
                Some(d) => {
                    w.u8(1);
                    write_chain(w, d);
                }
                None => w.u8(0),
            }
            match &b.axial {
                Some(a) => {
                    w.u8(1);
                    w.f64(a.hook_force);
                    write_chain(w, &a.chain);
                }
                None => w.u8(0),
            }
        }
        w.len(self.servos.len());
        for sv in &self.servos {
            w.u64(sv.wall as u64);
            w.v2(sv.dir);
            for x in [sv.target, sv.gain, sv.rate, sv.integral, sv.sum] {
                w.f64(x);
            }
            w.u64(sv.samples);
        }
        w.len(self.anchors.len());
        for a in &self.anchors {
            w.u32(a.p);
            w.v2(a.x0);
            w.v2(a.k);
            w.v2(a.c);
        }
    }

    /// Reads what [`Boundary::encode`] wrote, for `n` particles.
    pub fn decode(r: &mut R<'_>, n: usize) -> Result<Boundary> {
        let mut bd = Boundary::new(n);
        let nw = r.len("walls", 97)?;
        for _ in 0..nw {
            let a = r.v2("wall")?;
            let b = r.v2("wall")?;
            let vel = r.v2("wall")?;
            let fric = r.f64("wall")?;
            let force = r.v2("wall")?;
            let has = r.u8("wall")? == 1;
            let st = Stribeck::from_array(r.f64s::<3>("wall")?);
            let has_damp = r.u8("wall")? == 1;
            let damp = r.f64("wall")?;
            bd.walls.push(Wall {
                a,
                b,
                vel,
                fric,
                force,
                stribeck: has.then_some(st),
                damp_n: has_damp.then_some(damp),
            });
            bd.wall_ref.push(r.v2("wall reference")?);
        }
        let nc = r.len("wall contacts", 64)?;
        for _ in 0..nc {
            let p = r.u32("wall contact")?;
            let wi = r.u32("wall contact")?;
            if p as usize >= n || wi as usize >= nw {
                return Err(corrupt(&format!("wall contact ({p}, {wi}) out of range"), r.at));
            }
            let x = r.f64s::<7>("wall contact")?;
            bd.wcs.push(WallContact {
                p,
                w: wi,
                gref: x[0],
                fs: x[1],
                lin_fn: x[2],
                f: [x[3], x[4]],
                t: x[5],
                mr: x[6],
            });
        }
        if bd.wcs.windows(2).any(|w| w[0].key() >= w[1].key()) {
            return Err(Error::input("checkpoint.wall_contacts", "not sorted", "sorted by (particle, wall)"));
        }
        let nb = r.len("bodies", 90)?;
        for _ in 0..nb {
            let k = r.len("body walls", 8)?;
            let mut walls = Vec::with_capacity(k);
            for _ in 0..k {
                let x = r.u64("body wall")? as usize;
                if x >= nw {
                    return Err(corrupt(&format!("body wall {x} out of range"), r.at));
                }
                walls.push(x);
            }
            let np = r.len("body parts", 8)?;
            let mut parts = Vec::with_capacity(np);
            for _ in 0..np {
                parts.push(r.u64("body part")? as usize);
            }
            if parts.iter().any(|&n| n < 3) || parts.iter().sum::<usize>() != walls.len() {
                return Err(corrupt("body parts do not add up to its walls", r.at));
            }
            let mass = r.f64("body")?;
            let mass_v = r.f64("body")?;
            let vel = r.v2("body")?;
            let disp = r.v2("body")?;
            let contact_force = r.v2("body")?;
            let work = r.f64("body")?;
            let motion = if r.u8("body")? == 1 { BodyMotion::Dynamic } else { BodyMotion::Kinematic };
            let [q_h, q_v, freq, f_wob] = r.f64s::<4>("impact")?;
            let impact = Impact { q_h, q_v, freq, f_wob };
            let drive = if r.u8("drive")? == 1 { Some(read_chain(r, "drive")?) } else { None };
            let axial = if r.u8("axial stage")? == 1 {
                let hook_force = r.f64("axial stage")?;
                let chain = read_chain(r, "axial stage")?;
                let a = Axial::on_chain(hook_force, chain);
                a.params().validate()?;
                Some(a)
            } else {
                None
            };
            if walls.is_empty() || walls.windows(2).any(|p| p[1] != p[0] + 1) {
                return Err(corrupt("body walls not consecutive", r.at));
            }
            bd.bodies.push(Body {
                walls,
                parts,
                mass,
                mass_v,
                vel,
                disp,
                contact_force,
                work,
                motion,
                impact,
                drive,
                axial,
            });
        }
        let ns = r.len("servos", 64)?;
        for _ in 0..ns {
            let wall = r.u64("servo")? as usize;
            if wall >= nw {
                return Err(corrupt(&format!("servo wall {wall} out of range"), r.at));
            }
            let dir = r.v2("servo")?;
            let [target, gain, rate, integral, sum] = r.f64s::<5>("servo")?;
            let samples = r.u64("servo")?;
            bd.servos.push(Servo { wall, dir, target, gain, rate, integral, sum, samples });
        }
        let na = r.len("anchors", 52)?;
        for _ in 0..na {
            let p = r.u32("anchor")?;
            if p as usize >= n {
                return Err(corrupt(&format!("anchor of disk {p} out of range"), r.at));
            }
            let (x0, k, c) = (r.v2("anchor")?, r.v2("anchor")?, r.v2("anchor")?);
            bd.anchors.push(Anchor { p, x0, k, c });
        }
        if bd.anchors.windows(2).any(|w| w[0].p >= w[1].p) {
            return Err(Error::input("checkpoint.anchors", "not sorted", "sorted by disk, one each"));
        }
        bd.build_spans();
        Ok(bd)
    }
}

/// A drive chain into the state: its parameters, the cutter's mass, the
/// step, the time and the state vector (the horizontal drive and the axial
/// stage's chain alike).
fn write_chain(w: &mut W, d: &Drive) {
    let q = d.params;
    for x in [q.v_t, q.k_hp, q.c_hp, q.m_eq, q.k_hb, q.c_hb, d.m_pdc, d.dt, d.t] {
        w.f64(x);
    }
    for k in 0..5 {
        w.f64(d.z[k]);
    }
}

/// A drive chain from the state ([`write_chain`]), its propagator rebuilt.
fn read_chain(r: &mut R<'_>, what: &str) -> Result<Drive> {
    let x = r.f64s::<9>(what)?;
    let p = DriveParams { v_t: x[0], k_hp: x[1], c_hp: x[2], m_eq: x[3], k_hb: x[4], c_hb: x[5] };
    let mut d = Drive::new(p, x[6], x[7])?;
    d.t = x[8];
    for k in 0..5 {
        d.z[k] = r.f64(what)?;
    }
    Ok(d)
}
