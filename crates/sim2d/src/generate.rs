//! Seeded layout generation (docs/DECISIONS.md W1): arena size, rectangles, discs and convex
//! polygons, walls across the arena with doorways (a doubled wall makes a corridor), start,
//! goal and lair, drawn from [`GeneratorConfig`]'s ranges; the result is a plain [`Layout`],
//! written and read as the same TOML as a hand-made one.
//!
//! Every layout returned is solvable for the robot's disc ([`solvable`]): on the occupancy grid
//! of [`crate::navigation`], start, goal and lair lie in one component, and every spot the
//! object can (re)spawn at is within a cell of it. A draw that fails is redrawn from the same
//! stream, so a seed always gives the same layout.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::geometry::{Real, Vector};
use crate::layout::{Layout, Obstacle, Rect};
use crate::navigation::{CELL, Grid};

/// The ranges a generated layout is drawn from (each `[lo, hi]`, inclusive; counts are
/// integers). TOML / JSON: any subset of the fields; an unknown key is an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GeneratorConfig {
    /// Arena width and height ranges.
    pub width: [Real; 2],
    pub height: [Real; 2],
    /// How many rectangles, discs and convex polygons.
    pub rects: [u32; 2],
    pub discs: [u32; 2],
    pub polygons: [u32; 2],
    /// Extent of an obstacle (a rectangle's sides, a disc's or polygon's diameter).
    pub obstacle_size: [Real; 2],
    /// Walls across the whole arena (all along one axis), each with doorways.
    pub walls: [u32; 2],
    /// Doorways per wall and their width.
    pub doorways: [u32; 2],
    pub doorway_width: [Real; 2],
    pub wall_thickness: Real,
    /// Probability that a wall is doubled into a corridor (its twin's doorway at the other end).
    pub p_corridor: Real,
    pub corridor_width: [Real; 2],
    /// Side of the square lair.
    pub lair_size: Real,
    /// Least straight distance from start to goal and from goal to the lair's centre.
    pub min_goal_distance: Real,
    /// The bodies the layout must be solvable for.
    pub robot_radius: Real,
    pub object_radius: Real,
    /// Draws tried before giving up.
    pub attempts: u32,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig {
            width: [30.0, 50.0],
            height: [30.0, 50.0],
            rects: [2, 6],
            discs: [0, 3],
            polygons: [0, 3],
            obstacle_size: [2.0, 7.0],
            walls: [0, 1],
            doorways: [1, 2],
            doorway_width: [2.5, 4.0],
            wall_thickness: 1.0,
            p_corridor: 0.3,
            corridor_width: [3.0, 4.0],
            lair_size: 3.0,
            min_goal_distance: 10.0,
            robot_radius: 0.35,
            object_radius: 0.35,
            attempts: 1_000,
        }
    }
}

fn range_ok(field: &str, r: [Real; 2], lo: Real) -> Result<(), Error> {
    if r[0].is_finite() && r[1].is_finite() && lo <= r[0] && r[0] <= r[1] {
        Ok(())
    } else {
        Err(Error::config(
            field,
            format!("[{}, {}]", r[0], r[1]),
            &format!("a range [lo, hi] with {lo} <= lo <= hi"),
        ))
    }
}

fn count_ok(field: &str, r: [u32; 2]) -> Result<(), Error> {
    if r[0] <= r[1] && r[1] <= 64 {
        Ok(())
    } else {
        Err(Error::config(
            field,
            format!("[{}, {}]", r[0], r[1]),
            "a range [lo, hi] with lo <= hi <= 64",
        ))
    }
}

