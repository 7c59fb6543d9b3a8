//! Dense packings by radius expansion (Potyondy & Cundall 2004, SPEC 5).
//!
//! 1. Radii are drawn uniformly in [R_min, R_max] until the disks' area
//!    reaches `(1 − n)·W·H` for the target porosity `n`.
//! 2. Centres are placed uniformly at random inside four frictionless walls
//!    with radii shrunk to `shrink` of their final size (few overlaps).
//! 3. The radii grow to full size in `stages` steps, each followed by
//!    `steps_per_stage` damped, frictionless DEM steps, then the packing
//!    relaxes for `relax_steps`.
//! 4. Floaters (fewer than 3 contacts) grow by 2% per round and the packing
//!    relaxes `steps_per_stage` steps again, for at most `floater_rounds` rounds.
//!
//! A porosity well below the jamming porosity of frictionless disks (about
//! 0.15 in 2D) leaves overlaps and an isotropic stress in the packing; the
//! sample builder then installs bonds and *resets* contact forces (a
//! per-contact reference gap, see [`crate::contact`]), so the sample starts
//! stress-free. The stress before that reset is reported as
//! `locked_in_stress`.

use crate::error::{check_positive, check_range, Error, Result};
use crate::material::{Material, MaterialTable};
use crate::rng::Rng;
use crate::sim::{Params, Simulation};

/// Packing parameters. SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct PackParams {
    /// Width of the rectangle (m); it spans x ∈ [0, width].
    pub width: f64,
    /// Height of the rectangle (m); y ∈ [0, height].
    pub height: f64,
    /// Smallest radius (m). Paper: 0.3 mm.
    pub rmin: f64,
    /// Largest radius (m). Paper: 0.5 mm.
    pub rmax: f64,
    /// Target area porosity `1 − Σπr²/(W·H)`. Default 0.10 (paper: 8753
    /// disks in 50 × 100 mm at 0.3–0.5 mm).
    pub porosity: f64,
    /// Random seed.
    pub seed: u64,
    /// Worker threads.
    pub threads: usize,
    /// Initial radius factor of the random placement. Default 0.6.
    pub shrink: f64,
    /// Growth stages. Default 10.
    pub stages: u32,
    /// DEM steps after each growth stage. Default 150.
    pub steps_per_stage: u32,
    /// DEM steps of the final relaxation. Default 500.
    pub relax_steps: u32,
    /// Rounds of floater elimination. Default 6.
    pub floater_rounds: u32,
}

impl Default for PackParams {
    fn default() -> Self {
        PackParams {
            width: 0.05,
            height: 0.1,
            rmin: 0.3e-3,
            rmax: 0.5e-3,
            porosity: 0.10,
            seed: 1,
            threads: 1,
            shrink: 0.6,
            stages: 10,
            steps_per_stage: 150,
            relax_steps: 500,
            floater_rounds: 6,
        }
    }
}

/// What the packing reached.
#[derive(Debug, Clone, PartialEq)]
pub struct PackReport {
    /// Number of disks.
    pub particles: usize,
    /// Area porosity `1 − Σπr²/(W·H)`.
    pub porosity: f64,
    /// Mean number of contacts per disk (walls included).
    pub coordination: f64,
    /// Mean pressure of the contact forces before the reset (Pa, compression positive).
    pub locked_in_stress: f64,
    /// Disks with fewer than 3 contacts left.
    pub floaters: usize,
    /// DEM steps used.
    pub steps: u64,
    /// Neighbour-list rebuilds used.
    pub rebuilds: u64,
}

/// A packing: centres and radii, plus its report.
#[derive(Debug, Clone)]
pub struct Packing {
    /// Centres (m).
    pub pos: Vec<[f64; 2]>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// What was reached.
    pub report: PackReport,
}

/// Smallest and largest porosity targets accepted.
pub const POROSITY_RANGE: (f64, f64) = (0.05, 0.25);

