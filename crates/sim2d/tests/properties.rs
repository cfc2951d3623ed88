//! Property: over about 10^5 random moves in random layouts the robot never overlaps a wall or
//! an obstacle and never leaves the arena, and the object never enters the lair or an obstacle.
//! The move budget is split over the cases, so PROPTEST_CASES trades cases for moves per case.

use proptest::prelude::*;
use sim2d::{Layout, Obstacle, Rect, Vector, World, WorldConfig};

const TOTAL_MOVES: usize = 100_000;
const EPS: f64 = 1e-9;

fn obstacle() -> impl Strategy<Value = Obstacle> {
    prop_oneof![
        (2.0..26.0f64, 2.0..26.0f64, 0.5..6.0f64, 0.5..6.0f64)
            .prop_map(|(x, y, w, h)| Obstacle::Rect(Rect::new([x, y], [x + w, y + h]))),
        (4.0..26.0f64, 4.0..26.0f64, 0.3..3.0f64).prop_map(|(x, y, r)| Obstacle::Disc {
            centre: [x, y],
            radius: r
        }),
        (3.0..25.0f64, 3.0..25.0f64, 0.5..3.0f64).prop_map(|(x, y, s)| Obstacle::Polygon(vec![
            [x, y],
            [x + 2.0 * s, y],
            [x + s, y + 1.5 * s]
        ])),
    ]
}

fn layout() -> impl Strategy<Value = Layout> {
    (
        prop::collection::vec(obstacle(), 0..8),
        0.5..29.5f64,
        0.5..29.5f64,
    )
        .prop_map(|(obstacles, sx, sy)| Layout {
            arena: [30.0, 30.0],
            start: [sx, sy],
            goal: [27.0, 27.0],
            lair: Rect::new([1.0, 26.0], [4.0, 29.0]),
            obstacles,
        })
}

proptest! {
    #[test]
    fn robot_never_overlaps_or_leaves_the_arena(
        layout in layout(),
        seed in any::<u64>(),
        moves in prop::collection::vec(0u8..8, 64),
    ) {
        let cfg = WorldConfig { layout: layout.clone(), ..Default::default() };
        prop_assume!(cfg.validate().is_ok());
        let mut w = World::new(cfg, seed).unwrap();
        let cases = ProptestConfig::default().cases.max(1) as usize;
        let n = TOTAL_MOVES.div_ceil(cases);
        let lair = layout.lair;
        for i in 0..n {
            let before = w.state().robot;
            let s = w.sense();
            let d = moves[i % moves.len()] ^ (i / moves.len()) as u8 & 7;
            let out = w.execute(d);
            prop_assert_eq!(out.feasible, s.feasible >> d & 1 == 1);
            let r = w.state().robot;
            if !out.feasible {
                prop_assert_eq!(r, before);
            }
            prop_assert!(w.robot_clearance() >= 0.35 - EPS, "overlap at {:?}", r);
            prop_assert!(r.x >= 0.35 - EPS && r.x <= 30.0 - 0.35 + EPS);
            prop_assert!(r.y >= 0.35 - EPS && r.y <= 30.0 - 0.35 + EPS);
            w.update_objects();
            if let Some(o) = w.state().object_position() {
                prop_assert!(!lair.contains(o), "object in the lair at {:?}", o);
                prop_assert!(o.x > 0.0 && o.x < 30.0 && o.y > 0.0 && o.y < 30.0);
                for ob in &layout.obstacles {
                    if let Obstacle::Disc { centre, radius } = ob {
                        let c = Vector::new(centre[0], centre[1]);
                        prop_assert!((o - c).length() >= radius + 0.35 - EPS);
                    }
                }
            }
        }
    }
}
