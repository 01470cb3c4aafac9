//! GPU golden-image tests on the software adapter (lavapipe or llvmpipe, see `.ci/run`), one per
//! figure of the reference: each light type alone, all lights, normal mapping off vs on, and every
//! shared model through `--mesh`. Plus the banding check and a transparent background.

use crate::common;

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::OnceLock;

use common::{assert_golden, fraction_differing, gpu};
use image::RgbaImage;
use toonbox::cli::render_image;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Background, RenderSettings, View};

const SIZE: (u32, u32) = (320, 192);

fn islands() -> &'static Document {
    static SCENE: OnceLock<Document> = OnceLock::new();
    SCENE.get_or_init(|| Document::open(&SceneSource::default()).expect("the built-in scene loads"))
}

fn render(loaded: &Document, camera: Option<&str>, settings: RenderSettings) -> RgbaImage {
    render_image(gpu(), loaded, camera, SIZE, settings).expect("render")
}

fn view(view: View) -> RenderSettings {
    RenderSettings {
        view,
        ..Default::default()
    }
}

#[test]
fn builtin_scene_has_no_warnings() {
    assert!(
        islands().assets().warnings.is_empty(),
        "{:?}",
        islands().assets().warnings
    );
}

#[test]
fn ambient_only() {
    assert_golden(
        "islands_ambient",
        &render(islands(), None, view(View::Ambient)),
    );
}

#[test]
fn directional_only() {
    assert_golden(
        "islands_directional",
        &render(islands(), None, view(View::Directional)),
    );
}

#[test]
fn point_only() {
    assert_golden(
        "islands_point",
        &render(islands(), Some("castle"), view(View::Point)),
    );
}

#[test]
fn spot_only() {
    assert_golden("islands_spot", &render(islands(), None, view(View::Spot)));
}

#[test]
fn all_lights() {
    assert_golden("islands_lit", &render(islands(), None, view(View::Lit)));
}

#[test]
fn final_view_with_sky() {
    assert_golden("islands_final", &render(islands(), None, view(View::Final)));
}

#[test]
fn albedo_normals_depth_views() {
    for v in [View::Albedo, View::Normals, View::Depth] {
        assert_golden(
            &format!("islands_{}", v.name()),
            &render(islands(), Some("castle"), view(v)),
        );
    }
}

#[test]
fn shadows_view_and_the_spot_pool_under_the_west_island() {
    let shadows = render(islands(), None, view(View::Shadows));
    assert_golden("islands_shadows", &shadows);
    // The spot's pool on the sea under the west island: lit without shadows, gone with them (the
    // island stands between the spot and the sea). Counted as bright pixels of the spot view.
    let spot = |on: bool| {
        let image = render(
            islands(),
            None,
            RenderSettings {
                view: View::Spot,
                shadows: on,
                ..Default::default()
            },
        );
        // The sea below the west island (left of centre, under it in the frame).
        let (w, h) = image.dimensions();
        (w / 8..w / 2)
            .flat_map(|x| (h * 5 / 9..h).map(move |y| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y).0[2] > 40)
            .count()
    };
    let (without, with) = (spot(false), spot(true));
    assert!(without > 200, "no spot pool without shadows ({without} px)");
    assert_eq!(
        with, 0,
        "the spot still lights the sea under the west island"
    );
}

#[test]
fn ids_and_ramp_coordinate_views() {
    let ids = render(islands(), None, view(View::Ids));
    // Every object gets its own colour: at least a dozen distinct ones.
    let distinct: BTreeSet<[u8; 4]> = ids.pixels().map(|p| p.0).collect();
    assert!(
        distinct.len() >= 12,
        "only {} colours in the ids view",
        distinct.len()
    );
    assert_golden("islands_ids", &ids);
    assert_golden(
        "islands_ramp_coords",
        &render(islands(), None, view(View::RampCoords)),
    );
}

#[test]
fn wireframe_and_normal_line_views() {
    let lit = render(islands(), Some("castle"), view(View::Lit));
    let wire = render(islands(), Some("castle"), view(View::Wireframe));
    let lines = render(islands(), Some("castle"), view(View::NormalLines));
    let both = render(islands(), Some("castle"), view(View::WireframeNormals));
    let count =
        |img: &RgbaImage, f: &dyn Fn(&[u8; 4]) -> bool| img.pixels().filter(|p| f(&p.0)).count();
    let dark = |p: &[u8; 4]| p[0] < 20 && p[1] < 20 && p[2] < 30;
    // The normal lines' colour, linear (0.2, 0.5, 1.0) in sRGB.
    let blue = |p: &[u8; 4]| p[0].abs_diff(124) < 8 && p[1].abs_diff(188) < 8 && p[2] > 248;
    assert!(
        count(&wire, &dark) > count(&lit, &dark) + 2000,
        "the wireframe drew few lines"
    );
    let (lit_blue, line_blue) = (count(&lit, &blue), count(&lines, &blue));
    assert!(
        line_blue > lit_blue + 100,
        "few normal lines: {line_blue} line-coloured pixels, {lit_blue} in the lit view"
    );
    assert!(
        count(&both, &dark) > 2000 && count(&both, &blue) > 100,
        "both overlays expected"
    );
    assert_golden("castle_wireframe", &wire);
    common::assert_golden_lines("castle_normal_lines", &lines);
    common::assert_golden_lines("castle_wireframe_normals", &both);
}