impl GeneratorConfig {
    pub fn validate(&self) -> Result<(), Error> {
        range_ok("width", self.width, 10.0)?;
        range_ok("height", self.height, 10.0)?;
        count_ok("rects", self.rects)?;
        count_ok("discs", self.discs)?;
        count_ok("polygons", self.polygons)?;
        count_ok("walls", self.walls)?;
        if self.walls[1] > 3 {
            return Err(Error::config("walls", self.walls[1], "at most 3 walls"));
        }
        count_ok("doorways", self.doorways)?;
        if self.walls[1] > 0 && self.doorways[0] == 0 {
            return Err(Error::config(
                "doorways",
                self.doorways[0],
                "at least 1 doorway per wall (a wall without one closes a room)",
            ));
        }
        range_ok("obstacle_size", self.obstacle_size, 0.1)?;
        let pad = crate::navigation::robot_pad(self.robot_radius);
        range_ok("doorway_width", self.doorway_width, 2.0 * pad + CELL)?;
        range_ok("corridor_width", self.corridor_width, 2.0 * pad + CELL)?;
        for (field, v) in [
            ("wall_thickness", self.wall_thickness),
            ("lair_size", self.lair_size),
            ("robot_radius", self.robot_radius),
            ("object_radius", self.object_radius),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::config(field, v, "a finite number > 0"));
            }
        }
        if !(self.min_goal_distance.is_finite() && self.min_goal_distance >= 0.0) {
            return Err(Error::config(
                "min_goal_distance",
                self.min_goal_distance,
                "a finite number >= 0",
            ));
        }
        if !(0.0..=1.0).contains(&self.p_corridor) {
            return Err(Error::config(
                "p_corridor",
                self.p_corridor,
                "a probability in [0, 1]",
            ));
        }
        if self.attempts == 0 {
            return Err(Error::config("attempts", 0, "at least 1"));
        }
        Ok(())
    }
}

/// Round to a multiple of 1/8, so the TOML stays readable (and exact).
fn snap(v: Real) -> Real {
    (v * 8.0).round() / 8.0
}

struct Draw<'a> {
    cfg: &'a GeneratorConfig,
    rng: Xoshiro256PlusPlus,
}

