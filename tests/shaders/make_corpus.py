#!/usr/bin/env python3
"""Writes tests/shaders/broken/: the corpus of broken shaders for tests/library/shader_corpus.rs.

Each case is a toon-pass shader (it replaces shaders/scene/toon.wgsl in a test project) with the
marker `⟦` where the diagnostic must point. The marker is removed and its line:column (1-based,
characters, counted in the file as the test writes it: without this header line) written into the
first line as `// expect: PATH:LINE:COL MESSAGE-SUBSTRING`. Extra files
(for import cases) follow `//// file: PATH` lines. Run from the repository root; the output is
committed, so this script only needs re-running when cases change.
"""
import os

BASE_HEAD = """#import toonbox::frame::Frame

struct Object {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    flags: vec4<u32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(2) @binding(0) var<uniform> object: Object;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
};

struct FsOut {
    @location(0) color: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) id: vec4<u32>,
};
"""

VS = """
@vertex
fn vs_main(in: VsIn) -> VsOut {
    var out: VsOut;
    out.clip = frame.view_proj * object.model * vec4<f32>(in.position, 1.0);
    out.normal = in.normal;
    return out;
}
"""

FS = """
@fragment
fn fs_main(in: VsOut) -> FsOut {
    var out: FsOut;
    let n = normalize(in.normal);
    out.color = vec4<f32>(n * 0.5 + 0.5, 1.0);
    out.normal = vec4<f32>(n, 1.0);
    return out;
}
"""

def base(head=BASE_HEAD, vs=VS, fs=FS):
    return head + vs + fs

cases = {}
def case(name, text, message, path="shaders/scene/toon.wgsl", extra=None):
    cases[name] = (text, message, path, extra or {})

def fs_body(lines):
    return base(fs="\n@fragment\nfn fs_main(in: VsOut) -> FsOut {\n    var out: FsOut;\n" + lines + "    return out;\n}\n")

# --- syntax errors at the start, middle and end of the file
case("syntax_start_garbage", "⟦}}\n" + base(), "expected global item")
case("syntax_start_bad_import", "#import toonbox::frame::Frame\nfn\n" + base(BASE_HEAD.replace("#import toonbox::frame::Frame\n", "").replace("struct Object", "⟦struct Object", 1)), "reserved keyword")
case("syntax_start_missing_struct_brace", base(BASE_HEAD.replace("struct Object {\n    model", "struct Object\n    ⟦model")), "expected `{`")
case("syntax_middle_missing_semicolon", base(vs=VS.replace("var out: VsOut;\n    out.clip", "var out: VsOut\n    ⟦out.clip")), "expected `;`")
case("syntax_middle_unclosed_paren", base(vs=VS.replace("vec4<f32>(in.position, 1.0);", "vec4<f32>(in.position, 1.0⟦;")), "expected")
case("syntax_middle_double_operator", fs_body("    let n = normalize(in.normal) * ⟦* 2.0;\n    out.color = vec4<f32>(n, 1.0);\n    out.normal = vec4<f32>(n, 1.0);\n"), "operator")
case("syntax_middle_keyword_as_name", fs_body("    let ⟦loop = 1.0;\n    out.color = vec4<f32>(1.0);\n    out.normal = vec4<f32>(1.0);\n"), "")
case("syntax_middle_stray_token", base(vs=VS.replace("    return out;", "    return out; ⟦]")), "expected")
case("syntax_end_missing_brace", base(fs=FS.rstrip("\n").rstrip("}") + "⟦"), "expected")
case("syntax_end_trailing_garbage", base() + "\n⟦?\n", "expected global item")
case("syntax_end_unterminated_comment", base() + "\n⟦/* never closed\n", "")
case("syntax_end_half_function", base() + "\nfn helper(x: f32) -> f32 {\n    return x⟦", "expected")
case("syntax_attribute_typo", base(vs=VS.replace("@vertex", "@⟦vertx")), "unknown attribute")
case("syntax_bad_number", fs_body("    let x = 1.2⟦.3;\n    out.color = vec4<f32>(x);\n    out.normal = vec4<f32>(x);\n"), "")
case("syntax_bad_type_generic", fs_body("    let v = vec4<⟦f33>(1.0);\n    out.color = v;\n    out.normal = v;\n"), "no definition in scope")

