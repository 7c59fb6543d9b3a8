//! The one declaration of every engine-level run parameter: its key, default,
//! unit, allowed range and a one-line doc.
//!
//! [`Params::default`](crate::Params) and the set-up checks of the engine
//! ([`Params::validate`](crate::Params::validate), the body's impact, drive,
//! friction and contact damping) read their defaults and ranges from here;
//! the Python binding exports [`SPECS`] as `pebbledem._core.PARAM_SCHEMA`, and
//! `pebbledem.params` builds the engine-parameter type, the job configs'
//! fields, their checks and the command-line flags from it. A new parameter
//! gets one [`Spec`] here and is then known to every layer.
//!
//! Keys are the names a user types (config and TOML keys, sweep keys; the
//! command-line flag is the key with dashes unless [`Spec::flag`] says
//! otherwise); [`Spec::field`] is the name the core's own errors use.

use crate::error::{Error, Result};

/// What kind of value a parameter holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A real number.
    Float,
    /// A whole number.
    Int,
    /// One of a fixed list of words.
    Choice(&'static [&'static str]),
    /// A 2-vector of real numbers.
    Vec2,
}

/// A parameter's default value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A real number.
    Float(f64),
    /// A whole number.
    Int(i64),
    /// A word (of a [`Kind::Choice`]).
    Text(&'static str),
    /// A 2-vector.
    Vec2([f64; 2]),
    /// No value: the feature is off ([`Spec::optional`]) or the caller must
    /// give one (the drive chain's and the friction law's parameters).
    Unset,
}

/// An interval of allowed numbers; every number must also be finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end (may be `-inf`).
    pub lo: f64,
    /// Whether `lo` itself is allowed.
    pub lo_closed: bool,
    /// Upper end (may be `inf`).
    pub hi: f64,
    /// Whether `hi` itself is allowed.
    pub hi_closed: bool,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Range {
        Range { lo, lo_closed: true, hi, hi_closed: true }
    }
    /// `[lo, hi)`.
    pub const fn closed_open(lo: f64, hi: f64) -> Range {
        Range { lo, lo_closed: true, hi, hi_closed: false }
    }
    /// `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64) -> Range {
        Range { lo, lo_closed: false, hi, hi_closed: false }
    }
    /// `(0, inf)`: a finite number > 0.
    pub const POSITIVE: Range = Range::open(0.0, f64::INFINITY);
    /// `[0, inf)`: a finite number >= 0.
    pub const NON_NEGATIVE: Range = Range::closed_open(0.0, f64::INFINITY);
    /// Any finite number.
    pub const FINITE: Range = Range::open(f64::NEG_INFINITY, f64::INFINITY);

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (v > self.lo || (self.lo_closed && v == self.lo))
            && (v < self.hi || (self.hi_closed && v == self.hi))
    }

    /// The interval in words, as errors print it.
    pub fn describe(&self) -> String {
        match (self.lo == f64::NEG_INFINITY, self.hi == f64::INFINITY) {
            (true, true) => "a finite number".into(),
            (false, true) => format!("a finite number {} {}", if self.lo_closed { ">=" } else { ">" }, self.lo),
            (true, false) => format!("a finite number {} {}", if self.hi_closed { "<=" } else { "<" }, self.hi),
            (false, false) => format!(
                "a number in {}{}, {}{}",
                if self.lo_closed { "[" } else { "(" },
                self.lo,
                self.hi,
                if self.hi_closed { "]" } else { ")" }
            ),
        }
    }
}

