//! Paths around obstacles (docs/DECISIONS.md W1): an occupancy grid of the robot's configuration
//! space and a distance field over it, giving the geodesic distance to a point and the compass
//! move that most shortens it. The layout generator checks solvability with the grid, the
//! controller's geodesic judge and planner oracle read the field.
//!
//! Grid: square cells of side [`CELL`]; a cell is free iff the clearance of its centre (the
//! distance to the nearest wall or obstacle, computed analytically per obstacle) exceeds
//! `robot_radius + CELL·√2/2`. Clearance is 1-Lipschitz, so the segment between two
//! 8-neighbouring free centres (at most CELL·√2 long) keeps a clearance > robot_radius: every
//! path of free cells is a path of the robot's disc. (The converse fails only in gaps less than
//! about one cell wider than the disc, which the generator never makes.)
//!
//! Field: Dijkstra over the 8-neighbour graph (costs CELL and CELL·√2, the octile metric) from
//! the free cells around the target, seeded with their straight-line distance. The octile
//! metric overestimates a straight distance by at most 8.2%; off the cell centres the distance
//! is the least `D(c) + octile(p - c)` over the free cells c around p.

use crate::geometry::{DIRECTIONS, Real, Vector};
use crate::layout::{Layout, Obstacle};

/// Cell side of the occupancy grid.
pub const CELL: Real = 0.5;

const SQRT_2: Real = std::f64::consts::SQRT_2;

/// Distance from `p` to an obstacle (0 inside), analytic for each kind.
pub fn obstacle_distance(o: &Obstacle, p: Vector) -> Real {
    match o {
        Obstacle::Rect(r) => {
            let dx = (r.min[0] - p.x).max(p.x - r.max[0]).max(0.0);
            let dy = (r.min[1] - p.y).max(p.y - r.max[1]).max(0.0);
            // hypot(d, 0) is |d| exactly: the library call only off the sides.
            if dx == 0.0 {
                dy
            } else if dy == 0.0 {
                dx
            } else {
                dx.hypot(dy)
            }
        }
        Obstacle::Disc { centre, radius } => {
            ((p - Vector::new(centre[0], centre[1])).length() - radius).max(0.0)
        }
        Obstacle::Polygon(v) => polygon_distance(v, p),
    }
}

/// Distance from `p` to a convex polygon (either winding; 0 inside).
fn polygon_distance(v: &[[Real; 2]], p: Vector) -> Real {
    let n = v.len();
    let mut inside_sign = 0.0;
    let mut inside = true;
    let mut best = Real::INFINITY;
    for i in 0..n {
        let a = Vector::new(v[i][0], v[i][1]);
        let b = Vector::new(v[(i + 1) % n][0], v[(i + 1) % n][1]);
        let (e, w) = (b - a, p - a);
        let cross = e.x * w.y - e.y * w.x;
        if inside_sign == 0.0 {
            inside_sign = cross.signum();
        } else if cross.signum() != inside_sign && cross != 0.0 {
            inside = false;
        }
        let t = (w.dot(e) / e.length_squared()).clamp(0.0, 1.0);
        best = best.min((w - t * e).length());
    }
    if inside { 0.0 } else { best }
}

/// The axis-aligned bounds of an obstacle.
fn bounds(o: &Obstacle) -> ([Real; 2], [Real; 2]) {
    match o {
        Obstacle::Rect(r) => (r.min, r.max),
        Obstacle::Disc { centre, radius } => (
            [centre[0] - radius, centre[1] - radius],
            [centre[0] + radius, centre[1] + radius],
        ),
        Obstacle::Polygon(v) => v.iter().fold(
            ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]),
            |(lo, hi), p| {
                (
                    [lo[0].min(p[0]), lo[1].min(p[1])],
                    [hi[0].max(p[0]), hi[1].max(p[1])],
                )
            },
        ),
    }
}

/// Which cells of the arena a disc of radius `pad` centred on the cell's centre fits in.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    /// `free[j * nx + i]`: cell (i, j), centre ((i + 1/2) CELL, (j + 1/2) CELL).
    pub free: Vec<bool>,
}

