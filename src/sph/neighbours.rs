//! Neighbour search (thesis §3.4.4): a uniform cell grid of cell size h, so that every
//! neighbour of a particle lies in its own or an adjacent cell (3^D cells).
//!
//! The thesis threads a linked list through each cell; here the grid is rebuilt by a stable
//! counting sort, which stores each cell's particles contiguously (with a copy of their
//! positions) and visits them in index order, so sums over neighbours are deterministic and
//! independent of the thread count. Cells adjacent along the first axis are contiguous, so a
//! stencil is 3^(D−1) contiguous runs.
//!
//! Neighbours are found into Verlet candidate lists of radius h + skin, rebuilt only when some
//! particle has moved more than skin/2 since the last build; each step filters them into the
//! [`PairList`]s of pairs within h, which the physics passes read (they never search).

use super::vector::{Vector, bounds, norm2, sub};
use rayon::prelude::*;

/// Particles handled together by one task in the parallel passes.
pub const CHUNK: usize = 64;

/// A uniform grid over a set of points, built by counting sort.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    origin: [f64; D],
    inv_cell: f64,
    dims: [usize; D],
    /// `cell_start[c]..cell_start[c + 1]` is cell c's range in `order`.
    cell_start: Vec<u32>,
    /// Point indices sorted by cell, stable within a cell.
    order: Vec<u32>,
    /// Positions in `order`'s order.
    sorted: Vec<Vector<D>>,
    keys: Vec<u32>,
}

impl<const D: usize> Default for CellGrid<D> {
    fn default() -> Self {
        Self {
            origin: [0.0; D],
            inv_cell: 1.0,
            dims: [1; D],
            cell_start: vec![0, 0],
            order: Vec::new(),
            sorted: Vec::new(),
            keys: Vec::new(),
        }
    }
}

impl<const D: usize> CellGrid<D> {
    /// A grid of cell size `cell` over the bounding box of `points`, padded by one cell, with
    /// cell boundaries at integer multiples of `cell`.
    pub fn build(points: &[Vector<D>], cell: f64) -> Self {
        let mut g = Self::default();
        g.rebuild(points, cell);
        g
    }

