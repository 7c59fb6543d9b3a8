//! The disk–disk kernel: geometry of a pair, the linear law and the bond law,
//! the pair's force and moments. Pairs are processed in blocks of
//! [`GEO_BLOCK`] whose square roots and reciprocals are computed first in one
//! loop that vectorises; the laws then no longer wait on sqrt → div latency
//! pair after pair. Same operations as one pair at a time, so the same bits.

use super::law::{bond_law, linear_kn, linear_law};
use super::{BreakEvent, Kin, Law, Pair, PairGeom, PairOut, BOND_INTACT};
use crate::material::MaterialTable;

/// What every kernel reads of the disks and the run: the particle arrays of
/// this step (read-only while the pair pass runs), the material table, the
/// thickness and the time step.
#[derive(Clone, Copy)]
pub(crate) struct KernelCtx<'a> {
    /// Positions (m).
    pub pos: &'a [[f64; 2]],
    /// Velocities (m/s).
    pub vel: &'a [[f64; 2]],
    /// Angular velocities (rad/s).
    pub omega: &'a [f64],
    /// Radii (m).
    pub radius: &'a [f64],
    /// Material ids.
    pub mat: &'a [u8],
    /// Inverse (scaled) masses, 0 for fixed disks.
    pub inv_mass: &'a [f64],
    /// Material table.
    pub mats: &'a MaterialTable,
    /// Out-of-plane thickness (m).
    pub thick: f64,
    /// Time step (s).
    pub dt: f64,
}

/// Pairs per block of [`GeoBlock`].
pub(crate) const GEO_BLOCK: usize = 16;

/// Geometry of a block of pairs: centre offset `d` (j − i), `|d|²`, `|d|`,
/// `1/|d|` and `1/(R_i + R_j)`, exactly as the kernel would compute them.
pub(crate) struct GeoBlock {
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
    pub(crate) fn fill(&mut self, pairs: &[Pair], pos: &[[f64; 2]], radius: &[f64]) {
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

/// Disk–disk kernel for lane `l` of a filled [`GeoBlock`]: geometry, linear
/// law, bond law; updates the pair's history, writes its output and returns
/// the break, if its bond broke (step and time are filled in by the caller).
#[inline]
pub(crate) fn pair_kernel(
    p: &mut Pair,
    o: &mut PairOut,
    geo: &GeoBlock,
    l: usize,
    cx: &KernelCtx<'_>,
) -> Option<BreakEvent> {
    let (pos, vel, omega, radius) = (cx.pos, cx.vel, cx.omega, cx.radius);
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
    let (mi, mj) = (cx.mat[i], cx.mat[j]);
    let props = cx.mats.pair(mi, mj);
    let law = Law { props, der: cx.mats.pair_derived(mi, mj), dt: cx.dt };
    let inv_l = geo.inv_l[l];
    let kn = linear_kn(props, ri, rj, cx.thick, inv_l);
    let imsum = cx.inv_mass[i] + cx.inv_mass[j];
    let mc = if imsum > 0.0 && (props.damp_n > 0.0 || props.damp_s > 0.0) { 1.0 / imsum } else { 0.0 };
    let (lin_fn, mut fnt, mut fst) = linear_law(&law, &mut p.gref, &mut p.fs, &kin, kn, mc, bonded);
    p.lin_fn = lin_fn;
    let mut m = 0.0;
    let mut event = None;
    if bonded {
        let geom = PairGeom { ri, rj, t: cx.thick, inv_l };
        if let Some(mode) = bond_law(p, &kin, omega[j] - omega[i], &law, &geom) {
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

/// True when any output of a pair is infinite or NaN (exponent bits all set).
#[inline]
pub(crate) fn non_finite(o: &PairOut) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    let e = |x: f64| x.to_bits() & EXP == EXP;
    e(o.f[0]) | e(o.f[1]) | e(o.ti) | e(o.tj)
}
