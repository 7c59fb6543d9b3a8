//! The integration half of the motion pass (SPEC 3): local damping and the
//! central-difference update of one chunk of particles whose forces and
//! moments are summed, four particles at a time in AVX2 lanes or one at a
//! time. Each particle gets the same IEEE operations in the same order
//! either way (written once, in [`Lane`]s), so both builds give the same bits.

#[cfg(target_arch = "x86_64")]
use crate::contact::lanes::F64x4;
use crate::contact::lanes::Lane;
use crate::contact::PairKernel;

/// One chunk's particles: their summed forces and moments, constants, and
/// the state the update advances in place. Every slice has one entry a
/// particle (the same length; [`integrate`] checks it).
pub(super) struct Chunk<'a> {
    pub force: &'a [[f64; 2]],
    pub moment: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub fixed: &'a [bool],
    /// Positions at the last neighbour rebuild (for the skin test).
    pub pos_ref: &'a [[f64; 2]],
    pub vel: &'a mut [[f64; 2]],
    pub omega: &'a mut [f64],
    pub pos: &'a mut [[f64; 2]],
    pub rot: &'a mut [f64],
}

/// The step's constants: local damping α, the velocity kick `dtv` (the
/// step, or the mean of two steps across a step change) and the step `dt`.
#[derive(Clone, Copy)]
pub(super) struct Coef {
    pub alpha: f64,
    pub dtv: f64,
    pub dt: f64,
}

impl Chunk<'_> {
    fn len(&self) -> usize {
        self.force.len()
    }
}

