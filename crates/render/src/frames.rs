//! Frames to files: a PNG sequence (`frame_00000.png` …) encoded on a second
//! thread while the next frame renders, the frame size parser every command
//! shares, and the video assembled by ffmpeg.
//!
//! The caller draws each frame (a [`crate::Headless`] renderer, or the
//! viewer's whole window off-screen) as RGBA bytes; [`write_png_frames`] only
//! numbers, encodes and writes them, with a progress bar on a terminal.

use super::{encode_png, RenderError};
use std::path::{Path, PathBuf};

/// Errors writing frames or the video.
#[derive(Debug, thiserror::Error)]
pub enum FramesError {
    /// Drawing a frame failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A folder or file could not be written.
    #[error("{path}: {cause}")]
    Io {
        /// The folder or file.
        path: String,
        /// Why.
        cause: std::io::Error,
    },
    /// The encoder thread died (a bug).
    #[error("frames: the PNG encoder thread panicked")]
    EncoderPanicked,
    /// A frame rate outside (0, 1000] frames per second.
    #[error("--fps {fps}: must be a number of frames per second in (0, 1000]")]
    Fps {
        /// The rate given.
        fps: f64,
    },
    /// No ffmpeg to assemble the video with.
    #[error("--video {video}: ffmpeg is not on the PATH; install it (`apt-get install -y ffmpeg`), or leave --video out and assemble {frames}/frame_%05d.png yourself")]
    NoFfmpeg {
        /// The video asked for.
        video: String,
        /// The folder of frames.
        frames: String,
    },
    /// ffmpeg ran and failed.
    #[error("--video {video}: ffmpeg failed ({status})")]
    Ffmpeg {
        /// The video asked for.
        video: String,
        /// ffmpeg's exit status.
        status: String,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> FramesError + '_ {
    move |cause| FramesError::Io {
        path: path.display().to_string(),
        cause,
    }
}

/// Check a frame rate: finite and in (0, 1000] frames per second.
pub fn check_fps(fps: f64) -> Result<f64, FramesError> {
    if fps.is_finite() && fps > 0.0 && fps <= 1000.0 {
        Ok(fps)
    } else {
        Err(FramesError::Fps { fps })
    }
}

/// A frame size that does not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected WIDTHxHEIGHT in pixels, each from 1 to {MAX_SIDE_PX} (the largest texture a GPU must support), e.g. 1280x720")]
pub struct SizeError;

/// The longest side of a frame, px: the largest 2D texture every wgpu
/// adapter supports (`max_texture_dimension_2d` of the downlevel limits).
pub const MAX_SIDE_PX: u32 = 8192;

/// `WIDTHxHEIGHT` (e.g. `1280x720`) as two whole numbers, each 1 … [`MAX_SIDE_PX`].
pub fn parse_size(text: &str) -> Result<(u32, u32), SizeError> {
    text.split_once('x')
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
        .filter(|&(w, h)| (1..=MAX_SIDE_PX).contains(&w) && (1..=MAX_SIDE_PX).contains(&h))
        .ok_or(SizeError)
}

/// ffmpeg on the PATH, or the error a `--video` into `video` from the frames
/// in `frames_dir` gets without it (asked before any frame is drawn, so a
/// run without it writes nothing).
pub fn find_ffmpeg(video: &Path, frames_dir: &Path) -> Result<PathBuf, FramesError> {
    std::env::var_os("PATH")
        .and_then(|p| {
            std::env::split_paths(&p)
                .map(|d| d.join("ffmpeg"))
                .find(|f| f.is_file())
        })
        .ok_or_else(|| FramesError::NoFfmpeg {
            video: video.display().to_string(),
            frames: frames_dir.display().to_string(),
        })
}

/// Draw `frames` frames of `width`×`height` with `draw(index, t_s)` (frame `f` at
/// `t = f / fps`) and write them to `dir/frame_00000.png` …, encoding on a
/// second thread. `dir` is created if missing. Returns the wall time, s.
pub fn write_png_frames(
    dir: &Path,
    frames: usize,
    fps: f64,
    (width, height): (u32, u32),
    mut draw: impl FnMut(usize, f64) -> Result<Vec<u8>, RenderError>,
) -> Result<f64, FramesError> {
    use std::io::IsTerminal;
    let fps = check_fps(fps)?;
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let (tx, rx) = std::sync::mpsc::sync_channel::<(PathBuf, Vec<u8>)>(4);
    let encoder = std::thread::spawn(move || -> Result<(), FramesError> {
        for (path, rgba) in rx {
            let file = std::fs::File::create(&path).map_err(io_err(&path))?;
            encode_png(&rgba, width, height, std::io::BufWriter::new(file))
                .map_err(|e| io_err(&path)(std::io::Error::other(e)))?;
        }
        Ok(())
    });
    // A progress bar on a terminal; nothing when stderr is a pipe or a file.
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(frames as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "rendering {bar:40} {pos}/{len} frames, {per_sec}, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let started = std::time::Instant::now();
    let mut result = Ok(());
    for f in 0..frames {
        match draw(f, f as f64 / fps) {
            Ok(rgba) => {
                if tx
                    .send((dir.join(format!("frame_{f:05}.png")), rgba))
                    .is_err()
                {
                    break; // the encoder stopped: its error is reported below
                }
            }
            Err(e) => {
                result = Err(FramesError::from(e));
                break;
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    drop(tx);
    encoder.join().map_err(|_| FramesError::EncoderPanicked)??;
    result?;
    Ok(started.elapsed().as_secs_f64())
}

/// Encode `dir/frame_%05d.png` at `fps` into `video` with ffmpeg from the PATH
/// (H.264-compatible yuv420p, sides padded to even).
pub fn encode_video(dir: &Path, fps: f64, video: &Path) -> Result<(), FramesError> {
    let ffmpeg = find_ffmpeg(video, dir)?;
    let status = std::process::Command::new(ffmpeg)
        .args(["-y", "-loglevel", "error", "-framerate"])
        .arg(format!("{fps}"))
        .arg("-i")
        .arg(dir.join("frame_%05d.png"))
        .args([
            "-pix_fmt",
            "yuv420p",
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
        ])
        .arg(video)
        .status()
        .map_err(io_err(video))?;
    if !status.success() {
        return Err(FramesError::Ffmpeg {
            video: video.display().to_string(),
            status: status.to_string(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_rates_parse_or_name_the_rule() {
        assert_eq!(parse_size("1280x720"), Ok((1280, 720)));
        assert_eq!(parse_size(" 3840 x 2160 "), Ok((3840, 2160)));
        for bad in [
            "",
            "abc",
            "1280",
            "0x720",
            "1280x0",
            "-1x5",
            "1e3x5",
            "x",
            "8193x10",
            "100000x100000",
        ] {
            assert_eq!(parse_size(bad), Err(SizeError), "{bad:?}");
        }
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1000.5] {
            assert!(check_fps(bad).is_err(), "{bad}");
        }
        assert_eq!(check_fps(30.0).ok(), Some(30.0));
    }
}