# --- type errors
case("type_vec3_to_vec4", fs_body("    ⟦out.color = vec3<f32>(1.0);\n    out.normal = vec4<f32>(1.0);\n"), "")
case("type_float_plus_int", fs_body("    let x = ⟦1.0 + 1i;\n    out.color = vec4<f32>(x);\n    out.normal = vec4<f32>(x);\n"), "")
case("type_constructor_components", fs_body("    out.color = ⟦vec4<f32>(1.0, 2.0);\n    out.normal = vec4<f32>(1.0);\n"), "expects 4 components")
case("type_vector_sizes_differ", fs_body("    let v = ⟦vec3<f32>(1.0) + vec2<f32>(1.0);\n    out.color = vec4<f32>(v, 1.0);\n    out.normal = vec4<f32>(1.0);\n"), "")
case("type_vector_condition", fs_body("    if ⟦in.normal > vec3<f32>(0.0) { out.color = vec4<f32>(1.0); }\n    out.normal = vec4<f32>(1.0);\n"), "")
case("type_select_mismatch", fs_body("    let x = select(⟦1.0, 2u, true);\n    out.color = vec4<f32>(x);\n    out.normal = vec4<f32>(1.0);\n"), "type mismatch")
case("type_matrix_size", fs_body("    let m = mat2x2<f32>(1.0, 0.0, 0.0, 1.0);\n    let v = ⟦m * vec3<f32>(1.0);\n    out.color = vec4<f32>(v, 1.0);\n    out.normal = vec4<f32>(1.0);\n"), "")
case("type_bool_condition", fs_body("    if ⟦1.0 { out.color = vec4<f32>(1.0); }\n    out.normal = vec4<f32>(1.0);\n"), "")
case("type_wrong_arg_count", fs_body("    let n = ⟦normalize(in.normal, in.normal);\n    out.color = vec4<f32>(n, 1.0);\n    out.normal = vec4<f32>(n, 1.0);\n"), "")
case("type_assign_to_let", fs_body("    let x = 1.0;\n    ⟦x = 2.0;\n    out.color = vec4<f32>(x);\n    out.normal = vec4<f32>(x);\n"), "")
case("type_member_missing", fs_body("    let n = in.⟦tangent;\n    out.color = vec4<f32>(n);\n    out.normal = vec4<f32>(n);\n"), "")
case("type_swizzle_out_of_range", fs_body("    let n = in.normal.⟦w;\n    out.color = vec4<f32>(n);\n    out.normal = vec4<f32>(n);\n"), "")
case("type_matrix_times_wrong_vector", base(vs=VS.replace("frame.view_proj * object.model * vec4<f32>(in.position, 1.0)", "⟦frame.view_proj * in.position")), "")
case("type_index_out_of_bounds", fs_body("    var a: array<f32, 4>;\n    let y = ⟦a[7];\n    out.color = vec4<f32>(y);\n    out.normal = vec4<f32>(y);\n"), "")
case("type_u32_negative", fs_body("    let x: u32 = ⟦-1;\n    out.color = vec4<f32>(f32(x));\n    out.normal = vec4<f32>(1.0);\n"), "")
case("type_struct_constructor_args", fs_body("    let o = ⟦FsOut(vec4<f32>(1.0));\n    out = o;\n"), "")
case("type_builtin_argument", fs_body("    let y = ⟦dot(in.normal, 1.0);\n    out.color = vec4<f32>(y);\n    out.normal = vec4<f32>(1.0);\n"), "wrong type passed as argument #2")

# --- undefined identifiers
case("undefined_variable", fs_body("    let n = normalize(⟦nrm);\n    out.color = vec4<f32>(n, 1.0);\n    out.normal = vec4<f32>(n, 1.0);\n"), "no definition in scope")
case("undefined_function", fs_body("    let n = ⟦normalise(in.normal);\n    out.color = vec4<f32>(n, 1.0);\n    out.normal = vec4<f32>(n, 1.0);\n"), "no definition in scope")
case("undefined_type", fs_body("    var x: ⟦Vec3;\n    out.color = vec4<f32>(1.0);\n    out.normal = vec4<f32>(1.0);\n"), "")
case("undefined_struct_field_type", base(BASE_HEAD.replace("flags: vec4<u32>,", "flags: ⟦Flags,")), "")
case("undefined_global", base(vs=VS.replace("frame.view_proj", "⟦camera.view_proj")), "no definition in scope")
case("undefined_in_helper", base() + "\nfn helper() -> f32 {\n    return ⟦missing_value;\n}\n", "no definition in scope")
case("undefined_after_scope", fs_body("    {\n        let inner = 1.0;\n    }\n    out.color = vec4<f32>(⟦inner);\n    out.normal = vec4<f32>(1.0);\n"), "no definition in scope")
case("undefined_imported_item", "#import toonbox::frame::Camera\n" + base(BASE_HEAD.replace("#import toonbox::frame::Frame\n", "").replace("var<uniform> frame: Frame;", "var<uniform> frame: ⟦Camera;")), "toonbox::frame::Camera")

