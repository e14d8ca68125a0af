//! `gaitlab report DIR`: one self-contained `index.html` for an experiment
//! directory: its tables (the markdown `gaitlab tables` and `gaitlab
//! sensitivity` wrote, as HTML), its figures and the 3-D render of the best
//! seed of each arm, every image embedded, nothing fetched. A script on the
//! page counts the images that decoded (`data-images` on `<body>`), which
//! `tests/report/check.sh` reads back from a headless chromium.

use crate::experiment::error::{ExperimentError, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::tables::{self, JobResults};
use crate::experiment::ExperimentConfig;

/// The figures `gaitlab tables` writes, in the order the page shows them.
const FIGURES: [(&str, &str); 9] = [
    (
        "held_out_success",
        "Held-out success per arm over training: the mean over seeds, with the bootstrap band its legend describes",
    ),
    (
        "held_out_trot_success",
        "Held-out trot success per arm over training (a success whose gait is a trot): the mean over seeds, with the bootstrap band its legend describes",
    ),
    (
        "performance_profile",
        "Performance profile: the share of each arm's seeds whose final held-out success is at least tau",
    ),
    (
        "interval_estimates",
        "Interval estimates: the IQM and the mean of each arm's final held-out success, with bootstrap intervals over seeds",
    ),
    ("fig3_reward", "Fig. 3: episode return over training"),
    ("fig4_x_displacement", "Fig. 4: forward displacement"),
    (
        "fig6_roll_pitch",
        "Fig. 6: roll and pitch of the final policy",
    ),
    ("fig7_rates", "Fig. 7: roll and pitch rates (in numbers: the rates table)"),
    (
        "fig8_foot_trajectories",
        "Fig. 8: foot trajectories in the body xOz plane",
    ),
];

/// The markdown files shown, relative to the experiment directory.
const TABLES: [&str; 8] = [
    "tables/heldout.md",
    "tables/steadiness.md",
    "tables/table1.md",
    "tables/comparison.md",
    "tables/rates.md",
    "sensitivity/sensitivity.md",
    "sensitivity/gait.md",
    "tables/compute.md",
];

pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(A[(n >> shift) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Inline markdown: `code` and **bold**, the rest escaped.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{}</code>", escape(part));
        } else {
            for (j, bit) in escape(part).split("**").enumerate() {
                if j % 2 == 1 {
                    let _ = write!(out, "<b>{bit}</b>");
                } else {
                    out.push_str(bit);
                }
            }
        }
    }
    out
}

/// A table row's cells: split at each `|` that is not escaped (`\|` is a
/// pipe inside a cell, as GitHub reads it), each cell unescaped.
fn cells(line: &str) -> Vec<String> {
    let t = line.trim();
    let t = t.strip_prefix('|').unwrap_or(t);
    let t = match t.strip_suffix('|') {
        Some(inner) if !inner.ends_with('\\') => inner,
        _ => t,
    };
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut chars = t.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                cell.push('|');
                chars.next();
            }
            '|' => out.push(std::mem::take(&mut cell).trim().to_string()),
            c => cell.push(c),
        }
    }
    out.push(cell.trim().to_string());
    out
}

/// The markdown gaitlab writes (headings, paragraphs, pipe tables, lists)
/// as HTML; headings one level below `level`.
pub fn markdown(text: &str, level: usize) -> String {
    let mut html = String::new();
    let mut para: Vec<&str> = Vec::new();
    let lines: Vec<&str> = text.lines().collect();
    let flush = |para: &mut Vec<&str>, html: &mut String| {
        if !para.is_empty() {
            let _ = writeln!(html, "<p>{}</p>", inline(&para.join(" ")));
            para.clear();
        }
    };
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i].trim_end();
        if line.starts_with('|') {
            flush(&mut para, &mut html);
            html.push_str("<table>\n");
            let mut first = true;
            while i < lines.len() && lines[i].trim_start().starts_with('|') {
                let row = cells(lines[i]);
                let separator = row
                    .iter()
                    .all(|c| !c.is_empty() && c.chars().all(|ch| matches!(ch, '-' | ':')));
                if !separator {
                    let tag = if first { "th" } else { "td" };
                    html.push_str("<tr>");
                    for c in &row {
                        let _ = write!(html, "<{tag}>{}</{tag}>", inline(c));
                    }
                    html.push_str("</tr>\n");
                    first = false;
                }
                i += 1;
            }
            html.push_str("</table>\n");
            continue;
        }
        if let Some(h) = line.strip_prefix('#') {
            flush(&mut para, &mut html);
            let depth = 1 + h.chars().take_while(|&c| c == '#').count();
            let n = (depth + level).min(6);
            let _ = writeln!(
                html,
                "<h{n}>{}</h{n}>",
                inline(h.trim_start_matches('#').trim())
            );
        } else if let Some(item) = line.strip_prefix("- ") {
            flush(&mut para, &mut html);
            let _ = writeln!(html, "<ul><li>{}</li></ul>", inline(item));
        } else if line.trim().is_empty() {
            flush(&mut para, &mut html);
        } else {
            para.push(line.trim());
        }
        i += 1;
    }
    flush(&mut para, &mut html);
    html
}

