//! The generated sky: its six committed faces meet without seams (looked up as a GPU samples a cube
//! map, by the Vulkan/WebGPU face-selection table, not by the generator's own `cube_direction`), and
//! in the default scene's views its haze band rests on the sea's edge, with no strip of other sky
//! between them.

use crate::common;

use glam::Vec3;
use image::RgbaImage;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Background, Renderer, View};

const FACES: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

fn faces() -> Vec<RgbaImage> {
    FACES
        .iter()
        .map(|name| {
            let path = common::root().join(format!("assets/sky/{name}.png"));
            image::open(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                .to_rgba8()
        })
        .collect()
}

/// The texel a cube map lookup of `d` reads on face `face` (the table of the Vulkan spec, "Cube Map
/// Face Selection", which WebGPU follows): `sc`, `tc` and the major axis `ma`, then
/// `s = (sc / |ma| + 1) / 2`, clamped to the face.
fn texel(face: usize, d: Vec3, size: u32) -> (u32, u32) {
    let (sc, tc, ma) = match face {
        0 => (-d.z, -d.y, d.x),
        1 => (d.z, -d.y, d.x),
        2 => (d.x, d.z, d.y),
        3 => (d.x, -d.z, d.y),
        4 => (d.x, -d.y, d.z),
        _ => (-d.x, -d.y, d.z),
    };
    let to_texel = |c: f32| {
        let s = (c / ma.abs() + 1.0) * 0.5;
        ((s * size as f32).floor() as i64).clamp(0, size as i64 - 1) as u32
    };
    (to_texel(sc), to_texel(tc))
}

#[test]
fn adjacent_sky_faces_agree_along_every_edge() {
    let faces = faces();
    let size = faces[0].width();
    assert!(faces.iter().all(|f| f.dimensions() == (size, size)));
    // The twelve cube edges: two unit axes (the faces they bound) and the axis the edge runs along.
    let axes = [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
    ];
    let mut edges = 0;
    for a in 0..6 {
        for b in (a + 1)..6 {
            let (na, nb) = (axes[a], axes[b]);
            if na.dot(nb) != 0.0 {
                continue; // opposite faces share no edge
            }
            edges += 1;
            let along = na.cross(nb);
            let mut worst = 0u8;
            for i in 0..size {
                let t = 2.0 * (i as f32 + 0.5) / size as f32 - 1.0;
                // A direction on the edge, nudged a hair into each face so each face is the one read.
                let on_edge = na + nb + along * t;
                let da = on_edge - nb * 1e-4;
                let db = on_edge - na * 1e-4;
                let (xa, ya) = texel(a, da, size);
                let (xb, yb) = texel(b, db, size);
                let pa = faces[a].get_pixel(xa, ya).0;
                let pb = faces[b].get_pixel(xb, yb).0;
                let diff = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
                assert!(
                    diff <= 6,
                    "sky seam between {} and {} at {i}/{size}: {pa:?} ({xa},{ya}) against {pb:?} \
                     ({xb},{yb})",
                    FACES[a],
                    FACES[b]
                );
                worst = worst.max(diff);
            }
            eprintln!("{}|{}: largest difference {worst}/255", FACES[a], FACES[b]);
        }
    }
    assert_eq!(edges, 12);
}

fn luma(p: [u8; 4]) -> f32 {
    (0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32) / 255.0
}

/// In each column where the sea is the topmost object, the sky just above the sea's edge (past its
/// ink line) is the pale haze band, not the sea-blue sky below the horizon nor a darker band.
#[test]
fn the_haze_band_rests_on_the_sea_edge_in_the_default_views() {
    let doc = Document::open(&SceneSource {
        scene: Some(common::root().join("scenes/islands.ron")),
        ..Default::default()
    })
    .expect("the default scene");
    let size = (320, 192);
    for camera_name in ["main", "castle"] {
        let camera = doc
            .scene()
            .camera(Some(camera_name))
            .expect("camera")
            .clone();
        let mut renderer = Renderer::new(common::gpu(), doc.inputs(), size.0, size.1);
        assert!(
            renderer.diagnostics().is_empty(),
            "{:?}",
            renderer.diagnostics()
        );
        let final_image = renderer.render_rgba(&camera).expect("render");
        renderer.settings.view = View::Ids;
        renderer.settings.background = Some(Background::Color([0.0, 0.0, 0.0]));
        let ids = renderer.render_rgba(&camera).expect("render ids");

        // The topmost object of each column, and the sea: the one that is topmost most often.
        let top: Vec<Option<(u32, [u8; 4])>> = (0..size.0)
            .map(|x| {
                (0..size.1)
                    .map(|y| (y, ids.get_pixel(x, y).0))
                    .find(|(_, p)| p[..3] != [0, 0, 0])
            })
            .collect();
        let mut counts: Vec<([u8; 4], usize)> = Vec::new();
        for (_, id) in top.iter().flatten() {
            match counts.iter_mut().find(|(c, _)| c == id) {
                Some((_, n)) => *n += 1,
                None => counts.push((*id, 1)),
            }
        }
        let sea = counts
            .iter()
            .max_by_key(|(_, n)| *n)
            .expect("some object")
            .0;
        let mut checked = 0;
        for (x, column) in top.iter().enumerate() {
            let Some((edge_row, id)) = *column else {
                continue;
            };
            // Only where nothing but sky and sea lies within a line's width and more (no cloud,
            // tower or island outline reaching the pixels looked at).
            let x = x as u32;
            let clear = (x.saturating_sub(4)..(x + 5).min(size.0)).all(|nx| {
                (edge_row - 5..edge_row + 6).all(|y| {
                    let p = ids.get_pixel(nx, y).0;
                    p[..3] == [0, 0, 0] || p == sea
                })
            });
            let sea_below = (edge_row..edge_row + 6).all(|y| ids.get_pixel(x, y).0 == sea);
            if id != sea || edge_row < 6 || !sea_below || !clear {
                continue;
            }
            checked += 1;
            // The edges pass draws a line about 1.5 px wide on the sea's edge; just above it is sky.
            let above = final_image.get_pixel(x, edge_row - 3).0;
            let below = final_image.get_pixel(x, edge_row + 3).0;
            assert!(
                luma(above) > 0.75 && luma(above) > luma(below) + 0.25,
                "{camera_name}: column {x}: the sky just above the sea's edge (row {edge_row}) is \
                 {above:?}, not the haze band (the sea below is {below:?})"
            );
        }
        eprintln!("{camera_name}: {checked} columns where the sea meets the sky");
        assert!(
            checked >= size.0 as usize / 4,
            "{camera_name}: the sea meets the sky in only {checked} columns"
        );
    }
}
