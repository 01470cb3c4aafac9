//! Parameter reflection: every supported type, annotations, uniform layout by WGSL alignment,
//! persistence of values across edits and type changes, and GLSL post passes.

use std::collections::BTreeMap;
use std::path::PathBuf;

use toonbox::scene::{ParamValue, PostPass, Project, Scene};
use toonbox::shader::contract::POST;
use toonbox::shader::reflect::{self, ParamType, ParamsLayout, Widget};
use toonbox::shader::{Compiled, Library, compile};

const HEAD: &str = "#import toonbox::frame::Frame\n\
@group(0) @binding(0) var<uniform> frame: Frame;\n\
@group(0) @binding(1) var previous: texture_2d<f32>;\n\
@group(0) @binding(6) var post_sampler: sampler;\n";

const FS: &str = "\n@group(1) @binding(0) var<uniform> params: Params;\n\n\
@fragment\nfn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {\n    \
let c = textureSample(previous, post_sampler, uv);\n    return c * params.first.x;\n}\n";

fn project_with(name: &str, files: &[(&str, &str)]) -> (PathBuf, Library) {
    let dir = std::env::temp_dir().join(format!("toonbox-reflect-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("shaders/post")).unwrap();
    for (path, text) in files {
        std::fs::write(dir.join(path), text).unwrap();
    }
    (dir.clone(), Library::new(Project::at(dir)))
}

fn post(name: &str, params_struct: &str) -> Compiled {
    let src = format!("{HEAD}\n{params_struct}{FS}");
    let (_, library) = project_with(name, &[("shaders/post/pass.wgsl", &src)]);
    compile(&library, "shaders/post/pass.wgsl", Some(&POST)).unwrap_or_else(|d| panic!("{}", d[0]))
}

fn layout(name: &str, params_struct: &str) -> ParamsLayout {
    reflect::reflect(&post(name, params_struct))
        .unwrap()
        .expect("a Params struct")
}

#[test]
fn every_supported_type_and_annotation() {
    let l = layout(
        "types",
        "struct Params {
    first: vec4<f32>,
    // @range(0.0, 4.0) @default(1.5) @step(0.1) @label(\"Line strength\")
    strength: f32,
    count: i32, // @default(-3)
    mask: u32, // @default(7)
    enabled: u32, // @bool @default(true)
    offset: vec2<f32>, // @default(0.5, -0.5)
    direction: vec3<f32>,
    tint: vec3<f32>, // @color @default(1.0, 0.5, 0.25)
    overlay: vec4<f32>, // @color
};
",
    );
    let by_name: BTreeMap<&str, &reflect::Param> =
        l.params.iter().map(|p| (p.name.as_str(), p)).collect();
    let s = by_name["strength"];
    assert_eq!(
        (s.ty, s.range, s.step, s.default.clone(), s.widget),
        (
            ParamType::F32,
            Some((0.0, 4.0)),
            Some(0.1),
            ParamValue::F32(1.5),
            Widget::Slider
        )
    );
    assert_eq!(s.label, "Line strength");
    assert_eq!(
        (by_name["count"].ty, by_name["count"].default.clone()),
        (ParamType::I32, ParamValue::I32(-3))
    );
    assert_eq!(by_name["mask"].default, ParamValue::U32(7));
    assert_eq!(
        (by_name["enabled"].ty, by_name["enabled"].widget),
        (ParamType::Bool, Widget::Checkbox)
    );
    assert_eq!(by_name["enabled"].default, ParamValue::Bool(true));
    assert_eq!(by_name["offset"].default, ParamValue::Vec2([0.5, -0.5]));
    assert_eq!(
        (by_name["direction"].ty, by_name["direction"].widget),
        (ParamType::Vec3, Widget::Drag)
    );
    assert_eq!(
        (by_name["tint"].ty, by_name["tint"].default.clone()),
        (ParamType::Color3, ParamValue::Color3([1.0, 0.5, 0.25]))
    );
    assert_eq!(
        (by_name["overlay"].ty, by_name["overlay"].widget),
        (ParamType::Color4, Widget::Color)
    );
    assert_eq!(by_name["count"].label, "count");
}

#[test]
fn a_label_keeps_its_parentheses_and_commas() {
    let l = layout(
        "label_text",
        "struct Params {
    first: vec4<f32>,
    // @range(0.5, 6.0) @label(\"Line width (px), outer\") @default(2.0) @px
    width: f32,
};
",
    );
    let p = &l.params[1];
    assert_eq!(p.label, "Line width (px), outer");
    assert_eq!(
        (p.range, p.default.clone()),
        (Some((0.5, 6.0)), ParamValue::F32(2.0))
    );
    assert!(p.pixels, "the annotations after the label still count");
}

