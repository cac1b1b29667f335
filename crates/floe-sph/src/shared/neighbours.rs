//! Neighbour search on a uniform grid (cells no smaller than the search radius), with
//! neighbour lists stored compressed (CSR) and built in parallel; a naive O(N²) search is kept
//! as the oracle of the tests.

use super::math::{Vector, DIM};
use super::periodic::Periodicity;
use rayon::prelude::*;

/// Points sorted into the cells of a uniform grid covering their bounding box (on a periodic
/// axis: the period, in a whole number of cells, with the cells wrapping round).
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    origin: Vector,
    /// Cells per metre along every axis.
    inv_cell: Vector,
    dims: [usize; DIM],
    /// `start[c]..start[c+1]` indexes `items` for cell c.
    start: Vec<u32>,
    /// Point indices in cell order (stable within a cell).
    items: Vec<u32>,
    /// The domain's periods: distances in [`NeighbourList::build`] are to nearest images.
    periodic: Periodicity,
}

impl CellGrid {
    /// Sorts `points` into cells of size at least `min_cell`. If the points spread so far that
    /// the grid would have more than about 8 cells per point, the cells are enlarged (still
    /// correct, only slower): a particle that flies away must not exhaust memory.
    pub fn build(points: &[Vector], min_cell: f64) -> Self {
        Self::build_periodic(points, min_cell, Periodicity::none())
    }

