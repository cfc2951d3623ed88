//! Shared fixtures of sim2d's unit tests.

use crate::geometry::Real;
use crate::layout::{Layout, Obstacle};

/// The default layout with a disc and a triangle added, so that every kind of parry leaf is in
/// the scene.
pub(crate) fn mixed_layout() -> Layout {
    let mut layout = Layout::default();
    layout.obstacles.push(Obstacle::Disc {
        centre: [25.0, 36.0],
        radius: 1.5,
    });
    layout.obstacles.push(Obstacle::Polygon(vec![
        [14.0, 33.0],
        [19.0, 32.0],
        [17.0, 37.0],
    ]));
    layout
}

/// Uniform draws in [0, 1) from a xorshift64 stream seeded `x` (tests need reproducible
/// samples independent of the world's own RNG).
pub(crate) fn uniform(mut x: u64) -> impl FnMut() -> Real {
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as Real / (1u64 << 53) as Real
    }
}
