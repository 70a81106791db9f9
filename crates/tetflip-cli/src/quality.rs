//! `tetflip quality IN [MESH]`: the shape of a mesh's tetrahedra. A table of the
//! minimum, first percentile, median, mean and maximum of each measure of
//! `tetflip_core::quality` (volume, dihedral angles, minimum solid angle, radius
//! ratio, aspect ratio) and counts of poor tetrahedra; `--json` for machines;
//! `--plot FILE.svg|FILE.png` draws their histograms.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use tetflip_core::quality::{quality, Quality};
use tetflip_io::{extension, unknown_type, Error, OutputSet};

use crate::{json, progress, Failure, PointInput};

pub const QUALITY_HELP: &str = "\
Examples:
  tetflip quality scan.ply
  tetflip quality cube.xyz cube.vtu --json
  tetflip quality cube.xyz --plot cube-quality.png

Measures (per tetrahedron; see tetflip_core::quality): volume; the smallest and
largest dihedral angle, in degrees (70.53 for the regular tetrahedron); the
smallest solid angle at a vertex, in steradians (0.5513 regular); the radius
ratio 3 r / R (1 regular, 0 flat); the aspect ratio, longest edge over inradius
scaled to 1 for the regular tetrahedron (infinite when flat). Without MESH the
Delaunay triangulation of IN is measured.";

#[derive(Args)]
pub struct QualityArgs {
    #[command(flatten)]
    points: PointInput,
    /// The mesh of IN (TetGen .ele or .vtu); without it, IN's Delaunay triangulation.
    mesh: Option<PathBuf>,
    /// Print the summary (and the histograms) as JSON.
    #[arg(long)]
    json: bool,
    /// Draw the histograms into this file (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Size of the plot in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "960x640", value_name = "WxH")]
    size: String,
}

/// One measure: its name, unit, how to get it, and the histogram range.
struct Measure {
    name: &'static str,
    key: &'static str,
    get: fn(&Quality) -> f64,
    /// Histogram range (values outside go to the end bins).
    range: (f64, f64),
}

const MEASURES: [Measure; 6] = [
    Measure {
        name: "volume",
        key: "volume",
        get: |q| q.volume,
        range: (0.0, 0.0),
    },
    Measure {
        name: "min dihedral (deg)",
        key: "min_dihedral_deg",
        get: |q| q.min_dihedral.to_degrees(),
        range: (0.0, 70.6),
    },
    Measure {
        name: "max dihedral (deg)",
        key: "max_dihedral_deg",
        get: |q| q.max_dihedral.to_degrees(),
        range: (70.5, 180.0),
    },
    Measure {
        name: "min solid angle (sr)",
        key: "min_solid_angle",
        get: |q| q.min_solid_angle,
        range: (0.0, 0.552),
    },
    Measure {
        name: "radius ratio",
        key: "radius_ratio",
        get: |q| q.radius_ratio,
        range: (0.0, 1.0),
    },
    Measure {
        name: "aspect ratio",
        key: "aspect_ratio",
        get: |q| q.aspect_ratio,
        range: (1.0, 10.0),
    },
];

/// The measures drawn, by index into [`MEASURES`].
const PLOTTED: [usize; 4] = [1, 2, 3, 4];
const BINS: usize = 40;

struct Summary {
    min: f64,
    p1: f64,
    median: f64,
    mean: f64,
    max: f64,
}

fn summary(v: &mut [f64]) -> Summary {
    v.sort_unstable_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    let finite: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let mean = finite.iter().sum::<f64>() / finite.len().max(1) as f64;
    Summary {
        min: v[0],
        p1: at(0.01),
        median: at(0.5),
        mean,
        max: v[v.len() - 1],
    }
}

fn histogram(v: &[f64], (lo, hi): (f64, f64)) -> Vec<u64> {
    let mut h = vec![0u64; BINS];
    for &x in v {
        let t = if x.is_nan() { 0.0 } else { (x - lo) / (hi - lo) };
        let b = (t * BINS as f64).floor().clamp(0.0, (BINS - 1) as f64) as usize;
        h[b] += 1;
    }
    h
}

