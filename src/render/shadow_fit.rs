//! Where each light's shadow map looks: the view-projection of every shadow slice, fitted to the
//! shadow casters' world bounds (not to the camera), so the maps stay valid while the camera moves
//! and are redrawn only when the lights or the objects change.
//!
//! - directional: an orthographic box around the casters, seen along the light;
//! - spot: a perspective frustum down the spot's axis, as wide as its cone;
//! - point: six 90° faces (+X, −X, +Y, −Y, +Z, −Z), a cube map laid out as six slices.
//!
//! A receiver outside a map (beside it, or nearer the light than every caster) is lit: nothing
//! there can shadow it. Depth runs 0..1 (wgpu); receivers beyond the far plane compare at 1.

use glam::{Mat4, Vec3};

/// A caster's world-space bounds.
pub type Bounds = (Vec3, Vec3);

fn corners((min, max): Bounds) -> [Vec3; 8] {
    [
        Vec3::new(min.x, min.y, min.z),
        Vec3::new(max.x, min.y, min.z),
        Vec3::new(min.x, max.y, min.z),
        Vec3::new(max.x, max.y, min.z),
        Vec3::new(min.x, min.y, max.z),
        Vec3::new(max.x, min.y, max.z),
        Vec3::new(min.x, max.y, max.z),
        Vec3::new(max.x, max.y, max.z),
    ]
}

/// An up vector that is not parallel to `forward`.
fn up_for(forward: Vec3) -> Vec3 {
    if forward.normalize_or_zero().cross(Vec3::Y).length_squared() < 1e-6 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// The orthographic view-projection of a directional light travelling along `direction`, fitted
/// to `casters` with `margin_texels` of a `resolution`-texel map spare on each side.
pub fn directional(direction: Vec3, casters: &[Bounds], resolution: u32) -> Option<Mat4> {
    let dir = direction.normalize_or(Vec3::NEG_Y);
    let points: Vec<Vec3> = casters.iter().flat_map(|b| corners(*b)).collect();
    let (lo, hi) = points.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    if points.is_empty() {
        return None;
    }
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
    let view = Mat4::look_at_rh(centre - dir * radius * 2.0, centre, up_for(dir));
    let (vlo, vhi) = points.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| {
            let v = view.transform_point3(*p);
            (lo.min(v), hi.max(v))
        },
    );
    // Two texels spare on each side, so the casters' outline never touches the map's edge.
    let margin = (vhi - vlo).truncate().max_element() * 2.0 / resolution.max(1) as f32 + 1e-3;
    let proj = Mat4::orthographic_rh(
        vlo.x - margin,
        vhi.x + margin,
        vlo.y - margin,
        vhi.y + margin,
        (-vhi.z - margin).max(0.0),
        -vlo.z + margin,
    );
    Some(proj * view)
}

/// The near and far distances from `position` that hold every caster (none if there are none).
fn depth_range(position: Vec3, casters: &[Bounds]) -> Option<(f32, f32)> {
    let far = casters
        .iter()
        .flat_map(|b| corners(*b))
        .map(|p| p.distance(position))
        .fold(0.0f32, f32::max);
    (far > 0.0).then(|| {
        let far = far * 1.01 + 1e-3;
        ((far * 1e-4).max(0.01).min(far * 0.5), far)
    })
}

/// The perspective view-projection of a spot light, as wide as its cone (plus a degree each side).
pub fn spot(position: Vec3, direction: Vec3, cone_deg: f32, casters: &[Bounds]) -> Option<Mat4> {
    let (near, far) = depth_range(position, casters)?;
    let dir = direction.normalize_or(Vec3::NEG_Y);
    let fov = (2.0 * cone_deg + 2.0).clamp(1.0, 170.0).to_radians();
    let view = Mat4::look_at_rh(position, position + dir, up_for(dir));
    Some(Mat4::perspective_rh(fov, 1.0, near, far) * view)
}

/// The six axes of a point light's faces, in slice order.
pub const CUBE_FACES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// The six 90° view-projections of a point light (the shader picks a face by the major axis of
/// the direction from the light, in `CUBE_FACES` order).
pub fn point(position: Vec3, casters: &[Bounds]) -> Option<[Mat4; 6]> {
    let (near, far) = depth_range(position, casters)?;
    let proj = Mat4::perspective_rh(std::f32::consts::FRAC_PI_2, 1.0, near, far);
    Some(CUBE_FACES.map(|axis| proj * Mat4::look_at_rh(position, position + axis, up_for(axis))))
}

