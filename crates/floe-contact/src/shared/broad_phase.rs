//! # Broad phase: the pairs of axis-aligned boxes that overlap
//!
//! [`BroadPhase::candidate_pairs`] finds every pair of [`Aabb`]s that intersect (touching
//! counts) among up to ~10⁵ boxes: mostly spheres of similar size plus a few big bodies (walls,
//! floors, boxes, cylinders). The narrow phase then tests only these candidates.
//!
//! ## Method: a uniform grid of home cells, level by level
//!
//! 1. **Cell size.** The cell edge `h` is the 90th percentile of the boxes' largest extents,
//!    so that nine boxes in ten fit in one cell along every axis. If that percentile is zero
//!    (nearly all boxes are points), `h` comes from the spread of the boxes instead.
//! 2. **Cells.** Cell coordinates are `floor((x − origin) / h)` per axis, clamped to
//!    `0..2^(60/D)` so that a cell packs into one `u64` key. `origin` is the lower corner of the
//!    boxes no larger than `4 h` (a floor does not move it), or, on an axis where these spread
//!    over more than the coordinate range (far outliers), their median minus half the range;
//!    outliers then share the boundary cells. Every step of this map is monotone, which is all
//!    that exactness needs.
//! 3. **Small and large boxes.** A box whose lowest and highest cells differ by at most one on
//!    every axis is *small*: it is stored once, in its *home cell*, the cell of its lower corner.
//!    The others (about one box in ten at most: walls, floors, big bodies) are *large* and are
//!    never inserted, so a floor never fills thousands of cells.
//! 4. **The grid.** A counting sort orders the small boxes by home cell, so each cell's boxes
//!    are contiguous in memory (and neighbours are near each other whatever the input order).
//!    The cells are those of a **dense grid** over the small boxes' home cells when it has at
//!    most about 4 cells per small box; otherwise (sparse scenes, far outliers) buckets are a
//!    Fibonacci **hash** of the packed key into a power-of-two table of about twice as many
//!    buckets as small boxes, with the key stored to filter collisions out exactly. Memory is
//!    thus proportional to the number of boxes whatever the scene's spread.
//! 5. **Small–small pairs.** If small boxes `a` and `b` intersect, `b`'s home cell lies between
//!    `a`'s lowest cell minus one and `a`'s highest cell on every axis (`b` spans at most two
//!    cells and reaches `a`), and the other way round. So each box tests the boxes homed in
//!    that block of at most 3^D cells that come *after* it in the spatial order, which finds
//!    every pair exactly once; in the dense grid a row of the block is one contiguous run of
//!    boxes and the rows wholly before the box are skipped (a half shell, about half the
//!    block). The tests are branch-free and run in parallel over chunks of boxes in spatial
//!    order. The pairs, as `(lower, higher)` input indices, are then put in order by a two-pass
//!    counting (radix) sort, by the higher index and then stably by the lower one: linear,
//!    branch-free and independent of the thread count.
//! 6. **Large–small pairs**, in parallel over the large boxes: the same block rule (home cells
//!    from the large box's lowest cell minus one to its highest, clipped to the grid), or, when
//!    that is more cells than there are small boxes, a loop over all small boxes.
//! 7. **Large–large pairs**: the large boxes become the input of the next level, with their own
//!    (coarser) cell size; a level with at most 32 boxes tests its pairs one by one. Levels
//!    shrink about tenfold each, so there are few.
//!
//! The pairs of levels after the first and of large boxes are sorted (they are few) and merged
//! into the first level's sorted list. The output is a function of the input alone: chunk
//! boundaries do not depend on the number of threads and no step depends on scheduling.
//!
//! Boxes with a non-finite coordinate or with `mins > maxs` on some axis are *ignored*: they
//! appear in no pair (the caller checks for NaN elsewhere). Indices are `u32`.

use rayon::prelude::*;

use super::math::{Vector, DIM};

/// An axis-aligned box, given by its lower and upper corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner (componentwise minimum).
    pub mins: Vector,
    /// Upper corner (componentwise maximum).
    pub maxs: Vector,
}

impl Aabb {
    /// The box with lower corner `mins` and upper corner `maxs`.
    #[inline]
    pub fn new(mins: Vector, maxs: Vector) -> Self {
        Self { mins, maxs }
    }

    /// Whether the two boxes share at least one point: boxes that only touch (a shared face,
    /// edge or corner) intersect.
    #[inline]
    pub fn intersects(&self, other: &Aabb) -> bool {
        let mut overlap = true;
        for k in 0..DIM {
            // Non-short-circuiting `&`: cheaper than branching in the inner loop.
            overlap &= (self.mins[k] <= other.maxs[k]) & (other.mins[k] <= self.maxs[k]);
        }
        overlap
    }

    /// The box grown by `margin` on every side (shrunk if `margin` is negative).
    #[inline]
    pub fn loosened(&self, margin: f64) -> Aabb {
        Aabb::new(self.mins.add_scalar(-margin), self.maxs.add_scalar(margin))
    }

    /// Whether the box takes part in the broad phase: all coordinates finite and
    /// `mins <= maxs` on every axis. [`BroadPhase::candidate_pairs`] and
    /// [`naive_candidate_pairs`] ignore the other boxes.
    #[inline]
    pub fn is_valid(&self) -> bool {
        (0..DIM).all(|k| self.mins[k].is_finite() && self.maxs[k].is_finite() && self.mins[k] <= self.maxs[k])
    }

    /// The largest edge length.
    #[inline]
    fn max_extent(&self) -> f64 {
        (0..DIM).map(|k| self.maxs[k] - self.mins[k]).fold(0.0, f64::max)
    }
}

/// Every pair `(i, j)`, `i < j`, of valid boxes (see [`Aabb::is_valid`]) that intersect, in
/// ascending order, by testing all `N (N − 1) / 2` pairs.
///
/// This is the test oracle of [`BroadPhase::candidate_pairs`]; it is `O(N²)`, fine for a few
/// thousand boxes.
pub fn naive_candidate_pairs(boxes: &[Aabb]) -> Vec<(u32, u32)> {
    let mut pairs = Vec::new();
    for (i, a) in boxes.iter().enumerate() {
        if !a.is_valid() {
            continue;
        }
        for (j, b) in boxes.iter().enumerate().skip(i + 1) {
            if b.is_valid() && a.intersects(b) {
                pairs.push((i as u32, j as u32));
            }
        }
    }
    pairs
}