    /// Rebuild in place, reusing the allocations.
    pub fn rebuild(&mut self, points: &[Vector<D>], cell: f64) {
        let (lo, hi) = if points.is_empty() {
            ([0.0; D], [0.0; D])
        } else {
            bounds(points)
        };
        let cell = cell * coarsening(&lo, &hi, cell, points.len());
        self.inv_cell = 1.0 / cell;
        let mut n_cells = 1usize;
        for d in 0..D {
            // snapped to the global lattice of spacing `cell`, so every grid shares its cells
            self.origin[d] = ((lo[d] * self.inv_cell).floor() - 1.0) * cell;
            self.dims[d] = ((hi[d] - self.origin[d]) * self.inv_cell).floor() as usize + 2;
            n_cells *= self.dims[d];
        }
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        keys.extend(points.iter().map(|p| self.key(p) as u32));
        self.keys = keys;
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &k in &self.keys {
            self.cell_start[k as usize + 1] += 1;
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.order.clear();
        self.order.resize(points.len(), 0);
        self.sorted.clear();
        self.sorted.resize(points.len(), [0.0; D]);
        // `fill` is cell_start shifted: the next free slot of each cell.
        let mut fill: Vec<u32> = self.cell_start[..n_cells].to_vec();
        for (i, &k) in self.keys.iter().enumerate() {
            let slot = fill[k as usize] as usize;
            fill[k as usize] += 1;
            self.order[slot] = i as u32;
            self.sorted[slot] = points[i];
        }
    }

    fn coords(&self, p: &Vector<D>) -> [isize; D] {
        std::array::from_fn(|d| ((p[d] - self.origin[d]) * self.inv_cell).floor() as isize)
    }

    fn key(&self, p: &Vector<D>) -> usize {
        let c = self.coords(p);
        let mut k = 0usize;
        for d in (0..D).rev() {
            k = k * self.dims[d] + c[d].clamp(0, self.dims[d] as isize - 1) as usize;
        }
        k
    }

    /// Calls `f(j, slot)` for every point j in the 3^D cells around `p` (no distance test);
    /// `slot` indexes [`Self::sorted_position`].
    #[inline]
    pub fn for_each_in_stencil(&self, p: &Vector<D>, mut f: impl FnMut(u32, usize)) {
        self.for_each_run(p, |a, b| {
            for slot in a..b {
                f(self.order[slot], slot);
            }
        });
    }

    /// Calls `f(a, b)` for each contiguous run `a..b` of sorted slots that makes up the 3^D
    /// cells around `p`: 3^(D−1) runs (rows along the first axis), in ascending slot order.
    #[inline]
    fn for_each_run(&self, p: &Vector<D>, mut f: impl FnMut(usize, usize)) {
        self.for_each_row(p, |base, _, lo0, hi0| {
            f(
                self.cell_start[base + lo0] as usize,
                self.cell_start[base + hi0 + 1] as usize,
            )
        });
    }

    /// [`Self::for_each_run`] without the runs and cells that lie wholly beyond `radius` of
    /// `p`: a row of the stencil whose distance across the other axes already reaches the
    /// radius is skipped, and a row's end cells are dropped while their box is that far. A
    /// box is taken a billionth of a cell nearer than it is, so that no point that a rounding
    /// of its cell's edge put inside is lost: the runs are a subset of the stencil's, in its
    /// order, and hold every point within the radius.
    #[inline]
    fn for_each_run_within(&self, p: &Vector<D>, radius: f64, mut f: impl FnMut(usize, usize)) {
        let cell = 1.0 / self.inv_cell;
        let slack = 1e-9 * cell;
        let r2max = radius * radius;
        // the squared gap between p and cell `i` along axis `d` (0 inside it)
        let gap2 = |d: usize, i: usize| {
            let lo = self.origin[d] + i as f64 * cell;
            let g = (lo - p[d]).max(p[d] - (lo + cell)) - slack;
            let g = g.max(0.0);
            g * g
        };
        self.for_each_row(p, |base, idx, lo0, hi0| {
            let d2: f64 = (1..D).map(|d| gap2(d, idx[d])).sum();
            if d2 >= r2max {
                return;
            }
            let (mut a0, mut b0) = (lo0, hi0);
            while a0 < b0 && d2 + gap2(0, a0) >= r2max {
                a0 += 1;
            }
            while b0 > a0 && d2 + gap2(0, b0) >= r2max {
                b0 -= 1;
            }
            if d2 + gap2(0, a0) < r2max {
                f(
                    self.cell_start[base + a0] as usize,
                    self.cell_start[base + b0 + 1] as usize,
                );
            }
        });
    }

    /// Calls `f(base, idx, lo0, hi0)` for each row of the 3^D cells around `p` (clipped to the
    /// grid), in ascending slot order: `base` is the row's first cell key, `idx` its cell
    /// coordinates along axes 1..D, and `lo0..=hi0` its cells along the first axis.
    #[inline]
    fn for_each_row(&self, p: &Vector<D>, mut f: impl FnMut(usize, &[usize; D], usize, usize)) {
        let c = self.coords(p);
        let mut lo = [0usize; D];
        let mut hi = [0usize; D];
        for d in 0..D {
            let l = (c[d] - 1).max(0);
            let h = (c[d] + 1).min(self.dims[d] as isize - 1);
            if l > h {
                return;
            }
            lo[d] = l as usize;
            hi[d] = h as usize;
        }
        // odometer over axes 1..D; axis 0 is one contiguous run per row
        let mut idx = lo;
        loop {
            let mut row = 0usize;
            for d in (1..D).rev() {
                row = row * self.dims[d] + idx[d];
            }
            f(row * self.dims[0], &idx, lo[0], hi[0]);
            let mut d = 1;
            loop {
                if d == D {
                    return;
                }
                if idx[d] < hi[d] {
                    idx[d] += 1;
                    break;
                }
                idx[d] = lo[d];
                d += 1;
            }
        }
    }

    /// Appends to `js` and `rs` every point j ≠ `skip` within distance `radius` of `p` and its
    /// distance: the same points, order and distances as [`Self::for_each_within`]. The
    /// stencil's runs within reach ([`Self::for_each_run_within`]) are tested in blocks
    /// without a branch on the test (a point is written and the end advanced only when it is
    /// kept): in a candidate search about five points in six lie outside the radius, and a
    /// branch on that is mispredicted as often.
    #[inline]
    pub fn append_within(
        &self,
        p: &Vector<D>,
        radius: f64,
        skip: Option<u32>,
        js: &mut Vec<u32>,
        rs: &mut Vec<f64>,
    ) {
        const BLOCK: usize = 64;
        let r2max = radius * radius;
        let skip = skip.unwrap_or(u32::MAX);
        let (mut bj, mut br) = ([0u32; BLOCK], [0f64; BLOCK]);
        self.for_each_run_within(p, radius, |a, b| {
            let mut start = a;
            while start < b {
                let end = b.min(start + BLOCK);
                let mut n = 0;
                for slot in start..end {
                    let j = self.order[slot];
                    let r2 = norm2(&sub(p, &self.sorted[slot]));
                    bj[n] = j;
                    br[n] = r2;
                    n += usize::from((r2 < r2max) & (j != skip));
                }
                js.extend_from_slice(&bj[..n]);
                rs.extend(br[..n].iter().map(|r2| r2.sqrt()));
                start = end;
            }
        });
    }

    /// The position of the point in sorted slot `slot`.
    #[inline(always)]
    pub fn sorted_position(&self, slot: usize) -> &Vector<D> {
        &self.sorted[slot]
    }

    /// Calls `f(j, r)` for every point j within distance `radius` of `p`, in a fixed order.
    #[inline]
    pub fn for_each_within(&self, p: &Vector<D>, radius: f64, mut f: impl FnMut(u32, f64)) {
        let r2max = radius * radius;
        self.for_each_in_stencil(p, |j, slot| {
            let r2 = norm2(&sub(p, &self.sorted[slot]));
            if r2 < r2max {
                f(j, r2.sqrt());
            }
        });
    }
}

/// At most this many cells per point (and [`MIN_CELL_BUDGET`] in all) before a grid coarsens.
const CELLS_PER_POINT: f64 = 64.0;
const MIN_CELL_BUDGET: f64 = 65536.0;

/// The factor k = 2ⁿ ≥ 1 on the cell size that keeps a grid over the box [lo, hi] within
/// its cell budget. A dense set (a droplet, a wall) has fewer cells than points and gets k = 1;
/// a set with a particle flung far away (a run that blew up) would need a cell array of
/// petabytes at the requested size. A coarser cell still holds every neighbour within the
/// requested radius in the 3^D stencil, so queries stay exact and only get slower.
fn coarsening<const D: usize>(lo: &[f64; D], hi: &[f64; D], cell: f64, n: usize) -> f64 {
    let budget = (CELLS_PER_POINT * n as f64).max(MIN_CELL_BUDGET);
    let cells = |k: f64| -> f64 {
        (0..D)
            .map(|d| {
                let ext = (hi[d] - lo[d]) / (k * cell);
                if ext.is_finite() {
                    ext.floor() + 3.0
                } else {
                    3.0
                }
            })
            .product()
    };
    let mut k = 1.0;
    while cells(k) > budget {
        k *= 2.0;
    }
    k
}

/// Neighbour lists of a contiguous block of [`CHUNK`] query particles, in CSR form.
#[derive(Clone, Debug, Default)]
pub struct PairChunk {
    /// `start[k]..start[k + 1]` are the neighbours of query particle `first + k`.
    pub(crate) start: Vec<u32>,
    pub(crate) j: Vec<u32>,
    /// distances |rᵢⱼ| (m)
    pub(crate) r: Vec<f64>,
    /// In a list filtered from a symmetric candidate list: where each pair sits in its
    /// candidate chunk (the passes read the pair's gᵢⱼ slot through it).
    pub(crate) cand: Vec<u32>,
    /// In a symmetric candidate list after [`PairList::link_mates`]: for every pair, where
    /// the one evaluation of the pair {i, j} sits in a list-wide array with one entry per
    /// candidate ([`PairList::offsets`]): its own slot if j > i, its mate's if j < i.
    pub(crate) upper_slot: Vec<u32>,
    /// In a list filtered from a symmetric one: the pairs with j > i, each as [its index into
    /// `j`, `r` and `cand`, the chunk-local index of its i] (one store per candidate in the
    /// filter instead of two); the first `n_up` are valid.
    pub(crate) up: Vec<[u32; 2]>,
    pub(crate) n_up: usize,
}

impl PairChunk {
    /// Number of pairs. A filtered list keeps its buffers at the candidates' length from step
    /// to step (shrinking and regrowing them would clear them each time): only the first
    /// `len()` entries of `j`, `r` and `cand` are its pairs.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.start.last().map_or(0, |&n| n as usize)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// All pairs' neighbour indices and distances, particle by particle.
    pub fn pairs(&self) -> impl Iterator<Item = (u32, f64)> + '_ {
        let n = self.len();
        self.j[..n].iter().copied().zip(self.r[..n].iter().copied())
    }