fn image(path: &Path, alt: &str) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| ExperimentError::at(path, e))?;
    let mime = match path.extension().and_then(|e| e.to_str()) {
        Some("gif") => "image/gif",
        Some("svg") => "image/svg+xml",
        _ => "image/png",
    };
    Ok(format!(
        "<img alt=\"{}\" src=\"data:{mime};base64,{}\">",
        escape(alt),
        base64(&bytes)
    ))
}

/// Appends an embedded image with its caption (`attributes` on the
/// figure element, e.g. ` class="gif"`).
fn figure(body: &mut String, path: &Path, caption: &str, attributes: &str) -> Result<()> {
    let _ = writeln!(
        body,
        "<figure{attributes}>{}<figcaption>{}</figcaption></figure>",
        image(path, caption)?,
        escape(caption)
    );
    Ok(())
}

/// The seed of each arm shown walking: the most held-out starts reached,
/// then the farthest.
fn best_per_arm(jobs: &[JobResults]) -> Vec<&JobResults> {
    let mut best: Vec<&JobResults> = Vec::new();
    for job in jobs {
        let score = |j: &JobResults| {
            (
                j.record.held_out.success_rate,
                j.record.held_out.mean_distance,
            )
        };
        match best.iter_mut().find(|b| b.algorithm == job.algorithm) {
            Some(b) if score(job) > score(b) => *b = job,
            Some(_) => {}
            None => best.push(job),
        }
    }
    best
}

/// Writes the page (default `DIR/index.html`), rendering the best seed of
/// each arm first where `DIR/figures/fig5_ALG/` holds no render of that
/// very job and policy (`render.json`).
pub fn write(dir: &Path, out: Option<&Path>) -> Result<PathBuf> {
    let path = dir.join(crate::experiment::job_dir::EXPERIMENT_FILE);
    let text = crate::io::read_yaml(&path, "experiment file")?;
    let cfg: ExperimentConfig = serde_yaml_ng::from_str(&text)
        .map_err(|e| ExperimentError::file("experiment file", &path, e))?;
    let jobs = tables::load(dir)?;
    let mut body = heading(dir, &cfg, &jobs);
    // Each file's own heading (`# ...`) titles its section.
    for file in TABLES {
        let path = dir.join(file);
        if let Ok(md) = crate::io::read_record(&path) {
            let _ = writeln!(body, "<section>\n{}</section>", markdown(&md, 1));
        }
    }
    body.push_str("<section><h2>Figures</h2>\n");
    for (stem, title) in FIGURES {
        let png = dir.join("figures").join(format!("{stem}.png"));
        if png.is_file() {
            figure(&mut body, &png, title, "")?;
        }
    }
    body.push_str("</section>\n<section><h2>The gait (Fig. 5)</h2>\n");
    for job in best_per_arm(&jobs) {
        gait(&mut body, dir, job)?;
    }
    body.push_str("</section>\n");
    body.push_str(&footer(&text));
    let page = page(&cfg.name, &body);
    let written = match out {
        Some(out) => crate::io::write_user_path(out, page.as_bytes()).map(|_| out.to_path_buf()),
        None => {
            let own = dir.join("index.html");
            crate::io::write_atomic(&own, page.as_bytes()).map(|_| own)
        }
    };
    written.map_err(|e| ExperimentError::at(out.unwrap_or(&dir.join("index.html")), e))
}

/// The page's title and its first paragraph: the finished jobs per arm and
/// the command that wrote it.
fn heading(dir: &Path, cfg: &ExperimentConfig, jobs: &[JobResults]) -> String {
    let arms = cfg
        .algorithms
        .iter()
        .map(
            |a| match jobs.iter().filter(|j| j.algorithm == a.name()).count() {
                0 => format!("{} (none finished yet)", a.name()),
                1 => format!("{} (1 seed)", a.name()),
                n => format!("{} ({n} seeds)", a.name()),
            },
        )
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "<h1>{}</h1>\n<p>{} finished jobs: {}. Written by <code>gaitlab report {}</code>; the \
         numbers are those of the files beside this page.</p>\n",
        escape(&cfg.name),
        jobs.len(),
        escape(&arms),
        escape(&dir.display().to_string())
    )
}

