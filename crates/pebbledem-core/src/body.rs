//! Rigid bodies: translation-only polygons (the PDC cutter of SPEC 4 and 7;
//! one body of several polygons for the cutters of one bit)
//! whose faces are walls, moved kinematically or by Newton's law under the
//! rock's contact forces, the weight on bit, the composite impact and, in x,
//! the drive chain ([`crate::drive`]); in y, optionally, the axial
//! drill-string stage ([`crate::drive::Axial`]).

use crate::drive::{Axial, Drive, Impact};
use crate::wall::Wall;

/// How a rigid body moves.
#[derive(Debug, Clone, PartialEq)]
pub enum BodyMotion {
    /// Velocity prescribed (a scratch test at constant depth and speed).
    Kinematic,
    /// Newton's law under the rock's contact forces, the impact load and the
    /// weight on bit; horizontally through the drive chain when one is given.
    Dynamic,
}

/// A translation-only rigid body (its orientation is held) whose contact
/// geometry is a closed polygon of walls: exact faces, with the disks' own
/// contact law. The rock's contact forces on its walls are summed into the
/// body's force each step.
#[derive(Debug, Clone)]
pub struct Body {
    /// Indices of the walls that make up the body.
    pub walls: Vec<usize>,
    /// The number of walls of each closed polygon the body is made of, in
    /// the order of `walls` (one part: `[walls.len()]`). A disk makes one
    /// contact per (disk, part), at the part's nearest feature, held on the
    /// part's first wall.
    pub parts: Vec<usize>,
    /// Mass (kg): the cutter's, pulled by the drive chain.
    pub mass: f64,
    /// Vertical inertia (kg); the body's mass unless set.
    pub mass_v: f64,
    /// Velocity (m/s).
    pub vel: [f64; 2],
    /// Displacement since the body was added (m).
    pub disp: [f64; 2],
    /// Force of the disks on the body in the last step (N).
    pub contact_force: [f64; 2],
    /// Work done by the body on the rock since it was added (J):
    /// `−Σ F_contact · Δx` over every step, `F_contact` the disks' force on
    /// the body and `Δx` the body's displacement in that step.
    pub work: f64,
    /// Motion law.
    pub motion: BodyMotion,
    /// Composite impact load and weight on bit (zero for none).
    pub impact: Impact,
    /// Horizontal drive chain (dynamic bodies); `None`: free in x.
    pub drive: Option<Drive>,
    /// Axial drill-string stage (dynamic bodies); `None`: the weight on bit
    /// presses the body directly and it answers with `mass_v`.
    pub axial: Option<Axial>,
}

impl Body {
    /// A body at velocity `vel` made of the walls `walls`, with no load and
    /// no drive.
    pub fn new(walls: Vec<usize>, mass: f64, vel: [f64; 2], motion: BodyMotion) -> Self {
        let parts = vec![walls.len()];
        Body::of_parts(walls, parts, mass, vel, motion)
    }

    /// A body made of the polygons whose wall counts are `parts` (summing to
    /// `walls.len()`), otherwise as [`Body::new`].
    pub fn of_parts(walls: Vec<usize>, parts: Vec<usize>, mass: f64, vel: [f64; 2], motion: BodyMotion) -> Self {
        debug_assert_eq!(parts.iter().sum::<usize>(), walls.len());
        Body {
            walls,
            parts,
            mass,
            mass_v: mass,
            vel,
            disp: [0.0; 2],
            contact_force: [0.0; 2],
            work: 0.0,
            motion,
            impact: Impact { q_h: 0.0, q_v: 0.0, freq: 0.0, f_wob: 0.0 },
            drive: None,
            axial: None,
        }
    }

    /// Advances the body by one step (serial phase): sums the forces of the
    /// disks on its faces, applies the weight on bit and the impact load,
    /// integrates (drive chain exactly, the rest by the same central
    /// differences as the disks) and sets its faces' velocity to the step's
    /// mean velocity, so that the faces move by exactly the body's
    /// displacement. `dtv` is the velocity step (`dt`, or the mean of the old
    /// and new step on the one step after a step change).
    pub(crate) fn step(&mut self, walls: &mut [Wall], time: f64, dt: f64, dtv: f64) {
        let mut f = [0.0; 2];
        for &w in &self.walls {
            f[0] += walls[w].force[0];
            f[1] += walls[w].force[1];
        }
        self.contact_force = f;
        let mut d = [self.vel[0] * dt, self.vel[1] * dt];
        if self.motion == BodyMotion::Dynamic {
            let (fx_imp, f_down) = self.impact.at(time);
            match &mut self.axial {
                // Through the string: the hook holds its load on the axial
                // mass; the impactor, between that mass and the bit, pushes
                // the cutter down by its extra force and the mass up by it.
                Some(ax) => {
                    let extra = f_down - self.impact.f_wob;
                    let y0 = ax.chain.x_c();
                    ax.step(extra - f[1], ax.hook_force - extra);
                    d[1] = -(ax.chain.x_c() - y0);
                    self.vel[1] = -ax.chain.v_c();
                }
                None => {
                    self.vel[1] += (f[1] - f_down) / self.mass_v * dtv;
                    d[1] = self.vel[1] * dt;
                }
            }
            match &mut self.drive {
                Some(dr) => {
                    let x0 = dr.x_c();
                    dr.step(f[0] + fx_imp);
                    d[0] = dr.x_c() - x0;
                    self.vel[0] = dr.v_c();
                }
                None => {
                    self.vel[0] += (f[0] + fx_imp) / self.mass * dtv;
                    d[0] = self.vel[0] * dt;
                }
            }
        }
        self.disp[0] += d[0];
        self.disp[1] += d[1];
        self.work -= f[0] * d[0] + f[1] * d[1];
        for &w in &self.walls {
            walls[w].vel = [d[0] / dt, d[1] / dt];
        }
    }
}
