//! Run parameters of a simulation and their place in the state format.

use crate::codec::{R, W};
use crate::error::Result;
use crate::schema;

/// Run parameters. Every default is the one a quasi-static lab test wants;
/// defaults, units and ranges are declared once, in [`crate::schema`]
/// (which the Python layers read through the binding).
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
    /// `sim/critical.rs`) instead of the per-disk bound of SPEC 3: the
    /// parameter `critical_step` of [`crate::schema`] (`system` / `per-disk`).
    /// The engine's default is the per-disk bound (packing and bonding use
    /// it); the lab tests and cuts choose `system`.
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
    /// Checks both fields ([`schema::SLEEP_SPEED`], [`schema::SLEEP_TIME`]).
    pub fn validate(&self) -> Result<()> {
        schema::SLEEP_SPEED.check(self.speed)?;
        schema::SLEEP_TIME.check(self.time)
    }
}

impl Default for Params {
    fn default() -> Self {
        Params {
            thickness: schema::THICKNESS.float(),
            local_damping: schema::LOCAL_DAMPING.float(),
            gravity: schema::GRAVITY.vec2(),
            safety: schema::SAFETY.float(),
            dt: None,
            skin_factor: schema::SKIN_FACTOR.float(),
            threads: schema::THREADS.int() as usize,
            density_scale: schema::DENSITY_SCALE.float(),
            system_step: schema::CRITICAL_STEP.default == schema::Value::Text("system"),
            sleep: None,
        }
    }
}

/// Checks a thread count ([`schema::THREADS`]).
pub(crate) fn check_threads(threads: usize) -> Result<()> {
    schema::THREADS.check(threads as f64)
}

impl Params {
    /// Validates every field.
    pub fn validate(&self) -> Result<()> {
        schema::THICKNESS.check(self.thickness)?;
        schema::LOCAL_DAMPING.check(self.local_damping)?;
        schema::GRAVITY.check_as("gravity[0]", self.gravity[0])?;
        schema::GRAVITY.check_as("gravity[1]", self.gravity[1])?;
        schema::SAFETY.check(self.safety)?;
        if let Some(dt) = self.dt {
            schema::DT.check(dt)?;
        }
        schema::SKIN_FACTOR.check(self.skin_factor)?;
        check_threads(self.threads)?;
        schema::DENSITY_SCALE.check(self.density_scale)?;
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