# --- entry points: names, stages, outputs
case("entry_fragment_misnamed", base(fs=FS.replace("fn fs_main", "fn ⟦fs_mian").replace("@fragment\n", "@fragment\n")), "missing entry point `fs_main`")
case("entry_vertex_misnamed", base(vs=VS.replace("fn vs_main", "fn ⟦vertex_main")), "missing entry point `vs_main`")
case("entry_no_fragment", "⟦" + base(fs="\n"), "missing entry point `fs_main`")
case("entry_fragment_declared_vertex", base(vs="", fs=VS + FS.replace("@fragment\nfn fs_main(in: VsOut) -> FsOut", "@vertex\nfn ⟦fs_main(in: VsIn) -> VsOut").replace("""    var out: FsOut;
    let n = normalize(in.normal);
    out.color = vec4<f32>(n * 0.5 + 0.5, 1.0);
    out.normal = vec4<f32>(n, 1.0);
    return out;""", """    var out: VsOut;
    out.clip = vec4<f32>(in.position, 1.0);
    out.normal = in.normal;
    return out;""")), "must be a Fragment entry point")
case("entry_single_output", base(fs="\n@fragment\nfn ⟦fs_main(in: VsOut) -> @location(0) vec4<f32> {\n    return vec4<f32>(1.0);\n}\n"), "must return @location(0) vec4<f32>, @location(1) vec4<f32>, @location(2) vec4<u32>")
case("entry_output_vec3", base(BASE_HEAD.replace("@location(0) color: vec4<f32>,", "@location(0) color: vec3<f32>,"), fs=FS.replace("fn fs_main", "fn ⟦fs_main").replace("out.color = vec4<f32>(n * 0.5 + 0.5, 1.0);", "out.color = n;")), "must return")
case("entry_output_wrong_location", base(BASE_HEAD.replace("@location(1) normal: vec4<f32>,", "@location(3) normal: vec4<f32>,"), fs=FS.replace("fn fs_main", "fn ⟦fs_main")), "must return")
case("entry_vertex_input_wrong_type", base(BASE_HEAD.replace("@location(1) normal: vec3<f32>,", "⟦@location(1) normal: vec3<i32>,"), vs=VS.replace("out.normal = in.normal;", "out.normal = vec3<f32>(in.normal);")), "vertex input @location(1) is f32 or a vector of f32")
case("entry_vertex_input_unknown_location", base(BASE_HEAD.replace("@location(1) normal: vec3<f32>,", "@location(1) normal: vec3<f32>,\n    ⟦@location(7) extra: vec2<f32>,")), "vertex input @location(7) is absent")
case("entry_compute_instead", base(fs="\n@compute @workgroup_size(1)\nfn ⟦fs_main() {\n}\n"), "must be a Fragment entry point")

# --- bindings that do not match the pass layout
case("binding_unknown_slot", base(BASE_HEAD + "⟦@group(3) @binding(7) var<uniform> extra: vec4<f32>;\n"), "is not part of the scene pass")
case("binding_unknown_binding_in_group", base(BASE_HEAD + "⟦@group(0) @binding(9) var extra_texture: texture_2d<f32>;\n"), "is not part of the scene pass")
case("binding_texture_where_uniform", base(BASE_HEAD.replace("@group(0) @binding(0) var<uniform> frame: Frame;", "@group(0) @binding(0) var<uniform> frame: Frame;\n⟦@group(0) @binding(1) var lights: texture_2d<f32>;")), "must be var<uniform>")
case("binding_cube_where_2d", base(BASE_HEAD + "⟦@group(0) @binding(2) var ramp_atlas: texture_cube<f32>;\n"), "must be texture_2d<f32>")
case("binding_sampler_where_texture", base(BASE_HEAD + "⟦@group(1) @binding(1) var albedo_map: sampler;\n"), "must be texture_2d<f32>")
case("binding_texture_where_sampler", base(BASE_HEAD + "⟦@group(0) @binding(3) var ramp_sampler: texture_2d<f32>;\n"), "must be sampler")
case("binding_comparison_sampler", base(BASE_HEAD + "⟦@group(0) @binding(4) var material_sampler: sampler_comparison;\n"), "must be sampler")
case("binding_uniform_too_big", base(BASE_HEAD.replace("flags: vec4<u32>,", "flags: vec4<u32>,\n    extra: array<vec4<f32>, 64>,").replace("@group(2) @binding(0) var<uniform> object: Object;", "⟦@group(2) @binding(0) var<uniform> object: Object;")), "at most 256 bytes")
case("binding_storage_where_uniform", base(BASE_HEAD.replace("@group(2) @binding(0) var<uniform> object: Object;", "⟦@group(2) @binding(0) var<storage, read> object: Object;")), "must be var<uniform>")
case("binding_uint_texture", base(BASE_HEAD + "⟦@group(1) @binding(2) var normal_map: texture_2d<u32>;\n"), "must be texture_2d<f32>")