#[test]
fn layout_follows_wgsl_alignment() {
    // vec3 then f32: the f32 packs into the vec3's padding.
    let l = layout(
        "align-a",
        "struct Params {\n    first: vec3<f32>,\n    after: f32,\n};\n",
    );
    let offsets: Vec<u32> = l.params.iter().map(|p| p.offset).collect();
    assert_eq!((offsets, l.size), (vec![0, 12], 16));
    // f32 then vec3: the vec3 aligns to 16.
    let l = layout(
        "align-b",
        "struct Params {\n    first: vec4<f32>,\n    a: f32,\n    b: vec3<f32>,\n    c: vec2<f32>,\n};\n",
    );
    let offsets: Vec<u32> = l.params.iter().map(|p| p.offset).collect();
    assert_eq!((offsets, l.size), (vec![0, 16, 32, 48], 64));
    let mut values = BTreeMap::new();
    values.insert("a".to_string(), ParamValue::F32(2.0));
    values.insert("b".to_string(), ParamValue::Vec3([3.0, 4.0, 5.0]));
    let bytes = reflect::pack(&l, &values, 1.0);
    assert_eq!(bytes.len(), 64);
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!((f(16), f(32), f(36), f(40)), (2.0, 3.0, 4.0, 5.0));
    assert_eq!(f(20), 0.0, "padding stays zero");
}

#[test]
fn px_lengths_scale_with_the_pixel_scale_and_nothing_else_does() {
    let l = layout(
        "px",
        "struct Params {\n    first: vec4<f32>,\n    // @range(0.5, 6.0) @px\n    width: f32,\n    // @range(0.0, 1.0)\n    blend: f32,\n};\n",
    );
    assert!(!l.params[0].pixels && l.params[1].pixels && !l.params[2].pixels);
    let mut values = BTreeMap::new();
    values.insert("width".to_string(), ParamValue::F32(6.0));
    values.insert("blend".to_string(), ParamValue::F32(0.5));
    let bytes = reflect::pack(&l, &values, 4.0);
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    // Scaled past its range: the range bounds what the user picks, in output pixels.
    assert_eq!((f(16), f(20)), (24.0, 0.5));
}

#[test]
fn unsupported_field_types_are_diagnosed_at_the_field() {
    let src =
        format!("{HEAD}\nstruct Params {{\n    first: vec4<f32>,\n    m: mat4x4<f32>,\n}};\n{FS}");
    let (_, library) = project_with("unsupported", &[("shaders/post/pass.wgsl", &src)]);
    let compiled = compile(&library, "shaders/post/pass.wgsl", Some(&POST)).unwrap();
    let errors = reflect::reflect(&compiled).unwrap_err();
    let line = src.lines().position(|l| l.contains("m: mat4x4")).unwrap() as u32 + 1;
    assert_eq!(
        (errors[0].line, errors[0].column),
        (line, 5),
        "{}",
        errors[0]
    );
    assert!(errors[0].message.contains("`m`"));
}

#[test]
fn values_persist_across_edits_and_type_changes() {
    let v1 = layout(
        "persist-1",
        "struct Params {\n    first: vec4<f32>,\n    width: f32, // @default(1.0)\n    tint: vec3<f32>, // @color\n};\n",
    );
    let mut stored = BTreeMap::new();
    let (mut values, warnings) = reflect::merge(&v1, &stored, "pass");
    assert!(warnings.is_empty());
    values.insert("width".into(), ParamValue::F32(3.5));
    values.insert("tint".into(), ParamValue::Color3([0.1, 0.2, 0.3]));
    reflect::store(&mut stored, &values);

    // Another field is added before them, and one removed: the values follow their names.
    let v2 = layout(
        "persist-2",
        "struct Params {\n    first: vec4<f32>,\n    extra: f32,\n    width: f32,\n};\n",
    );
    let (values, warnings) = reflect::merge(&v2, &stored, "pass");
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(values["width"], ParamValue::F32(3.5));
    assert_eq!(values["extra"], ParamValue::F32(0.0));
    reflect::store(&mut stored, &values);
    assert_eq!(
        stored["tint"],
        ParamValue::Color3([0.1, 0.2, 0.3]),
        "a removed field's value is kept"
    );

    // The field comes back: its value with it. `width` changes type: dropped with a warning.
    let v3 = layout(
        "persist-3",
        "struct Params {\n    first: vec4<f32>,\n    width: vec2<f32>,\n    tint: vec3<f32>, // @color\n};\n",
    );
    let (values, warnings) = reflect::merge(&v3, &stored, "shaders/post/pass.wgsl");
    assert_eq!(values["tint"], ParamValue::Color3([0.1, 0.2, 0.3]));
    assert_eq!(values["width"], ParamValue::Vec2([0.0, 0.0]));
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0].contains("`width`")
            && warnings[0].contains("F32")
            && warnings[0].contains("Vec2"),
        "{}",
        warnings[0]
    );
}

