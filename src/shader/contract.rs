//! Pass contracts: what a pass's shader must provide so its pipeline can be built against the
//! pass's fixed layouts: entry points (name, stage, outputs) and the group/binding declarations.
//! A mismatch is reported with the binding and the expected type, before wgpu ever sees it.

use naga::{AddressSpace, ImageClass, ImageDimension, Module, ScalarKind, ShaderStage, TypeInner};

use crate::diagnostic::{Diagnostic, Severity};

/// What a binding must be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Resource {
    /// A uniform buffer of at most this many bytes (the pass uploads that much).
    Uniform {
        max_size: u32,
        /// One buffer holding every object's block, bound at a per-draw offset.
        dynamic: bool,
    },
    /// A sampled 2D texture of floats.
    Texture2d,
    /// A sampled 2D texture of unsigned integers.
    Texture2dUint,
    TextureCube,
    /// The depth buffer read as a 2D float texture with `textureLoad` (unfilterable: GL cannot
    /// load from a `texture_depth_2d`).
    DepthAsFloat,
    Sampler,
    /// The lights' shadow maps: `texture_depth_2d_array`, read with a comparison sampler.
    ShadowMaps,
    ComparisonSampler,
    /// A read-write storage buffer of at most this many bytes, fragment stage only (the pixel
    /// inspector's probe).
    Probe {
        max_size: u32,
    },
}

impl Resource {
    fn describe(self) -> String {
        match self {
            Resource::Uniform { max_size, .. } => {
                format!("var<uniform> of a struct of at most {max_size} bytes")
            }
            Resource::Texture2d => "texture_2d<f32>".into(),
            Resource::Texture2dUint => "texture_2d<u32>".into(),
            Resource::TextureCube => "texture_cube<f32>".into(),
            Resource::DepthAsFloat => {
                "texture_2d<f32> (the depth buffer; read it with textureLoad)".into()
            }
            Resource::Sampler => "sampler".into(),
            Resource::ShadowMaps => "texture_depth_2d_array".into(),
            Resource::ComparisonSampler => "sampler_comparison".into(),
            Resource::Probe { max_size } => {
                format!("var<storage, read_write> of a struct of at most {max_size} bytes")
            }
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub struct Slot {
    pub group: u32,
    pub binding: u32,
    pub name: &'static str,
    pub resource: Resource,
    /// The frame buffer this slot gives the pass, if it is one (what `Compiled::reads` reports).
    pub buffer: Option<FrameBuffer>,
}

/// The frame's buffers a screen-space pass may read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FrameBuffer {
    /// The previous pass's output (the lit scene for the first pass).
    Previous,
    Color,
    Depth,
    Normals,
    Ids,
    /// The jump-flood field: each pixel's nearest seed pixel (`render::flood_pass`), flooded as
    /// far as the reading node's `width` (and `softness`) parameters need, from the objects of its
    /// `group` parameter.
    Flood,
    /// Per object id: its material's line colour and width, and its outline group.
    Objects,
}

impl FrameBuffer {
    /// The scene's geometry buffers: a pass reading one of them finds edges (what the `edges` view
    /// runs).
    pub fn is_geometry(self) -> bool {
        matches!(
            self,
            FrameBuffer::Depth | FrameBuffer::Normals | FrameBuffer::Ids | FrameBuffer::Flood
        )
    }
}

#[derive(Debug, Clone, Copy)]
pub struct EntryPoint {
    pub name: &'static str,
    pub stage: ShaderStage,
    /// Fragment outputs: (location, WGSL type); ignored for vertex shaders.
    pub outputs: &'static [(u32, &'static str)],
}

/// A vertex input the pass's vertex buffer provides: location and vector width (f32 components).
pub type VertexInput = (u32, u32);

#[derive(Debug, Clone, Copy)]
pub struct Contract {
    pub pass: &'static str,
    pub entry_points: &'static [EntryPoint],
    pub slots: &'static [Slot],
    pub vertex_inputs: &'static [VertexInput],
    /// The pass draws after the shared full-screen vertex shader (its file has no vertex stage).
    pub shared_vertex: bool,
    /// The pass tests (and writes) the scene's depth buffer.
    pub depth_test: bool,
}