impl PackParams {
    /// Validates the parameters; every refusal names the field and the range.
    pub fn validate(&self) -> Result<()> {
        check_positive("width", self.width)?;
        check_positive("height", self.height)?;
        check_positive("rmin", self.rmin)?;
        check_positive("rmax", self.rmax)?;
        if self.rmin > self.rmax {
            return Err(Error::input("rmin", self.rmin, format!("at most rmax = {}", self.rmax)));
        }
        let side = self.width.min(self.height);
        if 4.0 * self.rmax > side {
            return Err(Error::input(
                "rmax",
                self.rmax,
                format!("at most a quarter of the smaller side ({side} m) so that disks fit"),
            ));
        }
        check_range("porosity", self.porosity, POROSITY_RANGE.0, POROSITY_RANGE.1)?;
        check_range("shrink", self.shrink, 0.1, 1.0)?;
        let n_est =
            self.width * self.height * (1.0 - self.porosity) / (std::f64::consts::PI * mean_r2(self.rmin, self.rmax));
        if n_est > 5.0e7 {
            return Err(Error::input(
                "width × height",
                self.width * self.height,
                format!("a sample of at most 5e7 disks (this one needs {n_est:.3e})"),
            ));
        }
        if self.threads == 0 {
            return Err(Error::input("threads", 0, "at least 1"));
        }
        Ok(())
    }
}

fn mean_r2(a: f64, b: f64) -> f64 {
    (a * a + a * b + b * b) / 3.0
}

/// Packs the rectangle. Deterministic for a given seed, whatever `threads`.
pub fn pack(pp: &PackParams) -> Result<Packing> {
    pp.validate()?;
    let mut rng = Rng::new(pp.seed);
    let area = pp.width * pp.height;
    let target = (1.0 - pp.porosity) * area;
    let mut radius = Vec::new();
    let mut solid = 0.0;
    while solid < target {
        let r = rng.range(pp.rmin, pp.rmax);
        solid += std::f64::consts::PI * r * r;
        radius.push(r);
    }
    // Drop the last disk if that brings the porosity closer to the target.
    let last = radius[radius.len() - 1];
    if (solid - std::f64::consts::PI * last * last - target).abs() < (solid - target).abs() && radius.len() > 1 {
        radius.pop();
    }
    let pos: Vec<[f64; 2]> = radius
        .iter()
        .map(|&r| {
            let r0 = r * pp.shrink;
            [rng.range(r0, pp.width - r0), rng.range(r0, pp.height - r0)]
        })
        .collect();
    // Number the disks in space order from the start: they move only locally
    // while packing, so the packing steps already enjoy the locality.
    let order = band_order(&pos, pp.width, pp.height, 2.0 * pp.rmax);
    let pos = permute(&pos, &order);
    let radius = permute(&radius, &order);
    let mut mat = Material::sandstone();
    mat.props.fric = 0.0;
    mat.props.damp_n = 0.3;
    mat.props.pb_emod = 0.0;
    let mats = MaterialTable::new(vec![mat])?;
    let params = Params { local_damping: 0.7, threads: pp.threads, skin_factor: SKIN, ..Params::default() };
    let full = radius.clone();
    let small: Vec<f64> = full.iter().map(|r| r * pp.shrink).collect();
    let n = full.len();
    let mut sim = Simulation::new(pos, small, vec![0; n], mats, params)?;
    let (w, h) = (pp.width, pp.height);
    for (a, b) in [([0.0, 0.0], [w, 0.0]), ([w, 0.0], [w, h]), ([w, h], [0.0, h]), ([0.0, h], [0.0, 0.0])] {
        sim.add_wall(a, b, [0.0; 2], 0.0)?;
    }
    let mut cur = vec![0.0; n];
    for s in 1..=pp.stages {
        let f = pp.shrink + (1.0 - pp.shrink) * s as f64 / pp.stages as f64;
        for k in 0..n {
            cur[k] = full[k] * f;
        }
        sim.set_radii(&cur)?;
        sim.run(pp.steps_per_stage as u64)?;
    }
    sim.run(pp.relax_steps as u64)?;
    let mut floaters = count_floaters(&sim);
    for _ in 0..pp.floater_rounds {
        if floaters == 0 {
            break;
        }
        let coord = sim.coordination();
        cur.copy_from_slice(sim.radii());
        for k in 0..n {
            if coord[k] < 3 {
                cur[k] *= 1.02;
            }
        }
        sim.set_radii(&cur)?;
        sim.run(pp.steps_per_stage as u64)?;
        floaters = count_floaters(&sim);
    }
    let coord = sim.coordination();
    let radius = sim.radii().to_vec();
    let solid: f64 = radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let report = PackReport {
        particles: n,
        porosity: 1.0 - solid / area,
        coordination: coord.iter().map(|&c| c as f64).sum::<f64>() / n as f64,
        locked_in_stress: sim.mean_pressure(area)?,
        floaters,
        steps: sim.step_count(),
        rebuilds: sim.rebuild_count(),
    };
    // Renumber by the final positions (the disks moved a little).
    let order = band_order(sim.positions(), pp.width, pp.height, 2.0 * pp.rmax);
    Ok(Packing { pos: permute(sim.positions(), &order), radius: permute(&radius, &order), report })
}