/// Cell size: this quantile of the boxes' largest extents.
const CELL_QUANTILE: f64 = 0.9;
/// Relative margin of the cell size over the quantile (far above the cell map's rounding, about
/// `2^-32` cell at most).
const CELL_MARGIN: f64 = 1e-6;
/// Boxes larger than this many cells do not take part in placing the grid's origin.
const LARGE_CELLS: f64 = 4.0;
/// A level with at most this many boxes tests all their pairs directly.
const BRUTE_FORCE_MAX: usize = 32;
/// Small boxes per parallel task.
const SMALL_CHUNK: usize = 1024;
/// Size of the per-task buffer of partners of one box.
const LOCAL: usize = 256;
/// Candidates tested between two checks of that buffer's room.
const PIECE: usize = 64;
/// Large boxes per parallel task.
const LARGE_CHUNK: usize = 4;
/// Bits per packed cell coordinate.
const CELL_BITS: u32 = (60 / DIM) as u32;
/// Largest cell coordinate (coordinates are clamped to `0..=CELL_MAX`).
const CELL_MAX: u32 = ((1u64 << CELL_BITS) - 1) as u32;
/// Multiplier of the Fibonacci hash of packed cell keys.
const HASH_MUL: u64 = 0x9E37_79B9_7F4A_7C15;

// The grid's row walk handles two and three dimensions.
const _: () = assert!(DIM == 2 || DIM == 3);

/// Integer cell coordinates.
type Cell = [u32; DIM];

/// Packs clamped cell coordinates into one key, injectively.
#[inline]
fn pack(c: &Cell) -> u64 {
    let mut key = 0u64;
    for (k, &ck) in c.iter().enumerate() {
        key |= u64::from(ck) << (CELL_BITS * k as u32);
    }
    key
}

/// Calls `f` on every cell of the block `lo..=hi` (requires `lo <= hi` componentwise), the
/// first axis fastest.
#[inline]
fn for_each_cell(lo: &Cell, hi: &Cell, mut f: impl FnMut(&Cell)) {
    let mut c = *lo;
    loop {
        f(&c);
        let mut k = 0;
        loop {
            if k == DIM {
                return;
            }
            if c[k] < hi[k] {
                c[k] += 1;
                break;
            }
            c[k] = lo[k];
            k += 1;
        }
    }
}

/// Number of cells in the block `lo..=hi` (`lo <= hi`), saturating.
#[inline]
fn block_cells(lo: &Cell, hi: &Cell) -> u64 {
    (0..DIM).fold(1u64, |n, k| n.saturating_mul(u64::from(hi[k] - lo[k]) + 1))
}

/// The monotone map from points to cells of one level.
#[derive(Clone, Copy, Debug)]
struct CellMap {
    origin: [f64; DIM],
    inv_h: f64,
}

impl Default for CellMap {
    fn default() -> Self {
        Self { origin: [0.0; DIM], inv_h: 1.0 }
    }
}

impl CellMap {
    /// The cell holding `p`. Every step is monotone (float subtraction and multiplication by a
    /// positive constant, then the saturating `as` cast, which also sends NaN and negatives to 0,
    /// and the clamp), which is all the block rule needs.
    #[inline]
    fn cell(&self, p: &Vector) -> Cell {
        let mut c = [0u32; DIM];
        for (k, ck) in c.iter_mut().enumerate() {
            *ck = (((p[k] - self.origin[k]) * self.inv_h) as u32).min(CELL_MAX);
        }
        c
    }
}

/// How cells map to buckets.
#[derive(Clone, Copy, Debug, Default)]
struct Buckets {
    /// `0`: dense grid (bucket = linear index within `gmin..=gmax`); otherwise the right shift
    /// of the Fibonacci hash.
    hash_shift: u32,
    /// Lowest home cell of the small boxes.
    gmin: Cell,
    /// Highest home cell of the small boxes.
    gmax: Cell,
    /// Strides of the dense grid.
    strides: [usize; DIM],
}

impl Buckets {
    /// The bucket of cell `c` (in dense mode `c` must lie within `gmin..=gmax`).
    #[inline]
    fn index(&self, c: &Cell) -> usize {
        if self.hash_shift == 0 {
            c.iter().zip(&self.gmin).zip(&self.strides).map(|((&c, &g), &s)| (c - g) as usize * s).sum()
        } else {
            (pack(c).wrapping_mul(HASH_MUL) >> self.hash_shift) as usize
        }
    }

    /// The block `lo..=hi` clipped to the home cells `gmin..=gmax`, if not empty.
    #[inline]
    fn clip(&self, mut lo: Cell, mut hi: Cell) -> Option<(Cell, Cell)> {
        for k in 0..DIM {
            lo[k] = lo[k].max(self.gmin[k]);
            hi[k] = hi[k].min(self.gmax[k]);
            if lo[k] > hi[k] {
                return None;
            }
        }
        Some((lo, hi))
    }
}

/// A small box in the grid's spatial order, with its input index. The box is stored as
/// `[maxs, −mins]` so that [`Probe::meets`] is one elementwise comparison (negation is exact).
#[derive(Clone, Copy, Debug)]
struct Slot {
    q: [f64; 2 * DIM],
    id: u32,
}

impl Slot {
    #[inline]
    fn new(b: &Aabb, id: u32) -> Self {
        let mut q = [0.0; 2 * DIM];
        for k in 0..DIM {
            q[k] = b.maxs[k];
            q[DIM + k] = -b.mins[k];
        }
        Self { q, id }
    }
}

/// A box about to be tested against slots, stored as `[mins, −maxs]`.
#[derive(Clone, Copy, Debug)]
struct Probe([f64; 2 * DIM]);

