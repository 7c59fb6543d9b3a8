//! The disk–disk contact group: candidate pairs with their history (bonds
//! included), this step's outputs, the CSR adjacency the gather pass reads,
//! and the break log; with their sections of the state format.

use crate::codec::{corrupt, R, W};
use crate::contact::{BreakEvent, BreakMode, Pair, PairOut};
use crate::error::Result;

/// Pairs, outputs, adjacency and the break log.
#[derive(Debug, Clone, Default)]
pub(crate) struct Contacts {
    /// Candidate pairs, sorted by (i, j), with their history.
    pub pairs: Vec<Pair>,
    /// This step's output of every pair (aligned with `pairs`).
    pub out: Vec<PairOut>,
    /// CSR offsets of each particle's pair entries; derived.
    pub adj_off: Vec<u32>,
    /// Entries `pair << 1 | side` (side 1: the particle is j); derived.
    pub adj: Vec<u32>,
    /// Every bond break so far, in order.
    pub breaks: Vec<BreakEvent>,
}

impl Contacts {
    /// No pairs yet, for `n` particles.
    pub fn new(n: usize) -> Self {
        Contacts { adj_off: vec![0; n + 1], ..Default::default() }
    }

    /// CSR adjacency of the pairs, each particle's entries in pair order.
    pub fn build_adjacency(&mut self, n: usize) {
        self.adj_off.clear();
        self.adj_off.resize(n + 1, 0);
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

    /// Writes the pair section: each pair's ids, bond state, history and output.
    pub fn encode_pairs(&self, w: &mut W) {
        w.len(self.pairs.len());
        for (q, o) in self.pairs.iter().zip(&self.out) {
            w.u32(q.i);
            w.u32(q.j);
            w.u8(q.bond);
            for x in [q.gref, q.fs, q.bond_fn, q.bond_fs, q.bond_m, q.lin_fn, o.f[0], o.f[1], o.ti, o.tj] {
                w.f64(x);
            }
        }
    }

    /// Reads the pair section for `n` particles (adjacency left to
    /// [`Contacts::build_adjacency`]).
    pub fn decode_pairs(r: &mut R<'_>, n: usize) -> Result<Contacts> {
        let mut c = Contacts::new(n);
        let np = r.len("pairs", 89)?;
        for _ in 0..np {
            let i = r.u32("pair")?;
            let j = r.u32("pair")?;
            let bond = r.u8("pair")?;
            if i >= j || j as usize >= n || bond > 2 {
                return Err(corrupt(&format!("pair ({i}, {j}) bond {bond} invalid for {n} particles"), r.at));
            }
            let x = r.f64s::<10>("pair")?;
            c.pairs.push(Pair {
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
            c.out.push(PairOut { f: [x[6], x[7]], ti: x[8], tj: x[9] });
        }
        if c.pairs.windows(2).any(|w| w[0].key() >= w[1].key()) {
            return Err(corrupt("pairs not sorted", r.at));
        }
        Ok(c)
    }

    /// Writes the break-log section (it follows the bodies in the format).
    pub fn encode_breaks(&self, w: &mut W) {
        w.len(self.breaks.len());
        for e in &self.breaks {
            w.u64(e.step);
            w.f64(e.time);
            w.v2(e.pos);
            w.u8(matches!(e.mode, BreakMode::Shear) as u8);
            w.u32(e.i);
            w.u32(e.j);
            w.u8(e.mat_i);
            w.u8(e.mat_j);
        }
    }

    /// Reads the break-log section into `self`.
    pub fn decode_breaks(&mut self, r: &mut R<'_>) -> Result<()> {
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
            self.breaks.push(BreakEvent { step, time, pos: p, mode, i, j, mat_i, mat_j });
        }
        Ok(())
    }
}