/// One run parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spec {
    /// The key a user types (configs, TOML, sweeps).
    pub key: &'static str,
    /// What it belongs to: `engine` (the simulation's [`Params`](crate::Params)),
    /// `impact`, `drive`, `axial`, `friction` or `body` (a rigid body's set-up).
    pub group: &'static str,
    /// The name the core's errors use (`impact.f_wob`, `sleep.speed`, ...).
    pub field: &'static str,
    /// The command-line flag without its dashes (`""`: the key with dashes).
    pub flag: &'static str,
    /// The value's kind.
    pub kind: Kind,
    /// The engine's default.
    pub default: Value,
    /// Whether "none" is a value (the feature off, or chosen automatically).
    pub optional: bool,
    /// The SI unit (`""`: dimensionless).
    pub unit: &'static str,
    /// Allowed numbers (of a number or of each component).
    pub range: Range,
    /// One line of documentation.
    pub doc: &'static str,
}

impl Spec {
    /// The default as a number (panics on a non-number default: a bug here).
    pub const fn float(&self) -> f64 {
        match self.default {
            Value::Float(v) => v,
            _ => panic!("not a number default"),
        }
    }

    /// The default as a whole number.
    pub const fn int(&self) -> i64 {
        match self.default {
            Value::Int(v) => v,
            _ => panic!("not an integer default"),
        }
    }

    /// The default as a 2-vector.
    pub const fn vec2(&self) -> [f64; 2] {
        match self.default {
            Value::Vec2(v) => v,
            _ => panic!("not a vector default"),
        }
    }

    /// What is allowed, in words.
    pub fn allowed(&self) -> String {
        match self.kind {
            Kind::Choice(words) => format!("one of {}", words.join(", ")),
            Kind::Int => format!("an integer in [{}, {}]", self.range.lo, self.range.hi),
            _ if self.unit.is_empty() => self.range.describe(),
            _ => format!("{} ({})", self.range.describe(), self.unit),
        }
    }

    /// Refuses a number outside the range, naming [`Spec::field`].
    pub fn check(&self, v: f64) -> Result<()> {
        self.check_as(self.field, v)
    }

    /// Refuses a number outside the range, naming `field` (a component or
    /// an indexed use of this parameter).
    pub fn check_as(&self, field: &str, v: f64) -> Result<()> {
        if self.range.contains(v) {
            Ok(())
        } else {
            Err(Error::input(field, v, self.allowed()))
        }
    }
}

#[allow(clippy::too_many_arguments)] // one argument per column of the declaration
const fn spec(
    key: &'static str,
    group: &'static str,
    field: &'static str,
    kind: Kind,
    default: Value,
    unit: &'static str,
    range: Range,
    doc: &'static str,
) -> Spec {
    Spec { key, group, field, flag: "", kind, default, optional: false, unit, range, doc }
}

/// The choices of [`CRITICAL_STEP`].
pub const CRITICAL_STEPS: &[&str] = &["per-disk", "system"];

