//! The clock group: step counter, simulated time, time steps and the
//! neighbour-list bookkeeping; with its section of the state format.

use crate::codec::{R, W};
use crate::error::Result;

/// Clocks and neighbour-list bookkeeping.
#[derive(Debug, Clone, Default)]
pub(crate) struct Clock {
    /// Verlet skin (m): `skin_factor × smallest radius`.
    pub skin: f64,
    /// The neighbour list must be rebuilt before the next step.
    pub dirty: bool,
    /// Neighbour-list rebuilds so far.
    pub rebuilds: u64,
    /// Steps done.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Time step in use (s).
    pub dt: f64,
    /// Stable time step (s), safety factor included.
    pub stable_dt: f64,
    /// The automatic step is chosen and held: set at the first step after
    /// set-up, cleared by every set-up change (see [`super::rebuild`]).
    pub fixed: bool,
    /// Times a rebuild found the held step above the critical one and lowered it.
    pub dt_changes: u64,
    /// Position step of the last step done (s): differs from `dt` on the one
    /// step after a change (variable-step leapfrog, see the step loop).
    pub dt_prev: f64,
    /// The system's critical step at the last Lanczos estimate (s, no
    /// safety; floored at the per-disk bound), 0 before the first.
    pub sys_dt: f64,
    /// The per-disk bound at that estimate (s): a rebuild whose bound falls
    /// below 0.98 of it estimates again (`rebuild.rs`).
    pub sys_per_disk: f64,
    /// Rebuild count at that estimate (a periodic re-estimate).
    pub sys_rebuild: u64,
    /// Pair chunks the steps so far had (chunks × steps) and those of them
    /// sleeping skipped (`Params::sleep`; 0 without it).
    pub pair_chunks: [u64; 2],
}

impl Clock {
    /// A set-up change (particles, materials, walls, bonds, fixity): the
    /// neighbour list is rebuilt and the automatic step chosen again.
    pub fn setup_changed(&mut self) {
        self.dirty = true;
        self.fixed = false;
    }

    /// Writes the clock section.
    pub fn encode(&self, w: &mut W) {
        w.f64(self.skin);
        w.u8(self.dirty as u8);
        w.u64(self.rebuilds);
        w.u64(self.step);
        w.f64(self.time);
        w.f64(self.dt);
        w.f64(self.stable_dt);
        w.u8(self.fixed as u8);
        w.u64(self.dt_changes);
        w.f64(self.dt_prev);
        w.f64(self.sys_dt);
        w.f64(self.sys_per_disk);
        w.u64(self.sys_rebuild);
        w.u64(self.pair_chunks[0]);
        w.u64(self.pair_chunks[1]);
    }

    /// Reads the clock section.
    pub fn decode(r: &mut R<'_>) -> Result<Clock> {
        Ok(Clock {
            skin: r.f64("skin")?,
            dirty: r.u8("flags")? == 1,
            rebuilds: r.u64("rebuilds")?,
            step: r.u64("step")?,
            time: r.f64("time")?,
            dt: r.f64("dt")?,
            stable_dt: r.f64("stable dt")?,
            fixed: r.u8("dt fixed")? == 1,
            dt_changes: r.u64("dt changes")?,
            dt_prev: r.f64("previous step")?,
            sys_dt: r.f64("system step")?,
            sys_per_disk: r.f64("system step's per-disk bound")?,
            sys_rebuild: r.u64("system step's rebuild")?,
            pair_chunks: [r.u64("pair chunks")?, r.u64("pair chunks skipped")?],
        })
    }
}