impl Probe {
    #[inline]
    fn new(b: &Aabb) -> Self {
        let mut p = [0.0; 2 * DIM];
        for k in 0..DIM {
            p[k] = b.mins[k];
            p[DIM + k] = -b.maxs[k];
        }
        Self(p)
    }

    /// The probe of a slot's box.
    #[inline]
    fn of_slot(s: &Slot) -> Self {
        let mut p = [0.0; 2 * DIM];
        for k in 0..DIM {
            p[k] = -s.q[DIM + k];
            p[DIM + k] = -s.q[k];
        }
        Self(p)
    }

    /// [`Aabb::intersects`]: `mins ≤ other.maxs` and `−maxs ≤ −other.mins` on every axis.
    #[inline]
    fn meets(&self, s: &Slot) -> bool {
        // Lane-wise `p <= q` as bit masks (a form that compiles to packed comparisons).
        let mut out = 0u64;
        for (p, q) in self.0.iter().zip(&s.q) {
            out |= u64::from(p > q);
        }
        out == 0
    }
}

/// The grid of one level and its buffers.
#[derive(Debug, Default)]
struct Grid {
    map: CellMap,
    buckets: Buckets,
    /// Small boxes (input indices, ascending), by *small index*.
    small: Vec<u32>,
    /// Lowest and highest cells, by small index.
    lo: Vec<Cell>,
    hi: Vec<Cell>,
    /// Small index at each position of the spatial order.
    order: Vec<u32>,
    /// By position: the box, its lowest and highest cells, its packed home key.
    slots: Vec<Slot>,
    slo: Vec<Cell>,
    shi: Vec<Cell>,
    skey: Vec<u64>,
    /// Bucket `b` holds the positions `starts[b]..starts[b + 1]`.
    starts: Vec<usize>,
    /// Counting-sort counters by input index, for the lower and higher index of a pair.
    counts: Vec<usize>,
    counts_hi: Vec<usize>,
    /// Pairs sorted by their higher index.
    tmp: Vec<(u32, u32)>,
}

impl Grid {
    /// Places the cells of size `h` for the boxes `ids` (see the module documentation).
    fn place(&mut self, boxes: &[Aabb], ids: &[u32], h: f64, scratch: &mut Vec<f64>) {
        let limit = LARGE_CELLS * h;
        let placing = |i: &&u32| boxes[**i as usize].max_extent() <= limit;
        let mut origin = [f64::INFINITY; DIM];
        let mut top = [f64::NEG_INFINITY; DIM];
        for &i in ids.iter().filter(placing) {
            let b = &boxes[i as usize];
            for k in 0..DIM {
                origin[k] = origin[k].min(b.mins[k]);
                top[k] = top[k].max(b.maxs[k]);
            }
        }
        let inv_h = 1.0 / h;
        for k in 0..DIM {
            // Also false for an infinite or NaN spread.
            let fits = (top[k] - origin[k]) * inv_h < f64::from(CELL_MAX);
            if !fits {
                // Too wide for the coordinate range (far outliers, or no box below the limit):
                // centre the range on the median.
                scratch.clear();
                scratch.extend(ids.iter().filter(placing).map(|&i| boxes[i as usize].mins[k]));
                if scratch.is_empty() {
                    scratch.extend(ids.iter().map(|&i| boxes[i as usize].mins[k]));
                }
                let mid = scratch.len() / 2;
                let (_, &mut median, _) = scratch.select_nth_unstable_by(mid, f64::total_cmp);
                origin[k] = median - f64::from(CELL_MAX / 2) * h;
            }
        }
        self.map = CellMap { origin, inv_h };
    }

    /// Splits the boxes `ids` into `self.small` (at most two cells along every axis) and
    /// `large`.
    fn split(&mut self, boxes: &[Aabb], ids: &[u32], large: &mut Vec<u32>) {
        self.small.clear();
        self.lo.clear();
        self.hi.clear();
        large.clear();
        for &i in ids {
            let b = &boxes[i as usize];
            let (lo, hi) = (self.map.cell(&b.mins), self.map.cell(&b.maxs));
            if (0..DIM).all(|k| hi[k] - lo[k] <= 1) {
                self.small.push(i);
                self.lo.push(lo);
                self.hi.push(hi);
            } else {
                large.push(i);
            }
        }
    }

    /// Sorts `self.small` (non-empty) into the buckets of their home cells.
    fn build(&mut self, boxes: &[Aabb]) {
        let n = self.small.len();
        let mut gmin = [CELL_MAX; DIM];
        let mut gmax = [0u32; DIM];
        for lo in &self.lo {
            for k in 0..DIM {
                gmin[k] = gmin[k].min(lo[k]);
                gmax[k] = gmax[k].max(lo[k]);
            }
        }
        // Dense grid when it is not much bigger than the boxes, hash table otherwise.
        let dense_cells = block_cells(&gmin, &gmax);
        let n_buckets;
        if dense_cells <= 4 * n as u64 + 1024 {
            n_buckets = dense_cells as usize;
            let mut strides = [0usize; DIM];
            let mut stride = 1usize;
            for (k, s) in strides.iter_mut().enumerate() {
                *s = stride;
                stride *= (gmax[k] - gmin[k]) as usize + 1;
            }
            self.buckets = Buckets { hash_shift: 0, gmin, gmax, strides };
        } else {
            n_buckets = (2 * n).next_power_of_two().max(1024);
            self.buckets = Buckets { hash_shift: 64 - n_buckets.trailing_zeros(), gmin, gmax, strides: [0; DIM] };
        }
        let buckets = self.buckets;

        // Counting sort by home bucket; `starts[b]` ends as the first position of bucket `b`.
        let starts = &mut self.starts;
        starts.clear();
        starts.resize(n_buckets + 1, 0);
        for lo in &self.lo {
            starts[buckets.index(lo)] += 1;
        }
        let mut end = 0;
        for s in starts.iter_mut() {
            end += *s;
            *s = end;
        }
        self.order.clear();
        self.order.resize(n, 0);
        for (s, lo) in self.lo.iter().enumerate().rev() {
            let b = buckets.index(lo);
            starts[b] -= 1;
            self.order[starts[b]] = s as u32;
        }
        self.slots.clear();
        self.slo.clear();
        self.shi.clear();
        self.skey.clear();
        for &s in &self.order {
            let s = s as usize;
            let id = self.small[s];
            self.slots.push(Slot::new(&boxes[id as usize], id));
            self.slo.push(self.lo[s]);
            self.shi.push(self.hi[s]);
            self.skey.push(pack(&self.lo[s]));
        }
    }

