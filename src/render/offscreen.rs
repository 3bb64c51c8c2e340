//! Offscreen rendering: a texture of any size, readback with padded rows, PNG files.

use super::{Frame, FrameRenderer, Gpu, RenderError};
use std::path::Path;
use std::sync::mpsc;

/// An 8-bit RGBA image, rows top to bottom, no padding; colours in sRGB.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbaImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

impl RgbaImage {
    /// The pixel at (x, y), or None outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = ((y as usize) * (self.width as usize) + x as usize) * 4;
        let p = self.pixels.get(i..i + 4)?;
        Some([p[0], p[1], p[2], p[3]])
    }
}

/// Owns a target texture and a readback buffer, both reused while the size stays the same.
#[derive(Debug)]
pub struct OffscreenRenderer {
    frame_renderer: FrameRenderer,
    format: wgpu::TextureFormat,
    target: Option<Target>,
}

#[derive(Debug)]
struct Target {
    width: u32,
    height: u32,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
}

fn is_bgra(format: wgpu::TextureFormat) -> bool {
    matches!(
        format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    )
}

impl OffscreenRenderer {
    /// Pipelines for `format`: one of the 8-bit RGBA/BGRA formats, sRGB or not.
    pub fn new(gpu: &Gpu, format: wgpu::TextureFormat) -> Result<Self, RenderError> {
        use wgpu::TextureFormat as F;
        if !matches!(
            format,
            F::Rgba8Unorm | F::Rgba8UnormSrgb | F::Bgra8Unorm | F::Bgra8UnormSrgb
        ) {
            return Err(RenderError::UnsupportedFormat(format));
        }
        Ok(OffscreenRenderer {
            frame_renderer: FrameRenderer::new(&gpu.device, format)?,
            format,
            target: None,
        })
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    fn ensure_target(&mut self, gpu: &Gpu, width: u32, height: u32) -> Result<(), RenderError> {
        let max = gpu.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::InvalidSize { width, height, max });
        }
        if let Some(t) = &self.target
            && t.width == width
            && t.height == height
        {
            return Ok(());
        }
        let texture = target_texture(&gpu.device, "offscreen target", width, height, self.format);
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        // Buffer rows must be multiples of 256 bytes for texture-to-buffer copies.
        let padded_row = padded_row(width);
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        self.target = Some(Target {
            width,
            height,
            texture,
            view,
            readback,
            padded_row,
        });
        Ok(())
    }

    /// Renders the frame and waits for the GPU, without reading back (for timing).
    pub fn render_only(
        &mut self,
        gpu: &Gpu,
        frame: &Frame,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        self.submit(gpu, frame, width, height, false)?;
        Ok(())
    }

    /// Renders the frame into a `width`×`height` texture and returns its pixels as RGBA8.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        frame: &Frame,
        width: u32,
        height: u32,
    ) -> Result<RgbaImage, RenderError> {
        self.submit(gpu, frame, width, height, true)?;
        self.read_back(gpu)
    }

    fn submit(
        &mut self,
        gpu: &Gpu,
        frame: &Frame,
        width: u32,
        height: u32,
        copy: bool,
    ) -> Result<(), RenderError> {
        self.ensure_target(gpu, width, height)?;
        let Some(t) = &self.target else {
            return Err(RenderError::Gpu("offscreen target missing".into()));
        };
        let device = &gpu.device;
        // Catch validation errors here instead of wgpu's panicking default handler.
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("offscreen frame"),
        });
        let encoded = self.frame_renderer.encode(
            device,
            &gpu.queue,
            &mut encoder,
            &t.view,
            (width, height),
            frame,
        );
        if encoded.is_ok() && copy {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &t.texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &t.readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(t.padded_row),
                        rows_per_image: Some(height),
                    },
                },
                wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
            );
        }
        let index = encoded
            .is_ok()
            .then(|| gpu.queue.submit([encoder.finish()]));
        let oom_err = pollster::block_on(oom.pop());
        let val_err = pollster::block_on(validation.pop());
        encoded?;
        if let Some(e) = val_err.or(oom_err) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        device.poll(wgpu::PollType::Wait {
            submission_index: index,
            timeout: None,
        })?;
        Ok(())
    }

    fn read_back(&self, gpu: &Gpu) -> Result<RgbaImage, RenderError> {
        let Some(t) = &self.target else {
            return Err(RenderError::Readback("nothing rendered".into()));
        };
        map_unpadded(
            gpu,
            &t.readback,
            t.width,
            t.height,
            t.padded_row,
            is_bgra(self.format),
        )
    }
}