/// One arm's gait: the snapshots of its best seed (rendered first when no
/// current render is there), its walk and its footfalls.
fn gait(body: &mut String, dir: &Path, job: &JobResults) -> Result<()> {
    let render = dir.join("figures").join(format!("fig5_{}", job.algorithm));
    let snapshots = render.join("snapshots.png");
    let job_dir = dir.join(&job.algorithm).join(format!("seed{}", job.seed));
    let policy = job_dir.join(crate::experiment::job_dir::POLICY);
    let current = policy.is_dir()
        && snapshots.is_file()
        && super::render::RenderStamp::of_render(&render)
            == Some(super::render::RenderStamp::of_job(&job_dir, &policy)?);
    if !current {
        if !policy.is_dir() {
            // Results stored before final policies were kept.
            let _ = writeln!(
                body,
                "<p>{} seed {}: no final policy stored, nothing to render.</p>",
                escape(&job.algorithm),
                job.seed
            );
            return Ok(());
        }
        super::render::render(&job_dir, Some(&render))?;
    }
    let h = &job.record.held_out;
    let caption = format!(
        "{} seed {}: {:.0} % of {} held-out starts succeed, {:.2} m/s; side, rear and top at mid-episode",
        job.algorithm,
        job.seed,
        100.0 * h.success_rate,
        h.episodes,
        h.mean_speed
    );
    figure(body, &snapshots, &caption, "")?;
    let gif = render.join("walk.gif");
    if gif.is_file() {
        let caption = format!(
            "{} seed {} walking (nominal start)",
            job.algorithm, job.seed
        );
        figure(body, &gif, &caption, " class=\"gif\"")?;
    }
    // Its footfalls (drawn here when `gaitlab tables` has not).
    let footfalls = dir
        .join("figures/footfalls")
        .join(format!("{}_seed{}.png", job.algorithm, job.seed));
    if !footfalls.is_file() {
        crate::results::footfalls::job_diagram(
            &job_dir,
            &job.algorithm,
            job.seed,
            &dir.join("figures"),
        )?;
    }
    if footfalls.is_file() {
        let caption = format!(
            "{} seed {}: footfalls of held-out start 0 (stance bars, 2 s)",
            job.algorithm, job.seed
        );
        figure(body, &footfalls, &caption, "")?;
    }
    Ok(())
}

/// What made the results (the experiment file's header, if it has one) and
/// this page.
fn footer(experiment_file: &str) -> String {
    let made_by = experiment_file
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("# gaitlab "))
        .map_or("not recorded (runs before 2026-12-18)".to_string(), |l| {
            format!("gaitlab {l}")
        });
    format!(
        "<footer><p class=\"provenance\">Results last run by {}. Page written by gaitlab {}.</p></footer>\n",
        escape(&made_by),
        escape(crate::provenance::VERSION)
    )
}

/// The whole page around `body`: its style, and the script that counts the
/// images that decoded.
fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>{title} - gaitlab</title>\n\
         <style>\nbody{{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}}\n\
         table{{border-collapse:collapse;margin:1em 0;font-size:13px}}\
         th,td{{border:1px solid #ccc;padding:3px 6px;text-align:right}}th{{background:#f0f3f7}}\
         td:first-child,th:first-child{{text-align:left}}\nfigure{{margin:1.5em 0}}img{{max-width:100%}}\
         figure.gif img{{max-width:480px}}figcaption{{font-size:13px;color:#555}}\
         section{{overflow-x:auto}}code{{background:#f4f4f4;padding:0 3px}}\n</style></head>\n\
         <body data-images=\"pending\">\n{body}\n<script>\n\
         window.addEventListener('load', function () {{\n\
           var imgs = Array.prototype.slice.call(document.images);\n\
           var ok = imgs.filter(function (i) {{ return i.complete && i.naturalWidth > 0; }}).length;\n\
           document.body.setAttribute('data-images', ok + '/' + imgs.length);\n\
         }});\n</script>\n</body></html>\n",
        title = escape(title)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_standard_alphabet_and_padding() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn markdown_tables_headings_and_code_become_html() {
        let md = "# Title\n\nSome `code` & **bold**.\n\n| a | b |\n|---|---:|\n| 1 | <2> |\n";
        let html = markdown(md, 1);
        assert!(html.contains("<h2>Title</h2>"), "{html}");
        assert!(
            html.contains("<code>code</code> &amp; <b>bold</b>"),
            "{html}"
        );
        assert!(html.contains("<tr><th>a</th><th>b</th></tr>"), "{html}");
        assert!(
            html.contains("<tr><td>1</td><td>&lt;2&gt;</td></tr>"),
            "{html}"
        );
        assert!(!html.contains("---"), "{html}");
        // An escaped pipe is a pipe inside its cell, as GitHub reads it.
        let html = markdown("| x \\|y\\| | z |\n|---|---|\n| 1 | 2 |\n", 1);
        assert!(html.contains("<tr><th>x |y|</th><th>z</th></tr>"), "{html}");
    }
}
