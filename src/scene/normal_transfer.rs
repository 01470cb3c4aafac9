//! Shading normals transferred from a smooth proxy (Guilty Gear Xrd's edited face normals,
//! Blender's Data Transfer): each vertex's normal blended toward the proxy's normal at that point,
//! computed once at load. Only the scene pass shades with them; outlines, silhouettes and shadows
//! keep the mesh's own geometry.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::mesh::MeshData;
use super::numbers;

/// The smooth shape whose normals a mesh borrows, in the mesh's own coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Proxy {
    /// A sphere about the mesh's bounds centre: normal = direction from the centre.
    Sphere,
    /// An ellipsoid: normal = the gradient of |(p − center) / radii|².
    Ellipsoid {
        #[serde(deserialize_with = "numbers::vec3")]
        center: Vec3,
        #[serde(deserialize_with = "numbers::vec3")]
        radii: Vec3,
    },
    /// Another mesh (OBJ, glTF...; a path relative to the project) in the same coordinates: the
    /// normal of its vertex nearest each point.
    Mesh(String),
}

/// How a mesh's shading normals are made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ShadingNormals {
    /// Blended toward `proxy`'s by `amount` (0: the mesh's own, 1: the proxy's; 0.6–0.8 is usual
    /// for faces).
    Transfer {
        proxy: Proxy,
        #[serde(deserialize_with = "numbers::unit")]
        amount: f32,
    },
}

impl ShadingNormals {
    /// What is wrong with it, if anything (a radius of 0 has no normal).
    pub fn check(&self) -> Result<(), String> {
        let ShadingNormals::Transfer { proxy, .. } = self;
        match proxy {
            Proxy::Ellipsoid { radii, .. } if radii.min_element() <= 0.0 => Err(format!(
                "expected an ellipsoid's radii above 0, found {radii}"
            )),
            _ => Ok(()),
        }
    }

    /// The proxy mesh it reads, if any.
    pub fn proxy_mesh(&self) -> Option<&str> {
        let ShadingNormals::Transfer { proxy, .. } = self;
        match proxy {
            Proxy::Mesh(path) => Some(path),
            _ => None,
        }
    }
}

/// The proxy's normal at `p`, if it has one there.
fn proxy_normal(
    proxy: &Proxy,
    centre: Vec3,
    nearest: &dyn Fn(Vec3) -> Option<Vec3>,
    p: Vec3,
) -> Option<Vec3> {
    match proxy {
        Proxy::Sphere => (p - centre).try_normalize(),
        Proxy::Ellipsoid { center, radii } => ((p - *center) / (*radii * *radii)).try_normalize(),
        Proxy::Mesh(_) => nearest(p),
    }
}

/// `mesh` with its normals transferred (`proxy_mesh`: a `Proxy::Mesh`'s data; a vertex with no
/// proxy normal keeps its own), tangents made perpendicular to the new normals again.
pub fn transferred(
    mesh: &MeshData,
    normals: &ShadingNormals,
    proxy_mesh: Option<&MeshData>,
) -> MeshData {
    let ShadingNormals::Transfer { proxy, amount } = normals;
    let centre = (mesh.min + mesh.max) * 0.5;
    let proxy_points: Vec<(Vec3, Vec3)> = (proxy_mesh.iter())
        .flat_map(|m| m.vertices.iter())
        .map(|v| (Vec3::from(v.position), Vec3::from(v.normal)))
        .collect();
    let grid = Grid::new(&proxy_points);
    let nearest = |p: Vec3| grid.nearest(&proxy_points, p);
    let mut out = mesh.clone();
    for v in &mut out.vertices {
        let own = Vec3::from(v.normal);
        let Some(target) = proxy_normal(proxy, centre, &nearest, Vec3::from(v.position)) else {
            continue;
        };
        let blended = own.lerp(target, *amount).try_normalize().unwrap_or(target);
        v.normal = blended.into();
        let t = Vec3::new(v.tangent[0], v.tangent[1], v.tangent[2]);
        if let Some(t) = (t - blended * t.dot(blended)).try_normalize() {
            v.tangent = [t.x, t.y, t.z, v.tangent[3]];
        }
    }
    out
}

/// A uniform grid over the proxy's vertices, for the nearest one to a point: about one vertex a
/// cell, searched ring by ring outward.
struct Grid {
    min: Vec3,
    cell: f32,
    dims: [i32; 3],
    cells: Vec<Vec<u32>>,
}

impl Grid {
    fn new(points: &[(Vec3, Vec3)]) -> Grid {
        let (mut min, mut max) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for (p, _) in points {
            (min, max) = (min.min(*p), max.max(*p));
        }
        let extent = (max - min).max(Vec3::splat(1e-6));
        let cell = (extent.x * extent.y * extent.z / points.len().max(1) as f32)
            .cbrt()
            .max(extent.max_element() / 256.0);
        let dims = ((extent / cell).ceil().as_ivec3() + 1)
            .min(glam::IVec3::splat(256))
            .to_array();
        let mut cells = vec![Vec::new(); (dims[0] * dims[1] * dims[2]).max(0) as usize];
        let mut grid = Grid {
            min,
            cell,
            dims,
            cells: Vec::new(),
        };
        for (i, (p, _)) in points.iter().enumerate() {
            let c = grid.cell_of(*p);
            cells[grid.index(c)].push(i as u32);
        }
        grid.cells = cells;
        grid
    }

    fn cell_of(&self, p: Vec3) -> [i32; 3] {
        let c = ((p - self.min) / self.cell).floor().as_ivec3().to_array();
        [0, 1, 2].map(|k| c[k].clamp(0, self.dims[k] - 1))
    }

    fn index(&self, c: [i32; 3]) -> usize {
        ((c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]) as usize
    }

    /// The normal of the point nearest `p`: rings of cells outward until the best found is
    /// nearer than the next ring can be.
    fn nearest(&self, points: &[(Vec3, Vec3)], p: Vec3) -> Option<Vec3> {
        if points.is_empty() {
            return None;
        }
        let centre = self.cell_of(p);
        let mut best: Option<(f32, usize)> = None;
        let reach = self.dims.iter().copied().max().unwrap_or(1);
        for ring in 0..=reach {
            for z in -ring..=ring {
                for y in -ring..=ring {
                    for x in -ring..=ring {
                        if x.abs().max(y.abs()).max(z.abs()) != ring {
                            continue;
                        }
                        let c = [centre[0] + x, centre[1] + y, centre[2] + z];
                        if (0..3).any(|k| c[k] < 0 || c[k] >= self.dims[k]) {
                            continue;
                        }
                        for &i in &self.cells[self.index(c)] {
                            let d = points[i as usize].0.distance_squared(p);
                            if best.is_none_or(|(b, _)| d < b) {
                                best = Some((d, i as usize));
                            }
                        }
                    }
                }
            }
            // Anything in a farther ring is at least `ring` cells away.
            if let Some((d, _)) = best
                && d.sqrt() <= ring as f32 * self.cell
            {
                break;
            }
        }
        best.and_then(|(_, i)| points[i].1.try_normalize())
    }
}
