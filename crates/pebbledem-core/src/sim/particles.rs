//! The particle group: the disks' state as a struct of arrays, their masses,
//! and their section of the state format.

use crate::codec::{R, W};
use crate::error::Result;
use crate::material::MaterialTable;

/// Every per-disk array of a simulation, one entry per disk.
#[derive(Debug, Clone)]
pub(crate) struct Particles {
    /// Centres (m).
    pub pos: Vec<[f64; 2]>,
    /// Velocities at the last half step (m/s).
    pub vel: Vec<[f64; 2]>,
    /// Rotations (rad).
    pub rot: Vec<f64>,
    /// Angular velocities (rad/s).
    pub omega: Vec<f64>,
    /// Resultant forces of the last step (N).
    pub force: Vec<[f64; 2]>,
    /// Resultant moments of the last step (N·m).
    pub moment: Vec<f64>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// Material ids.
    pub mat: Vec<u8>,
    /// Fixed flags (every degree of freedom held).
    pub fixed: Vec<bool>,
    /// Masses (kg, unscaled); derived.
    pub mass: Vec<f64>,
    /// Inverse scaled masses, 0 when fixed; derived.
    pub inv_mass: Vec<f64>,
    /// Inverse scaled moments of inertia, 0 when fixed; derived.
    pub inv_inertia: Vec<f64>,
    /// Applied forces (N).
    pub ext_force: Vec<[f64; 2]>,
    /// Applied moments (N·m).
    pub ext_moment: Vec<f64>,
    /// Positions at the last neighbour rebuild (m).
    pub pos_ref: Vec<[f64; 2]>,
}

impl Particles {
    /// Disks at rest at `pos` (validated by the caller).
    pub fn new(pos: Vec<[f64; 2]>, radius: Vec<f64>, mat: Vec<u8>) -> Self {
        let n = pos.len();
        Particles {
            vel: vec![[0.0; 2]; n],
            rot: vec![0.0; n],
            omega: vec![0.0; n],
            force: vec![[0.0; 2]; n],
            moment: vec![0.0; n],
            fixed: vec![false; n],
            mass: vec![0.0; n],
            inv_mass: vec![0.0; n],
            inv_inertia: vec![0.0; n],
            ext_force: vec![[0.0; 2]; n],
            ext_moment: vec![0.0; n],
            pos_ref: pos.clone(),
            pos,
            radius,
            mat,
        }
    }

    /// Number of disks.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Recomputes masses and inverse inertias (`m = ρπR²t`, `I = mR²/2`,
    /// both scaled by `density_scale`; zero inverses for fixed disks).
    pub fn update_masses(&mut self, mats: &MaterialTable, thickness: f64, density_scale: f64) {
        let (t, s) = (thickness, density_scale);
        for k in 0..self.pos.len() {
            let r = self.radius[k];
            let m = mats.materials()[self.mat[k] as usize].density * std::f64::consts::PI * r * r * t;
            self.mass[k] = m;
            if self.fixed[k] {
                self.inv_mass[k] = 0.0;
                self.inv_inertia[k] = 0.0;
            } else {
                self.inv_mass[k] = 1.0 / (m * s);
                self.inv_inertia[k] = 1.0 / (0.5 * m * s * r * r);
            }
        }
    }

    /// The smallest radius (m).
    pub fn rmin(&self) -> f64 {
        self.radius.iter().cloned().fold(f64::INFINITY, f64::min)
    }

    /// Writes the particle section: the count, then each disk's fields.
    pub fn encode(&self, w: &mut W) {
        let n = self.pos.len();
        w.len(n);
        for k in 0..n {
            w.v2(self.pos[k]);
            w.v2(self.vel[k]);
            w.f64(self.rot[k]);
            w.f64(self.omega[k]);
            w.v2(self.force[k]);
            w.f64(self.moment[k]);
            w.f64(self.radius[k]);
            w.u8(self.mat[k]);
            w.u8(self.fixed[k] as u8);
            w.v2(self.ext_force[k]);
            w.f64(self.ext_moment[k]);
            w.v2(self.pos_ref[k]);
        }
    }

    /// Reads what [`Particles::encode`] wrote (masses left to
    /// [`Particles::update_masses`]).
    pub fn decode(r: &mut R<'_>) -> Result<Particles> {
        let n = r.len("particles", 120)?;
        let mut p = Particles::new(Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        p.pos_ref = Vec::with_capacity(n);
        for _ in 0..n {
            p.pos.push(r.v2("positions")?);
            p.vel.push(r.v2("velocities")?);
            p.rot.push(r.f64("rotations")?);
            p.omega.push(r.f64("angular velocities")?);
            p.force.push(r.v2("forces")?);
            p.moment.push(r.f64("moments")?);
            p.radius.push(r.f64("radii")?);
            p.mat.push(r.u8("material ids")?);
            p.fixed.push(r.u8("fixed flags")? == 1);
            p.ext_force.push(r.v2("external forces")?);
            p.ext_moment.push(r.f64("external moments")?);
            p.pos_ref.push(r.v2("reference positions")?);
        }
        p.mass = vec![0.0; n];
        p.inv_mass = vec![0.0; n];
        p.inv_inertia = vec![0.0; n];
        Ok(p)
    }
}
