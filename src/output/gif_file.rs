//! Animated GIFs drawn with plotters frame by frame, on one fixed palette: 64 greys (the white
//! ground, black axes and text and its smoothing, grey particles) and 192 viridis colours (the
//! colour scale). Mapping a frame to it is a lookup per pixel, where quantising each frame
//! afresh (plotters' own GIF backend, NeuQuant) took two thirds of the time of an animation.

use std::borrow::Cow;
use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use crate::base::error::{Error, Result};
use crate::output::chart::{self, Area, DrawResult};

/// Palette entries: the greys first, then the viridis colours.
const GREYS: usize = 64;
const COLOURS: usize = 256 - GREYS;

/// A looping GIF drawn to a temporary file beside `path`, renamed into place by `finish`
/// like every output; dropped unfinished, it removes the temporary file.
pub struct Gif {
    encoder: Option<gif::Encoder<BufWriter<File>>>,
    tmp: PathBuf,
    path: PathBuf,
    size: (u16, u16),
    /// Centiseconds each frame shows.
    delay: u16,
    /// The frame being drawn (RGB) and its palette indices.
    rgb: Vec<u8>,
    indices: Vec<u8>,
    palette: Vec<[u8; 3]>,
    /// The palette index of every colour met so far that is not a grey.
    nearest: HashMap<[u8; 3], u8>,
}

impl Gif {
    /// Starts the GIF at `path`, frames of `size` pixels shown `delay_ms` each.
    pub fn create(path: &Path, size: (u32, u32), delay_ms: u32) -> Result<Gif> {
        chart::register_font();
        let tmp = chart::temporary(path, "gif");
        let (Ok(w), Ok(h)) = (u16::try_from(size.0), u16::try_from(size.1)) else {
            return Err(chart::drawing_error(
                &tmp,
                "a GIF is at most 65535 pixels a side",
            ));
        };
        let palette: Vec<[u8; 3]> = (0..GREYS)
            .map(|k| [(k * 255 / (GREYS - 1)) as u8; 3])
            .chain((0..COLOURS).map(|k| {
                let c = ViridisRGB::get_color_normalized(k as f64, 0.0, (COLOURS - 1) as f64);
                [c.0, c.1, c.2]
            }))
            .collect();
        let file = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        let mut encoder = gif::Encoder::new(BufWriter::new(file), w, h, palette.as_flattened())
            .map_err(|e| chart::drawing_error(&tmp, e))?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(|e| chart::drawing_error(&tmp, e))?;
        let pixels = w as usize * h as usize;
        Ok(Gif {
            encoder: Some(encoder),
            tmp,
            path: path.to_path_buf(),
            size: (w, h),
            delay: (delay_ms.div_ceil(10)).min(u16::MAX as u32) as u16,
            rgb: vec![0; 3 * pixels],
            indices: vec![0; pixels],
            palette,
            nearest: HashMap::new(),
        })
    }

    /// Draws one frame on a white ground and appends it.
    pub fn frame(&mut self, draw: impl FnOnce(&Area) -> DrawResult) -> Result<()> {
        let size = (self.size.0 as u32, self.size.1 as u32);
        let drawn = (|| -> DrawResult {
            let root = BitMapBackend::with_buffer(&mut self.rgb, size).into_drawing_area();
            root.fill(&WHITE)?;
            draw(&root)?;
            root.present()?;
            Ok(())
        })();
        drawn.map_err(|e| chart::drawing_error(&self.tmp, e))?;
        self.index_pixels();
        let frame = gif::Frame {
            width: self.size.0,
            height: self.size.1,
            delay: self.delay,
            buffer: Cow::Borrowed(&self.indices),
            ..gif::Frame::default()
        };
        self.encoder
            .as_mut()
            .expect("a Gif has its encoder until finished")
            .write_frame(&frame)
            .map_err(|e| chart::drawing_error(&self.tmp, e))
    }

    /// Sets `indices` to the palette entry of each pixel of `rgb`: a grey's nearest grey, any
    /// other colour's nearest entry.
    fn index_pixels(&mut self) {
        let (palette, nearest) = (&self.palette, &mut self.nearest);
        let mut last = ([255u8; 3], (GREYS - 1) as u8);
        for (pixel, index) in self.rgb.chunks_exact(3).zip(&mut self.indices) {
            let c = [pixel[0], pixel[1], pixel[2]];
            if c != last.0 {
                let i = if c[0] == c[1] && c[1] == c[2] {
                    ((c[0] as usize * (GREYS - 1) + 127) / 255) as u8
                } else {
                    *nearest.entry(c).or_insert_with(|| closest(palette, c))
                };
                last = (c, i);
            }
            *index = last.1;
        }
    }

    /// Closes the GIF and renames it into place.
    pub fn finish(mut self) -> Result<()> {
        let encoder = self.encoder.take().expect("finished once");
        let writer = encoder
            .into_inner()
            .map_err(|e| chart::drawing_error(&self.tmp, e))?;
        writer
            .into_inner()
            .map_err(|e| Error::io(&self.tmp, e.into_error()))?;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::io(&self.path, e))
    }
}

impl Drop for Gif {
    fn drop(&mut self) {
        if self.encoder.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// The index of the palette entry nearest to `c` (squared RGB distance).
fn closest(palette: &[[u8; 3]], c: [u8; 3]) -> u8 {
    let distance =
        |p: &[u8; 3]| -> i32 { (0..3).map(|k| (p[k] as i32 - c[k] as i32).pow(2)).sum() };
    (0..palette.len())
        .min_by_key(|&k| distance(&palette[k]))
        .unwrap_or(0) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_decode_to_what_was_drawn_on_the_palette() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.gif");
        let mut gif = Gif::create(&path, (40, 30), 100).unwrap();
        let teal = ViridisRGB::get_color_normalized(0.37, 0.0, 1.0);
        for colour in [BLACK, teal] {
            gif.frame(|root| {
                root.draw(&Rectangle::new([(0, 0), (20, 30)], colour.filled()))?;
                Ok(())
            })
            .unwrap();
        }
        gif.finish().unwrap();
        assert!(!dir.path().join(".a.tmp.gif").exists());
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options.read_info(File::open(&path).unwrap()).unwrap();
        let mut seen = Vec::new();
        while let Some(frame) = decoder.read_next_frame().unwrap() {
            assert_eq!((frame.width, frame.height, frame.delay), (40, 30, 10));
            // A pixel of the rectangle and one of the white ground.
            let at = |x: usize, y: usize| frame.buffer[4 * (y * 40 + x)..][..3].to_vec();
            assert_eq!(at(30, 10), [255, 255, 255]);
            seen.push(at(5, 10));
        }
        assert_eq!(seen.len(), 2);
        assert_eq!(seen[0], [0, 0, 0]);
        let drift = (0..3)
            .map(|k| (seen[1][k] as i32 - [teal.0, teal.1, teal.2][k] as i32).abs())
            .max();
        assert!(
            drift <= Some(4),
            "a viridis colour is in the palette: {seen:?}"
        );
    }
}