    /// The pairs with j > i (see [`Self::up`]) and their particles' chunk-local indices.
    pub fn upper(&self) -> &[[u32; 2]] {
        &self.up[..self.n_up]
    }

    /// Query particles in the chunk.
    pub fn particles(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// Neighbour indices and distances of the chunk's k-th particle.
    #[inline(always)]
    pub fn of(&self, k: usize) -> (&[u32], &[f64]) {
        let a = self.start[k] as usize;
        let b = self.start[k + 1] as usize;
        (&self.j[a..b], &self.r[a..b])
    }
}

/// For each query particle, the points of a grid within distance h (strictly inside the
/// kernel support), chunked so the passes can run in parallel without sharing writes.
#[derive(Clone, Debug, Default)]
pub struct PairList {
    pub chunks: Vec<PairChunk>,
}

impl PairList {
    /// Rebuild the lists of `queries` against `grid` within `h` (the grid's cells must be at
    /// least `h`); with `exclude_self` the pair (i, i) is skipped (queries and grid points are
    /// the same set).
    pub fn rebuild<const D: usize>(
        &mut self,
        queries: &[Vector<D>],
        grid: &CellGrid<D>,
        h: f64,
        exclude_self: bool,
    ) {
        let n_chunks = queries.len().div_ceil(CHUNK);
        self.chunks.resize_with(n_chunks, PairChunk::default);
        self.chunks
            .par_iter_mut()
            .zip(queries.par_chunks(CHUNK))
            .enumerate()
            .for_each(|(c, (chunk, qs))| {
                chunk.start.clear();
                chunk.j.clear();
                chunk.r.clear();
                chunk.upper_slot.clear();
                chunk.start.push(0);
                for (k, p) in qs.iter().enumerate() {
                    let i = (c * CHUNK + k) as u32;
                    let skip = exclude_self.then_some(i);
                    grid.append_within(p, h, skip, &mut chunk.j, &mut chunk.r);
                    chunk.start.push(chunk.j.len() as u32);
                }
            });
    }