impl Draw<'_> {
    fn uniform(&mut self, [lo, hi]: [Real; 2]) -> Real {
        lo + (hi - lo) * self.rng.random::<Real>()
    }

    fn count(&mut self, [lo, hi]: [u32; 2]) -> u32 {
        self.rng.random_range(lo..=hi)
    }

    /// One candidate layout (not yet checked) and its robot grid.
    fn layout(&mut self) -> Option<(Layout, Grid)> {
        let cfg = self.cfg;
        let w = snap(self.uniform(cfg.width));
        let h = snap(self.uniform(cfg.height));
        let mut obstacles = Vec::new();
        // Boxes the other obstacles keep out of: the doorways' approaches.
        let mut keep_clear: Vec<Rect> = Vec::new();
        self.walls(w, h, &mut obstacles, &mut keep_clear);
        let inside = |lo: [Real; 2], hi: [Real; 2]| {
            lo[0] > 0.5 && lo[1] > 0.5 && hi[0] < w - 0.5 && hi[1] < h - 0.5
        };
        let clear = |lo: [Real; 2], hi: [Real; 2], keep: &[Rect]| {
            keep.iter().all(|k| {
                hi[0] < k.min[0] || lo[0] > k.max[0] || hi[1] < k.min[1] || lo[1] > k.max[1]
            })
        };
        let (nr, nd, np) = (
            self.count(cfg.rects),
            self.count(cfg.discs),
            self.count(cfg.polygons),
        );
        for _ in 0..nr {
            let (sx, sy) = (
                self.uniform(cfg.obstacle_size),
                self.uniform(cfg.obstacle_size),
            );
            let x = snap(self.uniform([0.5, (w - sx - 0.5).max(0.5)]));
            let y = snap(self.uniform([0.5, (h - sy - 0.5).max(0.5)]));
            let (lo, hi) = ([x, y], [snap(x + sx), snap(y + sy)]);
            if inside(lo, hi) && hi[0] > lo[0] && hi[1] > lo[1] && clear(lo, hi, &keep_clear) {
                obstacles.push(Obstacle::Rect(Rect::new(lo, hi)));
            }
        }
        for _ in 0..nd {
            let r = snap(0.5 * self.uniform(cfg.obstacle_size)).max(0.25);
            let cx = snap(self.uniform([r + 0.5, w - r - 0.5]));
            let cy = snap(self.uniform([r + 0.5, h - r - 0.5]));
            let (lo, hi) = ([cx - r, cy - r], [cx + r, cy + r]);
            if inside(lo, hi) && clear(lo, hi, &keep_clear) {
                obstacles.push(Obstacle::Disc {
                    centre: [cx, cy],
                    radius: r,
                });
            }
        }
        for _ in 0..np {
            let r = 0.5 * self.uniform(cfg.obstacle_size);
            let cx = self.uniform([r + 0.5, w - r - 0.5]);
            let cy = self.uniform([r + 0.5, h - r - 0.5]);
            let k = self.rng.random_range(3..=6usize);
            // Vertices on a circle in angle order (convex by construction), each in its own
            // arc of 2π/k so no two coincide after snapping.
            let arc = std::f64::consts::TAU / k as Real;
            let v: Vec<[Real; 2]> = (0..k)
                .map(|i| {
                    let a = arc * (i as Real + 0.2 + 0.6 * self.rng.random::<Real>());
                    [snap(cx + r * a.sin()), snap(cy + r * a.cos())]
                })
                .collect();
            let o = Obstacle::Polygon(v);
            let (lo, hi) = bounds_of(&o);
            if inside(lo, hi) && clear(lo, hi, &keep_clear) {
                obstacles.push(o);
            }
        }
        // Start, goal and lair at free cells of the robot's grid.
        let grid = Grid::for_robot(
            &Layout {
                arena: [w, h],
                obstacles: obstacles.clone(),
                ..Layout::default()
            },
            true,
            cfg.robot_radius,
        );
        let start = self.free_point(&grid, w, h, |_| true)?;
        let goal = self.free_point(&grid, w, h, |p| {
            (p - start).length() >= cfg.min_goal_distance
        })?;
        let half = 0.5 * cfg.lair_size;
        let lair_centre = self.free_point(&grid, w, h, |p| {
            (p - goal).length() >= cfg.min_goal_distance.min(0.5 * w.min(h))
                && (p - start).length() >= 2.0 * half
                && p.x - half > 0.0
                && p.y - half > 0.0
                && p.x + half < w
                && p.y + half < h
        })?;
        let lair = Rect::new(
            [lair_centre.x - half, lair_centre.y - half],
            [lair_centre.x + half, lair_centre.y + half],
        );
        // The lair stays clear of obstacles, so its centre is a place to hide.
        if obstacles.iter().any(|o| {
            let (lo, hi) = bounds_of(o);
            !(hi[0] < lair.min[0]
                || lo[0] > lair.max[0]
                || hi[1] < lair.min[1]
                || lo[1] > lair.max[1])
        }) {
            return None;
        }
        let layout = Layout {
            arena: [w, h],
            start: [start.x, start.y],
            goal: [goal.x, goal.y],
            lair,
            obstacles,
        };
        Some((layout, grid))
    }

    /// Walls across the arena, all along one axis, each with doorways; a doubled wall makes a
    /// corridor whose twin has its doorway at the other end.
    fn walls(&mut self, w: Real, h: Real, out: &mut Vec<Obstacle>, keep: &mut Vec<Rect>) {
        let cfg = self.cfg;
        let n = self.count(cfg.walls);
        if n == 0 {
            return;
        }
        let vertical = self.rng.random_bool(0.5);
        // Along: the wall's length axis; across: where it stands.
        let (along, across) = if vertical { (h, w) } else { (w, h) };
        let t = cfg.wall_thickness;
        let mut stands: Vec<(Real, Real)> = Vec::new();
        for k in 0..n {
            // Spread the walls over the arena: wall k in the k-th of n equal bands.
            let band = across / n as Real;
            let lo = band * k as Real + 0.25 * band;
            let hi = band * (k + 1) as Real - 0.25 * band - t;
            let at = snap(self.uniform([lo, hi.max(lo)]));
            let corridor = self.rng.random_bool(cfg.p_corridor);
            let doors = self.count(cfg.doorways).max(1);
            let mut openings: Vec<(Real, Real)> = (0..doors)
                .map(|i| {
                    let dw = self.uniform(cfg.doorway_width);
                    let seg = along / doors as Real;
                    let s = snap(
                        self.uniform([seg * i as Real + 0.5, seg * (i + 1) as Real - dw - 0.5]),
                    );
                    (s, snap(s + dw))
                })
                .collect();
            openings.sort_by(|a, b| a.0.total_cmp(&b.0));
            stands.push((at, at + t));
            self.wall(vertical, at, t, along, &openings, out, keep);
            if corridor {
                let cw = self.uniform(cfg.corridor_width);
                let at2 = snap(at + t + cw);
                if at2 + t < across - 1.0 {
                    // The twin's one doorway at the end away from the first wall's first one.
                    let dw = self.uniform(cfg.doorway_width);
                    let first = openings[0].0;
                    let s = if first < 0.5 * along {
                        snap(along - dw - 1.0)
                    } else {
                        1.0
                    };
                    self.wall(vertical, at2, t, along, &[(s, snap(s + dw))], out, keep);
                }
            }
        }
    }

    /// One wall at `at..at + t` across the arena, open at `openings` (sorted, along its length).
    #[allow(clippy::too_many_arguments)]
    fn wall(
        &mut self,
        vertical: bool,
        at: Real,
        t: Real,
        along: Real,
        openings: &[(Real, Real)],
        out: &mut Vec<Obstacle>,
        keep: &mut Vec<Rect>,
    ) {
        let rect = |a0: Real, a1: Real, b0: Real, b1: Real| {
            if vertical {
                Rect::new([a0, b0], [a1, b1])
            } else {
                Rect::new([b0, a0], [b1, a1])
            }
        };
        let mut from = 0.0;
        for &(s, e) in openings {
            if s - from > 0.25 {
                out.push(Obstacle::Rect(rect(at, at + t, from, s)));
            }
            keep.push(rect(at - 2.5, at + t + 2.5, s - 0.5, e + 0.5));
            from = e;
        }
        if along - from > 0.25 {
            out.push(Obstacle::Rect(rect(at, at + t, from, along)));
        }
    }

    /// A random free cell centre of `grid` satisfying `ok` (up to 200 draws).
    fn free_point(
        &mut self,
        grid: &Grid,
        w: Real,
        h: Real,
        ok: impl Fn(Vector) -> bool,
    ) -> Option<Vector> {
        for _ in 0..200 {
            let p = Vector::new(self.uniform([0.0, w]), self.uniform([0.0, h]));
            let (i, j) = grid.cell_of(p)?;
            let c = grid.centre(i, j);
            if grid.is_free(i, j) && ok(c) {
                return Some(c);
            }
        }
        None
    }
}

