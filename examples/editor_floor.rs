//! The floor of an editor frame: a bare eframe window of the editor's size that shows one texture
//! of the viewport's size and repaints every frame, with no panels, no toonbox renderer and no
//! document. `cargo run --release --example editor_floor -- 60` prints the median frame interval
//! over 60 frames; compare it with `TOONBOX_FRAME_TIMES=1 toonbox --exit-after-frames 60`.

use eframe::egui;

struct Floor {
    texture: Option<egui::TextureHandle>,
    frames: usize,
    exit_after: usize,
    last: std::time::Instant,
    intervals: Vec<f32>,
}

impl eframe::App for Floor {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = std::time::Instant::now();
        self.intervals
            .push(now.duration_since(self.last).as_secs_f32() * 1000.0);
        self.last = now;
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| {
                let size = ui.available_size();
                let texture = self.texture.get_or_insert_with(|| {
                    let (w, h) = (size.x.max(1.0) as usize, size.y.max(1.0) as usize);
                    let image =
                        egui::ColorImage::new([w, h], vec![egui::Color32::DARK_BLUE; w * h]);
                    ui.ctx()
                        .load_texture("floor", image, egui::TextureOptions::NEAREST)
                });
                ui.image((texture.id(), size));
            });
        self.frames += 1;
        if self.frames >= self.exit_after {
            let mut steady: Vec<f32> = self.intervals.iter().skip(5).copied().collect();
            steady.sort_by(f32::total_cmp);
            if let Some(median) = steady.get(steady.len() / 2) {
                println!(
                    "floor: {} frames measured; median frame {median:.1} ms",
                    steady.len()
                );
            }
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        } else {
            ui.ctx().request_repaint();
        }
    }
}

fn main() -> eframe::Result {
    let exit_after = std::env::args()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap_or(60);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1400.0, 860.0]),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: toonbox::app::wgpu_options(),
        ..Default::default()
    };
    eframe::run_native(
        "toonbox editor floor",
        options,
        Box::new(move |_| {
            Ok(Box::new(Floor {
                texture: None,
                frames: 0,
                exit_after,
                last: std::time::Instant::now(),
                intervals: Vec::new(),
            }))
        }),
    )
}
