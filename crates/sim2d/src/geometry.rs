//! Plane geometry of the world (DESIGN B1): the scalar type, the 8 compass directions and the
//! sector of a bearing. Directions are clockwise from north: `0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW,
//! 6 W, 7 NW`; y grows north.

pub use parry2d_f64 as parry;

/// The scalar type of the world (`parry2d-f64`); switching to `parry2d` is a one-line change.
pub type Real = f64;
/// A point or vector of the plane (glam `DVec2`, parry's point type since 0.26).
pub type Vector = parry::math::Vector;

const H: Real = std::f64::consts::FRAC_1_SQRT_2;

/// Unit vectors u_d = (sin 45d deg, cos 45d deg), written exactly so that opposite directions
/// are exact negatives and perpendicular ones have a dot product of exactly 0.
pub const DIRECTIONS: [Vector; 8] = [
    Vector::new(0.0, 1.0),
    Vector::new(H, H),
    Vector::new(1.0, 0.0),
    Vector::new(H, -H),
    Vector::new(0.0, -1.0),
    Vector::new(-H, -H),
    Vector::new(-1.0, 0.0),
    Vector::new(-H, H),
];

/// Short names of the directions, for messages and plots.
pub const DIRECTION_NAMES: [&str; 8] = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"];

/// Unit vector of direction `d` (only the low 3 bits are used).
#[inline]
pub fn direction(d: u8) -> Vector {
    DIRECTIONS[(d & 7) as usize]
}

/// The opposite direction: d XOR 4 (B1), so `#` on the first direction bit pairs d with it.
#[inline]
pub fn opposite(d: u8) -> u8 {
    (d & 7) ^ 4
}

/// Angular distance of two directions in steps of 45 deg, in 0..=4.
#[inline]
pub fn turn_steps(a: u8, b: u8) -> u8 {
    let k = (a.wrapping_sub(b)) & 7;
    k.min(8 - k)
}

/// Bearing of `q` seen from `r` in degrees clockwise from north, in [0, 360) (B1):
/// phi = atan2(qx - rx, qy - ry). 0 if q = r.
#[inline]
pub fn bearing_deg(r: Vector, q: Vector) -> Real {
    let d = q - r;
    if d.x == 0.0 && d.y == 0.0 {
        return 0.0;
    }
    let phi = d.x.atan2(d.y).to_degrees();
    if phi < 0.0 { phi + 360.0 } else { phi }
}

/// Sector of `q` from `r`: floor((phi + 22.5) / 45) mod 8 (B1); 0 (N) if q = r.
#[inline]
pub fn sector(r: Vector, q: Vector) -> u8 {
    (((bearing_deg(r, q) + 22.5) / 45.0).floor() as i64).rem_euclid(8) as u8
}

/// The sector of a point at bearing `a` (radians clockwise from north, in [0, 2π)), read off
/// the angle without the `atan2` of [`sector`]; `None` within 1e-9 rad of a sector boundary,
/// where the rounding of the point's coordinates (about 1e-15 rad) could tip `sector` to the
/// neighbour. Otherwise equal to `sector(r, r + d·(sin a, cos a))` for any d > 0 (tested).
///
/// Speed: for e = a / (π/4) + 1/2 >= 0 it takes k = floor(e) by an integer conversion and
/// |e - round(e)| as e - k or 1 - (e - k), each difference exact (Sterbenz), so the same values
/// as `floor` and `round` without their library calls (x86-64's baseline has no `roundsd`).
#[inline]
pub fn sector_of_bearing(a: Real) -> Option<u8> {
    let eighths = a / std::f64::consts::FRAC_PI_4 + 0.5;
    if !(0.0..4.0e15).contains(&eighths) {
        return sector_of_bearing_by_rounding(eighths);
    }
    let k = eighths as i64;
    let frac = eighths - k as Real;
    let off = if frac < 0.5 { frac } else { 1.0 - frac };
    (off >= 1e-9).then_some((k % 8) as u8)
}

/// [`sector_of_bearing`] from e = a / (π/4) + 1/2 by `floor` and `round`, for any e.
#[inline]
fn sector_of_bearing_by_rounding(eighths: Real) -> Option<u8> {
    ((eighths - eighths.round()).abs() >= 1e-9)
        .then(|| (eighths.floor() as i64).rem_euclid(8) as u8)
}