fn bounds_of(o: &Obstacle) -> ([Real; 2], [Real; 2]) {
    let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
    let mut add = |p: [Real; 2]| {
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0]), hi[1].max(p[1])];
    };
    match o {
        Obstacle::Rect(r) => {
            add(r.min);
            add(r.max);
        }
        Obstacle::Disc { centre, radius } => {
            add([centre[0] - radius, centre[1] - radius]);
            add([centre[0] + radius, centre[1] + radius]);
        }
        Obstacle::Polygon(v) => v.iter().copied().for_each(add),
    }
    (lo, hi)
}

/// Is `layout` solvable for a robot of radius `robot_radius` and an object of radius
/// `object_radius`: on the robot's occupancy grid, the goal's and the lair centre's cells are
/// reachable from the start's, and every cell where the object fits (its centre farther than
/// `object_radius` from walls, obstacles and the lair) has a reachable cell among its 8
/// neighbours or itself, so the robot can come within catching distance.
pub fn solvable(layout: &Layout, robot_radius: Real, object_radius: Real) -> bool {
    solvable_on(
        layout,
        &Grid::for_robot(layout, true, robot_radius),
        object_radius,
    )
}

/// [`solvable`] on the layout's robot grid, already built.
fn solvable_on(layout: &Layout, grid: &Grid, object_radius: Real) -> bool {
    let reached = grid.reachable_from(layout.start_point());
    let at = |p: Vector| {
        grid.cell_of(p)
            .is_some_and(|(i, j)| reached[j * grid.nx + i])
    };
    if !at(layout.goal_point()) || !at(layout.lair.centre()) {
        return false;
    }
    let mut object = Grid::new(layout, true, object_radius);
    object.block(&Obstacle::Rect(layout.lair), object_radius);
    // The reached cells grown by one cell (rows, then columns) must cover every object cell.
    // Written as whole-slice passes (no per-cell bounds branches), so they vectorise (W8).
    let nx = grid.nx;
    if nx == 0 {
        return true;
    }
    let mut rows = reached.clone();
    for (grown, row) in rows.chunks_exact_mut(nx).zip(reached.chunks_exact(nx)) {
        for (g, r) in grown[1..].iter_mut().zip(row) {
            *g |= *r;
        }
        for (g, r) in grown.iter_mut().zip(&row[1..]) {
            *g |= *r;
        }
    }
    let outside = vec![false; nx];
    let row = |j: Option<usize>| {
        j.and_then(|j| rows.get(j * nx..(j + 1) * nx))
            .unwrap_or(&outside)
    };
    (0..grid.ny).all(|j| {
        let (below, here, above) = (row(j.checked_sub(1)), row(Some(j)), row(Some(j + 1)));
        let object = &object.free[j * nx..(j + 1) * nx];
        object
            .iter()
            .zip(here)
            .zip(below)
            .zip(above)
            .fold(true, |ok, (((&o, &h), &b), &a)| ok & (!o | h | b | a))
    })
}

