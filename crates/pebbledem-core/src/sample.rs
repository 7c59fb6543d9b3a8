//! Gravel by random regular polygons (paper section 3.1, SPEC 5).
//!
//! 1. draw a centre `p0` inside the sample;
//! 2. draw a circumradius `r` in [r_min, r_max];
//! 3. reject (back to 1) if the circle leaves the sample or intersects the
//!    circumscribed circle of a polygon already placed;
//! 4. build a regular `n`-gon (n drawn in [n_min, n_max]) inscribed in the
//!    circle with one vertex at angle `α` (drawn in [0, 2π/n)) from the x axis;
//! 5. add its area and stop once `Σ A_polygon / A_sample ≥ P_g`.
//!
//! The centre, radius and side count each follow a configurable
//! [`Dist`]ribution. Particles whose centres fall inside a polygon (parry's
//! convex-polygon point query) take the gravel material.

use nalgebra::Point2;
use parry2d::query::PointQuery;
use parry2d::shape::ConvexPolygon;

use crate::error::{check_positive, check_range, Error, Result};
use crate::rng::Rng;

/// A random distribution over an interval [lo, hi].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dist {
    /// Uniform in [lo, hi].
    Uniform,
    /// Normal with mean (lo+hi)/2 and standard deviation (hi−lo)/6,
    /// truncated (redrawn) to [lo, hi].
    TruncatedNormal,
}

impl Dist {
    fn draw(&self, rng: &mut Rng, lo: f64, hi: f64) -> f64 {
        match self {
            Dist::Uniform => rng.range(lo, hi),
            Dist::TruncatedNormal => {
                let (m, s) = (0.5 * (lo + hi), (hi - lo) / 6.0);
                loop {
                    // Box–Muller.
                    let u1 = rng.uniform().max(1e-300);
                    let u2 = rng.uniform();
                    let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                    let x = m + s * z;
                    if (lo..=hi).contains(&x) || hi == lo {
                        return x.clamp(lo, hi);
                    }
                }
            }
        }
    }

    /// Parses `uniform` or `normal`.
    pub fn parse(s: &str) -> Option<Dist> {
        match s {
            "uniform" => Some(Dist::Uniform),
            "normal" => Some(Dist::TruncatedNormal),
            _ => None,
        }
    }
}

/// Parameters of the gravel placement. SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct GravelParams {
    /// Target gravel content P_g (area fraction, 0 for none).
    pub fraction: f64,
    /// Smallest circumradius (m).
    pub rmin: f64,
    /// Largest circumradius (m).
    pub rmax: f64,
    /// Fewest polygon sides (≥ 3).
    pub sides_min: u32,
    /// Most polygon sides.
    pub sides_max: u32,
    /// Distribution of the centre coordinates over the sample.
    pub centre_dist: Dist,
    /// Distribution of the circumradius over [rmin, rmax].
    pub radius_dist: Dist,
    /// Distribution of the rotation over [0, 2π/n).
    pub angle_dist: Dist,
    /// Give up after this many rejected draws in a row.
    pub max_rejections: u64,
}

impl Default for GravelParams {
    fn default() -> Self {
        GravelParams {
            fraction: 0.4,
            rmin: 1.5e-3,
            rmax: 5.0e-3,
            sides_min: 4,
            sides_max: 8,
            centre_dist: Dist::Uniform,
            radius_dist: Dist::Uniform,
            angle_dist: Dist::Uniform,
            max_rejections: 200_000,
        }
    }
}

/// One gravel polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    /// Centre (m).
    pub centre: [f64; 2],
    /// Circumradius (m).
    pub radius: f64,
    /// Number of sides.
    pub sides: u32,
    /// Angle of the first vertex from the x axis (rad).
    pub angle: f64,
}

impl Polygon {
    /// Vertices, counter-clockwise (m).
    pub fn vertices(&self) -> Vec<[f64; 2]> {
        (0..self.sides)
            .map(|k| {
                let a = self.angle + 2.0 * std::f64::consts::PI * k as f64 / self.sides as f64;
                [self.centre[0] + self.radius * a.cos(), self.centre[1] + self.radius * a.sin()]
            })
            .collect()
    }

    /// Area of the regular polygon: (n/2)·r²·sin(2π/n).
    pub fn area(&self) -> f64 {
        let n = self.sides as f64;
        0.5 * n * self.radius * self.radius * (2.0 * std::f64::consts::PI / n).sin()
    }
}

/// Largest polygon fraction any placement could reach: circles packed
/// hexagonally (π/√12 ≈ 0.9069) times the area ratio of the roundest polygon.
pub fn max_fraction(sides_max: u32) -> f64 {
    let n = sides_max as f64;
    std::f64::consts::PI / 12f64.sqrt() * (n / (2.0 * std::f64::consts::PI)) * (2.0 * std::f64::consts::PI / n).sin()
}

