//! The domain boxes: free disks that leave their box are taken out of the run, as PFC
//! deletes such disks. A chip flying off a cut otherwise forces a rebuild
//! every few hundred steps for the rest of the run.
//!
//! A removed disk keeps its index (every array stays aligned) but is deleted
//! from the mechanics: fixed at rest where it left, and at the rebuild that
//! removes it its contacts and bonds are dropped (not logged as breaks), so it
//! touches nothing again; a chip half outside the box loses only the bonds to
//! its removed part instead of being held by disks pinned in space.

use super::Simulation;
use crate::codec::{R, W};
use crate::error::{check_finite, Error, Result};

/// The boxes and the disks that left them.
#[derive(Debug, Clone, Default)]
pub(crate) struct Domain {
    /// `[x_min, y_min, x_max, y_max]` (m) of each box, none if unset.
    pub boxes: Vec<[f64; 4]>,
    /// First particle of each box: box `g` holds the particles
    /// `starts[g]..starts[g + 1]` (the last to the end); `starts[0] = 0`.
    pub starts: Vec<u32>,
    /// Particles taken out, in the order they left.
    pub escaped: Vec<u32>,
    /// Whether each particle has been taken out; derived from `escaped`.
    pub removed: Vec<bool>,
}

/// True when `p` lies outside the box `[x_min, y_min, x_max, y_max]`.
#[inline]
pub(crate) fn outside(b: [f64; 4], p: [f64; 2]) -> bool {
    !(p[0] >= b[0] && p[0] <= b[2] && p[1] >= b[1] && p[1] <= b[3])
}

impl Domain {
    /// Writes the domain section (state format 12: the boxes, each with its
    /// first particle, then the escaped particles).
    pub fn encode(&self, w: &mut W) {
        w.len(self.boxes.len());
        for (b, &s) in self.boxes.iter().zip(&self.starts) {
            for &x in b {
                w.f64(x);
            }
            w.u32(s);
        }
        w.len(self.escaped.len());
        for &k in &self.escaped {
            w.u32(k);
        }
    }

    /// Reads the domain section for `n` particles.
    pub fn decode(r: &mut R<'_>, n: usize) -> Result<Domain> {
        let nb = r.len("domain boxes", 36)?;
        let (mut boxes, mut starts) = (Vec::with_capacity(nb), Vec::with_capacity(nb));
        for _ in 0..nb {
            boxes.push(r.f64s::<4>("domain")?);
            starts.push(r.u32("domain")?);
        }
        if !starts_ok(&starts, n) {
            return Err(Error::input(
                "checkpoint.domain",
                "box ranges out of order",
                "ascending first particles from 0",
            ));
        }
        let ne = r.len("escaped particles", 4)?;
        let mut escaped = Vec::with_capacity(ne);
        for _ in 0..ne {
            escaped.push(r.u32("escaped particles")?);
        }
        if escaped.iter().any(|&k| k as usize >= n) {
            return Err(Error::input("checkpoint.escaped", "index out of range", format!("indices < {n}")));
        }
        let mut d = Domain { boxes, starts, escaped, removed: Vec::new() };
        d.build_removed(n);
        Ok(d)
    }

    /// No box, nothing removed, for `n` particles.
    pub fn new(n: usize) -> Domain {
        Domain { boxes: Vec::new(), starts: Vec::new(), escaped: Vec::new(), removed: vec![false; n] }
    }

    /// Rebuilds [`Domain::removed`] from the escaped list.
    pub fn build_removed(&mut self, n: usize) {
        self.removed = vec![false; n];
        for &k in &self.escaped {
            self.removed[k as usize] = true;
        }
    }

    /// True when pair (i, j) involves a removed particle.
    #[inline]
    pub fn touches_removed(&self, i: u32, j: u32) -> bool {
        self.removed[i as usize] || self.removed[j as usize]
    }

    /// Each box with the range of particles it holds, for `n` particles.
    fn ranges(&self, n: usize) -> impl Iterator<Item = ([f64; 4], std::ops::Range<usize>)> + '_ {
        self.boxes.iter().enumerate().map(move |(g, &b)| {
            let end = self.starts.get(g + 1).map_or(n, |&s| s as usize);
            (b, self.starts[g] as usize..end)
        })
    }
}