    /// Keep, from the candidate lists `cand` (built with a larger radius), the pairs now closer
    /// than `h`, with their current distances. Same chunks, same order: deterministic.
    pub fn filter_from<const D: usize>(
        &mut self,
        cand: &PairList,
        qpos: &[Vector<D>],
        ppos: &[Vector<D>],
        h: f64,
    ) {
        let h2 = h * h;
        self.chunks
            .resize_with(cand.chunks.len(), PairChunk::default);
        self.chunks
            .par_iter_mut()
            .zip(cand.chunks.par_iter())
            .zip(qpos.par_chunks(CHUNK))
            .enumerate()
            .for_each(|(c, ((out, cc), qs))| {
                let symmetric = !cc.upper_slot.is_empty();
                let len = cc.j.len();
                out.start.clear();
                out.start.push(0);
                grow(&mut out.j, len);
                grow(&mut out.r, len);
                if symmetric {
                    grow(&mut out.cand, len);
                    if out.up.len() < len {
                        out.up.resize(len, [0; 2]);
                    }
                    out.n_up = filter_chunk::<D, true>(out, cc, c, qs, ppos, h2);
                } else {
                    out.n_up = filter_chunk::<D, false>(out, cc, c, qs, ppos, h2);
                }
            });
    }

    /// For a list of a point set against itself (built against `grid` with `exclude_self`),
    /// find for every pair (i, j) where (j, i) is stored and give both the list-wide slot of the
    /// one with i < j ([`PairChunk::upper_slot`]), so a pass can evaluate a symmetric pair term
    /// once and hand it to both particles (Newton's third law).
    ///
    /// A stencil visits the grid's slots in ascending order, so each particle's list is sorted
    /// by its neighbours' slots. Visiting the particles i in slot order, the pairs (i, j > i)
    /// therefore reach j in the order in which j's own list holds the pairs (j, i < j): one
    /// cursor per particle pairs them up in a single pass, without searching.
    pub fn link_mates<const D: usize>(&mut self, grid: &CellGrid<D>) {
        let mut cursor: Vec<u32> = Vec::with_capacity(grid.order.len());
        let offsets = self.offsets();
        for chunk in &mut self.chunks {
            chunk.upper_slot.clear();
            chunk.upper_slot.resize(chunk.j.len(), u32::MAX);
            cursor.extend_from_slice(&chunk.start[..chunk.start.len() - 1]);
        }
        for &i in &grid.order {
            let (ci, ki) = (i as usize / CHUNK, i as usize % CHUNK);
            let (a, b) = (
                self.chunks[ci].start[ki] as usize,
                self.chunks[ci].start[ki + 1] as usize,
            );
            for e in a..b {
                let j = self.chunks[ci].j[e];
                if j <= i {
                    continue;
                }
                let other = &mut self.chunks[j as usize / CHUNK];
                let mut m = cursor[j as usize] as usize;
                while other.j[m] > j {
                    m += 1;
                }
                debug_assert_eq!(other.j[m], i, "a symmetric list holds both directions");
                // the pair's one evaluation is held by i < j, at its own slot
                let slot = (offsets[ci] + e) as u32;
                other.upper_slot[m] = slot;
                cursor[j as usize] = m as u32 + 1;
                self.chunks[ci].upper_slot[e] = slot;
            }
        }
    }

