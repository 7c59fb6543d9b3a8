//! The disk–wall kernel. The wall is body `i` of the linear law (no
//! rotation, no bond) and the disk is `j`: the normal points from the closest
//! point to the disk centre. Stiffness `k_n = 2·t·E*` (SPEC: A = 2Rt, L = R)
//! with the disk's material; friction is the wall's own law
//! ([`crate::wall::Wall::friction`]); rolling resistance, where the disk's
//! material has it, with `R̄ = R` (the wall does not turn).
//!
//! A rigid body's faces make *one* contact per disk, at the nearest feature of
//! the polygon ([`crate::wall::nearest_feature`]): a disk at a convex vertex
//! touches the vertex once (as it would touch a corner rounded to radius
//! zero), not each of the two faces, and as it slides round the vertex the
//! normal turns continuously from one face's normal to the next, carrying the
//! shear force with it.

use super::disk_disk::KernelCtx;
use super::law::{linear_law, rolling};
use super::{Kin, Law};
use crate::wall::{nearest_feature, WallContact};

/// Computes wall contact `c` against `faces` (one wall, or a body's faces):
/// history updated, force and moment on the disk written into `c`. Returns
/// the energy the contact dissipated this step (friction slip, dashpot; J).
#[inline]
pub(crate) fn wall_kernel(c: &mut WallContact, faces: &[crate::wall::Wall], cx: &KernelCtx<'_>) -> [f64; 2] {
    let (pos, vel, omega) = (cx.pos, cx.vel, cx.omega);
    let wall = &faces[0];
    let k = c.p as usize;
    let r = cx.radius[k];
    // `dist` is signed for a polygon (negative inside): the normal below then
    // points from the centre out through the nearest feature.
    let (cp, dist) = nearest_feature(faces, pos[k]);
    let g = dist - r;
    if g >= 0.0 || dist == 0.0 {
        // The shear spring lets go (its force is at most μ·F_n, which has
        // reached zero): what it held is lost to slip.
        let m = cx.mat[k];
        let ks = 2.0 * cx.thick * cx.mats.pair(m, m).emod * cx.mats.pair_derived(m, m).inv_kratio;
        let mut lost = if c.fs != 0.0 { c.fs * c.fs / (2.0 * ks) } else { 0.0 };
        if c.mr != 0.0 {
            lost += c.mr * c.mr / (2.0 * ks * r * r);
            c.mr = 0.0;
        }
        c.gref = 0.0;
        c.fs = 0.0;
        c.lin_fn = 0.0;
        c.f = [0.0; 2];
        c.t = 0.0;
        return [lost, 0.0];
    }
    let n = [(pos[k][0] - cp[0]) / dist, (pos[k][1] - cp[1]) / dist];
    let t = [-n[1], n[0]];
    let aj = r + 0.5 * g;
    let dv = [vel[k][0] - wall.vel[0], vel[k][1] - wall.vel[1]];
    let kin = Kin { g, vn: dv[0] * n[0] + dv[1] * n[1], vs: dv[0] * t[0] + dv[1] * t[1] - aj * omega[k] };
    let m = cx.mat[k];
    let mut props = *cx.mats.pair(m, m);
    props.fric = wall.friction(kin.vs);
    if let Some(beta) = wall.damp_n {
        props.damp_n = beta;
    }
    let kn = 2.0 * cx.thick * props.emod;
    let mc = if cx.inv_mass[k] > 0.0 { 1.0 / cx.inv_mass[k] } else { 0.0 };
    let der = *cx.mats.pair_derived(m, m);
    let law = Law { props: &props, der: &der, dt: cx.dt };
    let (lin_fn, fnt, fst, mut lost) = linear_law(&law, &mut c.gref, &mut c.fs, &kin, kn, mc, false);
    c.lin_fn = lin_fn;
    c.f = [fnt * n[0] + fst * t[0], fnt * n[1] + fst * t[1]];
    c.t = -aj * fst;
    if props.rr_fric > 0.0 {
        // Rolling resistance against the wall (it does not turn): R̄ = R.
        let (mr, slip) = rolling(c.mr, kn * der.inv_kratio * r * r, omega[k], cx.dt, props.rr_fric * r * lin_fn);
        c.mr = mr;
        c.t += mr;
        lost[0] += slip;
    }
    lost
}
