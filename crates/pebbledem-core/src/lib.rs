//! # pebbledem-core
//!
//! A pure-Rust 2D bonded-particle discrete-element engine (linear contact with
//! Coulomb slip and dashpots, linear parallel bond with tensile and shear
//! breakage, local damping, walls, fixed particles), written for rock-cutting
//! studies of pebbled sandstone. No Python here: the `pebbledem-py` crate
//! binds it.
//!
//! Modules, by what they hold:
//! - [`material`]: micro-parameters and the material-pair table;
//! - [`contact`]: the disk–disk contact and bond kernels, the break log;
//! - [`wall`]: wall segments and their contacts;
//! - [`neighbor`]: the cell-grid neighbour search;
//! - [`sim`]: the simulation state and the stepping loop;
//! - [`packing`]: dense bonded packings (radius expansion) for samples and benchmarks;
//! - [`bench`]: the engine benchmark behind `pebbledem bench`.

pub mod bench;
pub mod contact;
pub mod drive;
pub mod error;
pub mod material;
pub mod neighbor;
pub mod packing;
pub mod rng;
pub mod sample;
pub mod sim;
pub mod state;
pub(crate) mod team;
pub mod wall;

pub use contact::{BreakEvent, BreakMode, Pair, PairOut, BOND_BROKEN, BOND_INTACT, BOND_NONE};
pub use error::{Error, Result};
pub use material::{ContactProps, Material, MaterialTable};
pub use sim::{Body, BodyMotion, Params, Simulation};
pub use wall::{Wall, WallContact};

/// Version of the engine, stored in every output file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
