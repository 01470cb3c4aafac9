//! Copying a frame back to the CPU (for PNG export and tests). Rows of a texture-to-buffer copy
//! must be padded to 256 bytes; the padding is stripped here. Large frames come back in stripes of
//! rows, each through a buffer of at most `STRIPE_BYTES`, so every size up to the texture limit
//! reads back (one buffer for a 16384² frame would be over wgpu's buffer limit).

use super::context::Gpu;

/// The largest readback buffer (per stripe).
pub const STRIPE_BYTES: u64 = 64 * 1024 * 1024;

/// Reads an RGBA8 texture (mip 0) into tightly packed rows.
pub fn read_rgba8(gpu: &Gpu, texture: &wgpu::Texture) -> Result<Vec<u8>, String> {
    let max = STRIPE_BYTES.min(gpu.device.limits().max_buffer_size);
    read_rgba8_in_stripes(gpu, texture, max)
}

/// Like [`read_rgba8`], with buffers of at most `max_bytes` (tests pass small ones).
pub fn read_rgba8_in_stripes(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    max_bytes: u64,
) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(texture.width() as usize * 4 * texture.height() as usize);
    let float = texture.format() == wgpu::TextureFormat::Rgba16Float;
    read_rows(gpu, texture, max_bytes, |_, rows| match float {
        // A high-precision frame, as the sRGB bytes an 8-bit one would hold.
        true => {
            out.extend(linear_pixels(texture.format(), rows).flat_map(crate::color::srgb8_pixel))
        }
        false => out.extend_from_slice(rows),
    })?;
    Ok(out)
}

/// Reads a colour texture (RGBA8 sRGB or RGBA16 float) as linear RGBA floats, stripe by stripe.
pub fn read_rgba32f(gpu: &Gpu, texture: &wgpu::Texture) -> Result<image::Rgba32FImage, String> {
    let max = STRIPE_BYTES.min(gpu.device.limits().max_buffer_size);
    let mut out = Vec::with_capacity(texture.width() as usize * 4 * texture.height() as usize);
    read_rows(gpu, texture, max, |_, rows| {
        out.extend(linear_pixels(texture.format(), rows).flatten())
    })?;
    image::Rgba32FImage::from_raw(texture.width(), texture.height(), out)
        .ok_or_else(|| "the readback has the wrong size".to_string())
}

/// The linear RGBA of each pixel of tightly packed rows of `format` (RGBA8 sRGB, RGBA16 float;
/// alpha as it is).
pub fn linear_pixels(
    format: wgpu::TextureFormat,
    rows: &[u8],
) -> impl Iterator<Item = [f32; 4]> + '_ {
    let float = format == wgpu::TextureFormat::Rgba16Float;
    let size = if float { 8 } else { 4 };
    rows.chunks_exact(size).map(move |p| match float {
        true => std::array::from_fn(|c| {
            half::f16::from_bits(u16::from_le_bytes([p[2 * c], p[2 * c + 1]])).to_f32()
        }),
        false => {
            let l = |b: u8| crate::color::srgb_to_linear(b as f32 / 255.0);
            [l(p[0]), l(p[1]), l(p[2]), p[3] as f32 / 255.0]
        }
    })
}

/// Reads a texture stripe by stripe through one buffer of at most `max_bytes`, handing `each` the
/// stripe's first row and its tightly packed rows: what a frame too large to hold twice in memory
/// (a supersampled one) is read back through.
pub fn read_rows(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    max_bytes: u64,
    mut each: impl FnMut(u32, &[u8]),
) -> Result<(), String> {
    let (width, height) = (texture.width(), texture.height());
    let texel = texture.format().block_copy_size(None).unwrap_or(4);
    let unpadded = width * texel;
    let padded =
        unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let rows_per_stripe = (max_bytes / padded as u64).clamp(1, height as u64) as u32;
    let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback::buffer"),
        size: padded as u64 * rows_per_stripe as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut tight = Vec::with_capacity(unpadded as usize * rows_per_stripe as usize);
    let mut y = 0;
    while y < height {
        let rows = rows_per_stripe.min(height - y);
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback::encoder"),
            });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x: 0, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(rows),
                },
            },
            wgpu::Extent3d {
                width,
                height: rows,
                depth_or_array_layers: 1,
            },
        );
        gpu.queue.submit([encoder.finish()]);
        let data = map_read(gpu, &buffer, padded as u64 * rows as u64)?;
        tight.clear();
        for row in data.chunks(padded as usize) {
            tight.extend_from_slice(&row[..unpadded as usize]);
        }
        each(y, &tight);
        y += rows;
    }
    Ok(())
}

/// The first `len` bytes of a MAP_READ `buffer`, once the GPU work writing it is done (it waits).
pub fn map_read(gpu: &Gpu, buffer: &wgpu::Buffer, len: u64) -> Result<Vec<u8>, String> {
    let slice = buffer.slice(..len);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.wait();
    rx.recv()
        .map_err(|e| e.to_string())?
        .map_err(|e| format!("mapping the readback buffer failed: {e}"))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| e.to_string())?
        .to_vec();
    buffer.unmap();
    Ok(data)
}
