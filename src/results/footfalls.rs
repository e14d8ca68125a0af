//! The footfall diagram of a job, as locomotion papers draw gaits: the
//! stance bars of the four feet over 2 s of the first held-out episode
//! (`final_footfalls.csv`), captioned with the job, the start and the
//! episode's gait (`final_episodes.csv`, row 0). Each control step's
//! contact is a bar one control period wide, centred on its time; only
//! rectangles are drawn, so the SVG and the PNG show the same marks.

use crate::plot::PlotError;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::experiment::error::{ExperimentError, Result};
use crate::gait::FEET;

/// The window drawn: from this time, s (the gait long past the standing
/// start), or the episode's last `WINDOW_S` when it is shorter.
pub const WINDOW_START_S: f64 = 4.0;
pub const WINDOW_S: f64 = 2.0;

/// An episode's contacts: time and the four feet (FR, FL, RR, RL).
#[derive(Debug, Clone, PartialEq)]
pub struct Footfalls {
    pub t: Vec<f64>,
    pub contacts: Vec<[bool; 4]>,
}

impl Footfalls {
    /// Reads `final_footfalls.csv` (`evaluation::footfalls_csv`).
    pub fn read(path: &Path) -> Result<Self> {
        let text = crate::io::read_record(path).map_err(|e| ExperimentError::at(path, e))?;
        let mut lines = text.lines();
        if lines.next() != Some("t,FR,FL,RR,RL") {
            return Err(ExperimentError::at(path, "header is not t,FR,FL,RR,RL"));
        }
        let (mut t, mut contacts) = (Vec::new(), Vec::new());
        for (i, line) in lines.enumerate() {
            let bad = || ExperimentError::at(path, format!("line {}: {line:?}", i + 2));
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != 5 {
                return Err(bad());
            }
            t.push(cells[0].parse::<f64>().map_err(|_| bad())?);
            let mut c = [false; 4];
            for (f, cell) in cells[1..].iter().enumerate() {
                c[f] = match *cell {
                    "1" => true,
                    "0" => false,
                    _ => return Err(bad()),
                };
            }
            contacts.push(c);
        }
        Ok(Self { t, contacts })
    }

    /// The control period (the first two samples apart).
    fn dt(&self) -> f64 {
        match self.t.as_slice() {
            [a, b, ..] => b - a,
            _ => 0.026,
        }
    }

    /// The drawn window, s.
    pub fn window(&self) -> (f64, f64) {
        let end = self.t.last().copied().unwrap_or(0.0);
        let start = if end >= WINDOW_START_S + WINDOW_S {
            WINDOW_START_S
        } else {
            (end - WINDOW_S).max(0.0)
        };
        (start, start + WINDOW_S)
    }

    /// Each foot's stance bars in `window`: (from, to) in seconds.
    pub fn stances(&self, window: (f64, f64)) -> [Vec<(f64, f64)>; 4] {
        let half = 0.5 * self.dt();
        std::array::from_fn(|f| {
            let mut bars: Vec<(f64, f64)> = Vec::new();
            for (t, c) in self.t.iter().zip(&self.contacts) {
                if !c[f] || t + half <= window.0 || t - half >= window.1 {
                    continue;
                }
                let (a, b) = ((t - half).max(window.0), (t + half).min(window.1));
                match bars.last_mut() {
                    Some(last) if (last.1 - a).abs() < 1e-9 => last.1 = b,
                    _ => bars.push((a, b)),
                }
            }
            bars
        })
    }
}

/// Each foot's own stepping rate, Hz ("FR 2.12, FL 2.37, RR 4.17, RL 3.85";
/// a foot that does not step: "none"), from the episode's contacts as the
/// gait analysis reads them; None when the stepping feet share one rate
/// (then the episode's frequency says it) or the episode is too short. It
/// is what makes a periodic gait whose phases fit a template `other`.
pub fn own_rates(footfalls: &Footfalls) -> Option<String> {
    let r = crate::gait::episode_rhythm(&footfalls.contacts, footfalls.dt())?;
    if r.feet_share_frequency() {
        return None;
    }
    let rates: Vec<String> = FEET
        .iter()
        .enumerate()
        .map(|(f, name)| match r.steps(f) {
            true => format!("{name} {:.2}", r.foot_frequency[f]),
            false => format!("{name} none"),
        })
        .collect();
    Some(rates.join(", "))
}