/// True when box ranges start at particle 0 and ascend strictly below `n`.
fn starts_ok(starts: &[u32], n: usize) -> bool {
    starts.first().map_or(true, |&s| s == 0)
        && starts.windows(2).all(|w| w[0] < w[1])
        && starts.last().map_or(true, |&s| (s as usize) < n.max(1))
}

impl Simulation {
    /// Sets (or clears) the domain box `[x_min, y_min, x_max, y_max]` (m) of
    /// every particle. A free disk found outside it at a neighbour rebuild
    /// is taken out of the run for good: fixed where it is, at rest, its
    /// contacts and bonds deleted (see the module doc). Every free disk must
    /// be inside the box when it is set.
    pub fn set_domain(&mut self, domain: Option<[f64; 4]>) -> Result<()> {
        match domain {
            Some(b) => self.set_domains(&[b], &[0]),
            None => self.set_domains(&[], &[]),
        }
    }

    /// Sets one domain box per group of particles: box `g` holds the
    /// particles from `starts[g]` to the next group's first (the last group
    /// to the end), so that the disks of several rocks in one simulation
    /// (the cutters of a bit, each on its own rock) each leave their own
    /// rock's box. `starts` begins at 0 and ascends; empty lists clear the
    /// domain. Every free disk must be inside its box.
    pub fn set_domains(&mut self, boxes: &[[f64; 4]], starts: &[usize]) -> Result<()> {
        if boxes.len() != starts.len() {
            return Err(Error::input(
                "domain.starts",
                starts.len(),
                format!("one first particle per box ({})", boxes.len()),
            ));
        }
        let n = self.particles.len();
        let st: Vec<u32> = starts.iter().map(|&s| s as u32).collect();
        if starts.iter().any(|&s| s > u32::MAX as usize) || !starts_ok(&st, n) {
            return Err(Error::input(
                "domain.starts",
                format!("{starts:?}"),
                format!("ascending particle indices from 0, below {n}"),
            ));
        }
        for b in boxes {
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
        }
        let d = Domain { boxes: boxes.to_vec(), starts: st, escaped: Vec::new(), removed: Vec::new() };
        let ps = &self.particles;
        for (b, range) in d.ranges(n) {
            if let Some(k) = range.clone().find(|&k| !ps.fixed[k] && outside(b, ps.pos[k])) {
                return Err(Error::input(
                    "domain",
                    format!("{b:?} leaves free particle {k} at {:?} outside", ps.pos[k]),
                    "a box that holds every free particle of its group",
                ));
            }
        }
        self.domain.boxes = d.boxes;
        self.domain.starts = d.starts;
        Ok(())
    }

    /// The domain box, if exactly one is set.
    pub fn domain(&self) -> Option<[f64; 4]> {
        (self.domain.boxes.len() == 1).then(|| self.domain.boxes[0])
    }

    /// The domain boxes with the first particle of each.
    pub fn domains(&self) -> Vec<([f64; 4], usize)> {
        self.domain.boxes.iter().zip(&self.domain.starts).map(|(&b, &s)| (b, s as usize)).collect()
    }

    /// Particles taken out of the run for leaving the domain, in the order
    /// they left.
    pub fn escaped(&self) -> &[u32] {
        &self.domain.escaped
    }

    /// True when some free particle is outside its domain box (the next
    /// rebuild takes it out).
    pub(super) fn escapes_pending(&self) -> bool {
        let ps = &self.particles;
        self.domain.ranges(ps.len()).any(|(b, mut range)| range.any(|k| !ps.fixed[k] && outside(b, ps.pos[k])))
    }

    /// Takes the free particles outside their domain boxes out of the run.
    pub(super) fn remove_escaped(&mut self) {
        let before = self.domain.escaped.len();
        let n = self.particles.len();
        let boxes: Vec<_> = self.domain.ranges(n).collect();
        let ps = &mut self.particles;
        for (b, range) in boxes {
            for k in range {
                if !ps.fixed[k] && outside(b, ps.pos[k]) {
                    ps.fixed[k] = true;
                    ps.vel[k] = [0.0; 2];
                    ps.omega[k] = 0.0;
                    self.domain.escaped.push(k as u32);
                    self.domain.removed[k] = true;
                }
            }
        }
        if self.domain.escaped.len() > before {
            self.update_masses();
        }
    }
}