    /// [`CellGrid::build`] in a domain with the periods `periodic`: along a periodic axis the
    /// grid covers the period and a point's neighbours are found across it (the caller makes
    /// the period at least twice the search radius, so that one image of a point is in reach).
    pub fn build_periodic(points: &[Vector], min_cell: f64, periodic: Periodicity) -> Self {
        let n = points.len();
        if n == 0 {
            return Self {
                start: vec![0, 0],
                inv_cell: Vector::from_element(1.0 / min_cell),
                dims: [1; DIM],
                periodic,
                ..Self::default()
            };
        }
        let (mut lo, hi) = bounding_box(points);
        let mut extent = hi - lo;
        for i in 0..DIM {
            if let Some((start, period)) = periodic.axis(i) {
                lo[i] = start;
                extent[i] = period;
            }
        }
        let cells_along = |i: usize, cell: f64| match periodic.axis(i) {
            Some((_, period)) => (period / cell).floor().max(1.0),
            None => (extent[i] / cell).floor() + 1.0,
        };
        let max_cells = (8 * n + 64) as f64;
        let mut cell = min_cell;
        loop {
            let total: f64 = (0..DIM).map(|i| cells_along(i, cell)).product();
            if total <= max_cells {
                break;
            }
            cell *= (total / max_cells).powf(1.0 / DIM as f64).max(1.01);
        }
        if !cell.is_finite() {
            cell = min_cell;
        }
        let mut dims = [1usize; DIM];
        let mut inv_cell = Vector::from_element(1.0 / cell);
        for (i, d) in dims.iter_mut().enumerate() {
            *d = cells_along(i, cell) as usize;
            if let Some((_, period)) = periodic.axis(i) {
                inv_cell[i] = *d as f64 / period;
            }
        }
        let mut grid = Self { origin: lo, inv_cell, dims, start: Vec::new(), items: Vec::new(), periodic };
        let cells: Vec<u32> =
            points.par_iter().with_min_len(4096).map(|x| grid.linear(&grid.coords(x)) as u32).collect();
        let total: usize = dims.iter().product();
        let mut start = vec![0u32; total + 1];
        for &c in &cells {
            start[c as usize + 1] += 1;
        }
        for c in 0..total {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; n];
        for (i, &c) in cells.iter().enumerate() {
            items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        grid.start = start;
        grid.items = items;
        grid
    }

    /// Point indices in cell order: a permutation that puts spatial neighbours close in memory.
    pub fn cell_order(&self) -> &[u32] {
        &self.items
    }

    /// The periods the grid was built with.
    pub fn periodicity(&self) -> &Periodicity {
        &self.periodic
    }

    #[inline]
    fn coords(&self, x: &Vector) -> [isize; DIM] {
        let mut c = [0isize; DIM];
        for (i, ci) in c.iter_mut().enumerate() {
            // NaN maps to 0 and ±inf saturates: the caller's state check reports such points.
            *ci = ((x[i] - self.origin[i]) * self.inv_cell[i]).floor() as isize;
            if self.periodic.axis(i).is_some() {
                *ci = ci.rem_euclid(self.dims[i] as isize);
            }
        }
        c
    }

    #[inline]
    fn linear(&self, c: &[isize; DIM]) -> usize {
        let mut idx = 0usize;
        for i in (0..DIM).rev() {
            idx = idx * self.dims[i] + c[i].clamp(0, self.dims[i] as isize - 1) as usize;
        }
        idx
    }

    /// The runs of cells (first, last) to scan along `axis` around cell `c`: one run of up to
    /// three cells, clipped to the grid on an open axis; on a periodic one the three cells
    /// wrapped round (two runs at the ends), or every cell when there are fewer than three.
    #[inline]
    fn runs(&self, axis: usize, c: isize) -> ([(isize, isize); 2], usize) {
        let last = self.dims[axis] as isize - 1;
        if self.periodic.axis(axis).is_none() {
            let (lo, hi) = (c.saturating_sub(1).max(0), c.saturating_add(1).min(last));
            return ([(lo, hi), (0, -1)], usize::from(lo <= hi));
        }
        if last < 2 {
            ([(0, last), (0, -1)], 1)
        } else if c == 0 {
            ([(0, 1), (last, last)], 2)
        } else if c == last {
            ([(0, 0), (last - 1, last)], 2)
        } else {
            ([(c - 1, c + 1), (0, -1)], 1)
        }
    }

    /// Calls `f` with every point of the 3^d cells around `x` (a superset of the points within
    /// one cell size of `x`, or of its nearest images on periodic axes).
    #[inline]
    pub fn for_each_candidate(&self, x: &Vector, mut f: impl FnMut(u32)) {
        let c = self.coords(x);
        let runs: [([(isize, isize); 2], usize); DIM] = std::array::from_fn(|i| self.runs(i, c[i]));
        if runs.iter().any(|r| r.1 == 0) {
            return;
        }
        // Odometer over (run, cell) of the axes above 0; along axis 0 each run is contiguous.
        let mut run = [0usize; DIM];
        let mut cur = [0isize; DIM];
        for i in 1..DIM {
            cur[i] = runs[i].0[0].0;
        }
        loop {
            for &(first0, last0) in &runs[0].0[..runs[0].1] {
                let mut first = cur;
                first[0] = first0;
                let mut last = cur;
                last[0] = last0;
                let (s, e) = (self.start[self.linear(&first)], self.start[self.linear(&last) + 1]);
                for &j in &self.items[s as usize..e as usize] {
                    f(j);
                }
            }
            let mut axis = 1;
            loop {
                if axis >= DIM {
                    return;
                }
                let (ranges, count) = runs[axis];
                if cur[axis] < ranges[run[axis]].1 {
                    cur[axis] += 1;
                    break;
                }
                if run[axis] + 1 < count {
                    run[axis] += 1;
                    cur[axis] = ranges[run[axis]].0;
                    break;
                }
                run[axis] = 0;
                cur[axis] = ranges[0].0;
                axis += 1;
            }
        }
    }
}

/// Lower and upper corners of the bounding box of the finite points among `points` (the
/// origin when there is none). Non-finite points are left out so that a state gone bad still
/// sorts (into the border cells) and the failure is reported by the state check.
pub fn bounding_box(points: &[Vector]) -> (Vector, Vector) {
    let mut finite = points.iter().filter(|x| x.iter().all(|c| c.is_finite()));
    match finite.next() {
        None => (Vector::zeros(), Vector::zeros()),
        Some(first) => finite.fold((*first, *first), |(lo, hi), x| (lo.inf(x), hi.sup(x))),
    }
}

/// For every query point, the indices of the points closer than a radius, stored compressed.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    offsets: Vec<u32>,
    indices: Vec<u32>,
}