const fn slot(group: u32, binding: u32, name: &'static str, resource: Resource) -> Slot {
    Slot {
        group,
        binding,
        name,
        resource,
        buffer: None,
    }
}

/// A slot holding one of the frame's buffers.
const fn frame_buffer(
    binding: u32,
    name: &'static str,
    resource: Resource,
    buffer: FrameBuffer,
) -> Slot {
    Slot {
        group: 0,
        binding,
        name,
        resource,
        buffer: Some(buffer),
    }
}

const fn uniform(max_size: u32) -> Resource {
    Resource::Uniform {
        max_size,
        dynamic: false,
    }
}

const FRAME: Resource = uniform(336);
/// `render::uniforms::ShadowsUniform` and `MaterialUniform`.
const SHADOWS: u32 = 3280;
/// `render::probe::ProbeData` (the pixel inspector's storage buffer).
pub const PROBE: u32 = 3360;
const MATERIAL: u32 = 304;

pub const SCENE: Contract = Contract {
    pass: "scene pass (shaders/scene/toon.wgsl)",
    entry_points: &[
        EntryPoint {
            name: "vs_main",
            stage: ShaderStage::Vertex,
            outputs: &[],
        },
        EntryPoint {
            name: "fs_main",
            stage: ShaderStage::Fragment,
            outputs: &[(0, "vec4<f32>"), (1, "vec4<f32>"), (2, "vec4<u32>")],
        },
    ],
    slots: &[
        slot(0, 0, "frame", FRAME),
        slot(0, 1, "lights", uniform(2064)),
        slot(0, 2, "ramp_atlas", Resource::Texture2d),
        slot(0, 3, "ramp_sampler", Resource::Sampler),
        slot(0, 4, "material_sampler", Resource::Sampler),
        slot(0, 5, "shadows", uniform(SHADOWS)),
        slot(0, 6, "shadow_maps", Resource::ShadowMaps),
        slot(0, 7, "shadow_sampler", Resource::ComparisonSampler),
        slot(1, 0, "material", uniform(MATERIAL)),
        slot(1, 1, "albedo_map", Resource::Texture2d),
        slot(1, 2, "normal_map", Resource::Texture2d),
        slot(1, 3, "matcap_map", Resource::Texture2d),
        slot(1, 4, "matcap_mask", Resource::Texture2d),
        slot(1, 5, "face_shadow_map", Resource::Texture2d),
        slot(
            2,
            0,
            "object",
            Resource::Uniform {
                max_size: 256,
                dynamic: true,
            },
        ),
        slot(3, 0, "probe", Resource::Probe { max_size: PROBE }),
        slot(3, 1, "probe_depth", Resource::DepthAsFloat),
    ],
    vertex_inputs: &[(0, 3), (1, 3), (2, 2), (3, 4), (4, 4)],
    shared_vertex: false,
    depth_test: true,
};

pub const SKY: Contract = Contract {
    pass: "sky pass (shaders/scene/sky.wgsl)",
    entry_points: &[
        EntryPoint {
            name: "vs_main",
            stage: ShaderStage::Vertex,
            outputs: &[],
        },
        EntryPoint {
            name: "fs_main",
            stage: ShaderStage::Fragment,
            outputs: &[(0, "vec4<f32>")],
        },
    ],
    slots: &[
        slot(0, 0, "frame", FRAME),
        slot(0, 1, "sky", Resource::TextureCube),
        slot(0, 2, "sky_sampler", Resource::Sampler),
    ],
    vertex_inputs: &[],
    shared_vertex: false,
    depth_test: true,
};

pub const PRESENT: Contract = Contract {
    pass: "present pass (shaders/scene/present.wgsl)",
    entry_points: &[
        EntryPoint {
            name: "vs_main",
            stage: ShaderStage::Vertex,
            outputs: &[],
        },
        EntryPoint {
            name: "fs_copy",
            stage: ShaderStage::Fragment,
            outputs: &[(0, "vec4<f32>")],
        },
        EntryPoint {
            name: "fs_encode_srgb",
            stage: ShaderStage::Fragment,
            outputs: &[(0, "vec4<f32>")],
        },
    ],
    slots: &[
        frame_buffer(0, "source", Resource::Texture2d, FrameBuffer::Previous),
        slot(0, 1, "source_sampler", Resource::Sampler),
    ],
    vertex_inputs: &[],
    shared_vertex: false,
    depth_test: false,
};