    /// Where each chunk's pairs start in a list-wide array of all pairs (chunk by chunk), and
    /// the array's length last.
    pub fn offsets(&self) -> Vec<usize> {
        let mut off = Vec::with_capacity(self.chunks.len() + 1);
        off.push(0);
        for ch in &self.chunks {
            off.push(off.last().unwrap() + ch.j.len());
        }
        off
    }

    /// Number of stored pairs.
    pub fn len(&self) -> usize {
        self.chunks.iter().map(PairChunk::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Neighbours of particle i.
    pub fn of(&self, i: usize) -> (&[u32], &[f64]) {
        self.chunks[i / CHUNK].of(i % CHUNK)
    }
}

/// One chunk of [`PairList::filter_from`]: its pairs within √`h2` into `out` (whose buffers
/// hold the candidates' length), and with `SYMMETRIC` each pair's candidate slot and the j > i
/// pairs; returns the number of j > i pairs. Every candidate is written and the end advanced
/// only when it is kept: about a quarter of the candidates lie outside h, and a branch on that
/// would be mispredicted as often. The outputs are local slices, so the loop keeps their
/// pointers in registers instead of reloading them from `out` after every store.
#[inline(always)]
fn filter_chunk<const D: usize, const SYMMETRIC: bool>(
    out: &mut PairChunk,
    cc: &PairChunk,
    c: usize,
    qs: &[Vector<D>],
    ppos: &[Vector<D>],
    h2: f64,
) -> usize {
    let len = cc.j.len();
    let (oj, or) = (&mut out.j[..len], &mut out.r[..len]);
    let (ocand, oup): (&mut [u32], &mut [[u32; 2]]) = if SYMMETRIC {
        (&mut out.cand[..len], &mut out.up[..len])
    } else {
        (&mut [], &mut [])
    };
    let (mut n, mut nu) = (0, 0);
    for (k, p) in qs.iter().enumerate() {
        let i = (c * CHUNK + k) as u32;
        let a = cc.start[k] as usize;
        for (e, &j) in cc.j[a..cc.start[k + 1] as usize].iter().enumerate() {
            let r2 = norm2(&sub(p, &ppos[j as usize]));
            let keep = r2 < h2;
            oj[n] = j;
            or[n] = r2.sqrt();
            if SYMMETRIC {
                ocand[n] = (a + e) as u32;
                oup[nu] = [n as u32, k as u32];
                nu += usize::from(keep & (j > i));
            }
            n += usize::from(keep);
        }
        out.start.push(n as u32);
    }
    nu
}

/// Make `v` at least `len` long, keeping what it holds.
pub(crate) fn grow<T: Copy + Default>(v: &mut Vec<T>, len: usize) {
    if v.len() < len {
        v.resize(len, T::default());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg_points<const D: usize>(n: usize, seed: u64) -> Vec<Vector<D>> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                std::array::from_fn(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (s >> 11) as f64 / (1u64 << 53) as f64
                })
            })
            .collect()
    }

