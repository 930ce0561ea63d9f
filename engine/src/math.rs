//! The math aliases every layer uses (f32, as the clouds are), in one place.

/// A point.
pub type Point3 = nalgebra::Point3<f32>;
/// A direction or displacement.
pub type Vector3 = nalgebra::Vector3<f32>;
/// A unit-length direction.
pub type UnitVector3 = nalgebra::Unit<Vector3>;
/// A rigid transform, named `<to>_from_<from>` in values.
pub type Isometry3 = nalgebra::Isometry3<f32>;
/// A rotation.
pub type UnitQuaternion = nalgebra::UnitQuaternion<f32>;
/// A point on the support plane (support-frame x, y).
pub type Point2 = nalgebra::Point2<f32>;
/// A 2D direction.
pub type Vector2 = nalgebra::Vector2<f32>;
/// A 3x3 matrix (covariances, rotations).
pub type Matrix3 = nalgebra::Matrix3<f32>;

/// `x.floor() as i32`, the same for every `x` (NaN and out of range included), without the
/// libm call that `f32::floor` is on the baseline x86-64 target (no SSE4.1 rounding).
pub fn floor_i32(x: f32) -> i32 {
    let t = x as i32;
    if (t as f32) > x { t.saturating_sub(1) } else { t }
}

/// `(x as usize).min(last)`, the same for every `x` (NaN and out of range included) when
/// `last` is below `u32::MAX`, through a conversion to `u32`: a float's conversion to
/// `usize` takes a branch on x86-64, to `u32` none. For a grid cell or a pixel index.
pub fn index_at_most(x: f32, last: usize) -> usize {
    (x as u32 as usize).min(last)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `check` on every `step`-th bit pattern (both signs, subnormals, NaNs, infinities,
    /// huge values), then on each of `special`.
    fn every_kind_of_float(step: usize, special: &[f32], check: impl Fn(f32)) {
        for bits in (0..=u32::MAX).step_by(step) {
            check(f32::from_bits(bits));
        }
        for &x in special {
            check(x);
        }
    }

    #[test]
    fn issue_19_index_at_most_is_the_usize_conversion_clamped_for_every_kind_of_float() {
        let magnitudes = [
            0.0,
            0.999,
            639.5,
            4294967040.0,
            4294967296.0,
            1e19,
            f32::MAX,
            f32::INFINITY,
        ];
        let special: Vec<f32> = magnitudes
            .iter()
            .flat_map(|&x| [x, -x])
            .chain([f32::NAN])
            .collect();
        for last in [0, 1, 639, 4095, u32::MAX as usize - 1] {
            every_kind_of_float(4093, &special, |x| {
                assert_eq!(index_at_most(x, last), (x as usize).min(last), "{x:e} {last}");
            });
        }
    }

    #[test]
    fn issue_19_floor_i32_is_floor_as_i32_for_every_kind_of_float() {
        let special = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2147483520.0,
            2147483648.0,
            -2147483648.0,
            -2147483904.0,
            8388607.5,
            -8388607.5,
            16777217.0,
            f32::MIN,
            f32::MAX,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        // Every 251st bit pattern, then the values where a floor or a cast turns.
        every_kind_of_float(251, &special, |x| {
            assert_eq!(floor_i32(x), x.floor() as i32, "{x:e} ({:#x})", x.to_bits());
        });
    }
}
