//! The critical time step of the whole linearised disk assembly (issue 16):
//! the central-difference update is stable for `Δt < 2/ω_max`, `ω_max` the
//! highest natural frequency of `M⁻¹K`, K the stiffness of the links that
//! carry force now. The per-disk bound of [`Simulation::critical_dt`] (SPEC 3)
//! is a local, conservative estimate; this is the system's own value,
//! found by Lanczos iterations on `A = M^-1/2 K M^-1/2`, matrix-free (each
//! iteration one pass over the links).
//!
//! Links: an intact bond's normal, shear and bending springs (`k̄_n Ā`,
//! `k̄_s Ā`, `k̄_n Ī`) and every candidate pair's normal and shear springs
//! (`k_n`, `k_s`), acting at the contact point (shear through the arms
//! `R + g/2`), no slip; every candidate wall or body face adds `k_n = 2tE*`
//! and `k_s` to its disk alone (walls are held). Candidates (within the
//! skin), not only touching pairs, because any of them may close before the
//! next rebuild: the same set the per-disk bound sums. Fixed disks are held.
//! The sums run in a fixed order on one thread: the result does not depend on
//! the thread count. With dashpots a second Lanczos run on the damping matrix
//! `M^-1/2 C M^-1/2` (the same links, `c = 2β·sqrt(m_c k)` for normal and
//! shear) gives its top rate μ_max, and [`SystemStep::bound`] shortens the
//! step to the damped central-difference limit. `benches/studies/timestep.py` assembles the touching links and
//! bonds for ARPACK; on the cutting rocks the two agree to 1e-6.

use nalgebra::{DMatrix, SymmetricEigen};

use super::Simulation;
use crate::contact::law::{bond_section, linear_kn, rolling_stiffness};
use crate::contact::BOND_INTACT;
use crate::error::{Error, Result};
use crate::rng::Rng;
use crate::wall::nearest_feature;

/// What [`Simulation::system_critical_dt`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemStep {
    /// Largest Ritz value's square root (rad/s): ω_max from below.
    pub omega_max: f64,
    /// `2/ω_max` (s), no safety factor.
    pub critical_dt: f64,
    /// The per-disk estimate (s, no safety factor), for comparison.
    pub per_disk_dt: f64,
    /// Lanczos iterations done.
    pub iterations: usize,
    /// Residual norm of the top Ritz pair (1/s²): an eigenvalue of A lies
    /// within this of ω_max².
    pub residual: f64,
    /// Links counted (bonds, candidate pairs and candidate wall contacts).
    pub links: usize,
    /// Largest eigenvalue μ_max of `M^-1/2 C M^-1/2` (1/s), C the dashpots'
    /// damping matrix (0 without dashpots).
    pub damping_max: f64,
}

impl SystemStep {
    /// The critical step from ω_max² widened by the residual and from the
    /// dashpots: `ω²Δt² + 2μΔt < 4` (a damped oscillator's central-difference
    /// limit, `2(sqrt(1 + ζ²) − ζ)/ω` with `μ = 2ζω`) with the extremes of
    /// both spectra, so `Δt = (sqrt(μ² + 4ω²) − μ)/ω²`; `2/ω` without dashpots.
    /// None when no estimate was made.
    pub fn bound(&self) -> Option<f64> {
        let w2 = self.omega_max * self.omega_max + self.residual;
        if self.iterations == 0 || !(self.omega_max > 0.0) {
            None
        } else if self.damping_max > 0.0 {
            let mu = self.damping_max;
            Some(((mu * mu + 4.0 * w2).sqrt() - mu) / w2)
        } else {
            Some(2.0 / w2.sqrt())
        }
    }
}

/// One spring set between two degrees-of-freedom blocks (`j = None`: a wall).
struct Link {
    i: usize,
    j: Option<usize>,
    n: [f64; 2],
    ai: f64,
    aj: f64,
    kn: f64,
    ks: f64,
    kb: f64,
    /// Dashpot coefficients (N·s/m), normal and shear.
    cn: f64,
    cs: f64,
}

impl Simulation {
    /// The system's critical step by `iterations` Lanczos steps (at least 2;
    /// 60–100 converge the top eigenvalue to a fraction of a percent on the
    /// cutting rocks). Every disk fixed or no link: the per-disk estimate.
    pub fn system_critical_dt(&self, iterations: usize) -> Result<SystemStep> {
        if !(2..=10_000).contains(&iterations) {
            return Err(Error::input("iterations", iterations, "an integer in [2, 10000]"));
        }
        Ok(self.system_estimate(self.critical_dt(), iterations))
    }

