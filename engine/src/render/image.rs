//! RGBA8 pictures: PNG in and out, and the comparison golden-image tests use.

use std::io::BufWriter;
use std::path::Path;

/// An RGBA8 picture (sRGB), rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes.
    pub rgba: Vec<u8>,
}

/// How two pictures of the same size differ.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageDiff {
    /// Largest difference of one channel (0..255).
    pub max: u8,
    /// Mean absolute difference per channel.
    pub mean: f64,
    /// Pixels where some channel differs by more than the threshold given.
    pub pixels_over: usize,
    /// The difference, amplified, as a picture.
    pub picture: Image,
}

impl Image {
    /// Writes a PNG, atomically (a temporary file renamed into place).
    pub fn save_png(&self, path: &Path) -> std::io::Result<()> {
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let tmp = tempfile_in(dir, path)?;
        {
            let f = std::fs::File::create(&tmp)?;
            let mut enc = png::Encoder::new(BufWriter::new(f), self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
            let mut w = enc.write_header().map_err(std::io::Error::other)?;
            w.write_image_data(&self.rgba)
                .map_err(std::io::Error::other)?;
            w.finish().map_err(std::io::Error::other)?;
        }
        std::fs::rename(&tmp, path).inspect_err(|_| {
            let _ = std::fs::remove_file(&tmp);
        })
    }

    /// Reads an 8-bit RGB or RGBA PNG.
    pub fn load_png(path: &Path) -> std::io::Result<Image> {
        let f = std::io::BufReader::new(std::fs::File::open(path)?);
        let mut dec = png::Decoder::new(f);
        dec.set_transformations(png::Transformations::EXPAND);
        let mut r = dec.read_info().map_err(std::io::Error::other)?;
        let mut buf = vec![0; r.output_buffer_size().unwrap_or(0)];
        let info = r.next_frame(&mut buf).map_err(std::io::Error::other)?;
        let (w, h) = (info.width, info.height);
        let rgba = match (info.color_type, info.bit_depth) {
            (png::ColorType::Rgba, png::BitDepth::Eight) => buf[..(w * h * 4) as usize].to_vec(),
            (png::ColorType::Rgb, png::BitDepth::Eight) => buf[..(w * h * 3) as usize]
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect(),
            (c, d) => {
                return Err(std::io::Error::other(format!(
                    "{}: {c:?} {d:?} PNG, expected 8-bit RGB or RGBA",
                    path.display()
                )));
            }
        };
        Ok(Image {
            width: w,
            height: h,
            rgba,
        })
    }

    /// The colour at pixel `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y * self.width + x) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// How `self` differs from `other` (same size), counting pixels off by more than
    /// `threshold` in some channel; `None` when the sizes differ.
    pub fn diff(&self, other: &Image, threshold: u8) -> Option<ImageDiff> {
        if (self.width, self.height) != (other.width, other.height) {
            return None;
        }
        let mut max = 0u8;
        let mut sum = 0u64;
        let mut over = 0;
        let mut pic = Vec::with_capacity(self.rgba.len());
        for (a, b) in self.rgba.chunks_exact(4).zip(other.rgba.chunks_exact(4)) {
            let d = [0, 1, 2, 3].map(|k| a[k].abs_diff(b[k]));
            let m = *d.iter().max().expect("4 channels");
            max = max.max(m);
            sum += d.iter().map(|&x| x as u64).sum::<u64>();
            if m > threshold {
                over += 1;
            }
            let v = (m as u32 * 8).min(255) as u8;
            pic.extend_from_slice(&[v, if m > threshold { 0 } else { v }, 0, 255]);
        }
        Some(ImageDiff {
            max,
            mean: sum as f64 / self.rgba.len().max(1) as f64,
            pixels_over: over,
            picture: Image {
                width: self.width,
                height: self.height,
                rgba: pic,
            },
        })
    }
}

fn tempfile_in(dir: &Path, path: &Path) -> std::io::Result<std::path::PathBuf> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "image".into());
    Ok(dir.join(format!(".{name}.{}.tmp", std::process::id())))
}