/// Advances every particle of `c`: for a free particle, per degree of
/// freedom `F_d = F − α·|F|·sign0(v)` and `v += F_d · (1/m) · dtv`; then
/// `x += v·dt`, `θ += ω·dt` (fixed particles keep their velocities).
/// Returns the largest squared displacement from `pos_ref` (0 at least).
pub(super) fn integrate(kernel: PairKernel, c: &mut Chunk<'_>, k: Coef) -> f64 {
    let n = c.len();
    assert!(
        [c.moment.len(), c.inv_mass.len(), c.inv_inertia.len(), c.fixed.len(), c.pos_ref.len()]
            .iter()
            .chain(&[c.vel.len(), c.omega.len(), c.pos.len(), c.rot.len()])
            .all(|&l| l == n),
        "integrate: slices of unequal lengths"
    );
    match kernel {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a `PairKernel::Avx2` is only ever held where the CPU has
        // AVX2 (`PairKernel::from_name` and `best` check it); the lengths
        // are checked above.
        PairKernel::Avx2 => unsafe { integrate_avx2(c, k) },
        // SAFETY: the lengths are checked above.
        _ => unsafe { integrate_lanes::<f64>(c, k) },
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_avx2(c: &mut Chunk<'_>, k: Coef) -> f64 {
    // SAFETY: the caller's promise.
    unsafe { integrate_lanes::<F64x4>(c, k) }
}

/// Every particle of `c`, `V::WIDTH` at a time and the rest one at a time.
///
/// # Safety
/// The slices of `c` have one length.
#[inline(always)]
unsafe fn integrate_lanes<V: Lane>(c: &mut Chunk<'_>, k: Coef) -> f64 {
    let w = V::WIDTH;
    let full = c.len() / w * w;
    let mut dmax = V::splat(0.0);
    for o in (0..full).step_by(w) {
        // SAFETY: o + w <= full <= len, the caller's promise for the rest.
        dmax = unsafe { block::<V>(c, o, k, dmax) };
    }
    // The lanes' running maxima, then the rest one at a time: the largest
    // of the same values (a NaN never wins a `>`), so the number one
    // running maximum over the particles in order gives.
    let mut d = dmax.to_array()[..w].iter().fold(0.0, |a, &x| if x > a { x } else { a });
    for o in full..c.len() {
        // SAFETY: as above.
        d = unsafe { block::<f64>(c, o, k, d) };
    }
    d
}

/// sign(x) with sign(0) = 0 (SPEC 3), as (x > 0 ? 1 : 0) − (x < 0 ? 1 : 0):
/// ±1.0 or +0.0, with no branch.
#[inline(always)]
fn sign0<V: Lane>(x: V) -> V {
    let (zero, one) = (V::splat(0.0), V::splat(1.0));
    V::keep(x.gt(zero), one) - V::keep(zero.gt(x), one)
}

/// Particles `o .. o + V::WIDTH` of `c`; returns the running maximum of
/// the squared displacement.
///
/// # Safety
/// `o + V::WIDTH` is at most the length of every slice of `c`.
#[inline(always)]
unsafe fn block<V: Lane>(c: &mut Chunk<'_>, o: usize, k: Coef, dmax: V) -> V {
    let w = V::WIDTH;
    // SAFETY (every access below): o + w is within each slice (the promise).
    let (fx, fy) = V::from_pairs(|q| unsafe { c.force.get_unchecked(o + q) });
    let (vx, vy) = V::from_pairs(|q| unsafe { c.vel.get_unchecked(o + q) });
    let (x, y) = V::from_pairs(|q| unsafe { c.pos.get_unchecked(o + q) });
    let (rx, ry) = V::from_pairs(|q| unsafe { c.pos_ref.get_unchecked(o + q) });
    let m = V::load(unsafe { c.moment.get_unchecked(o..o + w) });
    let om = V::load(unsafe { c.omega.get_unchecked(o..o + w) });
    let th = V::load(unsafe { c.rot.get_unchecked(o..o + w) });
    let im = V::load(unsafe { c.inv_mass.get_unchecked(o..o + w) });
    let ii = V::load(unsafe { c.inv_inertia.get_unchecked(o..o + w) });
    let free = V::mask_from_fn(|q| unsafe { !*c.fixed.get_unchecked(o + q) });
    let (alpha, dtv, dt) = (V::splat(k.alpha), V::splat(k.dtv), V::splat(k.dt));
    // Damped force and kick, per degree of freedom (the order of the scalar
    // statement `v += (F − α·|F|·sign0(v)) · (1/m) · dtv`).
    let kick = |f: V, v: V, inv: V| v + (f - alpha * f.abs() * sign0(v)) * inv * dtv;
    let vx = V::select(free, kick(fx, vx, im), vx);
    let vy = V::select(free, kick(fy, vy, im), vy);
    let om = V::select(free, kick(m, om, ii), om);
    let (x, y) = (x + vx * dt, y + vy * dt);
    let th = th + om * dt;
    // SAFETY: w pairs of f64 from `o` within `vel` and `pos`.
    unsafe {
        V::write_pairs(vx, vy, c.vel.as_mut_ptr().add(o) as *mut f64, 2, w);
        V::write_pairs(x, y, c.pos.as_mut_ptr().add(o) as *mut f64, 2, w);
    }
    om.store(unsafe { c.omega.get_unchecked_mut(o..o + w) });
    th.store(unsafe { c.rot.get_unchecked_mut(o..o + w) });
    let (dx, dy) = (x - rx, y - ry);
    // d2 > dmax ? d2 : dmax (a NaN never wins).
    (dx * dx + dy * dy).max(dmax)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The old per-particle statement of the update, the reference.
    fn reference(c: &mut Chunk<'_>, k: Coef) -> f64 {
        let s0 = |x: f64| {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        };
        let mut dmax2 = 0.0f64;
        for o in 0..c.len() {
            let (f, m) = (c.force[o], c.moment[o]);
            let (mut vk, mut wk, mut xk) = (c.vel[o], c.omega[o], c.pos[o]);
            if !c.fixed[o] {
                for d in 0..2 {
                    let fd = f[d] - k.alpha * f[d].abs() * s0(vk[d]);
                    vk[d] += fd * c.inv_mass[o] * k.dtv;
                }
                let md = m - k.alpha * m.abs() * s0(wk);
                wk += md * c.inv_inertia[o] * k.dtv;
            }
            xk[0] += vk[0] * k.dt;
            xk[1] += vk[1] * k.dt;
            (c.vel[o], c.omega[o], c.pos[o]) = (vk, wk, xk);
            c.rot[o] += wk * k.dt;
            let (dx, dy) = (xk[0] - c.pos_ref[o][0], xk[1] - c.pos_ref[o][1]);
            let d2 = dx * dx + dy * dy;
            dmax2 = if d2 > dmax2 { d2 } else { dmax2 };
        }
        dmax2
    }

    #[test]
    fn sign0_is_zero_at_zero() {
        let s: [f64; 4] = [2.5, -1e-300, 0.0, -0.0].map(sign0::<f64>);
        assert_eq!(s.map(f64::to_bits), [1.0f64, -1.0, 0.0, 0.0].map(f64::to_bits));
    }

    #[test]
    fn both_builds_match_the_per_particle_update_bit_for_bit() {
        let mut rng = Rng::new(11);
        // 4k + 3 particles (a remainder); every fifth value zero (sign0(0)
        // = 0, a free particle at rest), every seventh particle fixed.
        let n = 103;
        let mut vals =
            |s: f64| -> Vec<f64> { (0..2 * n).map(|k| if k % 5 == 0 { 0.0 } else { rng.range(-s, s) }).collect() };
        let pairs = |v: Vec<f64>| -> Vec<[f64; 2]> { v.chunks(2).map(|c| [c[0], c[1]]).collect() };
        let (force, vel0, pos0, pos_ref) = (pairs(vals(1.0)), pairs(vals(1.0)), pairs(vals(1.0)), pairs(vals(1.0)));
        let (moment, omega0, rot0) = (vals(1.0)[..n].to_vec(), vals(1.0)[n..].to_vec(), vals(3.0)[..n].to_vec());
        let inv_mass: Vec<f64> = vals(1.0)[..n].iter().map(|x| 1.0 + x.abs()).collect();
        let inv_inertia: Vec<f64> = vals(1.0)[..n].iter().map(|x| 3.0 + x.abs()).collect();
        let fixed: Vec<bool> = (0..n).map(|k| k % 7 == 3).collect();
        let k = Coef { alpha: 0.7, dtv: 1.3e-3, dt: 1.1e-3 };
        let run = |f: &dyn Fn(&mut Chunk<'_>) -> f64| {
            let (mut vel, mut omega, mut pos, mut rot) = (vel0.clone(), omega0.clone(), pos0.clone(), rot0.clone());
            let mut c = Chunk {
                force: &force,
                moment: &moment,
                inv_mass: &inv_mass,
                inv_inertia: &inv_inertia,
                fixed: &fixed,
                pos_ref: &pos_ref,
                vel: &mut vel,
                omega: &mut omega,
                pos: &mut pos,
                rot: &mut rot,
            };
            let d = f(&mut c);
            let bits = |v: &[[f64; 2]]| v.iter().flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
            let b1 = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (d.to_bits(), bits(&vel), b1(&omega), bits(&pos), b1(&rot))
        };
        let want = run(&|c| reference(c, k));
        for kernel in [PairKernel::Scalar, PairKernel::Avx2].into_iter().filter(|x| x.available()) {
            assert!(want == run(&|c| integrate(kernel, c, k)), "{kernel:?}");
        }
        // A fixed particle keeps its velocity (particle 3's x is value 6).
        assert_eq!(want.1[6], vel0[3][0].to_bits());
    }
}