    /// Calls `f(slots, keys)` on runs of small boxes that together hold every box homed in the
    /// block `lo..=hi` (within `gmin..=gmax`). In the dense grid a run is one row of the block
    /// and `keys` is `None`; in the hash table a run is one cell's bucket, possibly with boxes
    /// of other cells, and `keys` is `Some((their home keys, the cell's key))`.
    #[inline]
    fn visit(&self, lo: &Cell, hi: &Cell, mut f: impl FnMut(&[Slot], Option<(&[u64], u64)>)) {
        let b = &self.buckets;
        if b.hash_shift == 0 {
            // Rows along the first axis; `DIM` is 2 or 3.
            let base = b.index(lo);
            let len = (hi[0] - lo[0]) as usize + 1;
            let n1 = (hi[1] - lo[1]) as usize + 1;
            let (n2, stride2) =
                if DIM > 2 { ((hi[DIM - 1] - lo[DIM - 1]) as usize + 1, b.strides[DIM - 1]) } else { (1, 0) };
            for i2 in 0..n2 {
                for i1 in 0..n1 {
                    let first = base + i1 * b.strides[1] + i2 * stride2;
                    f(&self.slots[self.starts[first]..self.starts[first + len]], None);
                }
            }
        } else {
            for_each_cell(lo, hi, |c| {
                let bucket = b.index(c);
                let range = self.starts[bucket]..self.starts[bucket + 1];
                f(&self.slots[range.clone()], Some((&self.skey[range], pack(c))));
            });
        }
    }

    /// The block of home cells to search for boxes that may meet a box with lowest cell `lo`
    /// and highest cell `hi`, clipped to the grid.
    #[inline]
    fn search_block(&self, lo: &Cell, hi: &Cell) -> Option<(Cell, Cell)> {
        self.buckets.clip(lo.map(|c| c.saturating_sub(1)), *hi)
    }

    /// Calls `f(slots, keys)` like [`visit`](Self::visit) on the boxes that may meet the box at
    /// position `p` and come after it in the spatial order, so that each pair is met once.
    /// In the dense grid, rows of the block that lie wholly before `p` are skipped.
    #[inline]
    fn visit_after(&self, p: usize, mut f: impl FnMut(&[Slot], Option<(&[u64], u64)>)) {
        let (home, hi) = (&self.slo[p], &self.shi[p]);
        let Some((lo, hi)) = self.search_block(home, hi) else {
            return;
        };
        let b = &self.buckets;
        if b.hash_shift == 0 {
            let len = (hi[0] - lo[0]) as usize + 1;
            let mut run = |c: &Cell| {
                let first = b.index(c);
                let (start, end) = (self.starts[first].max(p + 1), self.starts[first + len]);
                if start < end {
                    f(&self.slots[start..end], None);
                }
            };
            // Rows along the first axis, from the home row on (`DIM` is 2 or 3).
            let top = DIM - 1;
            let mut c = lo;
            for ct in home[top]..hi[top] + 1 {
                c[top] = ct;
                if DIM == 3 {
                    let c1 = if ct == home[top] { home[1] } else { lo[1] };
                    for c1 in c1..hi[1] + 1 {
                        c[1] = c1;
                        run(&c);
                    }
                } else {
                    run(&c);
                }
            }
        } else {
            for_each_cell(&lo, &hi, |c| {
                let bucket = b.index(c);
                let (start, end) = (self.starts[bucket].max(p + 1), self.starts[bucket + 1]);
                if start < end {
                    f(&self.slots[start..end], Some((&self.skey[start..end], pack(c))));
                }
            });
        }
    }

    /// Appends the small–small pairs, sorted, to `out`.
    fn small_pairs(&mut self, chunks: &mut Vec<Vec<(u32, u32)>>, out: &mut Vec<(u32, u32)>) {
        let n = self.small.len();
        let n_chunks = n.div_ceil(SMALL_CHUNK);
        if chunks.len() < n_chunks {
            chunks.resize_with(n_chunks, Vec::new);
        }
        // Each pair once, from the box that comes first in the spatial order, as input indices
        // `(lower, higher)`.
        let grid = &*self;
        chunks[..n_chunks].par_iter_mut().enumerate().for_each(|(chunk, buf)| {
            buf.clear();
            // Partners of the current box, collected branch-free before they go to `buf`.
            let mut js = [0u32; LOCAL];
            for p in chunk * SMALL_CHUNK..n.min((chunk + 1) * SMALL_CHUNK) {
                let i = grid.slots[p].id;
                let a = Probe::of_slot(&grid.slots[p]);
                let mut n_js = 0;
                let ordered = |j: u32| if i < j { (i, j) } else { (j, i) };
                grid.visit_after(p, |run, keys| {
                    let mut rest = run;
                    let mut rest_keys = keys.map_or(&[][..], |(k, _)| k);
                    while !rest.is_empty() {
                        if n_js > LOCAL - PIECE {
                            buf.extend(js[..n_js].iter().map(|&j| ordered(j)));
                            n_js = 0;
                        }
                        let (piece, tail) = rest.split_at(rest.len().min(PIECE));
                        rest = tail;
                        n_js = match keys {
                            None => scan(&a, piece, &mut js, n_js),
                            Some((_, key)) => {
                                let (piece_keys, tail_keys) = rest_keys.split_at(piece.len());
                                rest_keys = tail_keys;
                                scan_keyed(&a, piece, piece_keys, key, &mut js, n_js)
                            }
                        };
                    }
                });
                buf.extend(js[..n_js].iter().map(|&j| ordered(j)));
            }
        });

        // Sorted by a two-pass radix (counting) sort: by the higher index, then, stably, by the
        // lower one; branch-free and linear.
        // Input indices of small boxes are below `n_ids`.
        let n_ids = self.small.last().map_or(0, |&i| i as usize + 1);
        let (by_lower, by_higher) = (&mut self.counts, &mut self.counts_hi);
        for counts in [&mut *by_lower, &mut *by_higher] {
            counts.clear();
            counts.resize(n_ids, 0);
        }
        let mut total = 0;
        for buf in &chunks[..n_chunks] {
            total += buf.len();
            for &(i, j) in buf {
                by_lower[i as usize] += 1;
                by_higher[j as usize] += 1;
            }
        }
        for counts in [&mut *by_lower, &mut *by_higher] {
            let mut start = 0;
            for c in counts.iter_mut() {
                let len = *c;
                *c = start;
                start += len;
            }
        }
        // `tmp` keeps its length between calls: no need to clear what is overwritten.
        if self.tmp.len() < total {
            self.tmp.resize(total, (0, 0));
        }
        let tmp = &mut self.tmp[..total];
        for buf in &chunks[..n_chunks] {
            for &pair in buf {
                let c = &mut by_higher[pair.1 as usize];
                tmp[*c] = pair;
                *c += 1;
            }
        }
        let base = out.len();
        out.resize(base + total, (0, 0));
        let sorted = &mut out[base..];
        for &pair in tmp.iter() {
            let c = &mut by_lower[pair.0 as usize];
            sorted[*c] = pair;
            *c += 1;
        }
    }