/// The face of a point light's map that holds the direction `d` from the light (major axis).
pub fn cube_face(d: Vec3) -> usize {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        if d.x > 0.0 { 0 } else { 1 }
    } else if a.y >= a.z {
        if d.y > 0.0 { 2 } else { 3 }
    } else if d.z > 0.0 {
        4
    } else {
        5
    }
}

/// How far a point or spot light reaches: the distance beyond which its attenuation
/// `1 / (kc + kl·d + kq·d²)` stays below `floor` (the smallest attenuation its ramp turns into any
/// light). Infinite when it never falls that low.
pub fn reach(kc: f32, kl: f32, kq: f32, floor: f32) -> f32 {
    if floor <= 0.0 {
        return f32::INFINITY;
    }
    let target = 1.0 / floor - kc;
    if target <= 0.0 {
        return 0.0;
    }
    if kq > 0.0 {
        (-kl + (kl * kl + 4.0 * kq * target).sqrt()) / (2.0 * kq)
    } else if kl > 0.0 {
        target / kl
    } else {
        f32::INFINITY
    }
}

/// Whether a box may receive light from a source at `position` reaching `range`, and (for a spot)
/// within `cone` (its axis and half-angle): conservative, by the box's bounding sphere.
pub fn reaches(position: Vec3, range: f32, cone: Option<(Vec3, f32)>, (min, max): Bounds) -> bool {
    let nearest = position.clamp(min, max);
    if nearest.distance(position) > range {
        return false;
    }
    let Some((axis, half_angle_deg)) = cone else {
        return true;
    };
    let centre = (min + max) * 0.5;
    let radius = (max - min).length() * 0.5;
    let to = centre - position;
    let d = to.length();
    if d <= radius {
        return true;
    }
    let angle = axis.normalize_or(Vec3::NEG_Y).angle_between(to / d);
    angle - (radius / d).min(1.0).asin() <= half_angle_deg.to_radians()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inside(m: Mat4, p: Vec3) -> bool {
        let c = m * p.extend(1.0);
        let n = c.truncate() / c.w;
        c.w > 0.0 && n.x.abs() <= 1.0 && n.y.abs() <= 1.0 && (0.0..=1.0).contains(&n.z)
    }

    #[test]
    fn every_caster_corner_is_inside_its_map() {
        let casters = [
            (Vec3::new(-3.0, 0.0, -2.0), Vec3::new(-1.0, 2.0, 0.0)),
            (Vec3::new(4.0, 1.0, 3.0), Vec3::new(5.0, 6.0, 4.0)),
        ];
        let all: Vec<Vec3> = casters.iter().flat_map(|b| corners(*b)).collect();
        let sun = directional(Vec3::new(-0.8, -0.5, -0.25), &casters, 2048).unwrap();
        assert!(all.iter().all(|p| inside(sun, *p)));
        let down = directional(Vec3::NEG_Y, &casters, 2048).unwrap();
        assert!(all.iter().all(|p| inside(down, *p)));
        let faces = point(Vec3::new(0.5, 0.5, 0.5), &casters).unwrap();
        for p in &all {
            let face = cube_face(*p - Vec3::new(0.5, 0.5, 0.5));
            assert!(inside(faces[face], *p), "{p} in face {face}");
        }
        assert!(directional(Vec3::NEG_Y, &[], 2048).is_none());
    }

    #[test]
    fn a_light_reaches_as_far_as_its_ramp_sees_it() {
        // The default scene's lantern: 1 / (1 + 0.35 d + 0.6 d²) falls below 0.08 beyond 4.28.
        let d = reach(1.0, 0.35, 0.6, 0.08);
        assert!((1.0 / (1.0 + 0.35 * d + 0.6 * d * d) - 0.08).abs() < 1e-4);
        assert_eq!(reach(1.0, 0.0, 0.0, 0.5), f32::INFINITY);
        assert_eq!(reach(1.0, 0.0, 0.0, 0.0), f32::INFINITY);
        assert_eq!(reach(4.0, 0.0, 0.0, 0.5), 0.0);
        let unit = (Vec3::splat(-0.5), Vec3::splat(0.5));
        assert!(reaches(Vec3::new(0.0, 3.0, 0.0), 3.0, None, unit));
        assert!(!reaches(Vec3::new(0.0, 3.0, 0.0), 2.0, None, unit));
        let down = Some((Vec3::NEG_Y, 10.0));
        assert!(reaches(Vec3::new(0.0, 3.0, 0.0), 9.0, down, unit));
        assert!(
            !reaches(Vec3::new(5.0, 3.0, 0.0), 9.0, down, unit),
            "beside the cone"
        );
    }
}
