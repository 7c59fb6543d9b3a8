//! The disk–disk contact group: candidate pairs with their history (bonds
//! included), this step's outputs, the adjacency the gather pass reads, and
//! the break log; with their sections of the state format.

use crate::codec::{corrupt, R, W};
use crate::contact::{BreakEvent, BreakMode, Pair, PairOut};
use crate::error::Result;

/// The output the padding of a row's entries as j points at (their force
/// and moment are added): −0.0 everywhere, and x + (−0.0) is x for every x.
const PAD_J: PairOut = PairOut { f: [-0.0, -0.0], ti: -0.0, tj: -0.0 };
/// The output the padding of a row's entries as i points at (the force is
/// subtracted, the moment added): a force of +0.0, x − (+0.0) being x for
/// every x, and moments of −0.0. So a padded sum keeps its bits.
const PAD_I: PairOut = PairOut { f: [0.0, 0.0], ti: -0.0, tj: -0.0 };

/// Pairs the adjacency's u32 byte offsets can address (with the two
/// padding outputs, 2²⁷ rows of 32 bytes): 2²⁷ − 2, about 134 million.
pub(crate) const MAX_PAIRS: usize = (1 << 27) - 2;

/// The adjacency entry of pair `k` for its particle on `side` (0: i, 1: j):
/// the byte offset of the pair's output plus 8 for side j.
#[inline]
pub(crate) fn entry(k: usize, side: u32) -> u32 {
    const _: () = assert!(std::mem::size_of::<PairOut>() == 32);
    ((k as u32) << 5) | (side << 3)
}

/// The shape of one motion ticket's rows in [`Contacts::adj`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Row {
    /// Where the ticket's first row starts.
    pub base: usize,
    /// Rows (the ticket's particles).
    pub count: usize,
    /// Entries a row holds as j (added), first.
    pub as_j: usize,
    /// Entries a row holds as i (subtracted), after them.
    pub as_i: usize,
}

impl Row {
    /// Entries a row.
    pub fn len(&self) -> usize {
        self.as_j + self.as_i
    }
}

/// Pairs, outputs, adjacency and the break log.
#[derive(Debug, Clone)]
pub(crate) struct Contacts {
    /// Candidate pairs, sorted by (i, j), with their history.
    pub pairs: Vec<Pair>,
    /// This step's output of every pair (aligned with `pairs`), then two
    /// more: `out[pairs.len()]` and `out[pairs.len() + 1]` are the outputs
    /// the adjacency pads with (`PAD_J`, `PAD_I`).
    pub out: Vec<PairOut>,
    /// Each particle's pair entries as byte offsets into `out`:
    /// `pair · 32 + side · 8` (a `PairOut` is 32 bytes with the moments on
    /// i and j at +16 and +24, so `entry + 16` is the particle's own
    /// moment). A particle's row is its entries as j (side 1: the pair's
    /// force is added; it sits at `entry − 8`), then its entries as i
    /// (side 0: the force is subtracted; at `entry`), each part in pair
    /// order. Pairs are (i < j) sorted by (i, j), so a particle's pairs as
    /// j all come before its pairs as i: the row is in pair order, and the
    /// gather needs no side test or sign flip. Rows have one shape
    /// per motion ticket (its particles' largest count of each side: the
    /// trip counts are the same across a ticket, where a count per particle
    /// mispredicted), short parts padded with `PAD_J`'s and `PAD_I`'s
    /// entries. Derived.
    pub adj: Vec<u32>,
    /// Per motion ticket: where its rows start in `adj`, and their shape.
    pub rows: Vec<Row>,
    /// Every bond break so far, in order.
    pub breaks: Vec<BreakEvent>,
    /// The material pair of each group of four pairs, or a mark that
    /// they mix pairs (`crate::contact::disk_disk::group_keys`). Derived,
    /// refreshed at the start of every segment (the materials of the disks
    /// may change between runs).
    pub gkeys: Vec<u32>,
    /// The seed of the bonds' strength draws (`contact::draw_strength`):
    /// a bond made now gets the factors of its pair under this seed.
    pub bond_seed: u64,
}

impl Contacts {
    /// No pairs yet.
    pub fn new() -> Self {
        Contacts {
            pairs: Vec::new(),
            out: vec![PAD_J, PAD_I],
            adj: Vec::new(),
            rows: Vec::new(),
            breaks: Vec::new(),
            gkeys: Vec::new(),
            bond_seed: 0,
        }
    }

    /// Zeroed outputs for the current pairs, and the padding outputs after them.
    pub fn reset_outputs(&mut self) {
        self.out.clear();
        self.out.reserve_exact(self.pairs.len() + 2);
        self.out.resize(self.pairs.len(), PairOut::default());
        self.out.extend([PAD_J, PAD_I]);
    }

