//! A render's episode as an MP4 (`gaitlab render --mp4`): every control
//! step one frame at the control rate (1 / 0.026 s, about 38.5 frames/s),
//! the three-quarter view the GIF shows, each frame captioned with the arm,
//! the seed and the time. Frames are drawn here and encoded by Debian's
//! ffmpeg (H.264, yuv420p), fed raw RGB on its standard input.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use plotters::prelude::*;

use super::scene::{self, Poses, RobotMesh, View};
use crate::experiment::error::{ExperimentError, Result};

/// Frame size, pixels (even, as yuv420p needs).
pub const SIZE: (u32, u32) = (640, 360);

/// What a video shows: the frames, the camera and the caption's words.
pub struct Episode<'a> {
    pub frames: &'a [Poses],
    pub mesh: &'a RobotMesh,
    /// The camera's distance over the A1's.
    pub scale: f64,
    /// Seconds per control step.
    pub dt: f64,
    /// "ALG seed K".
    pub label: String,
    /// Where the camera looks and which way it faces at frame k.
    pub camera_at: &'a dyn Fn(usize) -> (nalgebra::Point3<f64>, f64),
}

/// Writes `episode` to `path` (atomically); an error names ffmpeg when it
/// is missing or fails.
pub fn write_mp4(path: &Path, episode: &Episode<'_>) -> Result<PathBuf> {
    let (w, h) = SIZE;
    let tmp =
        crate::io::temporary_keeping_extension(path).map_err(|e| ExperimentError::at(path, e))?;
    let fps = 1.0 / episode.dt;
    let mut child = Command::new("ffmpeg")
        .args([
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
        ])
        .args([
            "-s",
            &format!("{w}x{h}"),
            "-framerate",
            &format!("{fps}"),
            "-i",
            "-",
        ])
        .args([
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
            "-f",
            "mp4",
        ])
        .arg(&tmp)
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            ExperimentError::Invalid(format!(
                "--mp4 needs ffmpeg on the PATH (Debian: apt-get install ffmpeg; .ci/setup \
                 installs it): {e}"
            ))
        })?;
    let mut stdin = child.stdin.take().expect("piped");
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    let mut drawn = Ok(());
    for (k, poses) in episode.frames.iter().enumerate() {
        if let Err(e) = draw(&mut buffer, episode, k, poses) {
            drawn = Err(e);
            break;
        }
        if stdin.write_all(&buffer).is_err() {
            break; // ffmpeg stopped: its status says why
        }
    }
    drop(stdin);
    let out = child
        .wait_with_output()
        .map_err(|e| ExperimentError::at(&tmp, e))?;
    drawn?;
    if !out.status.success() {
        let _ = std::fs::remove_file(&tmp);
        return Err(ExperimentError::Invalid(format!(
            "ffmpeg failed on {}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    crate::io::commit_temporary(&tmp, path).map_err(|e| ExperimentError::at(path, e))?;
    Ok(path.to_path_buf())
}

fn draw(buffer: &mut [u8], episode: &Episode<'_>, k: usize, poses: &Poses) -> Result<()> {
    let (w, h) = SIZE;
    let root = BitMapBackend::with_buffer(buffer, (w, h)).into_drawing_area();
    let (target, heading) = (episode.camera_at)(k);
    let camera = View::ThreeQuarter.camera(target, heading, h, episode.scale);
    let title = format!(
        "{}, t = {:.2} s, x = {:.2} m",
        episode.label,
        (k + 1) as f64 * episode.dt,
        poses[0].translation.x
    );
    scene::draw(&root, episode.mesh, poses, &camera, &title)?;
    root.present()
        .map_err(|e| crate::plot::PlotError(e.to_string()))?;
    Ok(())
}