#[test]
fn values_live_in_the_scene_file() {
    let mut scene = Scene::builtin();
    let mut params = BTreeMap::new();
    params.insert("width".to_string(), ParamValue::F32(2.25));
    params.insert("tint".to_string(), ParamValue::Color3([1.0, 0.5, 0.0]));
    params.insert("on".to_string(), ParamValue::Bool(false));
    scene.post.push(PostPass {
        shader: "shaders/post/pass.wgsl".into(),
        enabled: true,
        params,
    });
    let text = scene.to_ron();
    assert!(text.contains("width") && text.contains("Color3"), "{text}");
    let again = Scene::parse(&text, "s.ron").unwrap();
    assert_eq!(again.post, scene.post);
}

#[test]
fn glsl_post_passes_compile_reflect_and_diagnose() {
    let good = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
layout(set = 0, binding = 1) uniform texture2D previous;
layout(set = 0, binding = 6) uniform sampler post_sampler;
layout(set = 1, binding = 0) uniform Params {
    float strength; // @range(0.0, 2.0) @default(1.0)
    vec3 tint;      // @color @default(1.0, 0.5, 0.5)
};
void main() {
    color = texture(sampler2D(previous, post_sampler), uv) * strength * vec4(tint, 1.0);
}
";
    let broken = good.replace("* strength *", "* strenght *");
    let (_, library) = project_with(
        "glsl",
        &[
            ("shaders/post/tint.frag", good),
            ("shaders/post/broken.frag", &broken),
        ],
    );
    let compiled = compile(&library, "shaders/post/tint.frag", Some(&POST))
        .unwrap_or_else(|d| panic!("{}", d[0]));
    let l = reflect::reflect(&compiled).unwrap().unwrap();
    let names: Vec<(&str, ParamType, u32)> = l
        .params
        .iter()
        .map(|p| (p.name.as_str(), p.ty, p.offset))
        .collect();
    assert_eq!(
        names,
        vec![
            ("strength", ParamType::F32, 0),
            ("tint", ParamType::Color3, 16)
        ]
    );
    assert_eq!(l.params[0].range, Some((0.0, 2.0)));
    assert_eq!(l.params[1].default, ParamValue::Color3([1.0, 0.5, 0.5]));

    let errors = compile(&library, "shaders/post/broken.frag", Some(&POST)).unwrap_err();
    let d = &errors[0];
    let line = broken.lines().position(|l| l.contains("strenght")).unwrap() as u32 + 1;
    let column = broken
        .lines()
        .nth(line as usize - 1)
        .unwrap()
        .find("strenght")
        .unwrap() as u32
        + 1;
    assert_eq!(
        (d.path.as_str(), d.line, d.column),
        ("shaders/post/broken.frag", line, column),
        "{d}"
    );
}

#[test]
fn stored_values_outside_their_range_are_clamped_with_a_warning() {
    let l = layout(
        "clamp",
        "struct Params {\n    first: vec4<f32>,\n    // @range(0.0, 4.0)\n    strength: f32,\n};\n",
    );
    let stored = [("strength".to_string(), ParamValue::F32(1e30))].into();
    let (values, warnings) = reflect::merge(&l, &stored, "pass.wgsl");
    assert_eq!(values["strength"], ParamValue::F32(4.0));
    assert!(
        warnings.iter().any(|w| w.contains("clamped")),
        "{warnings:?}"
    );
}
