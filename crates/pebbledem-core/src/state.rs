//! The full simulation state as bytes, for checkpoints: everything a run needs
//! to continue bit-identically (particles, contacts with their history, bonds,
//! walls, bodies with their drive chains, the break log, the neighbour-list
//! bookkeeping and the clocks). Derived arrays (adjacency) are rebuilt.
//!
//! Layout: the magic `PBDMSTAT`, a format version (u32), the payload, and an
//! FNV-1a checksum (u64) of magic, version and payload. Every read is bounds
//! checked: a truncated, corrupted or hostile file gives
//! [`Error::InvalidInput`] naming what is wrong, never a panic.

use crate::contact::{BreakEvent, BreakMode, Pair, PairOut};
use crate::drive::{Drive, DriveParams, Impact};
use crate::error::{Error, Result};
use crate::material::{ContactProps, Material, MaterialTable};
use crate::sim::{Body, BodyMotion, Params, Simulation};
use crate::wall::{Wall, WallContact};

const MAGIC: &[u8; 8] = b"PBDMSTAT";
/// Version of the state format.
pub const STATE_FORMAT: u32 = 2;

struct W(Vec<u8>);

impl W {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn v2(&mut self, v: [f64; 2]) {
        self.f64(v[0]);
        self.f64(v[1]);
    }
    fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
    fn props(&mut self, p: &ContactProps) {
        for x in p.to_array() {
            self.f64(x);
        }
    }
}

struct R<'a> {
    b: &'a [u8],
    at: usize,
}

fn corrupt(what: &str, at: usize) -> Error {
    Error::input("checkpoint", format!("{what} at byte {at}"), "a complete state written by this pebbledem version")
}

impl<'a> R<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        if self.at + n > self.b.len() {
            return Err(corrupt(&format!("truncated while reading {what}"), self.at));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8> {
        Ok(self.take(1, what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().expect("4 bytes")))
    }
    fn u64(&mut self, what: &str) -> Result<u64> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }
    fn f64(&mut self, what: &str) -> Result<f64> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }
    fn v2(&mut self, what: &str) -> Result<[f64; 2]> {
        Ok([self.f64(what)?, self.f64(what)?])
    }
    /// A length, checked against the bytes left (each item at least `min_item` bytes).
    fn len(&mut self, what: &str, min_item: usize) -> Result<usize> {
        let n = self.u64(what)?;
        let left = (self.b.len() - self.at) as u64;
        if n > left / (min_item.max(1) as u64) + 1 {
            return Err(corrupt(&format!("impossible length {n} of {what}"), self.at));
        }
        Ok(n as usize)
    }
    fn props(&mut self) -> Result<ContactProps> {
        let mut x = [0.0; 12];
        for v in &mut x {
            *v = self.f64("contact parameters")?;
        }
        Ok(ContactProps::from_array(x))
    }
}

