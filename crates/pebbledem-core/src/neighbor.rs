//! O(N) neighbour search on a uniform cell grid.
//!
//! Cells are at least `2·R_max + skin` wide, so every pair closer than
//! `R_i + R_j + skin` lies in the same or an adjacent cell. Particles are
//! binned with a counting sort; each particle scans the 3 × 3 block of cells
//! around its own and keeps partners with a larger index. The result is
//! sorted by (i, j), which makes the history merge a linear two-pointer walk.

/// Share of the disks, at each end of each axis, left out of the grid's box
/// when the whole bounding box would need too many cells.
const OUTLIER_SHARE: f64 = 0.01;

/// Candidate pairs (i < j) with `|x_i − x_j| < R_i + R_j + skin`, as sorted
/// keys `(i << 32) | j`.
pub fn candidate_pairs(pos: &[[f64; 2]], radius: &[f64], skin: f64) -> Vec<u64> {
    candidate_pairs_threads(pos, radius, skin, 1)
}

/// [`candidate_pairs`] with the scan split over `threads` contiguous ranges of
/// i; the ranges are concatenated in order, so the result does not depend on
/// the thread count.
pub fn candidate_pairs_threads(pos: &[[f64; 2]], radius: &[f64], skin: f64, threads: usize) -> Vec<u64> {
    let n = pos.len();
    if n < 2 {
        return Vec::new();
    }
    let rmax = radius.iter().cloned().fold(0.0, f64::max);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pos {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let mut cell = 2.0 * rmax + skin;
    let max_cells = (4 * n).max(16) as f64;
    let cells =
        |lo: [f64; 2], hi: [f64; 2], cell: f64| ((hi[0] - lo[0]).max(cell) / cell) * ((hi[1] - lo[1]).max(cell) / cell);
    if cells(lo, hi, cell) > max_cells {
        // A few particles far away (chips flying off a cut) would stretch
        // the grid over metres and, with the cell count capped, make every
        // cell hold dozens of disks (measured: -17% on a whole cutting step
        // with 38 such chips). Grid the central part instead, OUTLIER_SHARE
        // cut off at each end of each axis; the rest clamp into the border
        // cells. Clamping is monotone and shifts no two indices apart, so
        // disks within one cell width still sit in the same or adjacent
        // cells: no pair is missed.
        let k = (n as f64 * OUTLIER_SHARE) as usize;
        let mut c: Vec<f64> = Vec::with_capacity(n);
        for d in 0..2 {
            c.clear();
            c.extend(pos.iter().map(|p| p[d]));
            lo[d] = *c.select_nth_unstable_by(k, f64::total_cmp).1;
            hi[d] = *c.select_nth_unstable_by(n - 1 - k, f64::total_cmp).1;
        }
    }
    // Keep the number of cells O(N) even for a cloud spread out throughout.
    let span = [(hi[0] - lo[0]).max(cell), (hi[1] - lo[1]).max(cell)];
    if cells(lo, hi, cell) > max_cells {
        cell = (span[0] * span[1] / max_cells).sqrt();
    }
    let nx = ((span[0] / cell) as usize + 1).max(1);
    let ny = ((span[1] / cell) as usize + 1).max(1);
    let cell_of = |p: &[f64; 2]| -> (usize, usize) {
        let cx = (((p[0] - lo[0]) / cell) as usize).min(nx - 1);
        let cy = (((p[1] - lo[1]) / cell) as usize).min(ny - 1);
        (cx, cy)
    };
    let mut start = vec![0u32; nx * ny + 1];
    let mut cid = Vec::with_capacity(n);
    for p in pos {
        let (cx, cy) = cell_of(p);
        let c = cy * nx + cx;
        cid.push(c as u32);
        start[c + 1] += 1;
    }
    for c in 0..nx * ny {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; n];
    for (i, &c) in cid.iter().enumerate() {
        sorted[fill[c as usize] as usize] = i as u32;
        fill[c as usize] += 1;
    }
    let scan = |range: std::ops::Range<usize>| -> Vec<u64> {
        let mut keys = Vec::with_capacity(3 * range.len());
        let mut mine: Vec<u32> = Vec::with_capacity(32);
        for i in range {
            let c = cid[i] as usize;
            let (cx, cy) = (c % nx, c / nx);
            mine.clear();
            let (pi, ri) = (pos[i], radius[i]);
            for yy in cy.saturating_sub(1)..(cy + 2).min(ny) {
                for xx in cx.saturating_sub(1)..(cx + 2).min(nx) {
                    let cc = yy * nx + xx;
                    for &j in &sorted[start[cc] as usize..start[cc + 1] as usize] {
                        if j as usize <= i {
                            continue;
                        }
                        let pj = pos[j as usize];
                        let reach = ri + radius[j as usize] + skin;
                        let (dx, dy) = (pj[0] - pi[0], pj[1] - pi[1]);
                        if dx * dx + dy * dy < reach * reach {
                            mine.push(j);
                        }
                    }
                }
            }
            mine.sort_unstable();
            keys.extend(mine.iter().map(|&j| ((i as u64) << 32) | j as u64));
        }
        keys
    };
    let threads = threads.clamp(1, 64).min(n / 4096 + 1);
    if threads == 1 {
        return scan(0..n);
    }
    let parts: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let r = crate::thread_team::chunk(n, threads, t);
                let scan = &scan;
                s.spawn(move || scan(r))
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("neighbour scan thread")).collect()
    });
    parts.concat()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(pos: &[[f64; 2]], radius: &[f64], skin: f64) -> Vec<u64> {
        let mut out = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let d = ((pos[i][0] - pos[j][0]).powi(2) + (pos[i][1] - pos[j][1]).powi(2)).sqrt();
                if d < radius[i] + radius[j] + skin {
                    out.push(((i as u64) << 32) | j as u64);
                }
            }
        }
        out
    }

    #[test]
    fn grid_matches_brute_force() {
        let mut s = 12345u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 600;
        let pos: Vec<[f64; 2]> = (0..n).map(|_| [rnd() * 0.02, rnd() * 0.03]).collect();
        let radius: Vec<f64> = (0..n).map(|_| 3e-4 + 2e-4 * rnd()).collect();
        assert_eq!(candidate_pairs(&pos, &radius, 1e-4), brute(&pos, &radius, 1e-4));
        // A spread-out cloud exercises the cell-count cap.
        let far: Vec<[f64; 2]> = pos.iter().map(|p| [p[0] * 1e4, p[1]]).collect();
        assert_eq!(candidate_pairs(&far, &radius, 1e-4), brute(&far, &radius, 1e-4));
        // Chips flown far off a dense block: the box shrinks to the block and
        // the chips clamp into its border cells, pairs among them included.
        let mut chips = pos.clone();
        for (k, p) in chips.iter_mut().enumerate().take(12) {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            *p = [s * (0.5 + 1e-4 * k as f64), 0.3 * s + 2e-4 * (k / 2) as f64];
        }
        assert_eq!(candidate_pairs(&chips, &radius, 1e-4), brute(&chips, &radius, 1e-4));
        let big: Vec<[f64; 2]> = (0..20_000).map(|_| [rnd() * 0.2, rnd() * 0.1]).collect();
        let rb: Vec<f64> = (0..20_000).map(|_| 3e-4 + 2e-4 * rnd()).collect();
        assert_eq!(candidate_pairs_threads(&big, &rb, 1e-4, 2), candidate_pairs_threads(&big, &rb, 1e-4, 1));
    }
}