#[test]
fn normal_mapping_visibly_changes_the_castle() {
    let on = render(
        islands(),
        Some("castle"),
        RenderSettings {
            view: View::Lit,
            normal_maps: true,
            background: None,
            ..Default::default()
        },
    );
    let off = render(
        islands(),
        Some("castle"),
        RenderSettings {
            view: View::Lit,
            normal_maps: false,
            background: None,
            ..Default::default()
        },
    );
    assert_golden("castle_normal_maps_on", &on);
    assert_golden("castle_normal_maps_off", &off);
    // The castle fills the middle of the frame: there the bricks' bevels must change the shading.
    let crop = |img: &RgbaImage| image::imageops::crop_imm(img, 100, 40, 120, 120).to_image();
    let changed = fraction_differing(&crop(&on), &crop(&off), 0.03);
    assert!(
        changed > 0.05,
        "normal mapping changed only {:.1}% of the castle's pixels",
        changed * 100.0
    );
    // ... and nothing without a normal map: the sky and the sea in the top corner.
    let corner = |img: &RgbaImage| image::imageops::crop_imm(img, 260, 0, 60, 20).to_image();
    assert_eq!(
        fraction_differing(&corner(&on), &corner(&off), 0.0),
        0.0,
        "normal maps leaked onto grass"
    );
}

fn shared_model(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/models")
        .join(name)
}

#[test]
fn every_shared_model_renders_through_mesh() {
    for model in ["suzanne", "teapot", "spot", "cow", "fandisk"] {
        let source = SceneSource {
            mesh: Some(shared_model(&format!("{model}.obj"))),
            ..Default::default()
        };
        let loaded = Document::open(&source).unwrap_or_else(|e| panic!("{model}: {e}"));
        let image = render(&loaded, None, view(View::Final));
        // The framing camera puts the model in view: a good share of the frame is covered.
        let covered = image.pixels().filter(|p| p.0 != [0, 0, 0, 255]).count() as f32
            / (SIZE.0 * SIZE.1) as f32;
        assert!(
            covered > 0.08,
            "{model}: only {:.1}% of the frame shows the model",
            covered * 100.0
        );
        assert_golden(&format!("mesh_{model}"), &image);
    }
}

#[test]
fn three_band_ramp_gives_exactly_three_colours() {
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/banding.ron");
    let loaded = Document::open(&SceneSource {
        scene: Some(scene),
        ..Default::default()
    })
    .expect("banding scene");
    let image = render(
        &loaded,
        None,
        RenderSettings {
            view: View::Lit,
            normal_maps: false,
            background: Some(Background::Color([0.0; 3])),
            ..Default::default()
        },
    );
    let (w, h) = image.dimensions();
    let background = [0u8, 0, 0, 255];
    let mut colours = BTreeSet::new();
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            // Interior pixels only: the pixel and its 8 neighbours are all on the sphere.
            let interior =
                (0..9).all(|i| image.get_pixel(x + i % 3 - 1, y + i / 3 - 1).0 != background);
            if interior {
                colours.insert(image.get_pixel(x, y).0);
            }
        }
    }
    assert_eq!(
        colours.len(),
        3,
        "expected exactly 3 band colours, found {}: {colours:?}",
        colours.len()
    );
    assert_golden("banded_sphere", &image);
}

#[test]
fn transparent_background_has_alpha() {
    let image = render(
        islands(),
        None,
        RenderSettings {
            view: View::Final,
            normal_maps: true,
            background: Some(Background::Transparent),
            ..Default::default()
        },
    );
    assert_eq!(
        image.get_pixel(2, 2).0[3],
        0,
        "the sky corner should be transparent"
    );
    assert_eq!(
        image.get_pixel(160, 110).0[3],
        255,
        "the island should be opaque"
    );
}

#[test]
fn solid_background_colour() {
    let image = render(
        islands(),
        None,
        RenderSettings {
            view: View::Final,
            normal_maps: true,
            background: Some(Background::Color([1.0, 0.0, 1.0])),
            ..Default::default()
        },
    );
    assert_eq!(image.get_pixel(2, 2).0, [255, 0, 255, 255]);
}
