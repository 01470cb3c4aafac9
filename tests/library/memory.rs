//! GPU memory by kind (`Renderer::memory`): the frame targets at exactly their formats' bytes,
//! one post output per enabled pass, the flood's fields only while a pass reads them, and the
//! inspector's targets only once it has probed.

use crate::common;

use toonbox::document::ChainEdit;
use toonbox::document::{Document, SceneSource};
use toonbox::render::Renderer;
use toonbox::render::memory::MemoryKind;

const SIZE: (u32, u32) = (320, 192);

#[test]
fn memory_is_counted_by_kind_and_made_only_while_used() {
    let (_serial, gpu) = common::counting_gpu();
    let mut doc = Document::open(&SceneSource::default()).unwrap();
    let mut renderer = Renderer::new(gpu, doc.inputs(), SIZE.0, SIZE.1);
    let camera = doc.scene().camera(None).unwrap().clone();
    renderer.render(&camera);
    let pixels = (SIZE.0 * SIZE.1) as u64;
    let memory = renderer.memory();
    // Colour (rgba8), normal (rgba16f), id (rgba32uint), depth (f32).
    assert_eq!(memory.of(MemoryKind::Targets), pixels * (4 + 8 + 16 + 4));
    assert!(memory.of(MemoryKind::ShadowMaps) > 0 && memory.of(MemoryKind::Sky) > 0);
    assert_eq!(
        memory.of(MemoryKind::Flood),
        0,
        "no enabled pass reads the flood"
    );
    assert_eq!(memory.of(MemoryKind::Probe), 0, "nothing probed yet");
    // The default chain: three enabled passes, an rgba8 output each (the parameter buffers too).
    let enabled = doc.scene().post.iter().filter(|p| p.enabled).count() as u64;
    let outputs = memory.of(MemoryKind::Post);
    assert!(
        (enabled * pixels * 4..enabled * pixels * 4 + 64 * 1024).contains(&outputs),
        "{outputs} bytes for {enabled} passes"
    );
    assert_eq!(
        memory.total(),
        renderer.memory().total(),
        "counting changes nothing"
    );
    assert!(memory.table().contains("| total |"));

    // A pass that reads the flood: its fields appear; disabled again, they go.
    let wide = (doc.scene().post.len(), "shaders/post/wide_outline.wgsl");
    assert!(doc.edit_chain(ChainEdit::Add(wide.1.into())));
    let step = |doc: &mut Document, renderer: &mut Renderer| {
        let changes = doc.poll();
        renderer.apply(&changes, doc.inputs());
        renderer.render(&camera);
    };
    step(&mut doc, &mut renderer);
    let with_flood = renderer.memory();
    assert!(
        with_flood.of(MemoryKind::Flood) >= 2 * pixels * 4,
        "{}",
        with_flood.table()
    );
    assert!(
        with_flood.of(MemoryKind::Post) > outputs,
        "an output for the added pass"
    );
    assert!(doc.edit_chain(ChainEdit::Toggle(wide.0)));
    step(&mut doc, &mut renderer);
    let after = renderer.memory();
    assert_eq!(after.of(MemoryKind::Flood), 0, "{}", after.table());
    // Its output went with it: what stays is its parameter buffer.
    let kept = after.of(MemoryKind::Post) - outputs;
    assert!(
        kept < 4096,
        "{kept} bytes more than before the pass was added"
    );
}