impl Grid {
    /// The cells whose centre lies farther than `pad` from every wall (and obstacle, when
    /// `obstacles`).
    pub fn new(layout: &Layout, obstacles: bool, pad: Real) -> Grid {
        let [w, h] = layout.arena;
        let nx = (w / CELL).floor().max(0.0) as usize;
        let ny = (h / CELL).floor().max(0.0) as usize;
        let mut free = vec![false; nx * ny];
        // The walls' test splits into one for the column and one for the row: one row's
        // pattern, copied into every row clear of the bottom and top walls.
        let pattern: Vec<bool> = (0..nx)
            .map(|i| {
                let x = (i as Real + 0.5) * CELL;
                x > pad && x < w - pad
            })
            .collect();
        for (j, row) in free.chunks_exact_mut(nx.max(1)).enumerate() {
            let y = (j as Real + 0.5) * CELL;
            if y > pad && y < h - pad {
                row.copy_from_slice(&pattern);
            }
        }
        let mut g = Grid { nx, ny, free };
        if obstacles {
            for o in &layout.obstacles {
                g.block(o, pad);
            }
        }
        // The border cells stay blocked whatever the pad, so a free cell's 8 neighbours are
        // always inside the grid (the searches below need no bounds checks).
        for i in 0..nx {
            g.free[i] = false;
            g.free[(ny.max(1) - 1) * nx + i] = false;
        }
        for j in 0..ny {
            g.free[j * nx] = false;
            g.free[j * nx + nx.max(1) - 1] = false;
        }
        g
    }

    /// The grid a robot of radius `robot_radius` moves on (`pad = robot_radius + CELL·√2/2`).
    pub fn for_robot(layout: &Layout, obstacles: bool, robot_radius: Real) -> Grid {
        Grid::new(layout, obstacles, robot_pad(robot_radius))
    }

    /// Mark blocked the cells within `pad` of `o` (only those in its grown bounds are tested).
    pub fn block(&mut self, o: &Obstacle, pad: Real) {
        let (lo, hi) = bounds(o);
        let i0 = ((lo[0] - pad) / CELL - 0.5).floor().max(0.0) as usize;
        let j0 = ((lo[1] - pad) / CELL - 0.5).floor().max(0.0) as usize;
        let i1 =
            (((hi[0] + pad) / CELL - 0.5).ceil().max(0.0) as usize).min(self.nx.saturating_sub(1));
        let j1 =
            (((hi[1] + pad) / CELL - 0.5).ceil().max(0.0) as usize).min(self.ny.saturating_sub(1));
        let polygon = match o {
            Obstacle::Polygon(v) => Some(ConvexEdges::of(v)),
            _ => None,
        };
        for j in j0..=j1.min(self.ny.saturating_sub(1)) {
            let row = &mut self.free[j * self.nx + i0..=j * self.nx + i1];
            let y = (j as Real + 0.5) * CELL;
            let x = |i: usize| ((i0 + i) as Real + 0.5) * CELL;
            match o {
                // `obstacle_distance <= pad` with the row's gap dy taken once (W8): beside the
                // sides (dy = 0) the test is dx <= pad alone, a loop that vectorises; off
                // them, hypot(dx, dy) >= max(dx, dy) and is dy where dx = 0.
                Obstacle::Rect(r) => {
                    let dy = (r.min[1] - y).max(y - r.max[1]).max(0.0);
                    let gap = |x: Real| (r.min[0] - x).max(x - r.max[0]).max(0.0);
                    if dy == 0.0 {
                        for (i, f) in row.iter_mut().enumerate() {
                            *f &= gap(x(i)) > pad;
                        }
                    } else if dy <= pad {
                        for (i, f) in row.iter_mut().enumerate() {
                            let dx = gap(x(i));
                            *f &= !(dx == 0.0 || (dx <= pad && dx.hypot(dy) <= pad));
                        }
                    }
                }
                Obstacle::Disc { centre, radius } => {
                    // Squared distances decide all but a thin ring, where the exact test does.
                    let c = Vector::new(centre[0], centre[1]);
                    let (near, far) = ((radius + pad - EPS).powi(2), (radius + pad + EPS).powi(2));
                    for (i, f) in row.iter_mut().enumerate() {
                        let p = Vector::new(x(i), y);
                        let d2 = (p - c).length_squared();
                        *f &= d2 > far || (d2 >= near && obstacle_distance(o, p) > pad);
                    }
                }
                Obstacle::Polygon(_) => {
                    for (i, f) in row.iter_mut().enumerate() {
                        if *f {
                            *f = !polygon.as_ref().expect("edges of a polygon").within(
                                o,
                                Vector::new(x(i), y),
                                pad,
                            );
                        }
                    }
                }
            }
        }
    }

    /// Index offsets of the 8 neighbours, with their step lengths in cells.
    #[inline]
    fn offsets(&self) -> [(isize, Real); 8] {
        let nx = self.nx as isize;
        [
            (1, 1.0),
            (-1, 1.0),
            (nx, 1.0),
            (-nx, 1.0),
            (nx + 1, SQRT_2),
            (nx - 1, SQRT_2),
            (-nx + 1, SQRT_2),
            (-nx - 1, SQRT_2),
        ]
    }