    /// [`Simulation::system_critical_dt`] with the per-disk bound already at
    /// hand (the rebuild has just computed it).
    pub(super) fn system_estimate(&self, per_disk_dt: f64, iterations: usize) -> SystemStep {
        let ps = &self.particles;
        let n = ps.len();
        // Degrees of freedom: 3 per free disk; M^-1/2 on each.
        let mut dof = vec![usize::MAX; n];
        let mut scale = Vec::new();
        for k in 0..n {
            if !ps.fixed[k] {
                dof[k] = scale.len();
                let (a, b) = (ps.inv_mass[k].sqrt(), ps.inv_inertia[k].sqrt());
                scale.extend_from_slice(&[a, a, b]);
            }
        }
        let links = self.links(&dof);
        if scale.is_empty() || links.is_empty() {
            return SystemStep {
                omega_max: 2.0 / per_disk_dt,
                critical_dt: per_disk_dt,
                per_disk_dt,
                iterations: 0,
                residual: 0.0,
                links: links.len(),
                damping_max: 0.0,
            };
        }
        let (lam, residual, k) = lanczos_top(&links, &dof, &scale, iterations, |l| (l.kn, l.ks, l.kb));
        // The dashpots' spectrum, only when there are any (none: no work, and
        // the undamped step keeps its bits).
        let damping_max = if links.iter().any(|l| l.cn > 0.0 || l.cs > 0.0) {
            lanczos_top(&links, &dof, &scale, iterations, |l| (l.cn, l.cs, 0.0)).0.max(0.0)
        } else {
            0.0
        };
        let omega = lam.max(0.0).sqrt();
        SystemStep {
            omega_max: omega,
            critical_dt: if omega > 0.0 { 2.0 / omega } else { per_disk_dt },
            per_disk_dt,
            iterations: k,
            residual,
            links: links.len(),
            damping_max,
        }
    }
    /// The links that carry force now (see the module doc); `dof[k]` is
    /// `usize::MAX` for a held disk, and links between two held disks are left out.
    fn links(&self, dof: &[usize]) -> Vec<Link> {
        let ps = &self.particles;
        let t = self.params.thickness;
        let mut out = Vec::new();
        for p in &self.contacts.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            if dof[i] == usize::MAX && dof[j] == usize::MAX {
                continue;
            }
            let bonded = p.bond == BOND_INTACT;
            let g = self.pair_gap(p);
            let props = self.mats.pair(ps.mat[i], ps.mat[j]);
            let (ri, rj) = (ps.radius[i], ps.radius[j]);
            // A far bonded pair (kept in the list for its bond) cannot touch
            // before the next rebuild; every other pair is a candidate.
            let candidate = g < self.clock.skin;
            let (mut kn, mut ks, mut kb) = (0.0, 0.0, 0.0);
            let kn_lin = linear_kn(props.emod, ri, rj, t, 1.0 / (ri + rj));
            if candidate {
                kn = kn_lin;
                ks = kn / props.kratio;
                if !bonded && props.rr_fric > 0.0 {
                    // rolling resistance: a spring on the relative rotation
                    kb = rolling_stiffness::<f64>(ks, ri, rj, 1.0 / (ri + rj)).0;
                }
            }
            if !bonded && !candidate {
                continue;
            }
            // The dashpots act on touching and bonded pairs, with the contact's
            // linear stiffness and the reduced mass (contact::law).
            let imsum = ps.inv_mass[i] + ps.inv_mass[j];
            let mc = if imsum > 0.0 { 1.0 / imsum } else { 0.0 };
            let cn = 2.0 * props.damp_n * (mc * kn_lin).sqrt();
            let cs = 2.0 * props.damp_s * (mc * kn_lin / props.kratio).sqrt();
            if bonded {
                let (_, area, inertia) = bond_section(props.pb_rmul, ri, rj, t);
                let kbn = props.pb_emod / (ri + rj);
                kn += kbn * area;
                ks += kbn / props.pb_kratio * area;
                kb = kbn * inertia;
            }
            let d = [ps.pos[j][0] - ps.pos[i][0], ps.pos[j][1] - ps.pos[i][1]];
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if !(len > 0.0) {
                continue;
            }
            out.push(Link {
                i,
                j: Some(j),
                n: [d[0] / len, d[1] / len],
                ai: ri + 0.5 * g,
                aj: rj + 0.5 * g,
                kn,
                ks,
                kb,
                cn,
                cs,
            });
        }
        for c in &self.boundary.wcs {
            let k = c.p as usize;
            if dof[k] == usize::MAX {
                continue;
            }
            let (q, _) = nearest_feature(self.boundary.faces(c.w as usize), ps.pos[k]);
            let d = [ps.pos[k][0] - q[0], ps.pos[k][1] - q[1]];
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if !(len > 0.0) {
                continue;
            }
            let props = self.mats.pair(ps.mat[k], ps.mat[k]);
            let kn = 2.0 * t * props.emod;
            let ks = kn / props.kratio;
            // A body's own dashpot replaces the material's normal one (contact::disk_wall).
            let damp_n = self.boundary.walls[c.w as usize].damp_n.unwrap_or(props.damp_n);
            let mk = if ps.inv_mass[k] > 0.0 { 1.0 / ps.inv_mass[k] } else { 0.0 };
            // The wall side is held: the disk's block alone, arm R.
            out.push(Link {
                i: k,
                j: None,
                n: [d[0] / len, d[1] / len],
                ai: ps.radius[k],
                aj: 0.0,
                kn,
                ks,
                kb: if props.rr_fric > 0.0 { ks * ps.radius[k] * ps.radius[k] } else { 0.0 },
                cn: 2.0 * damp_n * (mk * kn).sqrt(),
                cs: 2.0 * props.damp_s * (mk * ks).sqrt(),
            });
        }
        out
    }
}