    /// Appends the pairs between the boxes `large` (not in the grid) and the small boxes to
    /// `out`, unsorted but in a deterministic order.
    fn large_pairs(&self, boxes: &[Aabb], large: &[u32], chunks: &mut Vec<Vec<(u32, u32)>>, out: &mut Vec<(u32, u32)>) {
        let n_chunks = large.len().div_ceil(LARGE_CHUNK);
        if chunks.len() < n_chunks {
            chunks.resize_with(n_chunks, Vec::new);
        }
        let ordered = |i: u32, j: u32| if i < j { (i, j) } else { (j, i) };
        chunks[..n_chunks].par_iter_mut().zip(large.par_chunks(LARGE_CHUNK)).for_each(|(buf, ids)| {
            buf.clear();
            for &l in ids {
                let b = &boxes[l as usize];
                let a = Probe::new(b);
                let Some((lo, hi)) = self.search_block(&self.map.cell(&b.mins), &self.map.cell(&b.maxs)) else {
                    continue;
                };
                if block_cells(&lo, &hi) > self.slots.len() as u64 {
                    for s in &self.slots {
                        if a.meets(s) {
                            buf.push(ordered(l, s.id));
                        }
                    }
                    continue;
                }
                self.visit(&lo, &hi, |run, keys| match keys {
                    None => {
                        for s in run {
                            if a.meets(s) {
                                buf.push(ordered(l, s.id));
                            }
                        }
                    }
                    Some((run_keys, key)) => {
                        for (s, &k) in run.iter().zip(run_keys) {
                            if k == key && a.meets(s) {
                                buf.push(ordered(l, s.id));
                            }
                        }
                    }
                });
            }
        });
        for buf in &chunks[..n_chunks] {
            out.extend_from_slice(buf);
        }
    }
}

/// Writes the input index of every slot of `piece` (at most [`PIECE`]) that `a` meets into
/// `js[n..]` and returns the new count, branch-free.
#[inline(always)]
fn scan(a: &Probe, piece: &[Slot], js: &mut [u32; LOCAL], mut n: usize) -> usize {
    let a = *a;
    for s in piece {
        js[n] = s.id;
        n += usize::from(a.meets(s));
    }
    n
}

/// [`scan`] in the hash table: also requires the slot's home key to be `key`.
#[inline(always)]
fn scan_keyed(a: &Probe, piece: &[Slot], keys: &[u64], key: u64, js: &mut [u32; LOCAL], mut n: usize) -> usize {
    let a = *a;
    for (s, &k) in piece.iter().zip(keys) {
        js[n] = s.id;
        n += usize::from((k == key) & a.meets(s));
    }
    n
}

/// Appends every intersecting pair of the boxes `ids` (ascending) to `out`, sorted.
fn brute_force(boxes: &[Aabb], ids: &[u32], out: &mut Vec<(u32, u32)>) {
    for (a, &i) in ids.iter().enumerate() {
        let bi = &boxes[i as usize];
        for &j in &ids[a + 1..] {
            if bi.intersects(&boxes[j as usize]) {
                out.push((i, j));
            }
        }
    }
}

/// The cell size for the boxes `ids` (non-empty): the [`CELL_QUANTILE`] of their largest
/// extents (times `1 + CELL_MARGIN`), or, if that is zero, the spread of the boxes over
/// `N^(1/D)`; always positive and finite.
fn cell_size(boxes: &[Aabb], ids: &[u32], extents: &mut Vec<f64>) -> f64 {
    extents.clear();
    extents.extend(ids.iter().map(|&i| boxes[i as usize].max_extent()));
    let rank = ((extents.len() - 1) as f64 * CELL_QUANTILE) as usize;
    let (_, &mut quantile, _) = extents.select_nth_unstable_by(rank, f64::total_cmp);
    // A hair above the quantile, so that rounding in the cell map cannot make a box of exactly
    // that size span three cells (equal spheres all have it).
    let mut h = quantile * (1.0 + CELL_MARGIN);
    if h.is_nan() || h <= 0.0 {
        let mut mins = [f64::INFINITY; DIM];
        let mut maxs = [f64::NEG_INFINITY; DIM];
        for &i in ids {
            let b = &boxes[i as usize];
            for k in 0..DIM {
                mins[k] = mins[k].min(b.mins[k]);
                maxs[k] = maxs[k].max(b.maxs[k]);
            }
        }
        let spread = (0..DIM).map(|k| maxs[k] - mins[k]).fold(0.0, f64::max);
        h = spread / (ids.len() as f64).powf(1.0 / DIM as f64);
    }
    if h > 0.0 && h.is_finite() && (1.0 / h).is_finite() {
        h
    } else {
        1.0
    }
}