/// A numbering of the points that keeps neighbours close in memory: the
/// rectangle is cut into bands of width `band` across its shorter side, the
/// bands are taken in order and the points of a band by their coordinate
/// along it. A disk's neighbours then lie in its own band or the next one,
/// at most about two bands' worth of disks away in index, so the pair and
/// gather passes of a step touch a window of memory that stays in cache
/// whatever the size of the sample (random numbering makes every neighbour
/// access a trip to main memory: measured 2.3 times slower per disk at
/// 200,000 disks). Ties are broken by the original index, so the order is
/// deterministic.
pub fn band_order(pos: &[[f64; 2]], width: f64, height: f64, band: f64) -> Vec<usize> {
    // Bands across the shorter side: along x (rows) when the rectangle is
    // taller than wide, along y (columns) otherwise.
    let (across, along) = if width <= height { (1, 0) } else { (0, 1) };
    let band = band.max(f64::MIN_POSITIVE);
    let key = |p: &[f64; 2]| (p[across] / band).floor().max(0.0) as u64;
    let mut order: Vec<usize> = (0..pos.len()).collect();
    order.sort_by(|&a, &b| {
        key(&pos[a]).cmp(&key(&pos[b])).then(pos[a][along].total_cmp(&pos[b][along])).then(a.cmp(&b))
    });
    order
}

/// `v` renumbered: element `k` of the result is `v[order[k]]`.
pub fn permute<T: Copy>(v: &[T], order: &[usize]) -> Vec<T> {
    order.iter().map(|&k| v[k]).collect()
}

fn count_floaters(sim: &Simulation) -> usize {
    sim.coordination().iter().filter(|&&c| c < 3).count()
}

/// Verlet skin (fraction of R_min) while packing: particles travel far as
/// radii grow, and a wide skin trades a few more candidate pairs for about
/// three times fewer neighbour rebuilds (measured: 439 → 140 on 9,000 disks).
const SKIN: f64 = 1.2;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_order_is_a_permutation_in_band_then_coordinate_order() {
        let mut rng = Rng::new(3);
        let pos: Vec<[f64; 2]> = (0..500).map(|_| [rng.range(0.0, 1.0), rng.range(0.0, 3.0)]).collect();
        let order = band_order(&pos, 1.0, 3.0, 0.1);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..500).collect::<Vec<_>>());
        for w in order.windows(2) {
            let (a, b) = (pos[w[0]], pos[w[1]]);
            let (ba, bb) = ((a[1] / 0.1).floor(), (b[1] / 0.1).floor());
            assert!(ba < bb || (ba == bb && a[0] <= b[0]));
        }
        // A wide rectangle is cut into columns instead.
        let wide: Vec<[f64; 2]> = pos.iter().map(|p| [p[1], p[0]]).collect();
        assert_eq!(band_order(&wide, 3.0, 1.0, 0.1), order);
    }

    #[test]
    fn packed_neighbours_are_close_in_index() {
        // 50 x 10 mm at 0.3-0.5 mm: about 1,100 disks, columns of about 12.
        let pp = PackParams { width: 0.05, height: 0.01, ..PackParams::default() };
        let p = pack(&pp).unwrap();
        let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
        let n = p.pos.len();
        let mut sim = Simulation::new(p.pos, p.radius, vec![0; n], mats, Params::default()).unwrap();
        sim.install_bonds(0.05 * pp.rmin).unwrap();
        let worst = sim.pairs().iter().map(|q| q.j - q.i).max().unwrap();
        // Two columns of 1 mm hold about 2 * 10 mm / 0.8 mm * 1.4 = 35 disks.
        assert!(worst < 60, "a contact spans {worst} indices");
    }
}
