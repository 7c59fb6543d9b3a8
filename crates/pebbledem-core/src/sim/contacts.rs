//! The disk–disk contact group: candidate pairs with their history (bonds
//! included), this step's outputs, the adjacency the gather pass reads, and
//! the break log; with their sections of the state format.

use crate::codec::{corrupt, R, W};
use crate::contact::{BreakEvent, BreakMode, Pair, PairOut};
use crate::error::Result;

/// The output the gather pass's padding entries point at: −0.0 everywhere,
/// and x + (−0.0) is x for every x, so a padded sum keeps its bits.
const SENTINEL: PairOut = PairOut { f: [-0.0, -0.0], ti: -0.0, tj: -0.0 };

/// Pairs the adjacency's u32 byte offsets can address (the sentinel's
/// output included): 2²⁷ − 1, about 134 million.
pub(crate) const MAX_PAIRS: usize = (1 << 27) - 1;

/// The adjacency entry of pair `k` for its particle on `side` (0: i, 1: j):
/// the byte offset of the pair's output plus 8 for side j.
#[inline]
pub(crate) fn entry(k: usize, side: u32) -> u32 {
    const _: () = assert!(std::mem::size_of::<PairOut>() == 32);
    ((k as u32) << 5) | (side << 3)
}

/// Pairs, outputs, adjacency and the break log.
#[derive(Debug, Clone)]
pub(crate) struct Contacts {
    /// Candidate pairs, sorted by (i, j), with their history.
    pub pairs: Vec<Pair>,
    /// This step's output of every pair (aligned with `pairs`), then one
    /// more: `out[pairs.len()]` is the sentinel the adjacency pads with.
    pub out: Vec<PairOut>,
    /// Each particle's pair entries, in pair order, as byte offsets into
    /// `out`: `pair · 32 + side · 8` (side 1: the particle is j; a
    /// `PairOut` is 32 bytes with the moments on i and j at +16 and +24, so
    /// `entry + 16` is the particle's own moment and `entry & !31` the
    /// pair's force, with no shift in the gather). In rows of one length
    /// per motion ticket (its particles' largest count), short rows padded
    /// with the sentinel's entry (`pairs.len() · 32 + 8`): the gather
    /// loop's trip count is then the same across a ticket, where a count per
    /// particle mispredicted. Derived.
    pub adj: Vec<u32>,
    /// Per motion ticket: where its rows start in `adj`, and their length.
    pub rows: Vec<(usize, usize)>,
    /// Every bond break so far, in order.
    pub breaks: Vec<BreakEvent>,
    /// The material pair of each group of four pairs, or a mark that
    /// they mix pairs (`crate::contact::disk_disk::group_keys`). Derived,
    /// refreshed at the start of every segment (the materials of the disks
    /// may change between runs).
    pub gkeys: Vec<u32>,
}

impl Contacts {
    /// No pairs yet.
    pub fn new() -> Self {
        Contacts {
            pairs: Vec::new(),
            out: vec![SENTINEL],
            adj: Vec::new(),
            rows: Vec::new(),
            breaks: Vec::new(),
            gkeys: Vec::new(),
        }
    }

    /// Zeroed outputs for the current pairs, and the sentinel after them.
    pub fn reset_outputs(&mut self) {
        self.out.clear();
        self.out.reserve_exact(self.pairs.len() + 1);
        self.out.resize(self.pairs.len(), PairOut::default());
        self.out.push(SENTINEL);
    }

    /// The adjacency of the pairs for `n` particles, in rows per ticket of
    /// `chunk` particles (see [`Contacts::adj`]).
    pub fn build_adjacency(&mut self, n: usize, chunk: usize) {
        assert!(self.pairs.len() < MAX_PAIRS, "{} pairs: at most {MAX_PAIRS} (u32 byte offsets)", self.pairs.len());
        let mut off = vec![0u32; n + 1];
        for p in &self.pairs {
            off[p.i as usize + 1] += 1;
            off[p.j as usize + 1] += 1;
        }
        for k in 0..n {
            off[k + 1] += off[k];
        }
        let mut csr = vec![0u32; off[n] as usize];
        let mut fill: Vec<u32> = off[..n].to_vec();
        for (k, p) in self.pairs.iter().enumerate() {
            let e = entry(k, 0);
            csr[fill[p.i as usize] as usize] = e;
            fill[p.i as usize] += 1;
            csr[fill[p.j as usize] as usize] = entry(k, 1);
            fill[p.j as usize] += 1;
        }
        let sentinel = entry(self.pairs.len(), 1);
        self.adj.clear();
        self.rows.clear();
        for t in 0..n.div_ceil(chunk).max(1) {
            let r = t * chunk..((t + 1) * chunk).min(n);
            let len = r.clone().map(|k| (off[k + 1] - off[k]) as usize).max().unwrap_or(0);
            self.rows.push((self.adj.len(), len));
            for k in r {
                let own = &csr[off[k] as usize..off[k + 1] as usize];
                self.adj.extend_from_slice(own);
                self.adj.extend(std::iter::repeat(sentinel).take(len - own.len()));
            }
        }
    }

    /// True when the outputs are one row a pair plus the sentinel's and
    /// every adjacency entry is an [`entry`]: the byte offset of one of
    /// those rows (`e >> 5` at most the pair count) plus 0 or 8. The gather
    /// reads the force at `e & !31` and the moment at `e + 16` unchecked on
    /// the strength of this test.
    pub fn entries_valid(&self) -> bool {
        let np = self.pairs.len();
        self.out.len() == np + 1 && self.adj.iter().all(|&e| (e >> 5) as usize <= np && e & 0b10111 == 0)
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
        let mut c = Contacts::new();
        c.out.clear();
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
        c.out.push(SENTINEL);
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