fn fmt(v: f64) -> String {
    if v.is_infinite() {
        "inf".into()
    } else if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

pub fn run(args: &QualityArgs) -> Result<ExitCode, Failure> {
    let (w, h) = parse_size(&args.size)?;
    if let Some(p) = &args.plot {
        if !matches!(extension(p).as_str(), "svg" | "png") {
            return Err(unknown_type(p, "plot", ".svg or .png").into());
        }
    }
    let set = args.points.read()?;
    let tets = match &args.mesh {
        Some(mesh) => crate::read_mesh(&args.points.input, mesh, &set)?,
        None => {
            let stage = progress::get().stage("triangulating", None);
            let tri = tetflip_core::triangulate(&set.points, &tetflip_core::Options::default())
                .map_err(|e| Error::in_file(&tetflip_io::points::display_path(&args.points.input), e))?;
            stage.finish(&format!("{} tetrahedra", tri.tets.len()));
            tri.tets
        }
    };
    if tets.is_empty() {
        return Err(Error::Input("the mesh has no tetrahedra".into()).into());
    }
    let p = &set.points;
    let qs: Vec<Quality> = tets
        .iter()
        .map(|t| {
            quality([
                &p[t[0] as usize],
                &p[t[1] as usize],
                &p[t[2] as usize],
                &p[t[3] as usize],
            ])
        })
        .collect();
    let mut columns: Vec<Vec<f64>> = MEASURES.iter().map(|m| qs.iter().map(m.get).collect()).collect();
    let hists: Vec<Vec<u64>> = PLOTTED
        .iter()
        .map(|&k| histogram(&columns[k], MEASURES[k].range))
        .collect();
    let slivers = qs.iter().filter(|q| q.min_dihedral.to_degrees() < 5.0).count();
    let poor = qs.iter().filter(|q| q.radius_ratio < 0.1).count();
    let flat = qs.iter().filter(|q| q.volume <= 0.0).count();
    let sums: Vec<Summary> = columns.iter_mut().map(|c| summary(c)).collect();
    if args.json {
        let mut o = json::Object::new()
            .int("tetrahedra", tets.len() as u64)
            .int("min_dihedral_below_5_deg", slivers as u64)
            .int("radius_ratio_below_0_1", poor as u64)
            .int("non_positive_volume", flat as u64);
        for (m, s) in MEASURES.iter().zip(&sums) {
            let obj = json::Object::new()
                .num("min", s.min)
                .num("p1", s.p1)
                .num("median", s.median)
                .num("mean", s.mean)
                .num("max", s.max);
            o = o.raw(m.key, obj.compact());
        }
        for (&k, hgram) in PLOTTED.iter().zip(&hists) {
            let m = &MEASURES[k];
            let obj = json::Object::new()
                .num("from", m.range.0)
                .num("to", m.range.1)
                .raw("counts", json::array(hgram.iter().map(|c| c.to_string())));
            o = o.raw(&format!("histogram_{}", m.key), obj.compact());
        }
        println!("{}", o.pretty());
    } else {
        let mut t = String::new();
        let _ = writeln!(t, "tetrahedra: {}", tets.len());
        let _ = writeln!(
            t,
            "{:<22}{:>12}{:>12}{:>12}{:>12}{:>12}",
            "measure", "min", "1%", "median", "mean", "max"
        );
        for (m, s) in MEASURES.iter().zip(&sums) {
            let _ = writeln!(
                t,
                "{:<22}{:>12}{:>12}{:>12}{:>12}{:>12}",
                m.name,
                fmt(s.min),
                fmt(s.p1),
                fmt(s.median),
                fmt(s.mean),
                fmt(s.max)
            );
        }
        let _ = writeln!(t, "min dihedral below 5 deg: {slivers}");
        let _ = writeln!(t, "radius ratio below 0.1:   {poor}");
        let _ = writeln!(t, "non-positive volume:      {flat}");
        print!("{t}");
    }
    if let Some(path) = &args.plot {
        let panels: Vec<(&str, (f64, f64), &[u64])> = PLOTTED
            .iter()
            .zip(&hists)
            .map(|(&k, h)| (MEASURES[k].name, MEASURES[k].range, &h[..]))
            .collect();
        let title = format!("{} tetrahedra", tets.len());
        let mut out = OutputSet::new();
        if extension(path) == "svg" {
            let svg = plot_svg(&panels, w, h, &title);
            out.write(path, |f| f.write_all(svg.as_bytes()))?;
        } else {
            let img = plot_png(&panels, w, h, &title);
            out.write(path, |f| crate::render::write_png(f, &img, w, h))?;
        }
        out.commit()?;
    }
    Ok(ExitCode::SUCCESS)
}

fn parse_size(s: &str) -> Result<(u32, u32), Error> {
    let bad = || {
        Error::Input(format!(
            "--size takes WIDTHxHEIGHT in pixels, 200 to 8192 each, found \"{s}\""
        ))
    };
    let (a, b) = s.split_once('x').ok_or_else(bad)?;
    let (w, h) = (
        a.parse::<u32>().map_err(|_| bad())?,
        b.parse::<u32>().map_err(|_| bad())?,
    );
    if !(200..=8192).contains(&w) || !(200..=8192).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// Where each panel's plot area lies: (x, y, width, height) in pixels, for a 2 × 2 grid.
fn layout(n: usize, w: u32, h: u32) -> Vec<(f64, f64, f64, f64)> {
    let (w, h) = (w as f64, h as f64);
    let top = 36.0;
    let (cw, ch) = (w / 2.0, (h - top) / 2.0);
    (0..n)
        .map(|i| {
            let (cx, cy) = ((i % 2) as f64 * cw, top + (i / 2) as f64 * ch);
            (cx + 56.0, cy + 30.0, cw - 80.0, ch - 64.0)
        })
        .collect()
}

const BAR: [u8; 3] = [0x3b, 0x6e, 0xa8];

fn plot_svg(panels: &[(&str, (f64, f64), &[u64])], w: u32, h: u32, title: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\">"
    );
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"24\" font-size=\"16\" text-anchor=\"middle\">{title}</text>",
        w / 2
    );
    for ((name, (lo, hi), counts), (x, y, pw, ph)) in panels.iter().zip(layout(panels.len(), w, h)) {
        let max = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
        let bw = pw / counts.len() as f64;
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\">{name}</text>",
            x + pw / 2.0,
            y - 10.0
        );
        for (i, &c) in counts.iter().enumerate() {
            let bh = ph * c as f64 / max;
            let _ = writeln!(
                s,
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#{:02x}{:02x}{:02x}\"/>",
                x + i as f64 * bw,
                y + ph - bh,
                (bw - 1.0).max(0.5),
                bh,
                BAR[0],
                BAR[1],
                BAR[2]
            );
        }
        let _ = writeln!(
            s,
            "<path d=\"M{x} {y} V{} H{}\" stroke=\"black\" fill=\"none\"/>",
            y + ph,
            x + pw
        );
        for (t, v) in [(0.0, *lo), (0.5, (lo + hi) / 2.0), (1.0, *hi)] {
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"middle\">{}</text>",
                x + t * pw,
                y + ph + 15.0,
                tick(v)
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"end\">{}</text>",
            x - 4.0,
            y + 8.0,
            max as u64
        );
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"end\">0</text>",
            x - 4.0,
            y + ph
        );
    }
    s.push_str("</svg>\n");
    s
}