    /// A particle flung a kilometre away would ask for ~10^22 cells at the requested size: the
    /// grid coarsens instead and its queries still find exactly the points within the radius.
    #[test]
    fn a_far_outlier_coarsens_the_grid_and_keeps_queries_exact() {
        let mut pts = lcg_points::<3>(300, 3);
        pts.push([1000.0, -500.0, 2000.0]);
        let h = 1e-4;
        let grid = CellGrid::build(&pts, h);
        assert!(grid.cell_start.len() as f64 <= MIN_CELL_BUDGET + 1.0);
        let h = 0.07;
        let grid = CellGrid::build(&pts, h);
        for (i, p) in pts.iter().enumerate() {
            let mut got = Vec::new();
            grid.for_each_within(p, h, |j, _| got.push(j));
            got.sort();
            let brute: Vec<u32> = (0..pts.len() as u32)
                .filter(|&j| norm2(&sub(p, &pts[j as usize])) < h * h)
                .collect();
            assert_eq!(got, brute, "point {i}");
        }
        // a dense set keeps the requested cell
        let dense = CellGrid::build(&pts[..300], h);
        assert_eq!(dense.inv_cell, 1.0 / h);
    }

    fn check_against_brute_force<const D: usize>() {
        let pts = lcg_points::<D>(700, 7);
        let h = 0.13;
        let grid = CellGrid::build(&pts, h);
        let mut list = PairList::default();
        list.rebuild(&pts, &grid, h, true);
        for i in 0..pts.len() {
            let mut brute: Vec<u32> = (0..pts.len() as u32)
                .filter(|&j| j as usize != i && norm2(&sub(&pts[i], &pts[j as usize])) < h * h)
                .collect();
            let (js, rs) = list.of(i);
            let mut got = js.to_vec();
            got.sort();
            brute.sort();
            assert_eq!(got, brute, "particle {i}");
            for (&j, &r) in js.iter().zip(rs) {
                assert!((r - norm2(&sub(&pts[i], &pts[j as usize])).sqrt()).abs() < 1e-15);
            }
        }
    }

    /// The branch-free append finds what the closure search finds, in its order and to the
    /// bit, with and without a skipped point, for the set's own points and for queries half
    /// outside its grid, on a sparse set and on one dense enough that a stencil row spans
    /// several blocks; returns the share of the stencil's slots the trimmed runs visit.
    fn append_matches_the_closure_search<const D: usize>(n: usize, radius: f64) -> f64 {
        let pts = lcg_points::<D>(n, 11);
        let outside: Vec<Vector<D>> = lcg_points::<D>(n / 2, 5)
            .iter()
            .map(|q| std::array::from_fn(|d| q[d] + 0.5))
            .collect();
        let grid = CellGrid::build(&pts, radius);
        let (mut longest, mut full, mut trimmed) = (0, 0, 0);
        for (i, p) in pts.iter().chain(&outside).enumerate() {
            grid.for_each_run(p, |a, b| {
                longest = longest.max(b - a);
                full += b - a;
            });
            grid.for_each_run_within(p, radius, |a, b| trimmed += b - a);
            for skip in [None, Some(i as u32)] {
                let mut want = Vec::new();
                grid.for_each_within(p, radius, |j, r| {
                    if Some(j) != skip {
                        want.push((j, r.to_bits()));
                    }
                });
                let (mut js, mut rs) = (vec![7], vec![0.5]);
                grid.append_within(p, radius, skip, &mut js, &mut rs);
                assert_eq!((js[0], rs[0]), (7, 0.5), "appends, keeps what was there");
                let got: Vec<(u32, u64)> = js[1..]
                    .iter()
                    .zip(&rs[1..])
                    .map(|(&j, r)| (j, r.to_bits()))
                    .collect();
                assert_eq!(got, want, "point {i}, skip {skip:?}");
            }
        }
        if n > 1000 {
            assert!(
                longest > 3 * 64,
                "a row spans several blocks ({longest} slots)"
            );
        }
        trimmed as f64 / full as f64
    }

