//! Small GPU helpers every pass shares: shader modules from validated naga modules, buffers and
//! textures with contents, layout entries, the mesh vertex layout, and bind group layouts built
//! from a pass contract (the same builder serves drawing and `toonbox check`, so what `check`
//! passes is what draws).

use super::context::Gpu;
use crate::scene::assets::Image;
use crate::scene::mesh::MeshVertex;
use crate::shader::Compiled;
use crate::shader::contract::{Contract, Resource};

/// A wgpu shader module from a compiled (already validated) naga module.
pub(crate) fn shader_module(
    device: &wgpu::Device,
    label: &str,
    shader: &Compiled,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(shader.module.clone())),
    })
}

/// Mesh vertex attributes at locations 0–3 (position, normal, uv, tangent), as `MeshVertex` lays
/// them out.
const MESH_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4];

/// The vertex buffer layout of every mesh the scene pass draws (and user vertex shaders get).
pub(crate) fn mesh_vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<MeshVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &MESH_ATTRIBUTES,
    }
}

const TINT_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![4 => Float32x4];

/// The scene pass's second vertex buffer: each vertex's albedo tint (a glTF model's `COLOR_0`,
/// linear RGBA; white for meshes whose vertex colours are not colours, such as OBJ's hull widths).
pub(crate) fn tint_vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: 16,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &TINT_ATTRIBUTES,
    }
}

/// A layout entry for a 2D texture of unsigned integers read with `textureLoad` (ids, flood
/// fields).
pub(crate) fn uint_texture(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Uint,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A uniform-buffer layout entry (dynamic: the offset is given at draw time).
pub(crate) fn uniform(
    binding: u32,
    visibility: wgpu::ShaderStages,
    dynamic: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A depth attachment that keeps what is drawn (`load`: clear to a value or keep the contents).
pub(crate) fn depth_attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<f32>,
) -> Option<wgpu::RenderPassDepthStencilAttachment<'_>> {
    Some(wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        }),
        stencil_ops: None,
    })
}

/// A render pass drawing into one colour target (no depth), cleared to `clear` first: what every
/// full-screen pass opens.
pub(crate) fn color_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    clear: wgpu::Color,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// A full-screen pipeline: `vertex`'s `vs_main` (three vertices, no buffers), `fragment`'s
/// `entry` into one target of `format`, no depth, with `constants` for the shader's overrides.
pub(crate) fn screen_pipeline(
    gpu: &Gpu,
    label: &str,
    layout: &wgpu::PipelineLayout,
    (vertex, fragment, entry): (&wgpu::ShaderModule, &wgpu::ShaderModule, &str),
    format: wgpu::TextureFormat,
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    let options = wgpu::PipelineCompilationOptions {
        constants,
        ..Default::default()
    };
    gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: vertex,
            entry_point: Some("vs_main"),
            compilation_options: options.clone(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: fragment,
            entry_point: Some(entry),
            compilation_options: options,
            targets: &[Some(format.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Uploads a buffer with contents.
pub(crate) fn buffer(
    gpu: &Gpu,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    gpu.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage,
    })
}

/// Uploads an RGBA8 image with a CPU-built mip chain (so minified bricks don't shimmer).
pub(crate) fn upload_image(
    gpu: &Gpu,
    label: &str,
    image: &Image,
    format: wgpu::TextureFormat,
    mips: bool,
) -> wgpu::TextureView {
    let levels = if mips {
        32 - image.width.max(image.height).max(1).leading_zeros()
    } else {
        1
    };
    let texture = gpu.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: image.width,
            height: image.height,
            depth_or_array_layers: 1,
        },
        mip_level_count: levels,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let mut level = image::RgbaImage::from_raw(image.width, image.height, image.rgba.clone());
    for mip in 0..levels {
        let Some(img) = &level else { break };
        gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: mip,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            img.as_raw(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * img.width()),
                rows_per_image: Some(img.height()),
            },
            wgpu::Extent3d {
                width: img.width(),
                height: img.height(),
                depth_or_array_layers: 1,
            },
        );
        let (w, h) = ((img.width() / 2).max(1), (img.height() / 2).max(1));
        level = Some(image::imageops::resize(
            img,
            w,
            h,
            image::imageops::FilterType::Triangle,
        ));
    }
    texture.create_view(&Default::default())
}

fn binding_type(resource: Resource) -> wgpu::BindingType {
    let texture = |sample_type, view_dimension| wgpu::BindingType::Texture {
        sample_type,
        view_dimension,
        multisampled: false,
    };
    match resource {
        Resource::Uniform { dynamic, .. } => wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        Resource::Texture2d => texture(
            wgpu::TextureSampleType::Float { filterable: true },
            wgpu::TextureViewDimension::D2,
        ),
        Resource::Texture2dUint => texture(
            wgpu::TextureSampleType::Uint,
            wgpu::TextureViewDimension::D2,
        ),
        Resource::TextureCube => texture(
            wgpu::TextureSampleType::Float { filterable: true },
            wgpu::TextureViewDimension::Cube,
        ),
        Resource::DepthAsFloat => texture(
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D2,
        ),
        Resource::Sampler => wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        Resource::ShadowMaps => texture(
            wgpu::TextureSampleType::Depth,
            wgpu::TextureViewDimension::D2Array,
        ),
        Resource::ComparisonSampler => {
            wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison)
        }
        Resource::Probe { .. } => wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: false },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
    }
}

/// One bind group layout per group the contract names, in group order.
pub fn bind_group_layouts(
    device: &wgpu::Device,
    contract: &Contract,
) -> Vec<wgpu::BindGroupLayout> {
    let groups = contract
        .slots
        .iter()
        .map(|s| s.group)
        .max()
        .map_or(0, |g| g + 1);
    (0..groups)
        .map(|group| {
            let entries: Vec<wgpu::BindGroupLayoutEntry> = contract
                .slots
                .iter()
                .filter(|s| s.group == group)
                .map(|s| wgpu::BindGroupLayoutEntry {
                    binding: s.binding,
                    // Vertex shaders may not write storage.
                    visibility: match s.resource {
                        Resource::Probe { .. } => wgpu::ShaderStages::FRAGMENT,
                        _ => wgpu::ShaderStages::VERTEX_FRAGMENT,
                    },
                    ty: binding_type(s.resource),
                    count: None,
                })
                .collect();
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(contract.pass),
                entries: &entries,
            })
        })
        .collect()
}