/// A post-processing pass: `fs_main` after the shared full-screen vertex shader; group 0 is fixed,
/// group 1 binding 0 is the pass's own optional `Params` uniform.
pub const POST: Contract = Contract {
    pass: "post pass (shaders/post/*)",
    entry_points: &[EntryPoint {
        name: "fs_main",
        stage: ShaderStage::Fragment,
        outputs: &[(0, "vec4<f32>")],
    }],
    slots: &[
        slot(0, 0, "frame", FRAME),
        frame_buffer(1, "previous", Resource::Texture2d, FrameBuffer::Previous),
        frame_buffer(2, "scene_color", Resource::Texture2d, FrameBuffer::Color),
        frame_buffer(3, "scene_depth", Resource::DepthAsFloat, FrameBuffer::Depth),
        frame_buffer(4, "scene_normal", Resource::Texture2d, FrameBuffer::Normals),
        frame_buffer(5, "scene_id", Resource::Texture2dUint, FrameBuffer::Ids),
        slot(0, 6, "post_sampler", Resource::Sampler),
        frame_buffer(
            7,
            "scene_flood",
            Resource::Texture2dUint,
            FrameBuffer::Flood,
        ),
        frame_buffer(
            8,
            "scene_objects",
            Resource::Texture2dUint,
            FrameBuffer::Objects,
        ),
        slot(1, 0, "params", uniform(16384)),
    ],
    vertex_inputs: &[],
    shared_vertex: true,
    depth_test: false,
};

/// Byte offset of the first `needle` in `source` outside `//` comments, if any.
pub(crate) fn find_code(source: &str, needle: &str) -> Option<usize> {
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or("");
        if let Some(i) = code.find(needle) {
            return Some(offset + i);
        }
        offset += line.len();
    }
    None
}