/// The gait cells of a job's first held-out episode: label, frequency (Hz)
/// and whether it is a trot success; None in records without gaits.
pub fn first_episode_gait(episodes_csv: &Path) -> Option<(String, String, bool)> {
    let text = crate::io::read_record(episodes_csv).ok()?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next()?.split(',').collect();
    let row: Vec<&str> = lines.next()?.split(',').collect();
    let cell = |name: &str| {
        let i = header.iter().position(|h| *h == name)?;
        row.get(i).map(|s| s.to_string())
    };
    Some((
        cell("gait")?,
        cell("frequency")?,
        cell("trot_success")? == "true",
    ))
}

/// Height of the figure, px, and of the line a note adds under the caption.
const HEIGHT: u32 = 260;
const NOTE_LINE: u32 = 20;

fn draw_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    footfalls: &Footfalls,
    title: &str,
    caption: &str,
    note: Option<&str>,
) -> std::result::Result<(), PlotError> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError(e.to_string());
    root.fill(&WHITE).map_err(e)?;
    let window = footfalls.window();
    let note_line = if note.is_some() { NOTE_LINE } else { 0 };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 16))
        .margin(10)
        .margin_left(48)
        .margin_bottom(10 + note_line)
        .x_label_area_size(44)
        .y_label_area_size(4)
        .build_cartesian_2d(window.0..window.1, 0.0..4.0)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .disable_y_axis()
        .x_desc(caption)
        .x_labels(5)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    let bars = footfalls.stances(window);
    for (f, foot) in bars.iter().enumerate() {
        // FR on top, RL at the bottom.
        let y = 3.0 - f as f64;
        chart
            .draw_series(foot.iter().map(|&(a, b)| {
                Rectangle::new([(a, y + 0.2), (b, y + 0.8)], BLACK.mix(0.8).filled())
            }))
            .map_err(e)?;
        let (px, py) = chart.backend_coord(&(window.0, y + 0.5));
        root.draw(&Text::new(
            FEET[f],
            (px - 34, py - 7),
            ("sans-serif", 14).into_font(),
        ))
        .map_err(e)?;
    }
    if let Some(note) = note {
        let (w, h) = root.dim_in_pixel();
        use plotters::style::text_anchor::{HPos, Pos, VPos};
        let style = TextStyle::from(("sans-serif", 13).into_font())
            .pos(Pos::new(HPos::Center, VPos::Bottom));
        root.draw(&Text::new(note, (w as i32 / 2, h as i32 - 8), style))
            .map_err(e)?;
    }
    root.present().map_err(e)
}

/// Writes `stem.svg` and `stem.png`; a `note` is a line under the caption.
pub fn draw(
    stem: &Path,
    footfalls: &Footfalls,
    title: &str,
    caption: &str,
    note: Option<&str>,
) -> Result<Vec<PathBuf>> {
    crate::plot::register_fonts();
    let size = (640, HEIGHT + if note.is_some() { NOTE_LINE } else { 0 });
    if let Some(dir) = stem.parent() {
        std::fs::create_dir_all(dir).map_err(|e| ExperimentError::at(dir, e))?;
    }
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let svg_tmp =
        crate::io::temporary_keeping_extension(&svg).map_err(|e| ExperimentError::at(&svg, e))?;
    let png_tmp =
        crate::io::temporary_keeping_extension(&png).map_err(|e| ExperimentError::at(&png, e))?;
    draw_on(
        SVGBackend::new(&svg_tmp, size).into_drawing_area(),
        footfalls,
        title,
        caption,
        note,
    )?;
    draw_on(
        BitMapBackend::new(&png_tmp, size).into_drawing_area(),
        footfalls,
        title,
        caption,
        note,
    )?;
    crate::io::commit_temporary(&svg_tmp, &svg).map_err(|e| ExperimentError::at(&svg, e))?;
    crate::io::commit_temporary(&png_tmp, &png).map_err(|e| ExperimentError::at(&png, e))?;
    Ok(vec![svg, png])
}

