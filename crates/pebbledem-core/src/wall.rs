//! Walls: line segments with a prescribed velocity and a measured force.
//!
//! The force law of a wall contact is in [`crate::contact::disk_wall`].

use crate::contact::friction::Stribeck;

/// A stress servo on a plain wall (PFC's servo, per step): every step the
/// wall's velocity is set along `dir` from the error `e = F·dir − target` of
/// the force the disks exert on it, proportional plus integral:
/// `v = gain·e + I`, `I ← I + rate·gain·e`.
#[derive(Debug, Clone, PartialEq)]
pub struct Servo {
    /// The wall it drives.
    pub wall: usize,
    /// Unit direction the wall moves in when the force exceeds the target (outwards).
    pub dir: [f64; 2],
    /// Target of the force along `dir` (N).
    pub target: f64,
    /// Proportional gain (m/s per N).
    pub gain: f64,
    /// Integral share per step, in [0, 1].
    pub rate: f64,
    /// Integral term (m/s).
    pub integral: f64,
    /// Sum of `F·dir` over the steps since the last read (N), and their count.
    pub sum: f64,
    /// Steps summed into `sum`.
    pub samples: u64,
}

impl Servo {
    /// One step: records the force and returns the wall's new velocity.
    #[inline]
    pub fn update(&mut self, force: [f64; 2]) -> [f64; 2] {
        let f = force[0] * self.dir[0] + force[1] * self.dir[1];
        self.sum += f;
        self.samples += 1;
        let e = f - self.target;
        self.integral += self.rate * self.gain * e;
        let v = self.gain * e + self.integral;
        [v * self.dir[0], v * self.dir[1]]
    }
}

/// A wall segment from `a` to `b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// First end point (m).
    pub a: [f64; 2],
    /// Second end point (m).
    pub b: [f64; 2],
    /// Prescribed translational velocity (m/s).
    pub vel: [f64; 2],
    /// Friction coefficient between wall and disks (0 = frictionless platen).
    pub fric: f64,
    /// Measured force exerted **on the wall** by the disks in the last step (N).
    pub force: [f64; 2],
    /// Stribeck friction instead of `fric` (paper Eq. 12).
    pub stribeck: Option<Stribeck>,
    /// Normal critical-damping ratio of this wall's contacts (a cutter's own
    /// dashpot); `None`: the disk material's.
    pub damp_n: Option<f64>,
}

impl Wall {
    /// A wall at rest, frictionless.
    pub fn new(a: [f64; 2], b: [f64; 2]) -> Self {
        Wall { a, b, vel: [0.0; 2], fric: 0.0, force: [0.0; 2], stribeck: None, damp_n: None }
    }

    /// Closest point of the segment to `p` and the distance to it.
    #[inline]
    pub fn closest(&self, p: [f64; 2]) -> ([f64; 2], f64) {
        let ab = [self.b[0] - self.a[0], self.b[1] - self.a[1]];
        let ap = [p[0] - self.a[0], p[1] - self.a[1]];
        let len2 = ab[0] * ab[0] + ab[1] * ab[1];
        let s = ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0);
        let c = [self.a[0] + s * ab[0], self.a[1] + s * ab[1]];
        let d = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt();
        (c, d)
    }

    /// Friction coefficient at sliding speed `vs` (m/s): the Stribeck law
    /// when one is set, else the constant `fric`.
    #[inline]
    pub fn friction(&self, vs: f64) -> f64 {
        match &self.stribeck {
            Some(s) => s.coefficient(vs),
            None => self.fric,
        }
    }

    /// Length of the segment (m).
    pub fn length(&self) -> f64 {
        ((self.b[0] - self.a[0]).powi(2) + (self.b[1] - self.a[1]).powi(2)).sqrt()
    }
}

/// Closest point of a wall or of a closed polygon of walls to `p`, and the
/// distance to it: `faces` is one plain wall, or the faces of a rigid body in
/// order (counter-clockwise, each face ending where the next begins). For a
/// polygon the distance is signed, negative when `p` lies inside, so that a
/// disk whose centre crossed a face is still pushed out through the nearest
/// feature (face or vertex) instead of being pulled through.
#[inline]
pub fn nearest_feature(faces: &[Wall], p: [f64; 2]) -> ([f64; 2], f64) {
    let mut best = faces[0].closest(p);
    if faces.len() == 1 {
        return best;
    }
    let mut inside = true;
    for f in faces {
        let c = f.closest(p);
        if c.1 < best.1 {
            best = c;
        }
        let (e, q) = ([f.b[0] - f.a[0], f.b[1] - f.a[1]], [p[0] - f.a[0], p[1] - f.a[1]]);
        inside &= e[0] * q[1] - e[1] * q[0] > 0.0;
    }
    if inside {
        (best.0, -best.1)
    } else {
        best
    }
}

/// A candidate wall–disk contact with its history. For a rigid body, one
/// contact per (disk, body): `w` is the body's first wall and the contact
/// acts at the nearest feature of the whole polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContact {
    /// Particle index.
    pub p: u32,
    /// Wall index.
    pub w: u32,
    /// Reference gap (m, ≤ 0).
    pub gref: f64,
    /// Shear force on the disk along t (N).
    pub fs: f64,
    /// Output: linear normal force (N).
    pub lin_fn: f64,
    /// Output: force on the disk (N).
    pub f: [f64; 2],
    /// Output: moment on the disk (N·m).
    pub t: f64,
    /// Rolling-resistance moment on the disk (N·m; history, zero without
    /// rolling resistance: `contact::law::rolling`).
    pub mr: f64,
}

impl WallContact {
    pub(crate) fn new(p: u32, w: u32) -> Self {
        WallContact { p, w, gref: 0.0, fs: 0.0, lin_fn: 0.0, f: [0.0; 2], t: 0.0, mr: 0.0 }
    }

    /// Sort key (particle, wall).
    #[inline]
    pub fn key(&self) -> u64 {
        ((self.p as u64) << 32) | self.w as u64
    }
}

/// A disk held to a place by a spring and a dashpot along each axis: every
/// step disk `p` feels `F = −(k ⊙ (x − x0) + c ⊙ v)`, per axis, with `x` the
/// position and `v` the half-step velocity the contacts see. With `c` the
/// medium's impedance times the disk's share of a boundary (`ρ c_p` normal,
/// `ρ c_s` tangential, per unit area) and a soft `k`, anchors along a cut
/// edge of a rock make a viscous-spring absorbing boundary: waves leave
/// through it instead of ringing in the sample (docs/theory.md, "Anchors
/// and the absorbing base"). Anchors are not part of the critical-step
/// estimates;
/// [`crate::Simulation::set_anchors`] refuses any too stiff or too strongly
/// damped for the step in use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    /// The disk.
    pub p: u32,
    /// Where the spring holds it (m).
    pub x0: [f64; 2],
    /// Spring stiffness along x and y (N/m).
    pub k: [f64; 2],
    /// Dashpot coefficient along x and y (N·s/m).
    pub c: [f64; 2],
}

impl Anchor {
    /// The force on the disk at position `x` and velocity `v` (N). At rest
    /// at `x0` it is −0 along each axis, which added to a force changes no
    /// bit of it.
    #[inline(always)]
    pub fn force(&self, x: [f64; 2], v: [f64; 2]) -> [f64; 2] {
        [-(self.k[0] * (x[0] - self.x0[0]) + self.c[0] * v[0]), -(self.k[1] * (x[1] - self.x0[1]) + self.c[1] * v[1])]
    }
}