/// Lanczos without reorthogonalisation on `A = M^-1/2 Bᵀ D B M^-1/2`, D the
/// links' (normal, shear, bending) coefficients from `coef` (stiffnesses or
/// dashpots): the top Ritz value, its residual and the iterations done. The
/// top Ritz value converges first; lost orthogonality only adds copies of
/// converged values.
fn lanczos_top(
    links: &[Link],
    dof: &[usize],
    scale: &[f64],
    iterations: usize,
    coef: impl Fn(&Link) -> (f64, f64, f64),
) -> (f64, f64, usize) {
    let m = scale.len();
    let apply = |v: &[f64], w: &mut [f64]| {
        w.iter_mut().for_each(|x| *x = 0.0);
        let u = |d: usize, c: usize| if d == usize::MAX { 0.0 } else { v[d + c] * scale[d + c] };
        for l in links {
            let (di, dj) = (dof[l.i], l.j.map_or(usize::MAX, |j| dof[j]));
            let (kn, ks, kb) = coef(l);
            let t = [-l.n[1], l.n[0]];
            let du = [u(dj, 0) - u(di, 0), u(dj, 1) - u(di, 1)];
            let dn = l.n[0] * du[0] + l.n[1] * du[1];
            let ds = t[0] * du[0] + t[1] * du[1] - (l.ai * u(di, 2) + l.aj * u(dj, 2));
            let dr = u(dj, 2) - u(di, 2);
            let (fn_, fs, fb) = (kn * dn, ks * ds, kb * dr);
            // w = Bᵀ f, B the link's rows (normal, shear, bending).
            if di != usize::MAX {
                w[di] += -fn_ * l.n[0] - fs * t[0];
                w[di + 1] += -fn_ * l.n[1] - fs * t[1];
                w[di + 2] += -fs * l.ai - fb;
            }
            if dj != usize::MAX {
                w[dj] += fn_ * l.n[0] + fs * t[0];
                w[dj + 1] += fn_ * l.n[1] + fs * t[1];
                w[dj + 2] += -fs * l.aj + fb;
            }
        }
        for (x, s) in w.iter_mut().zip(scale) {
            *x *= s;
        }
    };
    let mut rng = Rng::new(0x5e_ed0f_1a9c);
    let mut v: Vec<f64> = (0..m).map(|_| rng.range(-1.0, 1.0)).collect();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    v.iter_mut().for_each(|x| *x /= norm);
    let mut v_prev = vec![0.0; m];
    let mut w = vec![0.0; m];
    let (mut alpha, mut beta) = (Vec::new(), Vec::new());
    let mut b_prev = 0.0;
    for _ in 0..iterations.min(m) {
        apply(&v, &mut w);
        for (x, p) in w.iter_mut().zip(&v_prev) {
            *x -= b_prev * p;
        }
        let a: f64 = w.iter().zip(&v).map(|(x, y)| x * y).sum();
        for (x, y) in w.iter_mut().zip(&v) {
            *x -= a * y;
        }
        alpha.push(a);
        let b = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        beta.push(b);
        if !(b > 1e-12 * a.abs()) {
            break;
        }
        std::mem::swap(&mut v_prev, &mut v);
        for (x, y) in v.iter_mut().zip(&w) {
            *x = y / b;
        }
        b_prev = b;
    }
    let k = alpha.len();
    let tri = DMatrix::from_fn(k, k, |r, c| {
        if r == c {
            alpha[r]
        } else if r + 1 == c {
            beta[r]
        } else if c + 1 == r {
            beta[c]
        } else {
            0.0
        }
    });
    let eig = SymmetricEigen::new(tri);
    let (top, lam) = eig.eigenvalues.iter().copied().enumerate().fold((0, f64::NEG_INFINITY), |best, (i, x)| {
        if x > best.1 {
            (i, x)
        } else {
            best
        }
    });
    let residual = beta[k - 1] * eig.eigenvectors[(k - 1, top)].abs();
    (lam, residual, k)
}