fn fnv(b: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &x in b {
        h ^= x as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Simulation {
    /// The whole state as bytes (see the module doc).
    pub fn to_state_bytes(&self) -> Vec<u8> {
        let mut w = W(Vec::with_capacity(64 + self.len() * 256));
        w.0.extend_from_slice(MAGIC);
        w.u32(STATE_FORMAT);
        let s = self.state_parts();
        // Params.
        let p = s.params;
        w.f64(p.thickness);
        w.f64(p.local_damping);
        w.v2(p.gravity);
        w.f64(p.safety);
        w.u8(p.dt.is_some() as u8);
        w.f64(p.dt.unwrap_or(0.0));
        w.f64(p.skin_factor);
        w.u64(p.threads as u64);
        w.f64(p.density_scale);
        // Materials and the pair table.
        let m = s.mats.materials();
        w.len(m.len());
        for mat in m {
            w.len(mat.name.len());
            w.0.extend_from_slice(mat.name.as_bytes());
            w.f64(mat.density);
            w.props(&mat.props);
        }
        for a in 0..m.len() {
            for b in 0..m.len() {
                w.props(s.mats.pair(a as u8, b as u8));
            }
        }
        // Particles.
        let n = s.pos.len();
        w.len(n);
        for k in 0..n {
            w.v2(s.pos[k]);
            w.v2(s.vel[k]);
            w.f64(s.rot[k]);
            w.f64(s.omega[k]);
            w.v2(s.force[k]);
            w.f64(s.moment[k]);
            w.f64(s.radius[k]);
            w.u8(s.mat[k]);
            w.u8(s.fixed[k] as u8);
            w.v2(s.ext_force[k]);
            w.f64(s.ext_moment[k]);
            w.v2(s.pos_ref[k]);
        }
        // Pairs with history and output.
        w.len(s.pairs.len());
        for (q, o) in s.pairs.iter().zip(s.out) {
            w.u32(q.i);
            w.u32(q.j);
            w.u8(q.bond);
            for x in [q.gref, q.fs, q.bond_fn, q.bond_fs, q.bond_m, q.lin_fn, o.f[0], o.f[1], o.ti, o.tj] {
                w.f64(x);
            }
        }
        // Walls.
        w.len(s.walls.len());
        for (wl, r) in s.walls.iter().zip(s.wall_ref) {
            w.v2(wl.a);
            w.v2(wl.b);
            w.v2(wl.vel);
            w.f64(wl.fric);
            w.v2(wl.force);
            w.u8(wl.stribeck.is_some() as u8);
            for x in wl.stribeck.unwrap_or([0.0; 3]) {
                w.f64(x);
            }
            w.v2(*r);
        }
        // Wall contacts.
        w.len(s.wcs.len());
        for c in s.wcs {
            w.u32(c.p);
            w.u32(c.w);
            for x in [c.gref, c.fs, c.lin_fn, c.f[0], c.f[1], c.t] {
                w.f64(x);
            }
        }
        // Bodies.
        w.len(s.bodies.len());
        for b in s.bodies {
            w.len(b.walls.len());
            for &x in &b.walls {
                w.u64(x as u64);
            }
            w.f64(b.mass);
            w.v2(b.vel);
            w.v2(b.disp);
            w.v2(b.contact_force);
            w.u8(matches!(b.motion, BodyMotion::Dynamic) as u8);
            for x in [b.impact.q_h, b.impact.q_v, b.impact.freq, b.impact.f_wob] {
                w.f64(x);
            }
            match &b.drive {
                Some(d) => {
                    w.u8(1);
                    let q = d.params;
                    for x in [q.v_t, q.k_hp, q.c_hp, q.m_eq, q.k_hb, q.c_hb, q.m_pdc, d.dt, d.t] {
                        w.f64(x);
                    }
                    for k in 0..5 {
                        w.f64(d.z[k]);
                    }
                }
                None => w.u8(0),
            }
        }
        // Break log.
        w.len(s.breaks.len());
        for e in s.breaks {
            w.u64(e.step);
            w.f64(e.time);
            w.v2(e.pos);
            w.u8(matches!(e.mode, BreakMode::Shear) as u8);
            w.u32(e.i);
            w.u32(e.j);
            w.u8(e.mat_i);
            w.u8(e.mat_j);
        }
        // Clocks and bookkeeping.
        w.f64(s.skin);
        w.u8(s.dirty as u8);
        w.u64(s.rebuilds);
        w.u64(s.step);
        w.f64(s.time);
        w.f64(s.dt);
        w.f64(s.stable_dt);
        // Domain and the particles that left it (format 2).
        w.u8(s.domain.is_some() as u8);
        for x in s.domain.unwrap_or([0.0; 4]) {
            w.f64(x);
        }
        w.len(s.escaped.len());
        for &k in s.escaped {
            w.u32(k);
        }
        let h = fnv(&w.0);
        w.u64(h);
        w.0
    }

    /// Rebuilds a simulation from [`Simulation::to_state_bytes`]; the result
    /// continues exactly as the original would have.
    pub fn from_state_bytes(bytes: &[u8]) -> Result<Simulation> {
        if bytes.len() < 20 || &bytes[..8] != MAGIC {
            return Err(Error::input("checkpoint", "bad magic", "a pebbledem state (starts with PBDMSTAT)"));
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        if fnv(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
            return Err(Error::input(
                "checkpoint",
                "checksum mismatch",
                "an unmodified state (the file is corrupted or truncated)",
            ));
        }
        let mut r = R { b: body, at: 8 };
        let ver = r.u32("format version")?;
        if ver != STATE_FORMAT {
            return Err(Error::input("checkpoint.format_version", ver, format!("{STATE_FORMAT}")));
        }
        let params = Params {
            thickness: r.f64("params")?,
            local_damping: r.f64("params")?,
            gravity: r.v2("params")?,
            safety: r.f64("params")?,
            dt: {
                let has = r.u8("params")? == 1;
                let v = r.f64("params")?;
                has.then_some(v)
            },
            skin_factor: r.f64("params")?,
            threads: r.u64("params")? as usize,
            density_scale: r.f64("params")?,
        };
        params.validate()?;
        let nm = r.len("materials", 104)?;
        let mut mats = Vec::with_capacity(nm);
        for _ in 0..nm {
            let l = r.len("material name", 1)?;
            let name = String::from_utf8(r.take(l, "material name")?.to_vec())
                .map_err(|_| corrupt("material name not UTF-8", r.at))?;
            let density = r.f64("material")?;
            let props = r.props()?;
            mats.push(Material { name, density, props });
        }
        let mut table = MaterialTable::new(mats)?;
        for a in 0..nm {
            for b in 0..nm {
                let p = r.props()?;
                table.set_pair(a, b, p)?;
            }
        }
        let n = r.len("particles", 120)?;
        let mut pos = Vec::with_capacity(n);
        let mut parts = StateParts::with_capacity(n);
        for _ in 0..n {
            pos.push(r.v2("positions")?);
            parts.vel.push(r.v2("velocities")?);
            parts.rot.push(r.f64("rotations")?);
            parts.omega.push(r.f64("angular velocities")?);
            parts.force.push(r.v2("forces")?);
            parts.moment.push(r.f64("moments")?);
            parts.radius.push(r.f64("radii")?);
            parts.mat.push(r.u8("material ids")?);
            parts.fixed.push(r.u8("fixed flags")? == 1);
            parts.ext_force.push(r.v2("external forces")?);
            parts.ext_moment.push(r.f64("external moments")?);
            parts.pos_ref.push(r.v2("reference positions")?);
        }
        let np = r.len("pairs", 89)?;
        for _ in 0..np {
            let i = r.u32("pair")?;
            let j = r.u32("pair")?;
            let bond = r.u8("pair")?;
            if i >= j || j as usize >= n || bond > 2 {
                return Err(corrupt(&format!("pair ({i}, {j}) bond {bond} invalid for {n} particles"), r.at));
            }
            let mut x = [0.0; 10];
            for v in &mut x {
                *v = r.f64("pair")?;
            }
            parts.pairs.push(Pair {
                i,
                j,
                bond,
                gref: x[0],
                fs: x[1],
                bond_fn: x[2],
                bond_fs: x[3],
                bond_m: x[4],
                lin_fn: x[5],
            });
            parts.out.push(PairOut { f: [x[6], x[7]], ti: x[8], tj: x[9] });
        }
        if parts.pairs.windows(2).any(|w| w[0].key() >= w[1].key()) {
            return Err(corrupt("pairs not sorted", r.at));
        }
        let nw = r.len("walls", 97)?;
        for _ in 0..nw {
            let a = r.v2("wall")?;
            let b = r.v2("wall")?;
            let vel = r.v2("wall")?;
            let fric = r.f64("wall")?;
            let force = r.v2("wall")?;
            let has = r.u8("wall")? == 1;
            let st = [r.f64("wall")?, r.f64("wall")?, r.f64("wall")?];
            parts.walls.push(Wall { a, b, vel, fric, force, stribeck: has.then_some(st) });
            parts.wall_ref.push(r.v2("wall reference")?);
        }
        let nc = r.len("wall contacts", 56)?;
        for _ in 0..nc {
            let p = r.u32("wall contact")?;
            let wi = r.u32("wall contact")?;
            if p as usize >= n || wi as usize >= nw {
                return Err(corrupt(&format!("wall contact ({p}, {wi}) out of range"), r.at));
            }
            let mut x = [0.0; 6];
            for v in &mut x {
                *v = r.f64("wall contact")?;
            }
            parts.wcs.push(WallContact { p, w: wi, gref: x[0], fs: x[1], lin_fn: x[2], f: [x[3], x[4]], t: x[5] });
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
            let mass = r.f64("body")?;
            let vel = r.v2("body")?;
            let disp = r.v2("body")?;
            let contact_force = r.v2("body")?;
            let motion = if r.u8("body")? == 1 { BodyMotion::Dynamic } else { BodyMotion::Kinematic };
            let impact = Impact {
                q_h: r.f64("impact")?,
                q_v: r.f64("impact")?,
                freq: r.f64("impact")?,
                f_wob: r.f64("impact")?,
            };
            let drive = if r.u8("drive")? == 1 {
                let mut x = [0.0; 9];
                for v in &mut x {
                    *v = r.f64("drive")?;
                }
                let p =
                    DriveParams { v_t: x[0], k_hp: x[1], c_hp: x[2], m_eq: x[3], k_hb: x[4], c_hb: x[5], m_pdc: x[6] };
                let mut d = Drive::new(p, x[7])?;
                d.t = x[8];
                for k in 0..5 {
                    d.z[k] = r.f64("drive state")?;
                }
                Some(d)
            } else {
                None
            };
            parts.bodies.push(Body { walls, mass, vel, disp, contact_force, motion, impact, drive });
        }
        let ne = r.len("break log", 38)?;
        for _ in 0..ne {
            let step = r.u64("break")?;
            let time = r.f64("break")?;
            let p = r.v2("break")?;
            let mode = if r.u8("break")? == 1 { BreakMode::Shear } else { BreakMode::Tension };
            let i = r.u32("break")?;
            let j = r.u32("break")?;
            let mat_i = r.u8("break")?;
            let mat_j = r.u8("break")?;
            parts.breaks.push(BreakEvent { step, time, pos: p, mode, i, j, mat_i, mat_j });
        }
        parts.skin = r.f64("skin")?;
        parts.dirty = r.u8("flags")? == 1;
        parts.rebuilds = r.u64("rebuilds")?;
        parts.step = r.u64("step")?;
        parts.time = r.f64("time")?;
        parts.dt = r.f64("dt")?;
        parts.stable_dt = r.f64("stable dt")?;
        let has_domain = r.u8("domain")? == 1;
        let mut b = [0.0; 4];
        for x in &mut b {
            *x = r.f64("domain")?;
        }
        parts.domain = has_domain.then_some(b);
        let ne = r.len("escaped particles", 4)?;
        for _ in 0..ne {
            parts.escaped.push(r.u32("escaped particles")?);
        }
        if r.at != body.len() {
            return Err(corrupt("trailing bytes", r.at));
        }
        Simulation::from_parts(pos, table, params, parts)
    }
}

/// Owned pieces of a simulation's state (the serialisable part).
pub(crate) struct StateParts {
    pub vel: Vec<[f64; 2]>,
    pub rot: Vec<f64>,
    pub omega: Vec<f64>,
    pub force: Vec<[f64; 2]>,
    pub moment: Vec<f64>,
    pub radius: Vec<f64>,
    pub mat: Vec<u8>,
    pub fixed: Vec<bool>,
    pub ext_force: Vec<[f64; 2]>,
    pub ext_moment: Vec<f64>,
    pub pos_ref: Vec<[f64; 2]>,
    pub pairs: Vec<Pair>,
    pub out: Vec<PairOut>,
    pub walls: Vec<Wall>,
    pub wall_ref: Vec<[f64; 2]>,
    pub wcs: Vec<WallContact>,
    pub bodies: Vec<Body>,
    pub breaks: Vec<BreakEvent>,
    pub skin: f64,
    pub dirty: bool,
    pub rebuilds: u64,
    pub step: u64,
    pub time: f64,
    pub dt: f64,
    pub stable_dt: f64,
    pub domain: Option<[f64; 4]>,
    pub escaped: Vec<u32>,
}

impl StateParts {
    fn with_capacity(n: usize) -> Self {
        StateParts {
            vel: Vec::with_capacity(n),
            rot: Vec::with_capacity(n),
            omega: Vec::with_capacity(n),
            force: Vec::with_capacity(n),
            moment: Vec::with_capacity(n),
            radius: Vec::with_capacity(n),
            mat: Vec::with_capacity(n),
            fixed: Vec::with_capacity(n),
            ext_force: Vec::with_capacity(n),
            ext_moment: Vec::with_capacity(n),
            pos_ref: Vec::with_capacity(n),
            pairs: Vec::new(),
            out: Vec::new(),
            walls: Vec::new(),
            wall_ref: Vec::new(),
            wcs: Vec::new(),
            bodies: Vec::new(),
            breaks: Vec::new(),
            skin: 0.0,
            dirty: true,
            rebuilds: 0,
            step: 0,
            time: 0.0,
            dt: 0.0,
            stable_dt: 0.0,
            domain: None,
            escaped: Vec::new(),
        }
    }
}

/// Borrowed view of the serialisable state.
pub(crate) struct StateView<'a> {
    pub params: &'a Params,
    pub mats: &'a MaterialTable,
    pub pos: &'a [[f64; 2]],
    pub vel: &'a [[f64; 2]],
    pub rot: &'a [f64],
    pub omega: &'a [f64],
    pub force: &'a [[f64; 2]],
    pub moment: &'a [f64],
    pub radius: &'a [f64],
    pub mat: &'a [u8],
    pub fixed: &'a [bool],
    pub ext_force: &'a [[f64; 2]],
    pub ext_moment: &'a [f64],
    pub pos_ref: &'a [[f64; 2]],
    pub pairs: &'a [Pair],
    pub out: &'a [PairOut],
    pub walls: &'a [Wall],
    pub wall_ref: &'a [[f64; 2]],
    pub wcs: &'a [WallContact],
    pub bodies: &'a [Body],
    pub breaks: &'a [BreakEvent],
    pub skin: f64,
    pub dirty: bool,
    pub rebuilds: u64,
    pub step: u64,
    pub time: f64,
    pub dt: f64,
    pub stable_dt: f64,
    pub domain: Option<[f64; 4]>,
    pub escaped: &'a [u32],
}
