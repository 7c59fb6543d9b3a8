//! # pebbledem-core
//!
//! A pure-Rust 2D bonded-particle discrete-element engine (linear contact with
//! Coulomb slip and dashpots, linear parallel bond with tensile and shear
//! breakage, local damping, walls, fixed particles, translation-only rigid
//! bodies with a drive chain), written for rock-cutting studies of pebbled
//! sandstone. No Python here: the `pebbledem-py` crate binds it.
//!
//! Modules, along the pipeline (geometry → contact law → step → measurement):
//! - [`material`]: micro-parameters and the material-pair table;
//! - [`packing`], [`sample`]: dense bonded packings and gravel polygons;
//! - [`neighbor`]: the cell-grid neighbour search;
//! - [`contact`]: what a contact is, its laws ([`contact::law`],
//!   [`contact::friction`]) and its kernels (disk–disk, disk–wall);
//! - [`wall`], [`body`], [`drive`]: walls, rigid bodies, the drive chain
//!   and the impact load;
//! - [`schema`]: every run parameter's key, default, unit and range;
//! - [`sim`]: the simulation's state groups, set-up, rebuild and the step;
//! - [`energy`]: the energy budget (work in, stored, dissipated, released);
//! - [`measure`]: diagnostics (stress, tables, checksums);
//! - [`state`]: the checkpoint format; `codec` (crate-private) its byte
//!   reader and writer; `thread_team` (crate-private) the worker threads of a
//!   segment of steps and the tickets they claim;
//! - [`bench`]: the engine benchmark behind `pebbledem bench`.

// Checks such as `!(x > 0.0)` are meant: NaN fails them, where `x <= 0.0`
// would let a NaN input through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod body;
pub(crate) mod codec;
pub mod contact;
pub mod drive;
pub mod energy;
pub mod error;
pub mod material;
pub mod measure;
pub mod neighbor;
pub mod packing;
pub mod rng;
pub mod sample;
pub mod schema;
pub mod sim;
pub mod state;
pub(crate) mod thread_team;
pub mod wall;

pub use body::{Body, BodyMotion};
pub use contact::friction::Stribeck;
pub use contact::{
    draw_strength, strength_code, strength_codes, BreakEvent, BreakMode, Pair, PairKernel, PairOut, BOND_BROKEN,
    BOND_INTACT, BOND_NONE, STRENGTH_UNIT,
};
pub use energy::{Budget, Ledger};
pub use error::{Error, Result};
pub use material::{ContactProps, Material, MaterialTable};
pub use measure::{BondTable, ContactTable};
pub use sim::{Params, Simulation, Sleep, SystemStep};
pub use wall::{Anchor, Wall, WallContact};

/// Version of the engine, stored in every output file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
