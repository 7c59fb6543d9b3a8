//! Diagnostics read off a simulation: stresses, energies, contact and bond
//! tables, coordination, checksums and memory. Nothing here changes the state.

use crate::contact::{BreakMode, Pair, PairOut, BOND_INTACT, BOND_NONE};
use crate::error::{check_positive, Result};
use crate::sim::{dist, Simulation};
use crate::wall::{nearest_feature, WallContact};

/// The pairs that carry force now (linear part active or bond intact), as
/// columns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContactTable {
    /// First particle of each contact.
    pub i: Vec<u32>,
    /// Second particle.
    pub j: Vec<u32>,
    /// Linear normal force (N, compression positive).
    pub normal_force: Vec<f64>,
    /// Total force on j, x (N).
    pub force_x: Vec<f64>,
    /// Total force on j, y (N).
    pub force_y: Vec<f64>,
    /// Gap (m; negative when overlapping).
    pub gap: Vec<f64>,
    /// Whether the pair carries an intact bond.
    pub bonded: Vec<bool>,
}

/// Every bond, intact or broken, as columns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BondTable {
    /// First particle.
    pub i: Vec<u32>,
    /// Second particle.
    pub j: Vec<u32>,
    /// Bond state (`BOND_INTACT` or `BOND_BROKEN`).
    pub state: Vec<u8>,
    /// Bond normal force (N, tension positive).
    pub normal_force: Vec<f64>,
    /// Bond shear force (N).
    pub shear_force: Vec<f64>,
    /// Bond moment (N·m).
    pub moment: Vec<f64>,
    /// The bond's factor on its material's tensile strength σ̄_c (1 without a spread).
    pub ten_factor: Vec<f64>,
    /// The bond's factor on its material's cohesion c̄ (1 without a spread).
    pub coh_factor: Vec<f64>,
}

/// Mode of a break, as a small integer for arrays (0 tension, 1 shear).
pub fn break_mode_code(m: BreakMode) -> u8 {
    match m {
        BreakMode::Tension => 0,
        BreakMode::Shear => 1,
    }
}

impl Simulation {
    /// Average stress tensor of the contact forces over a region of `area`
    /// (m², in the plane): `σ = −Σ f ⊗ l / (area·t)`, tension positive,
    /// returned as `[σ_xx, σ_xy, σ_yy]` (Pa). `l` is the branch vector from i
    /// to j (walls: from the contact point to the centre).
    pub fn average_stress(&self, area: f64) -> Result<[f64; 3]> {
        check_positive("area", area)?;
        let pos = &self.particles.pos;
        let mut s = [0.0; 3];
        for (p, o) in self.contacts.pairs.iter().zip(&self.contacts.out) {
            let (i, j) = (p.i as usize, p.j as usize);
            let l = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
            s[0] += o.f[0] * l[0];
            s[1] += 0.5 * (o.f[0] * l[1] + o.f[1] * l[0]);
            s[2] += o.f[1] * l[1];
        }
        for c in &self.boundary.wcs {
            let (cp, _) = nearest_feature(self.boundary.faces(c.w as usize), pos[c.p as usize]);
            let l = [pos[c.p as usize][0] - cp[0], pos[c.p as usize][1] - cp[1]];
            s[0] += c.f[0] * l[0];
            s[1] += 0.5 * (c.f[0] * l[1] + c.f[1] * l[0]);
            s[2] += c.f[1] * l[1];
        }
        let v = area * self.params.thickness;
        Ok([-s[0] / v, -s[1] / v, -s[2] / v])
    }

    /// Mean pressure of the contact forces (Pa, compression positive).
    pub fn mean_pressure(&self, area: f64) -> Result<f64> {
        let s = self.average_stress(area)?;
        Ok(-(s[0] + s[2]) / 2.0)
    }

    /// Gap of pair `p` (m; negative when overlapping).
    pub fn pair_gap(&self, p: &Pair) -> f64 {
        let (i, j) = (p.i as usize, p.j as usize);
        let ps = &self.particles;
        dist(ps.pos[i], ps.pos[j]) - ps.radius[i] - ps.radius[j]
    }

    /// Pairs that carry force now: linear part active or bond intact.
    pub fn active_contacts(&self) -> usize {
        self.contacts.pairs.iter().filter(|p| carries_force(p)).count()
    }

    /// Intact bonds.
    pub fn intact_bonds(&self) -> usize {
        self.contacts.pairs.iter().filter(|p| p.bond == BOND_INTACT).count()
    }