impl GravelParams {
    /// Validates against a sample of `width` × `height` (m).
    pub fn validate(&self, width: f64, height: f64) -> Result<()> {
        check_range("gravel.fraction", self.fraction, 0.0, 1.0)?;
        check_positive("gravel.rmin", self.rmin)?;
        check_positive("gravel.rmax", self.rmax)?;
        if self.rmin > self.rmax {
            return Err(Error::input("gravel.rmin", self.rmin, format!("at most gravel.rmax = {}", self.rmax)));
        }
        if 2.0 * self.rmin > width.min(height) {
            return Err(Error::input(
                "gravel.rmin",
                self.rmin,
                format!("a circle of that radius must fit the sample: at most {}", 0.5 * width.min(height)),
            ));
        }
        if self.sides_min < 3 || self.sides_max < self.sides_min || self.sides_max > 64 {
            return Err(Error::input(
                "gravel.sides",
                format!("[{}, {}]", self.sides_min, self.sides_max),
                "3 <= sides_min <= sides_max <= 64",
            ));
        }
        let cap = max_fraction(self.sides_max);
        if self.fraction > cap {
            return Err(Error::input(
                "gravel.fraction",
                self.fraction,
                format!(
                    "at most {cap:.3}: non-overlapping circumscribed circles of {}-gons cannot cover more",
                    self.sides_max
                ),
            ));
        }
        if self.max_rejections == 0 {
            return Err(Error::input("gravel.max_rejections", 0, "at least 1"));
        }
        Ok(())
    }
}

/// Places polygons until the target fraction is reached (paper steps 1–5).
pub fn place_polygons(width: f64, height: f64, gp: &GravelParams, seed: u64) -> Result<Vec<Polygon>> {
    gp.validate(width, height)?;
    let mut rng = Rng::new(seed ^ 0x6772_6176_656c_2121);
    let area = width * height;
    let mut polys: Vec<Polygon> = Vec::new();
    let mut placed = 0.0;
    let mut rejections = 0u64;
    // A cell grid over the circles placed, for the intersection test.
    let cell = 2.0 * gp.rmax;
    let (nx, ny) = ((width / cell) as usize + 1, (height / cell) as usize + 1);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
    while placed < gp.fraction * area {
        if rejections >= gp.max_rejections {
            return Err(Error::input(
                "gravel.fraction",
                gp.fraction,
                format!(
                    "unreachable with circumradii in [{}, {}] m: reached {:.4} with {} polygons before {} rejections in a row",
                    gp.rmin,
                    gp.rmax,
                    placed / area,
                    polys.len(),
                    gp.max_rejections
                ),
            ));
        }
        let c = [gp.centre_dist.draw(&mut rng, 0.0, width), gp.centre_dist.draw(&mut rng, 0.0, height)];
        let r = gp.radius_dist.draw(&mut rng, gp.rmin, gp.rmax);
        if c[0] - r < 0.0 || c[0] + r > width || c[1] - r < 0.0 || c[1] + r > height {
            rejections += 1;
            continue;
        }
        let (cx, cy) = (((c[0] / cell) as usize).min(nx - 1), ((c[1] / cell) as usize).min(ny - 1));
        let mut hit = false;
        'scan: for yy in cy.saturating_sub(1)..(cy + 2).min(ny) {
            for xx in cx.saturating_sub(1)..(cx + 2).min(nx) {
                for &k in &grid[yy * nx + xx] {
                    let q = &polys[k as usize];
                    let d2 = (q.centre[0] - c[0]).powi(2) + (q.centre[1] - c[1]).powi(2);
                    if d2 < (q.radius + r).powi(2) {
                        hit = true;
                        break 'scan;
                    }
                }
            }
        }
        if hit {
            rejections += 1;
            continue;
        }
        rejections = 0;
        let sides = rng.int_range(gp.sides_min, gp.sides_max);
        let angle = gp.angle_dist.draw(&mut rng, 0.0, 2.0 * std::f64::consts::PI / sides as f64);
        let p = Polygon { centre: c, radius: r, sides, angle };
        placed += p.area();
        grid[cy * nx + cx].push(polys.len() as u32);
        polys.push(p);
    }
    Ok(polys)
}