impl NeighbourList {
    /// Neighbours within `radius` of every query, found through `grid` (built over `points`
    /// with a cell no smaller than `radius`; distances are to nearest images when the grid is
    /// periodic). With `skip_self`, query `a` does not list point `a`
    /// (queries and points are then the same set).
    pub fn build(queries: &[Vector], points: &[Vector], grid: &CellGrid, radius: f64, skip_self: bool) -> Self {
        let r2 = radius * radius;
        let periodic = grid.periodic;
        let scan = |a: usize, f: &mut dyn FnMut(u32)| {
            let xa = queries[a];
            grid.for_each_candidate(&xa, |j| {
                // NaN distances are rejected too, so lists stay symmetric when a state has gone
                // bad (the step check reports it).
                let d2 = periodic.nearest(points[j as usize] - xa).norm_squared();
                if (skip_self && j as usize == a) || d2.is_nan() || d2 >= r2 {
                    return;
                }
                f(j);
            });
        };
        let counts: Vec<u32> = (0..queries.len())
            .into_par_iter()
            .with_min_len(512)
            .map(|a| {
                let mut n = 0u32;
                scan(a, &mut |_| n += 1);
                n
            })
            .collect();
        let mut offsets = Vec::with_capacity(queries.len() + 1);
        offsets.push(0u32);
        for c in &counts {
            offsets.push(offsets.last().unwrap() + c);
        }
        let mut indices = vec![0u32; *offsets.last().unwrap() as usize];
        split_by_offsets(&mut indices, &offsets).into_par_iter().for_each(|(start, end, out)| {
            let mut k = 0;
            for a in start..end {
                let first = k;
                scan(a, &mut |j| {
                    out[k] = j;
                    k += 1;
                });
                // Ascending neighbours: the pairs (a, b > a) form the tail of a's list.
                out[first..k].sort_unstable();
            }
        });
        Self { offsets, indices }
    }

    /// The neighbours of query `a`, in ascending order.
    #[inline]
    pub fn of(&self, a: usize) -> &[u32] {
        &self.indices[self.offsets[a] as usize..self.offsets[a + 1] as usize]
    }

    /// Prefix sums of the list lengths (`offsets[a]..offsets[a+1]` are a's slots).
    #[inline]
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// Index of query `a`'s first slot in the flat list.
    #[inline]
    pub fn start(&self, a: usize) -> usize {
        self.offsets[a] as usize
    }

    /// Total number of stored (query, neighbour) pairs.
    pub fn total(&self) -> usize {
        self.indices.len()
    }

    /// Bytes held by the list.
    pub fn bytes(&self) -> usize {
        4 * (self.offsets.capacity() + self.indices.capacity())
    }
}

/// Splits `data` (laid out per item by the prefix sums `offsets`) into blocks of consecutive
/// items, `(first item, end item, the block's slice)`, so that the blocks can be filled in
/// parallel without sharing memory.
pub fn split_by_offsets<'a, T>(data: &'a mut [T], offsets: &[u32]) -> Vec<(usize, usize, &'a mut [T])> {
    const BLOCK: usize = 256;
    let items = offsets.len() - 1;
    let mut blocks = Vec::with_capacity(items / BLOCK + 1);
    let mut rest = data;
    for start in (0..items).step_by(BLOCK) {
        let end = (start + BLOCK).min(items);
        let len = (offsets[end] - offsets[start]) as usize;
        let (mine, others) = rest.split_at_mut(len);
        blocks.push((start, end, mine));
        rest = others;
    }
    blocks
}