    /// The pairs that carry force now, with their forces and gaps.
    pub fn contact_table(&self) -> ContactTable {
        let mut t = ContactTable::default();
        for (p, o) in self.contacts.pairs.iter().zip(&self.contacts.out) {
            if carries_force(p) {
                t.i.push(p.i);
                t.j.push(p.j);
                t.normal_force.push(p.lin_fn);
                t.force_x.push(o.f[0]);
                t.force_y.push(o.f[1]);
                t.gap.push(self.pair_gap(p));
                t.bonded.push(p.bond == BOND_INTACT);
            }
        }
        t
    }

    /// Every bond, intact or broken, with its forces.
    pub fn bond_table(&self) -> BondTable {
        let mut t = BondTable::default();
        for p in self.contacts.pairs.iter().filter(|p| p.bond != BOND_NONE) {
            t.ten_factor.push(p.ten_factor());
            t.coh_factor.push(p.coh_factor());
            t.i.push(p.i);
            t.j.push(p.j);
            t.state.push(p.bond);
            t.normal_force.push(p.bond_fn);
            t.shear_force.push(p.bond_fs);
            // (a broken bond's slot holds the contact's rolling moment, not the bond's)
            t.moment.push(if p.bond == BOND_INTACT { p.bond_m } else { 0.0 });
        }
        t
    }

    /// Contacts per particle (active pairs and wall contacts touching it).
    pub fn coordination(&self) -> Vec<u32> {
        let mut c = vec![0u32; self.particles.len()];
        for p in self.contacts.pairs.iter().filter(|p| carries_force(p)) {
            c[p.i as usize] += 1;
            c[p.j as usize] += 1;
        }
        for w in &self.boundary.wcs {
            if w.lin_fn > 0.0 {
                c[w.p as usize] += 1;
            }
        }
        c
    }

    /// Kinetic energy, translational plus rotational (J, unscaled masses).
    pub fn kinetic_energy(&self) -> f64 {
        let ps = &self.particles;
        let mut e = 0.0;
        for k in 0..ps.len() {
            let m = ps.mass[k];
            let r = ps.radius[k];
            e += 0.5 * m * (ps.vel[k][0].powi(2) + ps.vel[k][1].powi(2)) + 0.25 * m * r * r * ps.omega[k].powi(2);
        }
        e
    }

    /// FNV-1a hash of the bits of every position and rotation: equal
    /// checksums mean bit-identical states.
    pub fn state_checksum(&self) -> u64 {
        let ps = &self.particles;
        let mut bytes = Vec::with_capacity(24 * ps.len());
        for k in 0..ps.len() {
            for x in [ps.pos[k][0], ps.pos[k][1], ps.rot[k]] {
                bytes.extend_from_slice(&x.to_bits().to_le_bytes());
            }
        }
        crate::codec::fnv(&bytes)
    }

    /// Free disks at rest (zero velocity and spin): with sleeping on
    /// ([`crate::Sleep`]) the disks asleep.
    pub fn resting(&self) -> usize {
        let ps = &self.particles;
        (0..ps.len()).filter(|&k| !ps.fixed[k] && ps.vel[k] == [0.0; 2] && ps.omega[k] == 0.0).count()
    }

    /// Bytes held per particle by the state, contacts included.
    pub fn bytes_per_particle(&self) -> f64 {
        use std::mem::size_of;
        let n = self.particles.len();
        let per_particle = 5 * size_of::<[f64; 2]>() // pos, vel, force, ext_force, pos_ref
            + 7 * size_of::<f64>() // rot, omega, moment, radius, mass, inv_mass, inv_inertia
            + size_of::<f64>() // ext_moment
            + 2 // mat, fixed
            + size_of::<u32>(); // wc_off
        let total = per_particle * n
            + self.contacts.pairs.capacity() * size_of::<Pair>()
            + self.contacts.out.capacity() * size_of::<PairOut>()
            + self.contacts.adj.capacity() * size_of::<u32>()
            + self.contacts.rows.capacity() * size_of::<crate::sim::Row>()
            + self.boundary.wcs.capacity() * size_of::<WallContact>();
        total as f64 / n as f64
    }
}

/// Linear part active or bond intact.
#[inline]
fn carries_force(p: &Pair) -> bool {
    p.bond == BOND_INTACT || p.lin_fn > 0.0
}