/// Out-of-plane thickness t of the disks.
pub const THICKNESS: Spec = spec(
    "thickness",
    "engine",
    "thickness",
    Kind::Float,
    Value::Float(1.0),
    "m",
    Range::POSITIVE,
    "out-of-plane thickness t of the disks (paper Eq. 10)",
);
/// Cundall's local damping α.
pub const LOCAL_DAMPING: Spec = spec(
    "local_damping",
    "engine",
    "local_damping",
    Kind::Float,
    Value::Float(0.7),
    "",
    Range::closed_open(0.0, 1.0),
    "Cundall's local damping alpha (0.7: quasi-static)",
);
/// Body acceleration.
pub const GRAVITY: Spec = spec(
    "gravity",
    "engine",
    "gravity",
    Kind::Vec2,
    Value::Vec2([0.0, 0.0]),
    "m/s^2",
    Range::FINITE,
    "body acceleration (x, y), e.g. gravity",
);
/// Safety factor on the critical step.
pub const SAFETY: Spec = spec(
    "safety",
    "engine",
    "safety",
    Kind::Float,
    Value::Float(0.8),
    "",
    Range::open(0.0, 1.0),
    "safety factor on the critical time step (as PFC)",
);
/// A user time step.
pub const DT: Spec = Spec {
    optional: true,
    ..spec(
        "dt",
        "engine",
        "dt",
        Kind::Float,
        Value::Unset,
        "s",
        Range::POSITIVE,
        "a user time step, refused above safety x critical (none: automatic)",
    )
};
/// The critical step the automatic step follows.
pub const CRITICAL_STEP: Spec = spec(
    "critical_step",
    "engine",
    "critical_step",
    Kind::Choice(CRITICAL_STEPS),
    Value::Text("per-disk"),
    "",
    Range::FINITE,
    "critical step of the automatic step: per-disk (SPEC 3's bound) or system (the whole assembly's, Lanczos)",
);
/// Verlet skin.
pub const SKIN_FACTOR: Spec = spec(
    "skin_factor",
    "engine",
    "skin_factor",
    Kind::Float,
    Value::Float(0.4),
    "",
    Range::closed(0.01, 2.0),
    "Verlet skin as a fraction of the smallest radius",
);
/// Worker threads.
pub const THREADS: Spec = spec(
    "threads",
    "engine",
    "threads",
    Kind::Int,
    Value::Int(1),
    "",
    Range::closed(1.0, 256.0),
    "worker threads (results do not depend on it)",
);
/// Density (mass) scaling.
pub const DENSITY_SCALE: Spec = spec(
    "density_scale",
    "engine",
    "density_scale",
    Kind::Float,
    Value::Float(1.0),
    "",
    Range::POSITIVE,
    "density (mass) scaling factor on inertia, not on body forces (1: none)",
);
/// Sleeping: the speed under which a disk may sleep.
pub const SLEEP_SPEED: Spec = Spec {
    optional: true,
    ..spec(
        "sleep_speed",
        "engine",
        "sleep.speed",
        Kind::Float,
        Value::Unset,
        "m/s",
        Range::POSITIVE,
        "sleeping of quiet disks below this speed (none: off, every disk integrated every step)",
    )
};
/// Sleeping: the time over which a force is judged.
pub const SLEEP_TIME: Spec = spec(
    "sleep_time",
    "engine",
    "sleep.time",
    Kind::Float,
    Value::Float(1e-4),
    "s",
    Range::POSITIVE,
    "time tau over which a resting disk's force is judged (about the slowest period over 2 pi)",
);
/// Horizontal impact coefficient.
pub const Q_H: Spec = spec(
    "q_h",
    "impact",
    "impact.q_h",
    Kind::Float,
    Value::Float(0.0),
    "",
    Range::NON_NEGATIVE,
    "horizontal impact amplitude coefficient (Eq. 13: q_h F_wob/2 (1 + sin 2 pi f t))",
);
/// Vertical impact coefficient.
pub const Q_V: Spec = spec(
    "q_v",
    "impact",
    "impact.q_v",
    Kind::Float,
    Value::Float(0.0),
    "",
    Range::NON_NEGATIVE,
    "vertical impact amplitude coefficient (Eq. 13)",
);
/// Impact frequency.
pub const FREQ: Spec = spec(
    "freq",
    "impact",
    "impact.freq",
    Kind::Float,
    Value::Float(0.0),
    "Hz",
    Range::NON_NEGATIVE,
    "impact frequency f",
);
/// Weight on bit.
pub const F_WOB: Spec = Spec {
    flag: "wob",
    ..spec(
        "f_wob",
        "impact",
        "impact.f_wob",
        Kind::Float,
        Value::Float(0.0),
        "N",
        Range::NON_NEGATIVE,
        "weight on bit F_wob pressing the cutter down, on the slice of thickness t",
    )
};
/// Driving-point velocity.
pub const V_T: Spec = spec(
    "v_t",
    "drive",
    "drive.v_t",
    Kind::Float,
    Value::Unset,
    "m/s",
    Range::FINITE,
    "driving-point velocity v_t of the drive chain",
);
/// Drive spring, driving point to mass.
pub const K_HP: Spec = spec(
    "k_hp",
    "drive",
    "drive.k_hp",
    Kind::Float,
    Value::Unset,
    "N/m",
    Range::NON_NEGATIVE,
    "drive-chain spring from the driving point to the mass unit",
);
/// Drive damper, driving point to mass.
pub const C_HP: Spec = spec(
    "c_hp",
    "drive",
    "drive.c_hp",
    Kind::Float,
    Value::Unset,
    "N s/m",
    Range::NON_NEGATIVE,
    "drive-chain damper from the driving point to the mass unit",
);
/// Drive mass unit.
pub const M_EQ: Spec = spec(
    "m_eq",
    "drive",
    "drive.m_eq",
    Kind::Float,
    Value::Unset,
    "kg",
    Range::POSITIVE,
    "the drive chain's lumped mass M_eq",
);
/// Drive spring, mass to cutter.
pub const K_HB: Spec = spec(
    "k_hb",
    "drive",
    "drive.k_hb",
    Kind::Float,
    Value::Unset,
    "N/m",
    Range::NON_NEGATIVE,
    "drive-chain spring from the mass unit to the cutter (bit stage)",
);
/// Drive damper, mass to cutter.
pub const C_HB: Spec = spec(
    "c_hb",
    "drive",
    "drive.c_hb",
    Kind::Float,
    Value::Unset,
    "N s/m",
    Range::NON_NEGATIVE,
    "drive-chain damper from the mass unit to the cutter (bit stage)",
);
/// Hook feed rate of the axial stage.
pub const FEED_RATE: Spec = spec(
    "feed_rate",
    "axial",
    "axial.feed_rate",
    Kind::Float,
    Value::Unset,
    "m/s",
    Range::NON_NEGATIVE,
    "downward speed of the hook of the axial drill-string stage (0: the hook holds the hookload)",
);
/// Hookload of the axial stage.
pub const HOOK_FORCE: Spec = spec(
    "hook_force",
    "axial",
    "axial.hook_force",
    Kind::Float,
    Value::Unset,
    "N",
    Range::NON_NEGATIVE,
    "constant downward force on the axial mass: the set weight on bit the hook holds (0 when it feeds)",
);
/// Axial spring of the drill string.
pub const K_AXIAL: Spec = spec(
    "k_axial",
    "axial",
    "axial.k_axial",
    Kind::Float,
    Value::Unset,
    "N/m",
    Range::NON_NEGATIVE,
    "axial spring of the drill string from the hook to the axial mass",
);
/// Axial damper of the drill string.
pub const C_AXIAL: Spec = spec(
    "c_axial",
    "axial",
    "axial.c_axial",
    Kind::Float,
    Value::Unset,
    "N s/m",
    Range::NON_NEGATIVE,
    "axial damper of the drill string from the hook to the axial mass",
);
/// Axial mass (the bottom-hole assembly's share).
pub const M_AXIAL: Spec = spec(
    "m_axial",
    "axial",
    "axial.m_axial",
    Kind::Float,
    Value::Unset,
    "kg",
    Range::POSITIVE,
    "the axial stage's lumped mass (the bottom-hole assembly's share of the slice)",
);
/// Axial spring of the bit stage.
pub const K_BIT_AXIAL: Spec = spec(
    "k_bit_axial",
    "axial",
    "axial.k_bit_axial",
    Kind::Float,
    Value::Unset,
    "N/m",
    Range::NON_NEGATIVE,
    "axial spring of the bit stage from the axial mass to the cutter",
);
/// Axial damper of the bit stage.
pub const C_BIT_AXIAL: Spec = spec(
    "c_bit_axial",
    "axial",
    "axial.c_bit_axial",
    Kind::Float,
    Value::Unset,
    "N s/m",
    Range::NON_NEGATIVE,
    "axial damper of the bit stage from the axial mass to the cutter",
);
/// Stribeck static coefficient.
pub const MU_S: Spec = spec(
    "mu_s",
    "friction",
    "stribeck.mu_s",
    Kind::Float,
    Value::Unset,
    "",
    Range::NON_NEGATIVE,
    "Stribeck static friction coefficient of a body's faces (Eq. 12)",
);
/// Stribeck dynamic coefficient.
pub const MU_D: Spec = spec(
    "mu_d",
    "friction",
    "stribeck.mu_d",
    Kind::Float,
    Value::Unset,
    "",
    Range::NON_NEGATIVE,
    "Stribeck dynamic friction coefficient of a body's faces",
);
/// Stribeck velocity.
pub const V_R: Spec = spec(
    "v_r",
    "friction",
    "stribeck.v_r",
    Kind::Float,
    Value::Unset,
    "m/s",
    Range::POSITIVE,
    "Stribeck velocity V_r of a body's faces",
);
/// Normal dashpot of a body's contacts.
pub const CONTACT_DAMPING: Spec = spec(
    "contact_damping",
    "body",
    "body.contact_damping",
    Kind::Float,
    Value::Float(0.0),
    "",
    Range::closed_open(0.0, 1.0),
    "normal dashpot of a body's contacts, a critical-damping ratio (0: the rock's own law)",
);