/// What the last call did (for tests).
#[derive(Clone, Copy, Debug, Default)]
struct Stats {
    /// Levels processed.
    levels: usize,
    /// Levels whose grid was a hash table.
    hashed_levels: usize,
    /// Large boxes at the first level.
    large_first_level: usize,
}

/// Buffers used by one level.
#[derive(Debug, Default)]
struct Work {
    grid: Grid,
    extents: Vec<f64>,
    chunks: Vec<Vec<(u32, u32)>>,
}

impl Work {
    /// Handles the boxes `ids` (ascending, at least 2): small–small pairs go to `small_out`
    /// (sorted), pairs with a large box to `large_out`; the large boxes go to `large` and the
    /// return value says whether they need a next level for the pairs among themselves.
    fn level(
        &mut self,
        boxes: &[Aabb],
        ids: &[u32],
        large: &mut Vec<u32>,
        small_out: &mut Vec<(u32, u32)>,
        large_out: &mut Vec<(u32, u32)>,
        stats: &mut Stats,
    ) -> bool {
        large.clear();
        if ids.len() <= BRUTE_FORCE_MAX {
            brute_force(boxes, ids, small_out);
            return false;
        }
        let h = cell_size(boxes, ids, &mut self.extents);
        let grid = &mut self.grid;
        grid.place(boxes, ids, h, &mut self.extents);
        grid.split(boxes, ids, large);
        if grid.small.is_empty() {
            // Cannot happen with a quantile cell size; stay correct anyway.
            large.clear();
            brute_force(boxes, ids, small_out);
            return false;
        }
        grid.build(boxes);
        stats.hashed_levels += usize::from(grid.buckets.hash_shift != 0);
        grid.small_pairs(&mut self.chunks, small_out);
        if !large.is_empty() {
            grid.large_pairs(boxes, large, &mut self.chunks, large_out);
        }
        large.len() >= 2
    }
}

/// Merges the sorted `extra` into the sorted `pairs`, in place from the back.
fn merge_sorted(pairs: &mut Vec<(u32, u32)>, extra: &[(u32, u32)]) {
    let (mut i, mut j) = (pairs.len(), extra.len());
    pairs.resize(i + j, (0, 0));
    while j > 0 {
        let w = i + j - 1;
        if i > 0 && pairs[i - 1] > extra[j - 1] {
            pairs[w] = pairs[i - 1];
            i -= 1;
        } else {
            pairs[w] = extra[j - 1];
            j -= 1;
        }
    }
}

/// The broad phase: finds the pairs of overlapping boxes with a uniform grid (see the module
/// documentation for the method).
///
/// It keeps its buffers between calls, so once they have grown to the size of the scene,
/// [`candidate_pairs`](Self::candidate_pairs) allocates nothing (provided the caller's `pairs`
/// keeps its capacity too).
#[derive(Debug, Default)]
pub struct BroadPhase {
    /// Boxes of the current level and large boxes of the current level.
    ids: Vec<u32>,
    next_ids: Vec<u32>,
    work: Work,
    /// Small–small pairs of a level after the first.
    level_pairs: Vec<(u32, u32)>,
    /// All pairs but the first level's small–small ones.
    extra: Vec<(u32, u32)>,
    stats: Stats,
}

impl BroadPhase {
    /// An empty broad phase; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Replaces the contents of `pairs` with every pair `(i, j)`, `i < j`, of indices into
    /// `boxes` whose boxes intersect (touching counts; see [`Aabb::intersects`]), each once, in
    /// ascending lexicographic order. The result is the same whatever the number of threads and
    /// equals [`naive_candidate_pairs`].
    ///
    /// Boxes with a non-finite coordinate or `mins > maxs` on some axis are ignored (see
    /// [`Aabb::is_valid`]).
    ///
    /// # Panics
    ///
    /// If there are more than `u32::MAX` boxes.
    pub fn candidate_pairs(&mut self, boxes: &[Aabb], pairs: &mut Vec<(u32, u32)>) {
        assert!(u32::try_from(boxes.len()).is_ok(), "broad phase: more than u32::MAX boxes");
        pairs.clear();
        let Self { ids, next_ids, work, level_pairs, extra, stats } = self;
        *stats = Stats::default();
        extra.clear();
        ids.clear();
        ids.extend((0..boxes.len() as u32).filter(|&i| boxes[i as usize].is_valid()));
        let mut first = true;
        while ids.len() >= 2 {
            stats.levels += 1;
            let more = if first {
                let more = work.level(boxes, ids, next_ids, pairs, extra, stats);
                stats.large_first_level = next_ids.len();
                more
            } else {
                level_pairs.clear();
                let more = work.level(boxes, ids, next_ids, level_pairs, extra, stats);
                extra.extend_from_slice(level_pairs);
                more
            };
            if !more {
                break;
            }
            std::mem::swap(ids, next_ids);
            first = false;
        }
        if !extra.is_empty() {
            extra.par_sort_unstable();
            merge_sorted(pairs, extra);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tiny deterministic generator (64-bit LCG, top 53 bits).
    struct Lcg(u64);

    impl Lcg {
        fn new(seed: u64) -> Self {
            let mut lcg = Lcg(seed ^ 0x2545_F491_4F6C_DD1D);
            lcg.next();
            lcg
        }
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            self.0
        }
        /// Uniform in `[0, 1)`.
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.unit()
        }
        fn point(&mut self, lo: f64, hi: f64) -> Vector {
            Vector::from_fn(|_, _| self.range(lo, hi))
        }
    }

    fn ball(center: Vector, radius: f64) -> Aabb {
        Aabb::new(center.add_scalar(-radius), center.add_scalar(radius))
    }

    fn pairs_of(boxes: &[Aabb]) -> Vec<(u32, u32)> {
        let mut bp = BroadPhase::new();
        let mut pairs = Vec::new();
        bp.candidate_pairs(boxes, &mut pairs);
        pairs
    }

