//! The files people bring: JPEG, TGA, BMP, HDR and EXR textures load (a broken JPEG is the checker
//! and a warning naming it), a sky comes from one equirectangular HDR, an OBJ's MTL gives its
//! material groups their Kd colour and map_Kd texture, and `--mesh` renders the final look with
//! its outlines.

use crate::common;

use std::path::{Path, PathBuf};

use common::gpu;
use toonbox::document::Document;
use toonbox::project::Project;
use toonbox::render::{Renderer, View};
use toonbox::scene::assets::{self, Image};
use toonbox::scene::{Albedo, Scene, Sky};

fn solid(rgb: [u8; 3], size: u32) -> image::RgbImage {
    image::RgbImage::from_pixel(size, size, image::Rgb(rgb))
}

/// `image` saved as `path` under `dir` in the format its extension names.
fn save(dir: &Path, path: &str, image: &image::DynamicImage) {
    let full = dir.join(path);
    std::fs::create_dir_all(full.parent().unwrap()).unwrap();
    image.save(&full).unwrap();
}

#[test]
fn jpeg_tga_bmp_hdr_and_exr_textures_load_and_a_broken_jpeg_is_the_checker() {
    let dir = common::temp("formats", "textures");
    let red = image::DynamicImage::ImageRgb8(solid([200, 30, 30], 16));
    save(&dir, "t/red.jpg", &red);
    save(&dir, "t/red.tga", &red);
    save(&dir, "t/red.bmp", &red);
    // Linear 0.5 grey in the float formats: sRGB 188.
    let grey = image::DynamicImage::ImageRgb32F(image::Rgb32FImage::from_pixel(
        8,
        8,
        image::Rgb([0.5, 0.5, 0.5]),
    ));
    save(&dir, "t/grey.hdr", &grey);
    let grey_rgba = image::DynamicImage::ImageRgba32F(grey.to_rgba32f());
    save(&dir, "t/grey.exr", &grey_rgba);
    let jpeg = std::fs::read(dir.join("t/red.jpg")).unwrap();
    std::fs::write(dir.join("t/broken.jpg"), &jpeg[..jpeg.len() / 3]).unwrap();
    let paths = [
        "t/red.jpg",
        "t/red.tga",
        "t/red.bmp",
        "t/grey.hdr",
        "t/grey.exr",
        "t/broken.jpg",
    ];
    let mut scene = Scene::builtin();
    let names: Vec<String> = scene.materials.keys().cloned().collect();
    for (name, path) in names.iter().zip(paths.iter().cycle()) {
        scene.materials.get_mut(name).unwrap().albedo = Albedo::Texture(path.to_string());
    }
    assert!(
        names.len() >= paths.len(),
        "enough materials for every file"
    );
    let loaded = assets::load(&scene, &Project::at(&dir));
    let pixel = |path: &str| {
        let img: &Image = &loaded.images[path];
        [img.rgba[0], img.rgba[1], img.rgba[2]]
    };
    for path in &paths[..3] {
        let [r, g, b] = pixel(path);
        assert!(
            r.abs_diff(200) <= 6 && g.abs_diff(30) <= 6 && b.abs_diff(30) <= 6,
            "{path}: {r}, {g}, {b}"
        );
    }
    for path in &paths[3..5] {
        let [r, g, b] = pixel(path);
        assert!(
            [r, g, b].iter().all(|c| c.abs_diff(188) <= 1),
            "{path}: linear 0.5 is sRGB 188, got {r}, {g}, {b}"
        );
    }
    assert!(*loaded.images["t/broken.jpg"] == Image::checker());
    let warned: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        warned.len() == 1 && warned[0].contains("t/broken.jpg") && warned[0].contains("checker"),
        "{warned:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sky_from_one_equirectangular_hdr() {
    let dir = common::temp("formats", "equirect");
    // Warm orange above the horizon, dark green below.
    let (w, h) = (256, 128);
    let sky = image::Rgb32FImage::from_fn(w, h, |_, y| {
        if y < h / 2 {
            image::Rgb([0.9, 0.4, 0.1])
        } else {
            image::Rgb([0.02, 0.1, 0.02])
        }
    });
    save(&dir, "sky.hdr", &image::DynamicImage::ImageRgb32F(sky));
    let mut scene = Scene::builtin();
    scene.sky = Some(Sky {
        px: String::new(),
        nx: String::new(),
        py: String::new(),
        ny: String::new(),
        pz: String::new(),
        nz: String::new(),
        equirect: Some("sky.hdr".into()),
    });
    let project = Project::at(&dir);
    let loaded = assets::load(&scene, &project);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let doc = Document::new(scene, project, loaded);
    let mut renderer = Renderer::new(gpu(), doc.inputs(), 160, 96);
    renderer.settings.view = View::Lit;
    let camera = doc.scene().camera(None).unwrap().clone();
    let frame = renderer.render_rgba(&camera).unwrap();
    // The top left corner is sky (no cloud), above the horizon: the orange (sRGB of linear 0.9, 0.4, 0.1).
    let p = frame.get_pixel(5, 2).0;
    assert!(
        p[0].abs_diff(243) <= 6 && p[1].abs_diff(170) <= 6 && p[2].abs_diff(89) <= 6,
        "sky pixel {p:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The spot model with an MTL: its first half of faces in material `skin` (map_Kd, a green
/// JPEG), the rest in `red` (Kd 1 0 0).
fn spot_with_mtl(dir: &Path) -> PathBuf {
    let spot = std::fs::read_to_string(common::root().join("tests/models/spot.obj")).unwrap();
    let faces = spot.lines().filter(|l| l.starts_with("f ")).count();
    let mut out = String::from("mtllib spot.mtl\nusemtl skin\n");
    let mut seen = 0;
    for line in spot.lines() {
        if line.starts_with("f ") {
            if seen == faces / 2 {
                out.push_str("usemtl red\n");
            }
            seen += 1;
        }
        out.push_str(line);
        out.push('\n');
    }
    std::fs::write(dir.join("spot.obj"), out).unwrap();
    std::fs::write(
        dir.join("spot.mtl"),
        "newmtl skin\nKd 0.5 0.5 0.5\nmap_Kd skin.jpg\n\nnewmtl red\nKd 1 0 0\n",
    )
    .unwrap();
    save(
        dir,
        "skin.jpg",
        &image::DynamicImage::ImageRgb8(solid([20, 210, 40], 32)),
    );
    dir.join("spot.obj")
}

/// Adding an OBJ to a project copies its MTL library and the library's texture beside it; a model
/// that does not load is refused before anything is copied.
#[test]
fn adding_an_obj_copies_its_mtl_and_texture_and_a_broken_one_nothing() {
    let dir = common::temp("formats", "add-obj");
    let source = dir.join("source");
    std::fs::create_dir_all(&source).unwrap();
    let obj = spot_with_mtl(&source);
    let root = dir.join("project");
    toonbox::document::scaffold::init(&root, true).unwrap();
    let mut doc = Document::open(&toonbox::document::SceneSource {
        scene: Some(root.join("scenes/islands.ron")),
        ..Default::default()
    })
    .unwrap();
    let added = doc.add_model(&obj).expect("the OBJ is added");
    assert_eq!(added.len(), 1, "{added:?}");
    for file in ["spot.obj", "spot.mtl", "skin.jpg"] {
        let copied = root.join("assets/meshes/spot").join(file);
        assert!(copied.is_file(), "{} was not copied", copied.display());
    }
    let broken = source.join("broken.obj");
    std::fs::write(&broken, "mtllib spot.mtl\nv 0 0 0\n").unwrap();
    assert!(
        doc.add_model(&broken).is_err(),
        "an OBJ without faces was added"
    );
    assert!(
        !root.join("assets/meshes/broken").exists(),
        "a model that does not load was copied"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_mtl_gives_each_material_group_its_kd_colour_or_map_kd_texture() {
    let dir = common::temp("formats", "mtl");
    let obj = spot_with_mtl(&dir);
    let png = dir.join("albedo.png");
    let out = common::toonbox("error")
        .args(["render", "--size", "160x96", "--view", "albedo", "--mesh"])
        .arg(&obj)
        .arg("-o")
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(&png).unwrap().to_rgba8();
    let count = |f: &dyn Fn([u8; 4]) -> bool| image.pixels().filter(|p| f(p.0)).count();
    let red = count(&|p| p[0] > 200 && p[1] < 40 && p[2] < 40);
    let green = count(&|p| p[1] > 170 && p[0] < 60 && p[2] < 80);
    assert!(red > 200, "Kd red on {red} pixels");
    assert!(green > 200, "the map_Kd JPEG on {green} pixels");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_mesh_renders_the_final_look_with_outlines() {
    let dir = common::temp("formats", "mesh-lines");
    let render = |view: &str| {
        let png = dir.join(format!("{view}.png"));
        let out = common::toonbox("error")
            .args(["render", "--size", "160x96", "--view", view, "--mesh"])
            .arg(common::root().join("tests/models/spot.obj"))
            .arg("-o")
            .arg(&png)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        image::open(&png).unwrap().to_rgba8()
    };
    let (edges, final_look, lit) = (render("edges"), render("final"), render("lit"));
    // The edge passes draw a line around the cow; the final frame has it, darker than the bare
    // shading where the line lies on the cow (outside it, the background is black in both).
    let luma = |p: [u8; 4]| p[0] as u32 + p[1] as u32 + p[2] as u32;
    let lines: Vec<(u32, u32)> = edges
        .enumerate_pixels()
        .filter(|(x, y, p)| p.0[0] < 128 && luma(lit.get_pixel(*x, *y).0) > 200)
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(
        lines.len() > 60,
        "only {} line pixels on the cow",
        lines.len()
    );
    let darker = lines
        .iter()
        .filter(|&&(x, y)| luma(final_look.get_pixel(x, y).0) + 60 < luma(lit.get_pixel(x, y).0))
        .count();
    assert!(
        darker * 2 > lines.len(),
        "the final frame is darker than the lit one on {darker} of {} line pixels",
        lines.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A box `size` long on each axis, as OBJ text.
fn box_obj(size: [f32; 3]) -> String {
    let mut obj = String::new();
    for i in 0..8 {
        let c = |bit: usize, axis: usize| if i & bit == 0 { 0.0 } else { size[axis] };
        obj.push_str(&format!("v {} {} {}\n", c(1, 0), c(2, 1), c(4, 2)));
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        obj.push_str(&format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]));
    }
    obj
}

#[test]
fn mesh_framing_fills_the_frame_whatever_the_models_shape() {
    let dir = common::temp("formats", "framing");
    let models = [
        ("long", box_obj([20.0, 1.0, 1.0])),
        ("tall", box_obj([1.0, 20.0, 1.0])),
        ("deep", box_obj([1.0, 1.0, 20.0])),
    ];
    let mut paths = Vec::new();
    for (name, obj) in models {
        let path = dir.join(format!("{name}.obj"));
        std::fs::write(&path, obj).unwrap();
        paths.push((name, path));
    }
    // And real models of other shapes: a long cow, a wide teapot, a fandisk.
    for name in ["cow", "teapot", "fandisk"] {
        paths.push((
            name,
            common::root().join(format!("tests/models/{name}.obj")),
        ));
    }
    for (name, path) in paths {
        let png = dir.join(format!("{name}.png"));
        let out = common::toonbox("error")
            .args(["render", "--size", "320x192", "--view", "albedo", "--mesh"])
            .arg(&path)
            .arg("-o")
            .arg(&png)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let image = image::open(&png).unwrap().to_rgba8();
        let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0, 0));
        for (x, y, p) in image.enumerate_pixels() {
            if p.0[..3] != [0, 0, 0] {
                lo = (lo.0.min(x), lo.1.min(y));
                hi = (hi.0.max(x), hi.1.max(y));
            }
        }
        let (w, h) = image.dimensions();
        let share_x = (hi.0 - lo.0 + 1) as f32 / w as f32;
        let share_y = (hi.1 - lo.1 + 1) as f32 / h as f32;
        let share = share_x.max(share_y);
        assert!(
            (0.60..=0.85).contains(&share),
            "{name}: the model spans {:.0}% × {:.0}% of the frame",
            share_x * 100.0,
            share_y * 100.0
        );
        assert!(
            lo.0 > 0 && lo.1 > 0 && hi.0 < w - 1 && hi.1 < h - 1,
            "{name}: the model touches the frame's edge ({lo:?}..{hi:?})"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