    #[inline]
    pub fn centre(&self, i: usize, j: usize) -> Vector {
        Vector::new((i as Real + 0.5) * CELL, (j as Real + 0.5) * CELL)
    }

    /// The cell holding `p`, if inside the grid.
    #[inline]
    pub fn cell_of(&self, p: Vector) -> Option<(usize, usize)> {
        let (fx, fy) = (p.x / CELL, p.y / CELL);
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (i, j) = (fx as usize, fy as usize);
        (i < self.nx && j < self.ny).then_some((i, j))
    }

    #[inline]
    pub fn is_free(&self, i: usize, j: usize) -> bool {
        self.free[j * self.nx + i]
    }

    /// Free cells reachable from the free cell holding `p` through 8-neighbour steps
    /// (`reached[j * nx + i]`); all false if that cell is not free.
    ///
    /// On runs of free cells, not cells (docs/DECISIONS.md W8): each row's runs, a union of
    /// every two runs of neighbouring rows that touch (8-neighbours: they overlap or meet at a
    /// corner), then the runs of the start's set. The same cells as a flood fill, in a fraction
    /// of its time: a row holds a few runs and a hundred cells.
    pub fn reachable_from(&self, p: Vector) -> Vec<bool> {
        let mut reached = vec![false; self.free.len()];
        let Some((si, sj)) = self.cell_of(p) else {
            return reached;
        };
        if !self.is_free(si, sj) {
            return reached;
        }
        let runs = Runs::of(self);
        let mut sets = DisjointSets::new(runs.len());
        for j in 1..self.ny {
            let (below, here) = (runs.row(j - 1), runs.row(j));
            let (mut a, mut b) = (0, 0);
            while a < below.len() && b < here.len() {
                let (ra, rb) = (below[a], here[b]);
                if ra.0 <= rb.1 + 1 && rb.0 <= ra.1 + 1 {
                    sets.union(runs.first[j - 1] + a, runs.first[j] + b);
                }
                // Step past the run that ends first; the other may touch the next one.
                if ra.1 < rb.1 { a += 1 } else { b += 1 }
            }
        }
        let start = runs.first[sj]
            + runs
                .row(sj)
                .iter()
                .position(|&(lo, hi)| (lo..=hi).contains(&si))
                .expect("a free cell lies in a run");
        let root = sets.find(start);
        for j in 0..self.ny {
            for (r, &(lo, hi)) in runs.row(j).iter().enumerate() {
                if sets.find(runs.first[j] + r) == root {
                    reached[j * self.nx + lo..=j * self.nx + hi].fill(true);
                }
            }
        }
        reached
    }
}

/// Margin of the grid's quick tests: a cell decided by one lies farther than this from the
/// exact test's threshold, far beyond its rounding (coordinates are tens, errors 1e-14).
const EPS: Real = 1e-9;

/// A convex polygon's edges, for quick cell tests (W8): a point strictly inside every edge's
/// half-plane is inside (distance 0); one beyond an edge's line by more than `pad` is farther
/// than `pad` from the polygon (it lies on the line's other side). Any other point gets the
/// exact `obstacle_distance`, so the grid is the same as with the exact test everywhere.
struct ConvexEdges {
    /// Per edge: its start, its vector, its length.
    edges: Vec<(Vector, Vector, Real)>,
    /// +1 counter-clockwise, -1 clockwise (the sign of a cross product towards the inside).
    orientation: Real,
}

impl ConvexEdges {
    fn of(v: &[[Real; 2]]) -> ConvexEdges {
        let n = v.len();
        let point = |i: usize| Vector::new(v[i % n][0], v[i % n][1]);
        let edges: Vec<_> = (0..n)
            .map(|i| {
                let (a, b) = (point(i), point(i + 1));
                (a, b - a, (b - a).length())
            })
            .collect();
        let area2: Real = edges.iter().map(|(a, e, _)| a.x * e.y - a.y * e.x).sum();
        ConvexEdges {
            edges,
            orientation: area2.signum(),
        }
    }

    #[inline]
    fn within(&self, o: &Obstacle, p: Vector, pad: Real) -> bool {
        let mut inside = true;
        for &(a, e, len) in &self.edges {
            let w = p - a;
            let towards_inside = self.orientation * (e.x * w.y - e.y * w.x);
            if towards_inside < -(pad + EPS) * len {
                return false;
            }
            inside &= towards_inside > 0.0;
        }
        inside || obstacle_distance(o, p) <= pad
    }
}

/// The runs of free cells of each row of a grid, as inclusive column ranges in column order.
struct Runs {
    spans: Vec<(usize, usize)>,
    /// Row j's runs are `spans[first[j]..first[j + 1]]`.
    first: Vec<usize>,
}