/// Checks `module` (compiled from `source`, the user's file `path`) against `contract`.
pub fn check(contract: &Contract, module: &Module, source: &str, path: &str) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let error_at = |at: Option<usize>, message: String, label: &str, notes: Vec<String>| {
        let at = at.unwrap_or(0);
        Diagnostic::at(path, source, at..at, Severity::Error, message, label, notes)
    };
    for expected in contract.entry_points {
        let found = module.entry_points.iter().find(|e| e.name == expected.name);
        let Some(entry) = found else {
            let same_stage: Vec<&str> = module
                .entry_points
                .iter()
                .filter(|e| e.stage == expected.stage)
                .map(|e| e.name.as_str())
                .collect();
            let at = same_stage.first().and_then(|n| find_function(source, n));
            let mut notes = vec![format!(
                "the {} needs a {:?} entry point named `{}`",
                contract.pass, expected.stage, expected.name
            )];
            if !same_stage.is_empty() {
                notes.push(format!(
                    "found {:?} entry point(s): {}",
                    expected.stage,
                    same_stage.join(", ")
                ));
            }
            out.push(error_at(
                at,
                format!("missing entry point `{}`", expected.name),
                "",
                notes,
            ));
            continue;
        };
        let at = find_function(source, expected.name);
        if entry.stage != expected.stage {
            out.push(error_at(
                at,
                format!(
                    "`{}` must be a {:?} entry point, but it is declared {:?}",
                    expected.name, expected.stage, entry.stage
                ),
                "wrong stage",
                vec![],
            ));
            continue;
        }
        if expected.stage == ShaderStage::Fragment {
            let locations = fragment_outputs(module, &entry.function);
            let wanted: Vec<(u32, String)> = expected
                .outputs
                .iter()
                .map(|&(l, t)| (l, t.to_string()))
                .collect();
            if locations != wanted {
                let show = |v: &[(u32, String)]| {
                    if v.is_empty() {
                        "nothing".to_string()
                    } else {
                        v.iter()
                            .map(|(l, t)| format!("@location({l}) {t}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                };
                out.push(error_at(
                    at,
                    format!(
                        "`{}` must return {}, but returns {}",
                        expected.name,
                        show(&wanted),
                        show(&locations)
                    ),
                    "wrong output type",
                    vec![format!("the {} renders into those targets", contract.pass)],
                ));
            }
        }
        if expected.stage == ShaderStage::Vertex {
            // Inputs are arguments or members of struct arguments.
            let mut inputs = Vec::new();
            for arg in &entry.function.arguments {
                match (&arg.binding, &module.types[arg.ty].inner) {
                    (Some(b), _) => inputs.push((b.clone(), arg.ty)),
                    (None, TypeInner::Struct { members, .. }) => inputs.extend(
                        members
                            .iter()
                            .filter_map(|m| m.binding.clone().map(|b| (b, m.ty))),
                    ),
                    _ => {}
                }
            }
            for (binding, ty) in inputs {
                let naga::Binding::Location { location, .. } = binding else {
                    continue;
                };
                let width = vector_width(&module.types[ty].inner);
                let provided = contract.vertex_inputs.iter().find(|(l, _)| *l == location);
                // WebGPU fills missing components, so any float width reads the buffer.
                if provided.is_none() || width.is_none() {
                    let expected_text = provided.map_or(
                        "absent: the vertex buffers have locations 0..=4".to_string(),
                        |(_, w)| {
                            format!(
                                "f32 or a vector of f32 (the buffer holds vec{w}<f32>), not {}",
                                type_name(module, ty)
                            )
                        },
                    );
                    let at = find_code(source, &format!("@location({location})")).or(at);
                    out.push(error_at(at, format!("vertex input @location({location}) is {expected_text}"), "", vec![
                        "the vertex layout is position: vec3, normal: vec3, uv: vec2, tangent: vec4, tint: vec4 at locations 0..=4".into(),
                    ]));
                }
            }
        }
    }
    for (_, var) in module.global_variables.iter() {
        let Some(binding) = &var.binding else {
            continue;
        };
        let at = binding_position(source, binding.group, binding.binding);
        let Some(slot) = contract
            .slots
            .iter()
            .find(|s| s.group == binding.group && s.binding == binding.binding)
        else {
            let slots: Vec<String> = contract
                .slots
                .iter()
                .map(|s| format!("@group({}) @binding({}) {}", s.group, s.binding, s.name))
                .collect();
            out.push(error_at(
                at,
                format!(
                    "@group({}) @binding({}) is not part of the {} layout",
                    binding.group, binding.binding, contract.pass
                ),
                "unknown binding",
                vec![format!("the layout has: {}", slots.join(", "))],
            ));
            continue;
        };
        if let Err(found) = matches(slot.resource, module, var) {
            out.push(error_at(
                at,
                format!(
                    "@group({}) @binding({}) (`{}`) must be {}, found {found}",
                    slot.group,
                    slot.binding,
                    slot.name,
                    slot.resource.describe()
                ),
                "binding does not match the pass layout",
                vec![],
            ));
        }
    }
    out
}

/// Byte offset of the name in `fn name`, outside comments.
fn find_function(source: &str, name: &str) -> Option<usize> {
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or("");
        for (i, _) in code.match_indices("fn ") {
            let rest = code[i + 3..].trim_start();
            let name_at = i + 3 + (code[i + 3..].len() - rest.len());
            let ident: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if ident == name && (i == 0 || !code.as_bytes()[i - 1].is_ascii_alphanumeric()) {
                return Some(offset + name_at);
            }
        }
        offset += line.len();
    }
    None
}

/// Byte offset of the declaration carrying `@group(g) @binding(b)` (on one line, either order).
fn binding_position(source: &str, group: u32, binding: u32) -> Option<usize> {
    let (g, b) = (format!("@group({group})"), format!("@binding({binding})"));
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or("");
        if code.contains(&g) && code.contains(&b) {
            return Some(offset + code.find('@').unwrap_or(0));
        }
        offset += line.len();
    }
    None
}

fn vector_width(inner: &TypeInner) -> Option<u32> {
    match inner {
        TypeInner::Scalar(s) if s.kind == ScalarKind::Float => Some(1),
        TypeInner::Vector { size, scalar } if scalar.kind == ScalarKind::Float => {
            Some(*size as u32)
        }
        _ => None,
    }
}

fn type_name(module: &Module, ty: naga::Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    match &t.inner {
        TypeInner::Vector { size, scalar } => {
            format!("vec{}<{}>", *size as u32, scalar_name(scalar))
        }
        TypeInner::Scalar(s) => scalar_name(s),
        other => t.name.clone().unwrap_or_else(|| format!("{other:?}")),
    }
}

fn scalar_name(s: &naga::Scalar) -> String {
    match s.kind {
        ScalarKind::Float => format!("f{}", s.width * 8),
        ScalarKind::Sint => format!("i{}", s.width * 8),
        ScalarKind::Uint => format!("u{}", s.width * 8),
        ScalarKind::Bool => "bool".into(),
        _ => format!("{:?}", s.kind),
    }
}

/// The (location, type) of each value a fragment entry point returns.
fn fragment_outputs(module: &Module, function: &naga::Function) -> Vec<(u32, String)> {
    let Some(result) = &function.result else {
        return vec![];
    };
    let mut out = Vec::new();
    match (&result.binding, &module.types[result.ty].inner) {
        (Some(naga::Binding::Location { location, .. }), _) => {
            out.push((*location, type_name(module, result.ty)))
        }
        (None, TypeInner::Struct { members, .. }) => {
            for m in members {
                if let Some(naga::Binding::Location { location, .. }) = m.binding {
                    out.push((location, type_name(module, m.ty)));
                }
            }
        }
        _ => {}
    }
    out.sort();
    out
}

fn matches(resource: Resource, module: &Module, var: &naga::GlobalVariable) -> Result<(), String> {
    let inner = &module.types[var.ty].inner;
    let describe = || match (var.space, inner) {
        (AddressSpace::Uniform, _) => format!("var<uniform> {}", type_name(module, var.ty)),
        (AddressSpace::Storage { .. }, _) => format!("var<storage> {}", type_name(module, var.ty)),
        (_, TypeInner::Image { dim, class, .. }) => format!("a {dim:?} {class:?} texture"),
        (_, TypeInner::Sampler { comparison: true }) => "sampler_comparison".into(),
        (_, TypeInner::Sampler { .. }) => "sampler".into(),
        _ => type_name(module, var.ty),
    };
    let ok = match resource {
        Resource::Uniform { max_size, .. } => {
            var.space == AddressSpace::Uniform && inner.size(module.to_ctx()) <= max_size
        }
        Resource::Texture2d => is_sampled_image(inner, ImageDimension::D2, ScalarKind::Float),
        Resource::Texture2dUint => is_sampled_image(inner, ImageDimension::D2, ScalarKind::Uint),
        Resource::TextureCube => is_sampled_image(inner, ImageDimension::Cube, ScalarKind::Float),
        Resource::DepthAsFloat => is_sampled_image(inner, ImageDimension::D2, ScalarKind::Float),
        Resource::Sampler => matches!(inner, TypeInner::Sampler { comparison: false }),
        Resource::ShadowMaps => matches!(
            inner,
            TypeInner::Image {
                dim: ImageDimension::D2,
                arrayed: true,
                class: ImageClass::Depth { multi: false }
            }
        ),
        Resource::ComparisonSampler => matches!(inner, TypeInner::Sampler { comparison: true }),
        Resource::Probe { max_size } => {
            matches!(var.space, AddressSpace::Storage { .. })
                && inner.size(module.to_ctx()) <= max_size
        }
    };
    if ok {
        Ok(())
    } else if let (Resource::Uniform { .. }, AddressSpace::Uniform) = (resource, var.space) {
        Err(format!(
            "{} of {} bytes",
            describe(),
            inner.size(module.to_ctx())
        ))
    } else {
        Err(describe())
    }
}

/// Whether `inner` is a single-sampled, non-arrayed texture of `dim` holding `kind` values.
fn is_sampled_image(inner: &TypeInner, dim: ImageDimension, kind: ScalarKind) -> bool {
    matches!(
        inner,
        TypeInner::Image { dim: d, arrayed: false, class: ImageClass::Sampled { kind: k, multi: false } }
            if *d == dim && *k == kind
    )
}
