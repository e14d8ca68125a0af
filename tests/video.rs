//! `gaitlab render --mp4`: the evaluation's first held-out episode, one
//! frame per control step at the control rate, captioned (ffmpeg encodes
//! it; ffprobe and a decoded frame check it).

use std::path::Path;
use std::process::Command;

mod common;
use common::stdout_of;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn probe(mp4: &Path) -> serde_json::Value {
    let out = stdout_of(
        Command::new("ffprobe")
            .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
            .args([
                "-show_entries",
                "stream=codec_name,width,height,r_frame_rate,nb_read_frames",
            ])
            .args(["-of", "json"])
            .arg(mp4),
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    v["streams"][0].clone()
}

#[test]
fn the_mp4_is_the_held_out_episode_frame_by_frame_and_captioned() {
    // sweep's EEPPO seed 9 falls (tilt) after 183 steps from its first
    // held-out start (final_episodes.csv, start 0): 183 frames.
    let job = "docs/results/sweep/eeppo/seed9";
    let episodes =
        std::fs::read_to_string(Path::new(ROOT).join(job).join("final_episodes.csv")).unwrap();
    let first: Vec<&str> = episodes.lines().nth(1).unwrap().split(',').collect();
    let length: u64 = first[2].parse().unwrap();
    assert_eq!((length, first[3]), (183, "tilt"));
    let d = std::env::temp_dir().join(format!("gaitlab-video-{}", std::process::id()));
    stdout_of(
        Command::new(env!("CARGO_BIN_EXE_gaitlab"))
            .current_dir(ROOT)
            .args(["render", job, "--mp4", "--out"])
            .arg(&d),
    );
    let mp4 = d.join("walk.mp4");
    let s = probe(&mp4);
    assert_eq!(s["codec_name"], "h264", "{s}");
    assert_eq!(
        (s["width"].as_u64(), s["height"].as_u64()),
        (Some(640), Some(360)),
        "{s}"
    );
    // 1 / 0.026 s = 500/13 frames per second.
    assert_eq!(s["r_frame_rate"], "500/13", "{s}");
    assert_eq!(
        s["nb_read_frames"].as_str().and_then(|n| n.parse().ok()),
        Some(length),
        "{s}"
    );
    // A decoded frame: the caption (dark text, top left) and the robot
    // (its orange trunk) are drawn.
    let png = d.join("frame.png");
    stdout_of(
        Command::new("ffmpeg")
            .args(["-loglevel", "error", "-y", "-i"])
            .arg(&mp4)
            .args(["-vf", "select=eq(n\\,90)", "-frames:v", "1"])
            .arg(&png),
    );
    let img = image::open(&png).unwrap().to_rgb8();
    let dark = |x0: u32, y0: u32, x1: u32, y1: u32| {
        (x0..x1)
            .flat_map(|x| (y0..y1).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 80))
            .count()
    };
    assert!(dark(0, 0, 320, 20) > 50, "no caption in the top-left band");
    assert_eq!(dark(0, 330, 640, 360), 0, "text where only the floor is");
    let orange = img
        .pixels()
        .filter(|p| p.0[0] > 200 && p.0[1] > 80 && p.0[1] < 170 && p.0[2] < 80)
        .count();
    assert!(orange > 200, "no trunk drawn: {orange} orange pixels");
    let _ = std::fs::remove_dir_all(&d);
}