# --- imports
case("import_missing_module", "⟦#import toonbox::nothing_here::Frame\n" + base(BASE_HEAD.replace("#import toonbox::frame::Frame\n", "")), "import `toonbox::nothing_here` not found")
case("import_typo", "⟦#import toonbox::fram::Frame\n" + base(BASE_HEAD.replace("#import toonbox::frame::Frame\n", "")), "not found")
case("import_cycle_two", "#import toonbox::cycle_a::value_a\n" + base() + "\nfn use_it() -> f32 { return value_a(); }\n", "import cycle",
     extra={"shaders/common/cycle_a.wgsl": "#define_import_path toonbox::cycle_a\n#import toonbox::cycle_b::value_b\nfn value_a() -> f32 { return value_b(); }\n",
            "shaders/common/cycle_b.wgsl": "#define_import_path toonbox::cycle_b\n⟦#import toonbox::cycle_a::value_a\nfn value_b() -> f32 { return value_a(); }\n"},
     path="shaders/common/cycle_b.wgsl")
case("import_self_cycle", "#import toonbox::selfish::f\n" + base() + "\nfn use_it() -> f32 { return f(); }\n", "import cycle",
     extra={"shaders/common/selfish.wgsl": "#define_import_path toonbox::selfish\n⟦#import toonbox::selfish::f\nfn f() -> f32 { return f(); }\n"},
     path="shaders/common/selfish.wgsl")
case("import_module_with_error", "#import toonbox::broken_helper::helper\n" + base() + "\nfn use_it() -> f32 { return helper(); }\n", "expected",
     extra={"shaders/common/broken_helper.wgsl": "#define_import_path toonbox::broken_helper\n\nfn helper() -> f32 {\n    return 1.0 +⟦;\n}\n"},
     path="shaders/common/broken_helper.wgsl")
case("import_module_undefined_name", "#import toonbox::bad_helper::helper\n" + base() + "\nfn use_it() -> f32 { return helper(); }\n", "no definition in scope",
     extra={"shaders/common/bad_helper.wgsl": "#define_import_path toonbox::bad_helper\n\nfn helper() -> f32 {\n    return ⟦nothing;\n}\n"},
     path="shaders/common/bad_helper.wgsl")

# --- degenerate input
case("empty_file", "⟦", "missing entry point")
case("only_comments", "⟦// just a comment\n// and another\n", "missing entry point")
case("unbounded_loop", fs_body("    var x = 0.0;\n    ⟦loop {\n        x = x + 1.0;\n    }\n    out.color = vec4<f32>(x);\n    out.normal = vec4<f32>(x);\n"), "can never end")
case("unbounded_for", fs_body("    var x = 0.0;\n    ⟦for (;;) {\n        x = x + 1.0;\n    }\n    out.color = vec4<f32>(x);\n    out.normal = vec4<f32>(x);\n"), "can never end")
case("unbounded_loop_in_helper", base() + "\nfn spin() -> f32 {\n    var x = 1.0;\n    ⟦loop {\n        x = x * 2.0;\n    }\n    return x;\n}\n", "can never end")
case("deep_parentheses", fs_body("    let x = " + "(" * 255 + "⟦" + "(" * (10000 - 255) + "1.0" + ")" * 9999 + ";\n    out.color = vec4<f32>(x);\n    out.normal = vec4<f32>(x);\n"), "nested more than 256 deep")

out_dir = "tests/shaders/broken"
os.makedirs(out_dir, exist_ok=True)
for f in os.listdir(out_dir):
    os.remove(os.path.join(out_dir, f))
for i, (name, (text, message, path, extra)) in enumerate(cases.items()):
    files = {"shaders/scene/toon.wgsl": text, **extra}
    marked = [p for p, t in files.items() if "⟦" in t]
    assert marked == [path], (name, marked, path)
    t = files[path]
    at = t.index("⟦")
    line = t[:at].count("\n") + 1
    col = len(t[:at].split("\n")[-1]) + 1
    files[path] = t.replace("⟦", "", 1)
    body = f"// expect: {path}:{line}:{col} {message}\n" + files.pop("shaders/scene/toon.wgsl")
    for p, t in files.items():
        body += f"//// file: {p}\n{t}"
    with open(os.path.join(out_dir, f"{i:03}_{name}.wgsl"), "w") as fh:
        fh.write(body)
# Not valid UTF-8: a Latin-1 byte in a comment on line 3.
with open(os.path.join(out_dir, f"{len(cases):03}_non_utf8.wgsl"), "wb") as fh:
    fh.write(b"// expect: shaders/scene/toon.wgsl:2:7 not valid UTF-8\n// first line\n// caf\xe9 au lait \xff\xfe\n" + base().encode())
print(len(cases) + 1, "cases")