    /// Checks against the oracle and returns the broad phase for inspection.
    fn check(boxes: &[Aabb]) -> (BroadPhase, Vec<(u32, u32)>) {
        let mut bp = BroadPhase::new();
        let mut pairs = vec![(7, 7)];
        bp.candidate_pairs(boxes, &mut pairs);
        let expected = naive_candidate_pairs(boxes);
        assert_eq!(pairs.len(), expected.len(), "pair count");
        assert!(pairs == expected, "pairs differ from the oracle");
        (bp, pairs)
    }

    fn equal_spheres(n: usize, seed: u64) -> Vec<Aabb> {
        let mut rng = Lcg::new(seed);
        // Side so that a sphere of radius 0.5 has a few overlapping boxes.
        let side = (n as f64).powf(1.0 / DIM as f64) * 0.9;
        (0..n).map(|_| ball(rng.point(0.0, side), 0.5)).collect()
    }

    #[test]
    fn aabb_intersects_touching_and_loosened() {
        let a = Aabb::new(Vector::zeros(), Vector::repeat(1.0));
        let touching = Aabb::new(Vector::repeat(1.0), Vector::repeat(2.0));
        let apart = Aabb::new(Vector::repeat(1.0 + 1e-12), Vector::repeat(2.0));
        assert!(a.intersects(&touching) && touching.intersects(&a));
        assert!(!a.intersects(&apart) && !apart.intersects(&a));
        assert!(a.loosened(1e-11).intersects(&apart));
        let l = a.loosened(0.5);
        assert_eq!(l, Aabb::new(Vector::repeat(-0.5), Vector::repeat(1.5)));
        assert!(a.is_valid());
        assert!(!Aabb::new(Vector::repeat(1.0), Vector::zeros()).is_valid());
        assert!(!Aabb::new(Vector::repeat(f64::NAN), Vector::zeros()).is_valid());
    }

    #[test]
    fn broad_phase_equal_spheres_matches_oracle() {
        let boxes = equal_spheres(2000, 1);
        let (bp, pairs) = check(&boxes);
        assert!(pairs.len() > 1000, "scene too sparse: {} pairs", pairs.len());
        assert_eq!(bp.stats.large_first_level, 0);
        assert_eq!(bp.stats.hashed_levels, 0);
    }

    #[test]
    fn broad_phase_mixed_sizes_matches_oracle() {
        let mut rng = Lcg::new(2);
        let side = 30.0;
        let boxes: Vec<Aabb> = (0..2000)
            .map(|_| {
                // Radii log-uniform over two orders of magnitude, 0.02 to 2.
                let r = 0.02 * 100f64.powf(rng.unit());
                ball(rng.point(0.0, side), r)
            })
            .collect();
        let (bp, pairs) = check(&boxes);
        assert!(pairs.len() > 100);
        // The largest tenth or so are large boxes, handled at the next level.
        assert!(bp.stats.large_first_level > 32, "large: {}", bp.stats.large_first_level);
        assert!(bp.stats.levels >= 2);
    }

    #[test]
    fn broad_phase_huge_boxes_among_small_match_oracle() {
        let mut rng = Lcg::new(3);
        let side = 20.0;
        let mut boxes: Vec<Aabb> = (0..3000).map(|_| ball(rng.point(0.0, side), 0.4)).collect();
        // A floor spanning everything, thin along the last axis.
        let mut mins = Vector::repeat(-1e3);
        let mut maxs = Vector::repeat(1e3);
        mins[DIM - 1] = -0.5;
        maxs[DIM - 1] = 0.5;
        boxes.insert(17, Aabb::new(mins, maxs));
        // A box containing everything, and walls at both ends of the first axis.
        boxes.push(Aabb::new(Vector::repeat(-100.0), Vector::repeat(100.0)));
        for x in [0.0, side] {
            let mut mins = Vector::repeat(-1.0);
            let mut maxs = Vector::repeat(side + 1.0);
            mins[0] = x - 0.2;
            maxs[0] = x + 0.2;
            boxes.insert(1000, Aabb::new(mins, maxs));
        }
        // 60 medium bodies, 5 to 50 times the spheres' radius (more than one level can test
        // pair by pair).
        for m in 0..60 {
            let r = 2.0 * 10f64.powf(rng.unit());
            boxes.insert(50 * m, ball(rng.point(-5.0, side + 5.0), r));
        }
        let (bp, pairs) = check(&boxes);
        assert!(bp.stats.large_first_level >= 60, "large: {}", bp.stats.large_first_level);
        assert!(bp.stats.levels >= 2, "levels: {}", bp.stats.levels);
        assert!(pairs.len() > 3000);
    }

    #[test]
    fn broad_phase_empty_single_and_two() {
        assert!(pairs_of(&[]).is_empty());
        let a = Aabb::new(Vector::zeros(), Vector::repeat(1.0));
        assert!(pairs_of(&[a]).is_empty());
        assert_eq!(pairs_of(&[a, a]), vec![(0, 1)]);
        let far = Aabb::new(Vector::repeat(5.0), Vector::repeat(6.0));
        assert!(pairs_of(&[a, far]).is_empty());
        // Points (zero extent) that coincide, and more than a brute-force level of them.
        let points: Vec<Aabb> = (0..100).map(|i| ball(Vector::repeat((i / 2) as f64), 0.0)).collect();
        let (_, pairs) = check(&points);
        assert_eq!(pairs.len(), 50);
    }

    #[test]
    fn broad_phase_exactly_touching_lattice() {
        // Unit boxes on an integer lattice: every pair of lattice neighbours (faces, edges and
        // corners) touches exactly, on cell boundaries.
        let m: usize = if DIM == 2 { 40 } else { 12 };
        let mut boxes = Vec::new();
        let total = m.pow(DIM as u32);
        for n in 0..total {
            let mut rest = n;
            let corner = Vector::from_fn(|_, _| {
                let c = (rest % m) as f64;
                rest /= m;
                c
            });
            boxes.push(Aabb::new(corner, corner.add_scalar(1.0)));
        }
        let (bp, pairs) = check(&boxes);
        assert_eq!(bp.stats.large_first_level, 0, "unit boxes must all be small");
        let ordered = (3 * m - 2).pow(DIM as u32) - total;
        assert_eq!(pairs.len(), ordered / 2);
        // Shifted so that faces no longer sit on cell boundaries, loosened by zero.
        let shifted: Vec<Aabb> =
            boxes.iter().map(|b| Aabb::new(b.mins.add_scalar(0.37), b.maxs.add_scalar(0.37)).loosened(0.0)).collect();
        assert_eq!(check(&shifted).1.len(), ordered / 2);
    }

