//! The full simulation state as bytes, for checkpoints: everything a run needs
//! to continue bit-identically (particles, contacts with their history, bonds,
//! walls, bodies with their drive chains, the break log, the neighbour-list
//! bookkeeping and the clocks). Derived arrays (masses, adjacency) are rebuilt.
//!
//! Layout: the magic `PBDMSTAT`, a format version (u32), the payload, and an
//! FNV-1a checksum (u64) of magic, version and payload. The payload is the
//! sections of the state groups in this order, each written and read by its
//! group: parameters, materials, particles, pairs, walls / wall contacts /
//! bodies, break log, clock, domain. Every read is bounds checked
//! ([`crate::codec`]).
//!
//! Format history: 1 (no domain section), 2 (a body's faces as separate
//! walls, no body work), 3 (the step recomputed at every rebuild) and 4 (the
//! held step from the per-disk bound) are refused by name; 5 and 6: one
//! contact per (disk, body), each body's vertical inertia and the work it
//! has done on the rock, each wall's own contact dashpot, and the held time
//! step (fixed flag, changes so far, the position step of the last step, the
//! last system-step estimate); 7 adds the sleeping parameters
//! (`Params::sleep`); 8 the anchors (`Boundary::anchors`); 9 the energy
//! ledger ([`crate::energy::Ledger`], after the domain: a flag, then the
//! ledger when one is kept); 10 the bonds' strength factors (a spread of
//! bond strengths); 11 a body's axial stage; 12 several domain boxes, each
//! with the first particle of the group it holds.

use crate::codec::{corrupt, fnv, R, W};
use crate::error::{Error, Result};
use crate::material::MaterialTable;
use crate::sim::{Boundary, Clock, Contacts, Domain, Params, Particles, Simulation};

const MAGIC: &[u8; 8] = b"PBDMSTAT";
/// Version of the state format.
pub const STATE_FORMAT: u32 = 12;

impl Simulation {
    /// The whole state as bytes (see the module doc).
    pub fn to_state_bytes(&self) -> Vec<u8> {
        let mut w = W(Vec::with_capacity(64 + self.len() * 256));
        w.0.extend_from_slice(MAGIC);
        w.u32(STATE_FORMAT);
        self.params.encode(&mut w);
        self.mats.encode(&mut w);
        self.particles.encode(&mut w);
        self.contacts.encode_pairs(&mut w);
        self.boundary.encode(&mut w);
        self.contacts.encode_breaks(&mut w);
        self.clock.encode(&mut w);
        self.domain.encode(&mut w);
        w.u8(u8::from(self.energy.is_some()));
        if let Some(l) = &self.energy {
            l.encode(&mut w);
        }
        let h = fnv(&w.0);
        w.u64(h);
        w.0
    }

    /// Rebuilds a simulation from [`Simulation::to_state_bytes`]; the result
    /// continues exactly as the original would have.
    pub fn from_state_bytes(bytes: &[u8]) -> Result<Simulation> {
        if bytes.len() < 20 || &bytes[..8] != MAGIC {
            return Err(Error::input("checkpoint", "bad magic", "a pebbledem state (starts with PBDMSTAT)"));
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        if fnv(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
            return Err(Error::input(
                "checkpoint",
                "checksum mismatch",
                "an unmodified state (the file is corrupted or truncated)",
            ));
        }
        let mut r = R { b: body, at: 8 };
        let ver = r.u32("format version")?;
        if ver != STATE_FORMAT {
            return Err(Error::input(
                "checkpoint.format_version",
                ver,
                format!("{STATE_FORMAT} (this pebbledem reads only its own state format; rerun the case)"),
            ));
        }
        let params = Params::decode(&mut r)?;
        let mats = MaterialTable::decode(&mut r)?;
        let particles = Particles::decode(&mut r)?;
        let n = particles.len();
        let mut contacts = Contacts::decode_pairs(&mut r, n)?;
        let boundary = Boundary::decode(&mut r, n)?;
        contacts.decode_breaks(&mut r)?;
        let clock = Clock::decode(&mut r)?;
        let domain = Domain::decode(&mut r, n)?;
        let energy = match r.u8("energy flag")? {
            0 => None,
            1 => Some(Box::new(crate::energy::Ledger::decode(&mut r)?)),
            f => return Err(corrupt(&format!("energy flag {f}"), r.at)),
        };
        if r.at != body.len() {
            return Err(corrupt("trailing bytes", r.at));
        }
        let mut sim = Simulation::from_groups(params, mats, particles, contacts, boundary, clock, domain)?;
        sim.energy = energy;
        Ok(sim)
    }
}