/// The layout of `seed`: draws from `config`'s ranges until one is valid and [`solvable`]
/// (deterministic in the seed); an error names the config field or says no draw succeeded.
pub fn generate(config: &GeneratorConfig, seed: u64) -> Result<Layout, Error> {
    generate_counting(config, seed).map(|(layout, _)| layout)
}

/// [`generate`], also returning how many draws it took (1 = the first was solvable).
pub fn generate_counting(config: &GeneratorConfig, seed: u64) -> Result<(Layout, u32), Error> {
    config.validate()?;
    let mut draw = Draw {
        cfg: config,
        rng: Xoshiro256PlusPlus::seed_from_u64(seed),
    };
    for k in 1..=config.attempts {
        let Some((layout, grid)) = draw.layout() else {
            continue;
        };
        if solvable_on(&layout, &grid, config.object_radius)
            && layout
                .validate(config.robot_radius, config.object_radius)
                .is_ok()
        {
            return Ok((layout, k));
        }
    }
    Err(Error::Unsatisfiable {
        what: "a generated layout",
        message: format!(
            "no solvable layout in {} draws from seed {seed}; widen the ranges (fewer or smaller \
             obstacles, wider doorways)",
            config.attempts
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thousand_seeds_give_solvable_layouts_that_round_trip() {
        let cfg = GeneratorConfig::default();
        let (mut walls, mut discs, mut polygons) = (0, 0, 0);
        let mut all = 0u64;
        for seed in 0..1_000 {
            let l = generate(&cfg, seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            all = all.rotate_left(7) ^ fingerprint(&l);
            assert!(solvable(&l, 0.35, 0.35), "seed {seed}");
            let back = Layout::from_toml_str(&l.to_toml_string()).unwrap();
            assert_eq!(back, l, "seed {seed}");
            // A wall piece: a rectangle as thick as `wall_thickness` (obstacles are >= 2).
            walls += usize::from(l.obstacles.iter().any(|o| match o {
                Obstacle::Rect(r) => r.max[0] - r.min[0] == 1.0 || r.max[1] - r.min[1] == 1.0,
                _ => false,
            }));
            discs += l.obstacles.iter().filter(|o| o.kind() == "disc").count();
            polygons += l.obstacles.iter().filter(|o| o.kind() == "polygon").count();
        }
        // The mix is there: long walls in many layouts, discs and polygons.
        assert!(
            walls > 200 && discs > 300 && polygons > 300,
            "{walls} {discs} {polygons}"
        );
        // The 1,000 layouts are those of before generation was made faster (W8).
        assert_eq!(all, 0x3ac0f274c927eb76, "{all:#x}");
    }

    /// FNV-1a of a layout's TOML: a fingerprint that changes with any coordinate.
    fn fingerprint(layout: &Layout) -> u64 {
        layout
            .to_toml_string()
            .bytes()
            .fold(0xcbf2_9ce4_8422_2325, |h, b| {
                (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
            })
    }

    #[test]
    fn seeds_keep_their_layouts() {
        // Fingerprints of seeds 0..20 under the default ranges, taken before generation was
        // made faster (docs/DECISIONS.md W8): a speed-up must not change a seed's layout.
        const PINNED: [u64; 20] = [
            0x81c362233d928a8b,
            0x66a4083d413ac7ef,
            0x9cd56d23b385789f,
            0xa5ea968375d65695,
            0x0ad19d433eec5b94,
            0xf88d7a52336c1891,
            0x7e0aa35642022725,
            0x84ea4bfe05669709,
            0x90f5ca863c0d6f9a,
            0x62f4c8628e0fce97,
            0x1e50dea4cd2d9f71,
            0x77c9f30d46179866,
            0xc7ff43ca50320f77,
            0x67bafa544b01fc6b,
            0x47b97d9db4cd999a,
            0xdbd5de0ae0031b08,
            0x86a0b4f7b83b2b34,
            0xb88166121ccb0396,
            0xc9bf7b7688a0ef73,
            0xc5f430549b2958c3,
        ];
        let cfg = GeneratorConfig::default();
        let got: Vec<u64> = (0..20)
            .map(|s| fingerprint(&generate(&cfg, s).unwrap()))
            .collect();
        assert_eq!(got, PINNED, "{got:#x?}");
    }

    #[test]
    fn the_same_seed_gives_the_same_layout() {
        let cfg = GeneratorConfig::default();
        assert_eq!(generate(&cfg, 42).unwrap(), generate(&cfg, 42).unwrap());
        assert_ne!(generate(&cfg, 42).unwrap(), generate(&cfg, 43).unwrap());
    }

    #[test]
    fn unsolvable_layouts_are_refused() {
        let r = |a: Real, b: Real, c: Real, d: Real| Obstacle::Rect(Rect::new([a, c], [b, d]));
        // The default layout is solvable; a wall across it without a doorway is not.
        assert!(solvable(&Layout::default(), 0.35, 0.35));
        let mut l = Layout::default();
        l.obstacles.push(r(0.0, 40.0, 20.0, 21.0));
        assert!(!solvable(&l, 0.35, 0.35));
        // A closed box somewhere the object could spawn in is unsolvable too.
        let mut l = Layout::default();
        l.obstacles.extend([
            r(2.0, 8.0, 24.0, 25.0),
            r(2.0, 8.0, 30.0, 31.0),
            r(2.0, 3.0, 24.0, 31.0),
            r(7.0, 8.0, 24.0, 31.0),
        ]);
        assert!(!solvable(&l, 0.35, 0.35));
    }

    #[test]
    fn bad_generator_configs_name_the_field() {
        let e = generate(
            &GeneratorConfig {
                doorway_width: [1.0, 2.0],
                ..Default::default()
            },
            1,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("'doorway_width'"), "{e}");
        let e: Result<GeneratorConfig, _> = toml::from_str("rectangles = [1, 2]");
        assert!(e.unwrap_err().to_string().contains("unknown field"));
        let e = generate(
            &GeneratorConfig {
                // No goal 100 from the start fits in a 50 x 50 arena.
                min_goal_distance: 100.0,
                attempts: 20,
                ..Default::default()
            },
            1,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("no solvable layout in 20 draws"), "{e}");
    }
}
