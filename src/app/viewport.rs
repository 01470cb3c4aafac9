//! The central viewport: the renderer's frame at the panel's pixel size (so resizing never stretches
//! it), re-encoded for egui by the present pass and shown as a native egui texture.

use eframe::egui;

use crate::render::Renderer;
use crate::render::present_pass::PresentPass;

/// What egui shows: a linear 8-bit texture holding sRGB-encoded values.
const UI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

pub struct Viewport {
    present: PresentPass,
    /// The frame re-encoded for egui, its view and egui id.
    shown: Option<(wgpu::Texture, wgpu::TextureView, egui::TextureId)>,
}

impl Viewport {
    pub fn new(device: &wgpu::Device) -> Viewport {
        Viewport {
            present: PresentPass::new(device, UI_FORMAT, true),
            shown: None,
        }
    }

    /// Copies the renderer's last frame into egui's texture; returns its id.
    pub fn texture(
        &mut self,
        rs: &eframe::egui_wgpu::RenderState,
        renderer: &Renderer,
    ) -> egui::TextureId {
        let targets = &renderer.targets;
        let stale = self
            .shown
            .as_ref()
            .is_none_or(|(t, _, _)| (t.width(), t.height()) != (targets.width, targets.height));
        if stale {
            let texture = rs.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("Viewport::shown"),
                size: wgpu::Extent3d {
                    width: targets.width,
                    height: targets.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: UI_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            let mut egui_renderer = rs.renderer.write();
            let id = match self.shown.take() {
                Some((_, _, id)) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        &rs.device,
                        &view,
                        wgpu::FilterMode::Nearest,
                        id,
                    );
                    id
                }
                None => egui_renderer.register_native_texture(
                    &rs.device,
                    &view,
                    wgpu::FilterMode::Nearest,
                ),
            };
            self.shown = Some((texture, view, id));
        }
        let Some((_, view, id)) = self.shown.as_ref() else {
            unreachable!("set above")
        };
        let mut encoder = rs
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("Viewport::present"),
            });
        self.present
            .record(&rs.device, &mut encoder, renderer.output_view(), view);
        rs.queue.submit([encoder.finish()]);
        *id
    }
}
