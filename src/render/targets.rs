//! The frame's render targets: lit colour (sRGB), view-space normal (16-bit float) and depth.

use super::context::Gpu;

pub use super::context::{COLOR_FORMAT, DEPTH_FORMAT, HDR_FORMAT, ID_FORMAT, NORMAL_FORMAT};

/// The format of the scene pass's colour target at `location` (colour, normal, id).
pub fn format_at(location: u32) -> wgpu::TextureFormat {
    match location {
        0 => COLOR_FORMAT,
        1 => NORMAL_FORMAT,
        _ => ID_FORMAT,
    }
}

/// About how many bytes a frame of one pixel takes on the GPU with colour target `color`: the
/// scene's four targets (colour, normal, id, depth), the post chain's two ping-pong outputs and
/// the final view's, and the jump-flood field's two. What a render checks against the machine's
/// memory before any GPU work (`offline::fits`); `info --memory` shows the measured figures.
pub fn frame_bytes_per_pixel(color: wgpu::TextureFormat) -> u64 {
    let texel = |f: wgpu::TextureFormat| f.block_copy_size(None).unwrap_or(16) as u64;
    let depth = texel(wgpu::TextureFormat::R32Float);
    let scene = texel(color) + texel(NORMAL_FORMAT) + texel(ID_FORMAT) + depth;
    let post = 3 * texel(color);
    let flood = 2 * texel(wgpu::TextureFormat::R32Uint);
    scene + post + flood
}

pub struct Targets {
    /// Different for every `Targets` made (what bind groups holding its views are cached by).
    pub generation: u64,
    pub width: u32,
    pub height: u32,
    pub color: wgpu::Texture,
    pub color_view: wgpu::TextureView,
    pub normal_view: wgpu::TextureView,
    pub id_view: wgpu::TextureView,
    /// Each pixel's object id (its index + 1; 0: no object), read back by the inspector's mask.
    pub id: wgpu::Texture,
    pub depth_view: wgpu::TextureView,
}

/// A 2D texture of the frame's size, one mip, one sample (every target and post-chain output).
pub fn frame_texture(
    gpu: &Gpu,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    gpu.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

impl Targets {
    /// The four targets' bytes, as `kind` (the frame's, or the inspector's own).
    pub fn memory(&self, m: &mut super::memory::MemoryUse, kind: super::memory::MemoryKind) {
        m.texture(kind, &self.color);
        m.view(kind, &self.normal_view);
        m.texture(kind, &self.id);
        m.view(kind, &self.depth_view);
    }

    pub fn new(gpu: &Gpu, width: u32, height: u32) -> Targets {
        let (width, height) = (width.max(1), height.max(1));
        let make = |label, format, usage| frame_texture(gpu, label, (width, height), format, usage);
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let color = make(
            "Targets::color",
            gpu.color_format,
            attach | wgpu::TextureUsages::COPY_SRC,
        );
        let normal = make("Targets::normal", NORMAL_FORMAT, attach);
        let depth = make("Targets::depth", DEPTH_FORMAT, attach);
        let id = make(
            "Targets::id",
            ID_FORMAT,
            attach | wgpu::TextureUsages::COPY_SRC,
        );
        static MADE: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        Targets {
            generation: MADE.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            width,
            height,
            color_view: color.create_view(&Default::default()),
            normal_view: normal.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            id_view: id.create_view(&Default::default()),
            color,
            id,
        }
    }

    /// A pass that draws over what is there: colour and depth loaded and kept (the sky, strokes,
    /// debug overlays).
    pub fn overlay_pass<'a>(
        &'a self,
        encoder: &'a mut wgpu::CommandEncoder,
        label: &'a str,
    ) -> wgpu::RenderPass<'a> {
        let keep = wgpu::Operations {
            load: wgpu::LoadOp::Load,
            store: wgpu::StoreOp::Store,
        };
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: keep,
            })],
            depth_stencil_attachment: super::gpu_util::depth_attachment(
                &self.depth_view,
                wgpu::LoadOp::Load,
            ),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }
}

/// The pipeline half of [`Targets::overlay_pass`]: draws `module`'s `vs_main` (no vertex buffers)
/// and `fs_main` over the lit colour, testing against the scene's depth without writing it. Sky,
/// silhouette strokes and the debug overlays all draw this way.
pub fn overlay_pipeline(
    gpu: &Gpu,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    topology: wgpu::PrimitiveTopology,
) -> wgpu::RenderPipeline {
    gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        // No culling: overlays (e.g. stroke quads) may wind either way.
        primitive: wgpu::PrimitiveState {
            topology,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(gpu.color_format.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}