/// A texture to render into and read back.
pub fn target_texture(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    super::texture_2d(
        device,
        label,
        [width, height],
        format,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    )
}

/// Bytes per row of a texture copy: the row padded to wgpu's 256-byte alignment.
fn padded_row(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * 4).div_ceil(align) * align
}

/// Copies a whole 8-bit RGBA or BGRA texture (made with `COPY_SRC`) into memory as RGBA.
pub fn read_texture(gpu: &Gpu, texture: &wgpu::Texture) -> Result<RgbaImage, RenderError> {
    let (width, height) = (texture.width(), texture.height());
    let row = padded_row(width);
    let bytes = u64::from(row) * u64::from(height);
    let max = gpu.device.limits().max_buffer_size;
    if bytes > max {
        return Err(RenderError::Readback(format!(
            "a {width}×{height} image needs {} MiB, more than this device's buffer limit of {} MiB",
            bytes >> 20,
            max >> 20
        )));
    }
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("texture readback"),
        size: u64::from(row) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    gpu.queue.submit([encoder.finish()]);
    map_unpadded(gpu, &buffer, width, height, row, is_bgra(texture.format()))
}

/// Maps a readback buffer and drops the row padding (and swaps BGRA to RGBA).
fn map_unpadded(
    gpu: &Gpu,
    buffer: &wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
    bgra: bool,
) -> Result<RgbaImage, RenderError> {
    let slice = buffer.slice(..);
    let (tx, rx) = mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        // The receiver only goes away if we returned early; nothing to report then.
        let _ = tx.send(r);
    });
    gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let row = (width * 4) as usize;
    let mut pixels = Vec::with_capacity(row * height as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        for chunk in data.chunks(padded_row as usize).take(height as usize) {
            pixels.extend_from_slice(&chunk[..row]);
        }
    }
    buffer.unmap();
    if bgra {
        for px in pixels.chunks_exact_mut(4) {
            px.swap(0, 2);
        }
    }
    Ok(RgbaImage {
        width,
        height,
        pixels,
    })
}

/// Writes the image as an RGBA PNG, atomically (see [`crate::io::files`]).
pub fn write_png_atomic(path: &Path, image: &RgbaImage) -> Result<(), RenderError> {
    let io = |e: crate::io::files::FileError| RenderError::Io {
        path: path.to_path_buf(),
        source: e.into(),
    };
    let mut file = crate::io::files::AtomicFile::create(path).map_err(io)?;
    {
        let mut enc = png::Encoder::new(&mut file, image.width, image.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&image.pixels)?;
        writer.finish()?;
    }
    file.commit().map_err(io)
}

/// Reads an 8-bit RGBA PNG (as written by [`write_png_atomic`]).
pub fn read_png(path: &Path) -> Result<RgbaImage, RenderError> {
    let file = std::fs::File::open(path).map_err(|source| RenderError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info()?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| RenderError::PngLayout("image too large".into()))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf)?;
    if info.color_type != png::ColorType::Rgba || info.bit_depth != png::BitDepth::Eight {
        return Err(RenderError::PngLayout(format!(
            "{:?} {:?}, expected 8-bit RGBA",
            info.color_type, info.bit_depth
        )));
    }
    buf.truncate(info.buffer_size());
    Ok(RgbaImage {
        width: info.width,
        height: info.height,
        pixels: buf,
    })
}