/// Numbering of the unordered pairs of a symmetric neighbour list (built with `skip_self`),
/// so that each pair's flux is computed once and read by both particles. Pair (a, b), a < b,
/// has the number `first_pair[a] + (its place among a's neighbours above a)`.
#[derive(Clone, Debug, Default)]
pub struct PairNumbering {
    /// Where a's pairs with higher neighbours start in a's list (slot offset within the list).
    pub first_upper: Vec<u32>,
    /// Number of the first pair (a, b > a); `first_pair[n]` is the number of pairs.
    pub first_pair: Vec<u32>,
    /// For every slot of a lower neighbour b < a, the number of the pair (b, a).
    pub lower_pair: Vec<u32>,
}

impl PairNumbering {
    /// Numbers the pairs of `list` (symmetric, with ascending neighbours).
    pub fn new(list: &NeighbourList) -> Self {
        let n = list.offsets.len() - 1;
        let first_upper: Vec<u32> =
            (0..n).into_par_iter().map(|a| list.of(a).partition_point(|&b| (b as usize) < a) as u32).collect();
        let mut first_pair = Vec::with_capacity(n + 1);
        first_pair.push(0u32);
        for a in 0..n {
            let upper = list.of(a).len() as u32 - first_upper[a];
            first_pair.push(first_pair[a] + upper);
        }
        let mut lower_pair = vec![u32::MAX; list.indices.len()];
        split_by_offsets(&mut lower_pair, &list.offsets).into_par_iter().for_each(|(start, end, out)| {
            let mut k = 0;
            for a in start..end {
                for (slot, &b) in list.of(a).iter().enumerate() {
                    if slot < first_upper[a] as usize {
                        let b = b as usize;
                        let place = list.of(b).binary_search(&(a as u32)).expect("neighbour lists are symmetric");
                        out[k] = first_pair[b] + (place as u32 - first_upper[b]);
                    }
                    k += 1;
                }
            }
        });
        Self { first_upper, first_pair, lower_pair }
    }

    /// The number of the pair in slot `slot` of particle a's list, and whether a is its lower
    /// index (the pair's flux then counts + for a, else −).
    #[inline]
    pub fn pair_of(&self, list: &NeighbourList, a: usize, slot: usize) -> (usize, bool) {
        let first_upper = self.first_upper[a] as usize;
        if slot < first_upper {
            (self.lower_pair[list.start(a) + slot] as usize, false)
        } else {
            (self.first_pair[a] as usize + slot - first_upper, true)
        }
    }

    /// Number of pairs.
    pub fn pairs(&self) -> usize {
        *self.first_pair.last().unwrap_or(&0) as usize
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        4 * (self.first_upper.capacity() + self.first_pair.capacity() + self.lower_pair.capacity())
    }
}

/// The O(N²) oracle: neighbours within `radius` of every query, in increasing index order.
pub fn naive_neighbours(queries: &[Vector], points: &[Vector], radius: f64, skip_self: bool) -> Vec<Vec<u32>> {
    naive_neighbours_periodic(queries, points, radius, skip_self, &Periodicity::none())
}

