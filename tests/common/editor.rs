//! The editor under test (egui_kittest on the software adapter), shared by the editor's test
//! binaries.

use std::ops::{Deref, DerefMut};
use std::sync::{Mutex, MutexGuard};

use egui_kittest::Harness;
use toonbox::app::ToonApp;
use toonbox::document::{Document, SceneSource};

/// The editor under test, one at a time in this binary: each harness makes its own device, and the
/// GL run of this binary crashed once (SIGSEGV, in one of eight runs) with several llvmpipe
/// contexts working at once. Serial costs nothing here: two cores run one software-rendered editor
/// flat out.
pub struct Editor {
    // Dropped before the guard: the next test starts only once this device is gone.
    harness: Harness<'static, ToonApp>,
    _one_at_a_time: MutexGuard<'static, ()>,
}

impl Deref for Editor {
    type Target = Harness<'static, ToonApp>;
    fn deref(&self) -> &Self::Target {
        &self.harness
    }
}

impl DerefMut for Editor {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.harness
    }
}

pub fn harness(scene_file: Option<std::path::PathBuf>) -> Editor {
    static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());
    // A test that failed while holding it poisons it; the next one still runs.
    let guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // Fail loudly, with the reason, when there is no adapter.
    let _ = super::gpu();
    let source = SceneSource {
        scene: scene_file,
        ..Default::default()
    };
    let doc = Document::open(&source).expect("scene loads");
    let mut h = Harness::builder()
        .with_size(eframe::egui::Vec2::new(1280.0, 900.0))
        .wgpu_setup(toonbox::app::wgpu_setup())
        .build_eframe(move |cc| ToonApp::new(cc, doc).expect("the editor starts"));
    h.run();
    Editor {
        harness: h,
        _one_at_a_time: guard,
    }
}