    #[test]
    fn the_branch_free_append_is_the_closure_search() {
        let shares = [
            append_matches_the_closure_search::<2>(700, 0.13),
            append_matches_the_closure_search::<3>(700, 0.13),
            append_matches_the_closure_search::<2>(3000, 0.3),
            append_matches_the_closure_search::<3>(3000, 0.3),
        ];
        // a point uniform in its cell reaches a corner cell with probability π/4 in 2D and
        // π/6 in 3D (an edge cell π/4): the trimmed share is 0.905 in 2D and 0.765 in 3D away
        // from the set's faces; measured 0.913 / 0.792 / 0.927 / 0.814 with the faces
        for (k, (share, (lo, hi))) in shares
            .iter()
            .zip([(0.90, 0.92), (0.78, 0.80), (0.92, 0.935), (0.80, 0.825)])
            .enumerate()
        {
            assert!(
                *share > lo && *share < hi,
                "set {k}: the runs visit {share} of the stencil"
            );
        }
    }

    #[test]
    fn grid_finds_exactly_the_brute_force_neighbours() {
        check_against_brute_force::<2>();
        check_against_brute_force::<3>();
    }

    #[test]
    fn mates_and_upper_slots_point_at_the_reverse_pair_and_filtering_keeps_both_directions() {
        let pts = lcg_points::<3>(600, 3);
        let (h, skin) = (0.12, 0.02);
        let grid = CellGrid::build(&pts, h + skin);
        let mut cand = PairList::default();
        cand.rebuild(&pts, &grid, h + skin, true);
        cand.link_mates(&grid);
        let offsets = cand.offsets();
        assert_eq!(offsets[cand.chunks.len()], cand.len());
        let mut list = PairList::default();
        list.filter_from(&cand, &pts, &pts, h);
        for i in 0..pts.len() {
            let chunk = &cand.chunks[i / CHUNK];
            let a = chunk.start[i % CHUNK] as usize;
            for (e, &j) in chunk.of(i % CHUNK).0.iter().enumerate() {
                // the reverse pair (j, i): exactly once in j's list
                let other = &cand.chunks[j as usize / CHUNK];
                let kj = j as usize % CHUNK;
                let of_j = other.start[kj] as usize..other.start[kj + 1] as usize;
                let back: Vec<usize> = of_j.filter(|&m| other.j[m] as usize == i).collect();
                assert_eq!(back.len(), 1, "mate of ({i}, {j})");
                let m = back[0];
                // both directions name one list-wide slot: the pair's held by min(i, j)
                let (lo, hi) = (i.min(j as usize), i.max(j as usize));
                let slot = chunk.upper_slot[a + e] as usize;
                let owner = offsets.partition_point(|&o| o <= slot) - 1;
                assert_eq!(owner, lo / CHUNK, "slot of ({i}, {j})");
                let local = slot - offsets[owner];
                let held = &cand.chunks[owner];
                assert_eq!(held.j[local] as usize, hi);
                let k = lo % CHUNK;
                assert!((held.start[k] as usize..held.start[k + 1] as usize).contains(&local));
                assert_eq!(other.upper_slot[m] as usize, slot);
            }
            // each kept pair names its candidate, and the reverse pair is kept too
            let kept = &list.chunks[i / CHUNK];
            let b = kept.start[i % CHUNK] as usize;
            for (e, (&j, &r)) in kept
                .of(i % CHUNK)
                .0
                .iter()
                .zip(kept.of(i % CHUNK).1)
                .enumerate()
            {
                assert!(r < h);
                let c = kept.cand[b + e] as usize;
                assert_eq!(chunk.j[c], j);
                assert!(list.of(j as usize).0.contains(&(i as u32)));
            }
        }
        // the j > i pairs are half of all, each once
        let mut n_up = 0;
        for (c, kept) in list.chunks.iter().enumerate() {
            for &[e, k] in kept.upper() {
                let (e, k) = (e as usize, k as usize);
                assert!(kept.start[k] as usize <= e && e < kept.start[k + 1] as usize);
                assert!(kept.j[e] as usize > c * CHUNK + k);
                n_up += 1;
            }
        }
        assert_eq!(2 * n_up, list.len());
    }

    #[test]
    fn queries_outside_the_grid_find_nothing_or_the_edge() {
        let pts = vec![[0.0, 0.0], [0.05, 0.0]];
        let grid = CellGrid::build(&pts, 0.1);
        let mut n = 0;
        grid.for_each_within(&[10.0, 10.0], 0.1, |_, _| n += 1);
        assert_eq!(n, 0);
        grid.for_each_within(&[-0.08, 0.0], 0.1, |_, _| n += 1);
        assert_eq!(n, 1);
    }
}