    #[test]
    fn broad_phase_sparse_scene_uses_hash_and_stays_exact() {
        // Two clusters far apart and a few far outliers: the dense grid would be huge.
        let mut boxes = equal_spheres(1000, 4);
        let offset = 1e6;
        boxes.extend(
            equal_spheres(1000, 5).iter().map(|b| Aabb::new(b.mins.add_scalar(offset), b.maxs.add_scalar(offset))),
        );
        boxes.push(ball(Vector::repeat(1e15), 0.5));
        boxes.push(ball(Vector::repeat(1e15 + 0.5), 0.5));
        boxes.push(ball(Vector::repeat(-1e300), 0.5));
        let (bp, pairs) = check(&boxes);
        assert!(bp.stats.hashed_levels >= 1);
        assert!(pairs.contains(&(2000, 2001)));
    }

    #[test]
    fn broad_phase_ignores_invalid_boxes() {
        let mut boxes = equal_spheres(500, 6);
        boxes[3].mins[0] = f64::NAN;
        boxes[10].maxs[DIM - 1] = f64::INFINITY;
        boxes[20] = Aabb::new(Vector::repeat(5.0), Vector::repeat(4.0));
        let (_, pairs) = check(&boxes);
        assert!(pairs.iter().all(|&(i, j)| ![3, 10, 20].contains(&i) && ![3, 10, 20].contains(&j)));
    }

    #[test]
    fn broad_phase_reuse_and_thread_count_give_same_result() {
        let boxes = equal_spheres(3000, 7);
        let other = equal_spheres(500, 8);
        let mut bp = BroadPhase::default();
        let (mut first, mut second) = (Vec::new(), Vec::new());
        bp.candidate_pairs(&boxes, &mut first);
        bp.candidate_pairs(&other, &mut second);
        bp.candidate_pairs(&boxes, &mut second);
        assert_eq!(first, second);
        bp.candidate_pairs(&boxes, &mut second);
        assert_eq!(first, second);
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
            let mut pairs = Vec::new();
            pool.install(|| BroadPhase::new().candidate_pairs(&boxes, &mut pairs));
            assert_eq!(first, pairs, "{threads} threads");
        }
    }

    /// Random boxes with independent extents per axis (rods and plates), sizes over two orders of
    /// magnitude.
    #[test]
    fn broad_phase_random_aspect_ratios_match_oracle() {
        let mut rng = Lcg::new(10);
        let boxes: Vec<Aabb> = (0..1500)
            .map(|_| {
                let c = rng.point(0.0, 15.0);
                let half = Vector::from_fn(|_, _| 0.02 * 100f64.powf(rng.unit()));
                Aabb::new(c - half, c + half)
            })
            .collect();
        let (bp, pairs) = check(&boxes);
        assert!(pairs.len() > 500);
        assert!(bp.stats.large_first_level > 0);
    }

    /// Timing on 20 000 spheres of radius `r` in a cube, boxes loosened by `0.1 r`; run with
    /// `cargo test --release -p floe-contact broad_phase_timing -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn broad_phase_timing() {
        let (r, n) = (0.5, 20_000);
        let n_side = (n as f64).powf(1.0 / DIM as f64).ceil() as usize;
        let mut rng = Lcg::new(9);
        // Simple cubic packing, touching spheres (spacing 2r, 6 contacts each; the loosened boxes
        // also meet the diagonal neighbours), in creation order.
        let mut packed = Vec::new();
        for m in 0..n {
            let mut rest = m;
            let c = Vector::from_fn(|_, _| {
                let c = (rest % n_side) as f64 * 2.0 * r;
                rest /= n_side;
                c + rng.range(-0.01, 0.01) * r
            });
            packed.push(ball(c, r).loosened(0.1 * r));
        }
        // The same in random order.
        let mut shuffled = packed.clone();
        for k in (1..shuffled.len()).rev() {
            shuffled.swap(k, (rng.next() % (k as u64 + 1)) as usize);
        }
        // Random positions at the same density.
        let side = n_side as f64 * 2.0 * r;
        let random = (0..n).map(|_| ball(rng.point(0.0, side), r).loosened(0.1 * r)).collect();
        // The packed cube on a floor and between two walls.
        let mut walled = packed.clone();
        let mut floor = Aabb::new(Vector::repeat(-10.0), Vector::repeat(side + 10.0));
        floor.maxs[DIM - 1] = 0.0;
        walled.push(floor);
        for x in [-r, side - r] {
            let mut wall = Aabb::new(Vector::repeat(-10.0), Vector::repeat(side + 10.0));
            wall.mins[0] = x - 0.5;
            wall.maxs[0] = x;
            walled.push(wall);
        }
        for (name, boxes) in
            [("packed", packed), ("packed, shuffled", shuffled), ("random", random), ("walled", walled)]
        {
            let mut bp = BroadPhase::new();
            let mut pairs = Vec::new();
            bp.candidate_pairs(&boxes, &mut pairs);
            let (reps, mut best, mut sum) = (100, f64::INFINITY, 0.0);
            for _ in 0..reps {
                let t = std::time::Instant::now();
                bp.candidate_pairs(&boxes, &mut pairs);
                let e = t.elapsed().as_secs_f64();
                best = best.min(e);
                sum += e;
            }
            println!(
                "broad phase {DIM}D, {name}: {} boxes, {} pairs ({:.1} per box), {:.3} ms per call (mean {:.3}), {} threads",
                boxes.len(),
                pairs.len(),
                2.0 * pairs.len() as f64 / boxes.len() as f64,
                best * 1e3,
                sum / reps as f64 * 1e3,
                rayon::current_num_threads()
            );
        }
    }
}
