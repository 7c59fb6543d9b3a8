//! Little-endian byte writer and bounds-checked reader of the state format
//! ([`crate::state`]). Every read checks the bytes left: a truncated,
//! corrupted or hostile file gives [`Error::InvalidInput`] naming what is
//! wrong, never a panic.

use crate::error::{Error, Result};

/// A growing byte buffer.
pub(crate) struct W(pub Vec<u8>);

impl W {
    pub fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    pub fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn v2(&mut self, v: [f64; 2]) {
        self.f64(v[0]);
        self.f64(v[1]);
    }
    /// A length or count (u64).
    pub fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
}

/// A reader over a byte slice; `at` is the offset of the next byte.
pub(crate) struct R<'a> {
    pub b: &'a [u8],
    pub at: usize,
}

/// The error of a state that cannot be read.
pub(crate) fn corrupt(what: &str, at: usize) -> Error {
    Error::input("checkpoint", format!("{what} at byte {at}"), "a complete state written by this pebbledem version")
}

impl<'a> R<'a> {
    pub fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        if self.at + n > self.b.len() {
            return Err(corrupt(&format!("truncated while reading {what}"), self.at));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    pub fn u8(&mut self, what: &str) -> Result<u8> {
        Ok(self.take(1, what)?[0])
    }
    pub fn u32(&mut self, what: &str) -> Result<u32> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().expect("4 bytes")))
    }
    pub fn u64(&mut self, what: &str) -> Result<u64> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }
    pub fn f64(&mut self, what: &str) -> Result<f64> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }
    pub fn v2(&mut self, what: &str) -> Result<[f64; 2]> {
        Ok([self.f64(what)?, self.f64(what)?])
    }
    /// `N` consecutive f64.
    pub fn f64s<const N: usize>(&mut self, what: &str) -> Result<[f64; N]> {
        let mut x = [0.0; N];
        for v in &mut x {
            *v = self.f64(what)?;
        }
        Ok(x)
    }
    /// A length, checked against the bytes left (each item at least `min_item` bytes).
    pub fn len(&mut self, what: &str, min_item: usize) -> Result<usize> {
        let n = self.u64(what)?;
        let left = (self.b.len() - self.at) as u64;
        if n > left / (min_item.max(1) as u64) + 1 {
            return Err(corrupt(&format!("impossible length {n} of {what}"), self.at));
        }
        Ok(n as usize)
    }
}

/// FNV-1a hash of `b` (the state's trailer, and the state checksum's hash).
pub(crate) fn fnv(b: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &x in b {
        h ^= x as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}