/// [`naive_neighbours`] with distances to nearest images under `periodic`.
pub fn naive_neighbours_periodic(
    queries: &[Vector],
    points: &[Vector],
    radius: f64,
    skip_self: bool,
    periodic: &Periodicity,
) -> Vec<Vec<u32>> {
    queries
        .iter()
        .enumerate()
        .map(|(a, xa)| {
            (0..points.len() as u32)
                .filter(|&j| {
                    !(skip_self && j as usize == a)
                        && periodic.nearest(points[j as usize] - xa).norm_squared() < radius * radius
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(n: usize, seed: u64) -> Vec<Vector> {
        let mut s = seed;
        let mut rand = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| Vector::from_fn(|_, _| rand() * 3.0)).collect()
    }

    #[test]
    fn grid_search_equals_naive_search() {
        let pts = cloud(600, 7);
        let radius = 0.45;
        let grid = CellGrid::build(&pts, radius);
        let list = NeighbourList::build(&pts, &pts, &grid, radius, true);
        let oracle = naive_neighbours(&pts, &pts, radius, true);
        for (a, expected) in oracle.iter().enumerate() {
            let mut got = list.of(a).to_vec();
            got.sort_unstable();
            assert_eq!(&got, expected, "particle {a}");
        }
    }

    #[test]
    fn pair_numbering_gives_each_pair_one_number_seen_from_both_sides() {
        let pts = cloud(400, 9);
        let grid = CellGrid::build(&pts, 0.4);
        let list = NeighbourList::build(&pts, &pts, &grid, 0.4, true);
        let numbering = PairNumbering::new(&list);
        let mut owner = vec![(u32::MAX, u32::MAX); numbering.pairs()];
        for a in 0..pts.len() {
            let fu = numbering.first_upper[a] as usize;
            for (slot, &b) in list.of(a).iter().enumerate() {
                if slot >= fu {
                    assert!(b as usize > a);
                    let number = numbering.first_pair[a] as usize + slot - fu;
                    assert_eq!(owner[number], (u32::MAX, u32::MAX));
                    owner[number] = (a as u32, b);
                }
            }
        }
        for a in 0..pts.len() {
            for (slot, &b) in list.of(a).iter().enumerate().take(numbering.first_upper[a] as usize) {
                let number = numbering.lower_pair[list.start(a) + slot] as usize;
                assert_eq!(owner[number], (b, a as u32));
            }
        }
        assert!(owner.iter().all(|o| o.0 != u32::MAX));
    }

    #[test]
    fn non_finite_points_do_not_hang_the_grid() {
        let mut pts = cloud(20, 5);
        pts.push(Vector::from_element(f64::NAN));
        pts.push(Vector::from_element(f64::INFINITY));
        let grid = CellGrid::build(&pts, 0.5);
        let list = NeighbourList::build(&pts, &pts, &grid, 0.5, true);
        assert_eq!(list.of(0).len(), naive_neighbours(&pts[..1], &pts, 0.5, false)[0].len() - 1);
    }

    #[test]
    fn queries_outside_the_grid_and_far_outliers_work() {
        let mut pts = cloud(300, 3);
        pts.push(Vector::from_element(1e6)); // one particle far away: grid cells are enlarged
        let queries = cloud(50, 11).into_iter().map(|q| q * 1.5 - Vector::from_element(0.7)).collect::<Vec<_>>();
        let radius = 0.3;
        let grid = CellGrid::build(&pts, radius);
        let list = NeighbourList::build(&queries, &pts, &grid, radius, false);
        let oracle = naive_neighbours(&queries, &pts, radius, false);
        for (a, expected) in oracle.iter().enumerate() {
            let mut got = list.of(a).to_vec();
            got.sort_unstable();
            assert_eq!(&got, expected, "query {a}");
        }
    }

    #[test]
    fn periodic_grid_search_equals_naive_periodic_search() {
        // A box periodic along x (3 units over 10, 4 and 2 cells) and, in a second case,
        // along every axis; points a little outside the period (lists are reused while
        // particles drift) are found through their wrapped cells.
        for (radius, all_axes) in [(0.29, false), (0.7, false), (1.2, true), (0.45, true)] {
            let mut axes = [None; DIM];
            axes[0] = Some((0.0, 3.0));
            if all_axes {
                axes = [Some((0.0, 3.0)); DIM];
            }
            let periodic = Periodicity::new(axes).unwrap();
            let mut pts = cloud(500, 13);
            pts[0][0] = -0.05;
            pts[1][0] = 3.04;
            let grid = CellGrid::build_periodic(&pts, radius, periodic);
            let list = NeighbourList::build(&pts, &pts, &grid, radius, true);
            let oracle = naive_neighbours_periodic(&pts, &pts, radius, true, &periodic);
            let mut across = 0;
            for (a, expected) in oracle.iter().enumerate() {
                assert_eq!(list.of(a), &expected[..], "particle {a}, radius {radius}");
                across += expected.iter().filter(|&&b| (pts[b as usize] - pts[a]).norm() >= radius).count();
            }
            assert!(across > 0, "some pairs must be found across the period");
        }
    }
}