fn tick(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// An RGB image with rectangles and 8 × 8 bitmap text (the public-domain font of
/// the `font8x8` crate).
struct Raster {
    w: usize,
    h: usize,
    px: Vec<u8>,
}

impl Raster {
    fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, c: [u8; 3]) {
        let (x0, y0) = (x.round().max(0.0) as usize, y.round().max(0.0) as usize);
        let (x1, y1) = (
            ((x + w).round() as usize).min(self.w),
            ((y + h).round() as usize).min(self.h),
        );
        for yy in y0..y1 {
            for xx in x0..x1 {
                self.px[(yy * self.w + xx) * 3..(yy * self.w + xx) * 3 + 3].copy_from_slice(&c);
            }
        }
    }

    /// `text` with its top left at (x, y); `anchor` 0 left, 0.5 centre, 1 right.
    fn text(&mut self, x: f64, y: f64, text: &str, anchor: f64) {
        use font8x8::UnicodeFonts;
        let x = x - anchor * 8.0 * text.chars().count() as f64;
        for (k, ch) in text.chars().enumerate() {
            let glyph = font8x8::BASIC_FONTS.get(ch).unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        self.rect(x + (k * 8 + col) as f64, y + row as f64, 1.0, 1.0, [0, 0, 0]);
                    }
                }
            }
        }
    }
}

fn plot_png(panels: &[(&str, (f64, f64), &[u64])], w: u32, h: u32, title: &str) -> Vec<u8> {
    let mut r = Raster {
        w: w as usize,
        h: h as usize,
        px: vec![255; w as usize * h as usize * 3],
    };
    r.text(w as f64 / 2.0, 10.0, title, 0.5);
    for ((name, (lo, hi), counts), (x, y, pw, ph)) in panels.iter().zip(layout(panels.len(), w, h)) {
        let max = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
        let bw = pw / counts.len() as f64;
        r.text(x + pw / 2.0, y - 20.0, name, 0.5);
        for (i, &c) in counts.iter().enumerate() {
            let bh = ph * c as f64 / max;
            r.rect(x + i as f64 * bw, y + ph - bh, (bw - 1.0).max(1.0), bh, BAR);
        }
        r.rect(x - 1.0, y, 1.0, ph + 1.0, [0, 0, 0]);
        r.rect(x - 1.0, y + ph, pw + 1.0, 1.0, [0, 0, 0]);
        for (t, v) in [(0.0, *lo), (0.5, (lo + hi) / 2.0), (1.0, *hi)] {
            r.text(x + t * pw, y + ph + 6.0, &tick(v), 0.5);
        }
        r.text(x - 6.0, y, &(max as u64).to_string(), 1.0);
        r.text(x - 6.0, y + ph - 8.0, "0", 1.0);
    }
    r.px
}