impl Runs {
    fn of(grid: &Grid) -> Runs {
        let mut spans = Vec::new();
        let mut first = Vec::with_capacity(grid.ny + 1);
        for row in grid.free.chunks_exact(grid.nx.max(1)).take(grid.ny) {
            first.push(spans.len());
            let mut i = 0;
            while let Some(lo) = row[i..].iter().position(|&f| f).map(|d| i + d) {
                let hi = row[lo..]
                    .iter()
                    .position(|&f| !f)
                    .map_or(row.len(), |d| lo + d);
                spans.push((lo, hi - 1));
                i = hi;
            }
        }
        first.push(spans.len());
        Runs { spans, first }
    }

    fn len(&self) -> usize {
        self.spans.len()
    }

    fn row(&self, j: usize) -> &[(usize, usize)] {
        &self.spans[self.first[j]..self.first[j + 1]]
    }
}

/// Union-find over `0..n` (path halving, union by index: deterministic).
struct DisjointSets {
    parent: Vec<usize>,
}

impl DisjointSets {
    fn new(n: usize) -> DisjointSets {
        DisjointSets {
            parent: (0..n).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// The grid padding that makes free-cell paths paths of a disc of radius `robot_radius`.
pub fn robot_pad(robot_radius: Real) -> Real {
    robot_radius + CELL * std::f64::consts::FRAC_1_SQRT_2
}

/// The octile distance of an offset: the 8-neighbour grid's metric.
#[inline]
fn octile(d: Vector) -> Real {
    let (a, b) = (d.x.abs(), d.y.abs());
    a.max(b) + (SQRT_2 - 1.0) * a.min(b)
}

/// Width of [`DistanceField`]'s buckets: a sixteenth of the shortest edge (CELL), so that a
/// bucket holds a few cells of the frontier and sorts in a few comparisons; a power of two,
/// so that a bucket index is exact.
const BUCKET: Real = CELL / 16.0;

/// Buckets of the ring: more than the live spread, the seeds' (a straight distance within 2.5
/// cells' diagonal, 1.77: buckets 0..=56) or an edge's (at most CELL·√2 ahead: 23 buckets).
const RING: usize = 64;

/// The bucket of a distance: ⌊d / BUCKET⌋ (exact, BUCKET being a power of two). An edge of
/// length ≥ CELL from a distance in bucket b lands in bucket ≥ b + 16: fl(d + s) ≥ b·BUCKET +
/// CELL, which is exact.
#[inline]
fn bucket_of(d: Real) -> usize {
    (d * (1.0 / BUCKET)) as usize
}

/// Geodesic distances from every free cell of a grid to one target point.
#[derive(Clone, Debug, Default)]
pub struct DistanceField {
    target: Vector,
    /// `dist[j * nx + i]`, infinite where the target cannot be reached (or the cell is blocked).
    dist: Vec<Real>,
    /// Dijkstra's queue as a ring of buckets (Dial's) of width [`BUCKET`]: every edge is at least
    /// CELL long, so a cell settled from bucket b pushes into a later bucket, never into b.
    /// Each bucket, complete once it is reached, is sorted by (distance bits, cell), the
    /// order a binary heap of those keys pops in (non-negative f64s order as their bits, and no
    /// key repeats): the same cells settle in the same order, an early stop included
    /// (docs/DECISIONS.md SP8).
    buckets: Vec<Vec<(u64, u32)>>,
    /// `compute_around`'s window, marked for the search and cleared after it.
    in_window: Vec<bool>,
}

impl DistanceField {
    /// The field of `grid` towards `target`.
    pub fn new(grid: &Grid, target: Vector) -> DistanceField {
        let mut f = DistanceField::default();
        f.compute(grid, target);
        f
    }

    pub fn target(&self) -> Vector {
        self.target
    }

    /// Recompute towards `target`, reusing the buffers. Seeds: the free cells within 2 cells of
    /// the target's cell (the target may lie in a blocked cell near a wall), at their straight
    /// distance.
    pub fn compute(&mut self, grid: &Grid, target: Vector) {
        self.compute_around(grid, target, None);
    }

    /// [`DistanceField::compute`], stopping once every cell within `reach` cells (a square) of
    /// `near`'s cell is final, when `near` is given: exact there (Dijkstra settles cells in
    /// order), unfinished farther away. The search stops early for a target near the robot.
    pub fn compute_around(&mut self, grid: &Grid, target: Vector, near: Option<(Vector, usize)>) {
        self.target = target;
        self.in_window.resize(grid.free.len(), false);
        // Free cells of the window not yet settled; the search ends when none is left.
        let mut left = 0usize;
        let window = near.map(|(p, reach)| {
            let pi = (p.x / CELL).floor().max(0.0) as usize;
            let pj = (p.y / CELL).floor().max(0.0) as usize;
            let (i0, i1) = (
                pi.saturating_sub(reach),
                (pi + reach).min(grid.nx.saturating_sub(1)),
            );
            let (j0, j1) = (
                pj.saturating_sub(reach),
                (pj + reach).min(grid.ny.saturating_sub(1)),
            );
            for j in j0..=j1 {
                for i in i0..=i1 {
                    if grid.is_free(i, j) {
                        self.in_window[j * grid.nx + i] = true;
                        left += 1;
                    }
                }
            }
            (i0, i1, j0, j1)
        });
        // Blocked cells at -∞ for the search, so that no relaxation improves them (no test of
        // `free` per edge); +∞ again after it.
        self.dist.clear();
        self.dist.extend(grid.free.iter().map(|&f| {
            if f {
                Real::INFINITY
            } else {
                Real::NEG_INFINITY
            }
        }));
        self.buckets.resize_with(RING, Vec::new);
        self.buckets.iter_mut().for_each(Vec::clear);
        let mut pending = 0usize;
        let mut first = usize::MAX;
        let ti = (target.x / CELL).floor() as i64;
        let tj = (target.y / CELL).floor() as i64;
        for j in (tj - 2).max(0)..=(tj + 2).min(grid.ny as i64 - 1) {
            for i in (ti - 2).max(0)..=(ti + 2).min(grid.nx as i64 - 1) {
                let (i, j) = (i as usize, j as usize);
                if grid.is_free(i, j) {
                    let k = j * grid.nx + i;
                    let d = (grid.centre(i, j) - target).length();
                    self.dist[k] = d;
                    let b = bucket_of(d);
                    first = first.min(b);
                    self.buckets[b % RING].push((d.to_bits(), k as u32));
                    pending += 1;
                }
            }
        }
        debug_assert!(self.buckets.iter().map(Vec::len).sum::<usize>() == pending);
        let offsets = grid.offsets().map(|(off, len)| (off, len * CELL));
        let (dist, in_window) = (&mut self.dist[..], &self.in_window[..]);
        let mut b = first;
        'search: while pending > 0 {
            let mut bucket = std::mem::take(&mut self.buckets[b % RING]);
            pending -= bucket.len();
            bucket.sort_unstable();
            for &(bits, k) in &bucket {
                let (d, k) = (Real::from_bits(bits), k as usize);
                if d > dist[k] {
                    continue;
                }
                if window.is_some() && in_window[k] {
                    left -= 1;
                    if left == 0 {
                        self.buckets[b % RING] = bucket;
                        break 'search;
                    }
                }
                for (off, step) in offsets {
                    // A free cell is never on the border: its neighbours are in the grid.
                    let n = k.wrapping_add_signed(off);
                    let nd = d + step;
                    if nd < dist[n] {
                        dist[n] = nd;
                        let nb = bucket_of(nd);
                        debug_assert!(nb > b && nb < b + RING);
                        self.buckets[nb % RING].push((nd.to_bits(), n as u32));
                        pending += 1;
                    }
                }
            }
            bucket.clear();
            self.buckets[b % RING] = bucket;
            b += 1;
        }
        for d in &mut self.dist {
            if *d == Real::NEG_INFINITY {
                *d = Real::INFINITY;
            }
        }
        if let Some((i0, i1, j0, j1)) = window {
            for j in j0..=j1 {
                self.in_window[j * grid.nx + i0..=j * grid.nx + i1].fill(false);
            }
        }
    }

    /// The field at cell (i, j) (infinite when blocked or unreachable).
    #[inline]
    pub fn at_cell(&self, grid: &Grid, i: usize, j: usize) -> Real {
        self.dist[j * grid.nx + i]
    }

    /// Geodesic distance from `p` to the target: the least `D(c) + octile(p - c)` over the free
    /// cells c within `reach` cells of p's cell (1, then 2 when none is reachable: a robot
    /// pressed against a wall sits in a blocked cell); infinite if none.
    pub fn distance(&self, grid: &Grid, p: Vector) -> Real {
        let pi = (p.x / CELL).floor() as i64;
        let pj = (p.y / CELL).floor() as i64;
        for reach in [1i64, 2] {
            let mut best = Real::INFINITY;
            for j in (pj - reach).max(0)..=(pj + reach).min(grid.ny as i64 - 1) {
                for i in (pi - reach).max(0)..=(pi + reach).min(grid.nx as i64 - 1) {
                    let (i, j) = (i as usize, j as usize);
                    let d = self.dist[j * grid.nx + i];
                    if d.is_finite() {
                        best = best.min(d + octile(p - grid.centre(i, j)));
                    }
                }
            }
            if best.is_finite() {
                return best;
            }
        }
        Real::INFINITY
    }

    /// The path from `p` downhill: the centres of the cells of steepest descent (each the
    /// 8-neighbour with the least field value, lowest index on ties), starting from the cell
    /// that gives [`DistanceField::distance`] at `p`, until the target's seed cells (a local
    /// minimum) or `max` cells. Empty when `p` is cut off from the target. `out` is cleared.
    pub fn descent(&self, grid: &Grid, p: Vector, max: usize, out: &mut Vec<Vector>) {
        out.clear();
        let Some(mut k) = self.nearest_cell(grid, p) else {
            return;
        };
        while out.len() < max {
            out.push(grid.centre(k % grid.nx, k / grid.nx));
            let mut next = k;
            for (off, _) in grid.offsets() {
                // A free cell is never on the border: its neighbours are in the grid.
                let n = k.wrapping_add_signed(off);
                if self.dist[n] < self.dist[next] {
                    next = n;
                }
            }
            if next == k {
                return;
            }
            k = next;
        }
    }

    /// The cell whose `D(c) + octile(p - c)` is [`DistanceField::distance`] at `p`.
    fn nearest_cell(&self, grid: &Grid, p: Vector) -> Option<usize> {
        let pi = (p.x / CELL).floor() as i64;
        let pj = (p.y / CELL).floor() as i64;
        for reach in [1i64, 2] {
            let mut best: Option<(Real, usize)> = None;
            for j in (pj - reach).max(0)..=(pj + reach).min(grid.ny as i64 - 1) {
                for i in (pi - reach).max(0)..=(pi + reach).min(grid.nx as i64 - 1) {
                    let k = j as usize * grid.nx + i as usize;
                    let d = self.dist[k];
                    if d.is_finite() {
                        let v = d + octile(p - grid.centre(i as usize, j as usize));
                        if best.is_none_or(|(b, _)| v < b) {
                            best = Some((v, k));
                        }
                    }
                }
            }
            if let Some((_, k)) = best {
                return Some(k);
            }
        }
        None
    }

    /// The compass move of length `step` from `p` that most shortens [`DistanceField::distance`]
    /// (lowest direction on ties), among the moves whose bit is set in `allowed`; `None` when
    /// no allowed move reaches a finite distance.
    pub fn best_direction(&self, grid: &Grid, p: Vector, step: Real, allowed: u8) -> Option<u8> {
        let mut best: Option<(Real, u8)> = None;
        for (d, u) in DIRECTIONS.iter().enumerate() {
            if allowed >> d & 1 == 0 {
                continue;
            }
            let v = self.distance(grid, p + step * *u);
            if v.is_finite() && best.is_none_or(|(b, _)| v < b) {
                best = Some((v, d as u8));
            }
        }
        best.map(|(_, d)| d)
    }
}

impl crate::World {
    /// Can the robot's disc slide straight from `p` to `q` without touching a wall or obstacle?
    /// (One ray cast in the robot's configuration space.)
    pub fn segment_clear(&self, p: Vector, q: Vector) -> bool {
        let d = q - p;
        let len = d.length();
        len == 0.0 || !self.scene.robot_sweep_hits(p, d / len, len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::Rect;

    fn u_trap() -> Layout {
        // A U open to the south around (20, 20); the target sits inside the U's mouth side.
        let r = |a: Real, b: Real, c: Real, d: Real| Obstacle::Rect(Rect::new([a, c], [b, d]));
        Layout {
            obstacles: vec![
                r(14.0, 26.0, 25.0, 26.0),
                r(14.0, 15.0, 14.0, 26.0),
                r(25.0, 26.0, 14.0, 26.0),
            ],
            ..Layout::default()
        }
    }

    #[test]
    fn analytic_distances_match_the_scene() {
        let layout = crate::test_support::mixed_layout();
        let scene = crate::scene::Scene::new(&layout, true, 0.35, 0.35);
        let mut u = crate::test_support::uniform(3);
        for _ in 0..5_000 {
            let p = Vector::new(40.0 * u(), 40.0 * u());
            let [w, h] = layout.arena;
            let walls = p.x.min(p.y).min(w - p.x).min(h - p.y);
            let ours = layout
                .obstacles
                .iter()
                .map(|o| obstacle_distance(o, p))
                .fold(walls, Real::min);
            let theirs = scene.clearance(p);
            assert!((ours - theirs).abs() < 1e-9, "{p:?}: {ours} vs {theirs}");
        }
    }

    #[test]
    fn the_field_goes_round_a_wall() {
        let layout = u_trap();
        let grid = Grid::for_robot(&layout, true, 0.35);
        // Target inside the U, robot right above its closed top: the straight line is 4, the
        // path goes round an arm and in from the south.
        let target = Vector::new(20.0, 22.0);
        let f = DistanceField::new(&grid, target);
        let p = Vector::new(20.0, 28.0);
        let d = f.distance(&grid, p);
        // About 31 round the west arm: 6.8 to its top corner, 13.4 down, 10 back in.
        assert!(d > 30.0 && d < 34.0, "{d}");
        // In the open the field is the straight distance within the octile's 8.2%.
        let q = Vector::new(20.0, 16.0);
        let dq = f.distance(&grid, q);
        assert!((6.0..6.0 * 1.09).contains(&dq), "{dq}");
        // From above the U, the best first move is sideways (E or W), not south into the top.
        let d0 = f.best_direction(&grid, p, 1.0, 0xFF).unwrap();
        assert!(matches!(d0, 1 | 2 | 6 | 7), "{d0}");
        // Without obstacles the field is the straight distance within the grid's rounding.
        let open = Grid::for_robot(&layout, false, 0.35);
        let f = DistanceField::new(&open, target);
        let d = f.distance(&open, p);
        assert!((6.0..6.3).contains(&d), "{d}");
    }

    /// The field as a binary heap computed it before the bucket queue (SP8), tentative values of
    /// the cells left unsettled by an early stop included.
    fn binary_heap_field(grid: &Grid, target: Vector, near: Option<(Vector, usize)>) -> Vec<Real> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let mut window = near.map(|(p, reach)| {
            let pi = (p.x / CELL).floor().max(0.0) as usize;
            let pj = (p.y / CELL).floor().max(0.0) as usize;
            let (i0, i1) = (pi.saturating_sub(reach), (pi + reach).min(grid.nx - 1));
            let (j0, j1) = (pj.saturating_sub(reach), (pj + reach).min(grid.ny - 1));
            let left = (j0..=j1)
                .flat_map(|j| (i0..=i1).map(move |i| (i, j)))
                .filter(|&(i, j)| grid.is_free(i, j))
                .count();
            (i0, i1, j0, j1, left)
        });
        let mut dist = vec![Real::INFINITY; grid.free.len()];
        let mut heap = BinaryHeap::new();
        let ti = (target.x / CELL).floor() as i64;
        let tj = (target.y / CELL).floor() as i64;
        for j in (tj - 2).max(0)..=(tj + 2).min(grid.ny as i64 - 1) {
            for i in (ti - 2).max(0)..=(ti + 2).min(grid.nx as i64 - 1) {
                let (i, j) = (i as usize, j as usize);
                if grid.is_free(i, j) {
                    let k = j * grid.nx + i;
                    dist[k] = (grid.centre(i, j) - target).length();
                    heap.push(Reverse((dist[k].to_bits(), k)));
                }
            }
        }
        while let Some(Reverse((bits, k))) = heap.pop() {
            let d = Real::from_bits(bits);
            if d > dist[k] {
                continue;
            }
            if let Some((i0, i1, j0, j1, left)) = &mut window
                && (*i0..=*i1).contains(&(k % grid.nx))
                && (*j0..=*j1).contains(&(k / grid.nx))
            {
                *left -= 1;
                if *left == 0 {
                    break;
                }
            }
            for (off, len) in grid.offsets() {
                let n = k.wrapping_add_signed(off);
                let nd = d + len * CELL;
                if grid.free[n] && nd < dist[n] {
                    dist[n] = nd;
                    heap.push(Reverse((nd.to_bits(), n)));
                }
            }
        }
        dist
    }

    /// The bucket queue settles the same cells in the same order as the binary heap did: every
    /// cell's value, settled or not, is bit for bit the same, with and without an early stop,
    /// over generated layouts, the U-trap and the open arena, one field reused throughout.
    #[test]
    fn the_bucket_queue_field_is_the_binary_heap_field_bit_for_bit() {
        let generator = crate::generate::GeneratorConfig::default();
        let mut layouts = vec![
            u_trap(),
            Layout::default(),
            crate::test_support::mixed_layout(),
        ];
        layouts.extend((0..6).map(|seed| crate::generate::generate(&generator, seed).unwrap()));
        let mut u = crate::test_support::uniform(11);
        let mut field = DistanceField::default();
        for layout in &layouts {
            let grid = Grid::for_robot(layout, true, 0.35);
            let [w, h] = layout.arena;
            for q in 0..40 {
                let target = Vector::new(w * u(), h * u());
                let robot = Vector::new(w * u(), h * u());
                let near = (q % 4 != 0).then_some((robot, 1 + q % 7));
                field.compute_around(&grid, target, near);
                let reference = binary_heap_field(&grid, target, near);
                assert!(
                    field
                        .dist
                        .iter()
                        .zip(&reference)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "target {target:?}, near {near:?}"
                );
            }
        }
    }

    /// The cell-by-cell flood fill that `reachable_from`'s runs replace (W8).
    fn flood_fill(grid: &Grid, p: Vector) -> Vec<bool> {
        let mut reached = vec![false; grid.free.len()];
        let Some((i, j)) = grid.cell_of(p).filter(|&(i, j)| grid.is_free(i, j)) else {
            return reached;
        };
        let mut stack = vec![j * grid.nx + i];
        reached[j * grid.nx + i] = true;
        while let Some(k) = stack.pop() {
            for (off, _) in grid.offsets() {
                let n = k.wrapping_add_signed(off);
                if grid.free[n] && !reached[n] {
                    reached[n] = true;
                    stack.push(n);
                }
            }
        }
        reached
    }

    #[test]
    fn quick_cell_tests_give_the_exact_grid() {
        // Grid::new's per-row and quick tests (W8) against `obstacle_distance` at every cell,
        // for the generator's layouts (walls, discs, polygons) at the robot's and the object's
        // pads and odd ones.
        let cfg = crate::GeneratorConfig::default();
        let mut layouts: Vec<Layout> = (0..200)
            .map(|seed| crate::generate(&cfg, seed).unwrap())
            .collect();
        layouts.push(crate::test_support::mixed_layout());
        for (n, layout) in layouts.iter().enumerate() {
            for pad in [0.35, robot_pad(0.35), 0.1, 1.3, 2.0] {
                let grid = Grid::new(layout, true, pad);
                let [w, h] = layout.arena;
                for j in 1..grid.ny - 1 {
                    for i in 1..grid.nx - 1 {
                        let c = grid.centre(i, j);
                        let walls = c.x.min(c.y).min(w - c.x).min(h - c.y);
                        let exact = walls > pad
                            && layout
                                .obstacles
                                .iter()
                                .all(|o| obstacle_distance(o, c) > pad);
                        assert_eq!(
                            grid.is_free(i, j),
                            exact,
                            "layout {n}, pad {pad}, ({i}, {j})"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn runs_reach_what_a_flood_fill_reaches() {
        // Random grids of every density (corner contacts, pockets, single cells), and the
        // generator's layouts, from several starts each.
        let mut u = crate::test_support::uniform(11);
        for case in 0..300 {
            let (nx, ny) = (3 + (u() * 60.0) as usize, 3 + (u() * 60.0) as usize);
            let density = u();
            let mut grid = Grid {
                nx,
                ny,
                free: (0..nx * ny).map(|_| u() < density).collect(),
            };
            for i in 0..nx {
                grid.free[i] = false;
                grid.free[(ny - 1) * nx + i] = false;
            }
            for j in 0..ny {
                grid.free[j * nx] = false;
                grid.free[j * nx + nx - 1] = false;
            }
            for _ in 0..5 {
                let p = Vector::new(u() * nx as Real * CELL, u() * ny as Real * CELL);
                assert_eq!(grid.reachable_from(p), flood_fill(&grid, p), "case {case}");
            }
        }
        let cfg = crate::GeneratorConfig::default();
        for seed in 0..50 {
            let layout = crate::generate(&cfg, seed).unwrap();
            let grid = Grid::for_robot(&layout, true, 0.35);
            for p in [
                layout.start_point(),
                layout.goal_point(),
                Vector::new(3.0, 3.0),
            ] {
                assert_eq!(grid.reachable_from(p), flood_fill(&grid, p), "seed {seed}");
            }
        }
    }

    #[test]
    fn reachability_sees_a_closed_room() {
        let r = |a: Real, b: Real, c: Real, d: Real| Obstacle::Rect(Rect::new([a, c], [b, d]));
        let mut layout = Layout {
            obstacles: vec![r(20.0, 21.0, 0.0, 40.0)],
            ..Layout::default()
        };
        let grid = Grid::for_robot(&layout, true, 0.35);
        let reached = grid.reachable_from(Vector::new(10.0, 10.0));
        let (i, j) = grid.cell_of(Vector::new(30.0, 10.0)).unwrap();
        assert!(!reached[j * grid.nx + i], "the wall splits the arena");
        // A 2.5-wide doorway joins the rooms.
        layout.obstacles = vec![r(20.0, 21.0, 0.0, 20.0), r(20.0, 21.0, 22.5, 40.0)];
        let grid = Grid::for_robot(&layout, true, 0.35);
        let reached = grid.reachable_from(Vector::new(10.0, 10.0));
        assert!(reached[j * grid.nx + i], "through the doorway");
    }
}