    /// The adjacency of the pairs for `n` particles, in rows per ticket of
    /// `chunk` particles (see [`Contacts::adj`]).
    pub fn build_adjacency(&mut self, n: usize, chunk: usize) {
        let np = self.pairs.len();
        assert!(np <= MAX_PAIRS, "{np} pairs: at most {MAX_PAIRS} (u32 byte offsets)");
        // Each particle's entries as j and as i, in pair order (CSR).
        let mut off = [vec![0u32; n + 1], vec![0u32; n + 1]];
        for p in &self.pairs {
            assert!(p.i < p.j, "pair ({}, {}): the adjacency needs i < j", p.i, p.j);
            off[0][p.j as usize + 1] += 1;
            off[1][p.i as usize + 1] += 1;
        }
        for o in &mut off {
            for k in 0..n {
                o[k + 1] += o[k];
            }
        }
        let mut csr = [vec![0u32; off[0][n] as usize], vec![0u32; off[1][n] as usize]];
        let mut fill = [off[0][..n].to_vec(), off[1][..n].to_vec()];
        for (k, p) in self.pairs.iter().enumerate() {
            for (s, q, side) in [(0, p.j, 1), (1, p.i, 0)] {
                csr[s][fill[s][q as usize] as usize] = entry(k, side);
                fill[s][q as usize] += 1;
            }
        }
        let pads = [entry(np, 1), entry(np + 1, 0)];
        self.adj.clear();
        self.rows.clear();
        for t in 0..n.div_ceil(chunk).max(1) {
            let r = t * chunk..((t + 1) * chunk).min(n);
            let most = |s: usize| r.clone().map(|k| (off[s][k + 1] - off[s][k]) as usize).max().unwrap_or(0);
            let row = Row { base: self.adj.len(), count: r.len(), as_j: most(0), as_i: most(1) };
            self.rows.push(row);
            for k in r {
                for (s, len) in [(0, row.as_j), (1, row.as_i)] {
                    let own = &csr[s][off[s][k] as usize..off[s][k + 1] as usize];
                    self.adj.extend_from_slice(own);
                    self.adj.extend(std::iter::repeat(pads[s]).take(len - own.len()));
                }
            }
        }
    }

    /// True when the outputs are one row a pair plus the two padding rows,
    /// the tickets' rows tile the adjacency in order, and every entry is an
    /// [`entry`] of one of those outputs (`e >> 5` at most one more than
    /// the pair count) with the side its part of the row says (+8 in the
    /// part as j, +0 in the part as i). The gather reads the force at `e − 8` or `e` and
    /// the moment at `e + 16` unchecked on the strength of this test.
    pub fn entries_valid(&self) -> bool {
        let np = self.pairs.len();
        let ok = |e: u32, side: u32| (e >> 5) as usize <= np + 1 && e & 31 == side << 3;
        let mut at = 0;
        for r in &self.rows {
            let Some(part) = self.adj.get(at..at + r.count * r.len()) else { return false };
            let valid = |row: &[u32]| row.iter().enumerate().all(|(k, &e)| ok(e, u32::from(k < r.as_j)));
            if r.base != at || !part.chunks(r.len().max(1)).all(valid) {
                return false;
            }
            at += part.len();
        }
        self.out.len() == np + 2 && at == self.adj.len()
    }

    /// Writes the pair section: the bond seed, then each pair's ids, bond
    /// state, strength factors, history and output.
    pub fn encode_pairs(&self, w: &mut W) {
        w.u64(self.bond_seed);
        w.len(self.pairs.len());
        for (q, o) in self.pairs.iter().zip(&self.out) {
            w.u32(q.i);
            w.u32(q.j);
            w.u8(q.bond);
            for b in q.strength {
                w.u8(b);
            }
            w.f64(f64::from(q.kappa));
            for x in [q.gref, q.fs, q.bond_fn, q.bond_fs, q.bond_m, q.lin_fn, o.f[0], o.f[1], o.ti, o.tj] {
                w.f64(x);
            }
        }
    }

    /// Reads the pair section for `n` particles (adjacency left to
    /// [`Contacts::build_adjacency`]).
    pub fn decode_pairs(r: &mut R<'_>, n: usize) -> Result<Contacts> {
        let mut c = Contacts::new();
        c.out.clear();
        c.bond_seed = r.u64("bond seed")?;
        let np = r.len("pairs", 100)?;
        for _ in 0..np {
            let i = r.u32("pair")?;
            let j = r.u32("pair")?;
            let bond = r.u8("pair")?;
            let strength = [r.u8("pair")?, r.u8("pair")?, r.u8("pair")?];
            let kappa = r.f64("pair")? as f32;
            if i >= j || j as usize >= n || bond > 2 {
                return Err(corrupt(&format!("pair ({i}, {j}) bond {bond} invalid for {n} particles"), r.at));
            }
            let probe = Pair { strength, ..Pair::new(i, j) };
            if probe.ten_factor() <= 0.0 || probe.coh_factor() <= 0.0 {
                return Err(corrupt(&format!("pair ({i}, {j}) has a zero strength factor"), r.at));
            }
            let x = r.f64s::<10>("pair")?;
            c.pairs.push(Pair {
                i,
                j,
                bond,
                strength,
                kappa,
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
        c.out.extend([PAD_J, PAD_I]);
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