/// Every run parameter, engine group first.
pub const SPECS: &[Spec] = &[
    THICKNESS,
    LOCAL_DAMPING,
    GRAVITY,
    SAFETY,
    DT,
    CRITICAL_STEP,
    SKIN_FACTOR,
    THREADS,
    DENSITY_SCALE,
    SLEEP_SPEED,
    SLEEP_TIME,
    Q_H,
    Q_V,
    FREQ,
    F_WOB,
    V_T,
    K_HP,
    C_HP,
    M_EQ,
    K_HB,
    C_HB,
    FEED_RATE,
    HOOK_FORCE,
    K_AXIAL,
    C_AXIAL,
    M_AXIAL,
    K_BIT_AXIAL,
    C_BIT_AXIAL,
    MU_S,
    MU_D,
    V_R,
    CONTACT_DAMPING,
];

/// The parameter of key `key`.
pub fn find(key: &str) -> Option<&'static Spec> {
    SPECS.iter().find(|s| s.key == key)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_fields_are_unique_and_defaults_lie_in_their_ranges() {
        for (i, a) in SPECS.iter().enumerate() {
            for b in &SPECS[i + 1..] {
                assert_ne!(a.key, b.key);
                assert_ne!(a.field, b.field);
            }
            match a.default {
                Value::Float(v) => assert!(a.range.contains(v), "{}", a.key),
                Value::Int(v) => assert!(a.range.contains(v as f64), "{}", a.key),
                Value::Vec2(v) => assert!(v.iter().all(|&x| a.range.contains(x)), "{}", a.key),
                Value::Text(w) => match a.kind {
                    Kind::Choice(words) => assert!(words.contains(&w), "{}", a.key),
                    _ => panic!("{}: a word default of a non-choice", a.key),
                },
                Value::Unset => {}
            }
            assert!(!a.doc.is_empty());
        }
    }

    #[test]
    fn ranges_say_what_they_refuse() {
        assert!(LOCAL_DAMPING.check(0.0).is_ok());
        assert!(LOCAL_DAMPING.check(0.999).is_ok());
        let e = LOCAL_DAMPING.check(1.0).unwrap_err().to_string();
        assert!(e.contains("`local_damping` = 1") && e.contains("[0, 1)"), "{e}");
        assert!(SAFETY.check(0.0).is_err() && SAFETY.check(1.0).is_err() && SAFETY.check(0.5).is_ok());
        assert!(F_WOB.check(f64::NAN).is_err() && F_WOB.check(-1.0).is_err() && F_WOB.check(0.0).is_ok());
        assert!(V_T.check(f64::INFINITY).is_err() && V_T.check(-1.0).is_ok());
        let e = SLEEP_SPEED.check(0.0).unwrap_err().to_string();
        assert!(e.contains("`sleep.speed`") && e.contains("> 0") && e.contains("m/s"), "{e}");
        assert_eq!(THREADS.allowed(), "an integer in [1, 256]");
    }
}
