//! Frustum culling on the CPU: each object's world AABB against the six planes of the camera
//! frustum, extracted from the view-projection rows (Gribb–Hartmann). wgpu's clip z runs 0..w, so
//! the near plane is row 2 alone and the far plane is row 3 − row 2 (not row 3 ± row 2 as in GL).

use glam::{Mat4, Vec3, Vec4};

#[derive(Debug, Clone, Copy)]
pub struct Frustum {
    /// Plane (n, d): a point p is inside when dot(n, p) + d ≥ 0. Normalised.
    planes: [Vec4; 6],
}

impl Frustum {
    pub fn from_view_proj(m: Mat4) -> Frustum {
        let (r0, r1, r2, r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
        let planes = [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2]
            .map(|p| p / p.truncate().length().max(f32::MIN_POSITIVE));
        Frustum { planes }
    }

    /// Whether the box may be visible (conservative: a box near a corner may pass).
    pub fn intersects_aabb(&self, min: Vec3, max: Vec3) -> bool {
        let centre = (min + max) * 0.5;
        let extent = (max - min) * 0.5;
        self.planes.iter().all(|p| {
            let n = p.truncate();
            n.dot(centre) + p.w + extent.dot(n.abs()) >= 0.0
        })
    }
}

/// The world-space AABB of a local AABB under `model`.
pub fn transform_aabb(model: Mat4, min: Vec3, max: Vec3) -> (Vec3, Vec3) {
    let centre = model.transform_point3((min + max) * 0.5);
    let half = (max - min) * 0.5;
    let m = glam::Mat3::from_mat4(model);
    let extent = Vec3::new(
        m.row(0).abs().dot(half),
        m.row(1).abs().dot(half),
        m.row(2).abs().dot(half),
    );
    (centre - extent, centre + extent)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Camera at the origin looking down −Z, near 1, far 10, 90° fov, square.
    fn frustum() -> Frustum {
        let proj = Mat4::perspective_rh(90f32.to_radians(), 1.0, 1.0, 10.0);
        Frustum::from_view_proj(proj)
    }

    fn unit_box_at(c: Vec3) -> (Vec3, Vec3) {
        (c - Vec3::splat(0.25), c + Vec3::splat(0.25))
    }

    #[test]
    fn boxes_inside_outside_and_straddling_each_plane() {
        let f = frustum();
        let cases = [
            (Vec3::new(0.0, 0.0, -5.0), true, "inside"),
            (Vec3::new(0.0, 0.0, 5.0), false, "behind the camera"),
            (
                Vec3::new(0.0, 0.0, -0.5),
                false,
                "in front of the near plane (0..1 depth: near = row 2)",
            ),
            (Vec3::new(0.0, 0.0, -1.0), true, "straddling near"),
            (
                Vec3::new(0.0, 0.0, -12.0),
                false,
                "beyond far (far = row 3 - row 2)",
            ),
            (Vec3::new(0.0, 0.0, -10.0), true, "straddling far"),
            (Vec3::new(-8.0, 0.0, -5.0), false, "left"),
            (Vec3::new(8.0, 0.0, -5.0), false, "right"),
            (Vec3::new(0.0, 8.0, -5.0), false, "above"),
            (Vec3::new(0.0, -8.0, -5.0), false, "below"),
            (Vec3::new(-5.0, 0.0, -5.0), true, "straddling left"),
            (Vec3::new(5.0, 0.0, -5.0), true, "straddling right"),
            (Vec3::new(0.0, 5.0, -5.0), true, "straddling top"),
            (Vec3::new(0.0, -5.0, -5.0), true, "straddling bottom"),
        ];
        for (centre, visible, what) in cases {
            let (min, max) = unit_box_at(centre);
            assert_eq!(
                f.intersects_aabb(min, max),
                visible,
                "{what}: box at {centre}"
            );
        }
    }

    #[test]
    fn rotated_box_bounds_contain_its_corners() {
        let model = Mat4::from_rotation_y(0.7) * Mat4::from_translation(Vec3::new(2.0, 0.0, 0.0));
        let (min, max) = transform_aabb(model, Vec3::splat(-1.0), Vec3::splat(1.0));
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            let p = model.transform_point3(corner);
            assert!(
                p.cmpge(min - 1e-5).all() && p.cmple(max + 1e-5).all(),
                "{p} outside {min}..{max}"
            );
        }
    }
}
