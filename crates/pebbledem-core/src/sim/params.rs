//! Run parameters of a simulation and their place in the state format.

use crate::codec::{R, W};
use crate::error::{check_finite, check_positive, check_range, Error, Result};

/// Run parameters. Every default is the one a quasi-static lab test wants;
/// these are the only definitions of the defaults (the Python binding and
/// `pebbledem.engine` take theirs from [`Params::default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Out-of-plane thickness t of the disks (m). Default 1 m (paper Eq. 10).
    pub thickness: f64,
    /// Local (Cundall) damping coefficient α. Default 0.7 (quasi-static).
    pub local_damping: f64,
    /// Body acceleration, e.g. gravity (m/s²). Default zero.
    pub gravity: [f64; 2],
    /// Safety factor on the critical time step. Default 0.8 (as PFC 3).
    pub safety: f64,
    /// User time step (s); `None` picks `safety × critical` automatically.
    /// A user step above that is refused.
    pub dt: Option<f64>,
    /// Verlet skin as a fraction of the smallest radius. Default 0.4.
    pub skin_factor: f64,
    /// Worker threads (1 or more). Default 1. Results do not depend on it.
    pub threads: usize,
    /// Density (mass) scaling factor applied to inertia (not to body
    /// forces). Default 1 (none). Reported in every result.
    pub density_scale: f64,
    /// Critical step from the whole linearised assembly (Lanczos,
    /// `sim/critical.rs`) instead of the per-disk bound of SPEC 3. Default
    /// false until its effect on the studies is measured (docs/performance.md).
    pub system_step: bool,
    /// Sleeping of quiet disks (a disk at rest under a negligible force is
    /// not moved, and pairs among such disks are not evaluated again); off
    /// (`None`) by default, when every disk is integrated at every step.
    pub sleep: Option<Sleep>,
}

/// When a free disk falls asleep and wakes (`sim/step.rs`, docs/theory.md
/// "Sleeping"). With the force measure `q_F = max(|F_x|, |F_y|)·τ/m` and
/// the moment measure `q_M = |M|·τ·R/I` (speeds: what the force would add
/// in the time `τ`), a disk that moved falls asleep (its velocity and spin
/// set to zero) when, after its update, `max(|v_x|, |v_y|, |ω|R) < speed`
/// and `q_F, q_M < speed`; a disk at rest (zero velocity and spin) stays
/// at rest while `q_F, q_M ≤ 2·speed` and otherwise moves this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sleep {
    /// The speed `v_s` under which a disk may sleep (m/s).
    pub speed: f64,
    /// The time `τ` (s) over which a force is judged: a disk whose force
    /// would not take it past `v_s` within `τ` may sleep. It should reach
    /// the slowest period of the assembly over 2π, so that a disk at the
    /// turning point of a slow vibration is not taken as quiet.
    pub time: f64,
}

impl Sleep {
    /// Checks both fields (positive and finite).
    pub fn validate(&self) -> Result<()> {
        check_positive("sleep.speed", self.speed)?;
        check_positive("sleep.time", self.time)
    }
}

impl Default for Params {
    fn default() -> Self {
        Params {
            thickness: 1.0,
            local_damping: 0.7,
            gravity: [0.0; 2],
            safety: 0.8,
            dt: None,
            skin_factor: 0.4,
            threads: 1,
            density_scale: 1.0,
            system_step: false,
            sleep: None,
        }
    }
}

/// Checks a thread count.
pub(crate) fn check_threads(threads: usize) -> Result<()> {
    if threads == 0 || threads > 256 {
        return Err(Error::input("threads", threads, "an integer in [1, 256]"));
    }
    Ok(())
}

impl Params {
    /// Validates every field.
    pub fn validate(&self) -> Result<()> {
        check_positive("thickness", self.thickness)?;
        check_range("local_damping", self.local_damping, 0.0, 0.99)?;
        check_finite("gravity[0]", self.gravity[0])?;
        check_finite("gravity[1]", self.gravity[1])?;
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return Err(Error::input("safety", self.safety, "a number in (0, 1)"));
        }
        if let Some(dt) = self.dt {
            check_positive("dt", dt)?;
        }
        check_range("skin_factor", self.skin_factor, 0.01, 2.0)?;
        check_threads(self.threads)?;
        check_positive("density_scale", self.density_scale)?;
        if let Some(s) = &self.sleep {
            s.validate()?;
        }
        Ok(())
    }

    pub(crate) fn encode(&self, w: &mut W) {
        w.f64(self.thickness);
        w.f64(self.local_damping);
        w.v2(self.gravity);
        w.f64(self.safety);
        w.u8(self.dt.is_some() as u8);
        w.f64(self.dt.unwrap_or(0.0));
        w.f64(self.skin_factor);
        w.u64(self.threads as u64);
        w.f64(self.density_scale);
        w.u8(self.system_step as u8);
        w.u8(self.sleep.is_some() as u8);
        let s = self.sleep.unwrap_or(Sleep { speed: 0.0, time: 0.0 });
        w.f64(s.speed);
        w.f64(s.time);
    }

    pub(crate) fn decode(r: &mut R<'_>) -> Result<Params> {
        let params = Params {
            thickness: r.f64("params")?,
            local_damping: r.f64("params")?,
            gravity: r.v2("params")?,
            safety: r.f64("params")?,
            dt: {
                let has = r.u8("params")? == 1;
                let v = r.f64("params")?;
                has.then_some(v)
            },
            skin_factor: r.f64("params")?,
            threads: r.u64("params")? as usize,
            density_scale: r.f64("params")?,
            system_step: r.u8("params")? == 1,
            sleep: {
                let has = r.u8("params")? == 1;
                let (speed, time) = (r.f64("params")?, r.f64("params")?);
                has.then_some(Sleep { speed, time })
            },
        };
        params.validate()?;
        Ok(params)
    }
}