/// The diagram of the job in `job_dir` (`ALG`, seed `seed`) into
/// `figures/footfalls/ALG_seedK`; None when the job has no footfalls.
pub fn job_diagram(
    job_dir: &Path,
    alg: &str,
    seed: u64,
    fdir: &Path,
) -> Result<Option<Vec<PathBuf>>> {
    let path = job_dir.join(crate::experiment::job_dir::FOOTFALLS);
    if !path.is_file() {
        return Ok(None);
    }
    let footfalls = Footfalls::read(&path)?;
    let (a, b) = footfalls.window();
    let title = format!("{alg} seed {seed}: footfalls of held-out start 0, t = {a:.1}-{b:.1} s");
    let caption =
        match first_episode_gait(&job_dir.join(crate::experiment::job_dir::FINAL_EPISODES)) {
            Some((gait, hz, trot)) => format!(
                "time (s); bars: stance. Whole episode: {gait}{}, {}",
                if hz.is_empty() {
                    String::new()
                } else {
                    format!(" at {hz} Hz")
                },
                if trot {
                    "a trot success"
                } else {
                    "not a trot success"
                }
            ),
            None => "time (s); bars: stance".to_string(),
        };
    let note = own_rates(&footfalls).map(|r| format!("Each foot's own stepping rate: {r} Hz"));
    let stem = fdir.join("footfalls").join(format!("{alg}_seed{seed}"));
    draw(&stem, &footfalls, &title, &caption, note.as_deref()).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 600 samples 0.026 s apart, foot i down while sin(2 pi (f_i t -
    /// lag_i)) > cos(pi duty) (the gait module's synthetic definition).
    fn episode(freq: [f64; 4], lag: [f64; 4], duty: f64) -> Footfalls {
        let dt = 0.026;
        let t: Vec<f64> = (1..=600).map(|k| k as f64 * dt).collect();
        let pi = std::f64::consts::PI;
        let contacts = t
            .iter()
            .map(|t| {
                std::array::from_fn(|i| {
                    (2.0 * pi * (freq[i] * t - lag[i])).sin() > (pi * duty).cos()
                })
            })
            .collect();
        Footfalls { t, contacts }
    }

    #[test]
    fn each_foots_rate_is_given_only_when_the_feet_step_at_different_rates() {
        // A trot at 4 Hz: one rate, which the episode's frequency says.
        assert_eq!(
            own_rates(&episode([4.0; 4], [0.0, 0.5, 0.5, 0.0], 0.4)),
            None
        );
        // The hind feet hop together at 4 Hz, the fore feet alternate at
        // 2 Hz each (block b's untemplated gait).
        let rates = own_rates(&episode([2.0, 2.0, 4.0, 4.0], [0.0, 0.5, 0.0, 0.0], 0.3)).unwrap();
        let hz: Vec<f64> = rates
            .split(", ")
            .map(|x| x.split(' ').nth(1).unwrap().parse().unwrap())
            .collect();
        assert!(
            rates.starts_with("FR ") && rates.contains(", RL "),
            "{rates}"
        );
        for (got, want) in hz.iter().zip([2.0, 2.0, 4.0, 4.0]) {
            assert!((got - want).abs() <= 0.05, "{rates}");
        }
        // A foot that stays down does not step.
        let mut three = episode([2.0, 2.0, 4.0, 4.0], [0.0, 0.5, 0.0, 0.0], 0.3);
        three.contacts.iter_mut().for_each(|c| c[1] = true);
        assert!(own_rates(&three).unwrap().contains("FL none"));
    }

    #[test]
    fn stance_bars_cover_the_contact_samples_in_the_window() {
        let dt = 0.026;
        let t: Vec<f64> = (1..=300).map(|k| k as f64 * dt).collect();
        // FR down on even samples' pairs (2 down, 2 up), the rest always down.
        let contacts: Vec<[bool; 4]> = (0..300).map(|k| [k % 4 < 2, true, true, false]).collect();
        let f = Footfalls { t, contacts };
        assert_eq!(f.window(), (4.0, 6.0));
        let bars = f.stances(f.window());
        assert!(bars[3].is_empty());
        assert_eq!(bars[1].len(), 1);
        assert!((bars[1][0].0 - 4.0).abs() < 1e-12 && (bars[1][0].1 - 6.0).abs() < 1e-12);
        // FR: bars of two control periods every four, the first and last
        // clipped to the window.
        let inner = &bars[0][1..bars[0].len() - 1];
        for w in inner.windows(2) {
            let (a, b) = (w[0], w[1]);
            assert!((b.0 - a.0 - 4.0 * dt).abs() < 1e-9, "{a:?} {b:?}");
        }
        assert!((bars[0][0].0 - 4.0).abs() < 1e-12 && bars[0][0].1 <= inner[0].0);
        assert!(inner.iter().all(|(a, b)| (b - a - 2.0 * dt).abs() < 1e-9));
        // A short episode shows its last 2 s.
        let short = Footfalls {
            t: f.t[..100].to_vec(),
            contacts: f.contacts[..100].to_vec(),
        };
        let (a, b) = short.window();
        assert!((b - 2.6).abs() < 1e-9 && (a - 0.6).abs() < 1e-9, "{a} {b}");
    }
}