/// For each particle centre, the index of the polygon containing it (or None).
pub fn containing_polygon(pos: &[[f64; 2]], polys: &[Polygon]) -> Vec<Option<u32>> {
    let mut out = vec![None; pos.len()];
    if polys.is_empty() || pos.is_empty() {
        return out;
    }
    let rmax = polys.iter().map(|p| p.radius).fold(0.0, f64::max);
    let lo = pos.iter().fold([f64::INFINITY; 2], |a, p| [a[0].min(p[0]), a[1].min(p[1])]);
    let hi = pos.iter().fold([f64::NEG_INFINITY; 2], |a, p| [a[0].max(p[0]), a[1].max(p[1])]);
    let cell = rmax.max(1e-12);
    let (nx, ny) = (((hi[0] - lo[0]) / cell) as usize + 1, ((hi[1] - lo[1]) / cell) as usize + 1);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
    for (k, p) in pos.iter().enumerate() {
        let (cx, cy) = (((p[0] - lo[0]) / cell) as usize, ((p[1] - lo[1]) / cell) as usize);
        grid[cy.min(ny - 1) * nx + cx.min(nx - 1)].push(k as u32);
    }
    for (pi, poly) in polys.iter().enumerate() {
        let verts: Vec<Point2<f64>> = poly.vertices().iter().map(|v| Point2::new(v[0], v[1])).collect();
        let Some(shape) = ConvexPolygon::from_convex_polyline(verts) else { continue };
        let x0 = (((poly.centre[0] - poly.radius - lo[0]) / cell).floor().max(0.0)) as usize;
        let y0 = (((poly.centre[1] - poly.radius - lo[1]) / cell).floor().max(0.0)) as usize;
        let x1 = ((((poly.centre[0] + poly.radius - lo[0]) / cell).floor().max(0.0)) as usize).min(nx - 1);
        let y1 = ((((poly.centre[1] + poly.radius - lo[1]) / cell).floor().max(0.0)) as usize).min(ny - 1);
        for yy in y0.min(ny - 1)..=y1 {
            for xx in x0.min(nx - 1)..=x1 {
                for &k in &grid[yy * nx + xx] {
                    let p = pos[k as usize];
                    if shape.contains_local_point(&Point2::new(p[0], p[1])) {
                        out[k as usize] = Some(pi as u32);
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_do_not_overlap_stay_inside_and_reach_the_target() {
        for seed in 0..20 {
            let gp = GravelParams { fraction: 0.3, ..Default::default() };
            let (w, h) = (0.05, 0.1);
            let polys = place_polygons(w, h, &gp, seed).unwrap();
            let total: f64 = polys.iter().map(Polygon::area).sum();
            assert!(total >= 0.3 * w * h);
            let last = polys.last().unwrap().area();
            assert!(total - last < 0.3 * w * h, "exceeds by at most one polygon");
            for (a, p) in polys.iter().enumerate() {
                for v in p.vertices() {
                    assert!(v[0] >= -1e-15 && v[0] <= w + 1e-15 && v[1] >= -1e-15 && v[1] <= h + 1e-15);
                }
                for q in &polys[a + 1..] {
                    let d = ((p.centre[0] - q.centre[0]).powi(2) + (p.centre[1] - q.centre[1]).powi(2)).sqrt();
                    assert!(d >= p.radius + q.radius);
                }
            }
        }
    }

    #[test]
    fn containment_matches_half_plane_test() {
        let p = Polygon { centre: [0.0, 0.0], radius: 1.0, sides: 4, angle: 0.0 };
        let pts = vec![[0.0, 0.0], [0.49, 0.49], [0.51, 0.51], [0.99, 0.0], [-0.2, 0.7], [2.0, 2.0]];
        let inside = containing_polygon(&pts, &[p]);
        let expect = [true, true, false, true, true, false];
        for (k, e) in expect.iter().enumerate() {
            // The diamond |x| + |y| <= 1.
            assert_eq!(inside[k].is_some(), *e, "point {k}");
        }
    }

    #[test]
    fn impossible_targets_are_refused() {
        let gp = GravelParams { fraction: 0.95, ..Default::default() };
        assert!(place_polygons(0.05, 0.1, &gp, 1).unwrap_err().to_string().contains("gravel.fraction"));
        let gp = GravelParams { fraction: 0.55, max_rejections: 2000, ..Default::default() };
        let e = place_polygons(0.05, 0.1, &gp, 1).unwrap_err().to_string();
        assert!(e.contains("reached") && e.contains("rejections"), "{e}");
        let gp = GravelParams { rmin: 0.03, rmax: 0.04, ..Default::default() };
        assert!(place_polygons(0.05, 0.1, &gp, 1).unwrap_err().to_string().contains("gravel.rmin"));
    }
}

#[cfg(test)]
mod reach {
    use super::*;

    #[test]
    fn paper_range_up_to_45_percent_is_reachable() {
        for (f, seed) in [(0.05, 1), (0.25, 2), (0.45, 3), (0.45, 4), (0.45, 5)] {
            let gp = GravelParams { fraction: f, ..Default::default() };
            let polys = place_polygons(0.05, 0.1, &gp, seed).unwrap();
            let total: f64 = polys.iter().map(Polygon::area).sum();
            assert!(total >= f * 0.005);
        }
    }
}