/// Serde for [`Vector`] as an `[x, y]` pair (glam's own serde feature is not enabled).
pub(crate) mod vector_serde {
    use super::{Real, Vector};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &Vector, s: S) -> Result<S::Ok, S::Error> {
        [v.x, v.y].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector, D::Error> {
        let [x, y] = <[Real; 2]>::deserialize(d)?;
        Ok(Vector::new(x, y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sector_of_bearing_is_the_sector_of_the_point_at_that_bearing() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(5);
        let mut undecided = 0;
        // Uniform bearings, and bearings within 1e-6 rad of a boundary (both sides).
        for i in 0..1_000_000 {
            let a = if i % 2 == 0 {
                std::f64::consts::TAU * rng.random::<Real>()
            } else {
                let k = rng.random_range(0..8) as Real + 0.5;
                (k + (rng.random::<Real>() - 0.5) * 1e-6) * std::f64::consts::FRAC_PI_4
            };
            let r = Vector::new(40.0 * rng.random::<Real>(), 40.0 * rng.random::<Real>());
            let d = 3.0 + 12.0 * rng.random::<Real>();
            let q = r + d * Vector::new(a.sin(), a.cos());
            match sector_of_bearing(a) {
                Some(s) => assert_eq!(s, sector(r, q), "a = {a}"),
                None => undecided += 1,
            }
        }
        // Only the near-boundary draws come within 1e-9 rad: about 1e-3 of them.
        assert!((100..2_000).contains(&undecided), "{undecided}");
    }

    /// The integer path of `sector_of_bearing` agrees with `floor` and `round`, on uniform
    /// bearings, on values next to every half and whole eighth, and on negative bearings.
    #[test]
    fn sector_of_bearing_agrees_with_rounding() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(9);
        let e = |a: Real| a / std::f64::consts::FRAC_PI_4 + 0.5;
        let check = |a: Real| {
            assert_eq!(
                sector_of_bearing(a),
                sector_of_bearing_by_rounding(e(a)),
                "a = {a}"
            )
        };
        for _ in 0..1_000_000 {
            check(std::f64::consts::TAU * rng.random::<Real>());
        }
        for k in 0..=32 {
            let a0 = (k as Real * 0.5 - 0.5) * std::f64::consts::FRAC_PI_4;
            let mut a = a0;
            for _ in 0..200 {
                check(a);
                a = a.next_up();
            }
            let mut a = a0;
            for _ in 0..200 {
                check(a);
                a = a.next_down();
            }
            for off in [1e-9, -1e-9, 7.853e-10, -7.853e-10, 7.854e-10, -7.854e-10] {
                check(a0 + off);
            }
        }
        for a in [-1.0, -0.3, -1e-12, -7.0, Real::NAN, Real::INFINITY] {
            check(a);
        }
    }

    fn at_bearing(deg: Real, dist: Real) -> Vector {
        let a = deg.to_radians();
        Vector::new(dist * a.sin(), dist * a.cos())
    }

    #[test]
    fn directions_are_unit_and_clockwise_from_north() {
        for (d, u) in DIRECTIONS.iter().enumerate() {
            assert!((u.length() - 1.0).abs() < 1e-15, "direction {d}");
            let b = bearing_deg(Vector::ZERO, *u);
            assert!(
                (b - 45.0 * d as Real).abs() < 1e-9,
                "direction {d} bearing {b}"
            );
            assert_eq!(sector(Vector::ZERO, *u), d as u8);
        }
    }

    #[test]
    fn opposite_is_xor_4_and_antiparallel() {
        for d in 0..8u8 {
            assert_eq!(opposite(d), d ^ 4);
            assert_eq!(direction(opposite(d)), -direction(d));
            assert_eq!(turn_steps(d, opposite(d)), 4);
        }
        assert_eq!(opposite(0), 4);
        assert_eq!(opposite(3), 7);
    }

    #[test]
    fn sectors_of_bearings() {
        let r = Vector::new(10.0, 10.0);
        assert_eq!(sector(r, r + Vector::new(3.0, 1.0)), 2, "(+3,+1) is E");
        assert_eq!(sector(r, r + Vector::new(-3.0, -3.1)), 5, "SW");
        assert_eq!(sector(r, r + at_bearing(22.4, 5.0)), 0);
        assert_eq!(sector(r, r + at_bearing(22.6, 5.0)), 1);
        assert_eq!(sector(r, r + at_bearing(337.6, 5.0)), 0, "wraps to N");
        assert_eq!(sector(r, r + at_bearing(337.4, 5.0)), 7);
        assert_eq!(sector(r, r), 0, "q = r gives N");
    }

    #[test]
    fn turn_steps_wraps() {
        assert_eq!(turn_steps(0, 7), 1);
        assert_eq!(turn_steps(7, 1), 2);
        assert_eq!(turn_steps(2, 2), 0);
    }
}
