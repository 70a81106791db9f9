//! A picture of a mesh without a GUI: the tetrahedra on one side of a cutting
//! plane, their exposed faces filled with a colour for a per-tetrahedron value
//! (its quality), flat-shaded, edges drawn dark, rendered with a z-buffer into an
//! RGB image and written as PNG.
//!
//! The view is orthographic, turned by an azimuth about z and an elevation above
//! the x-y plane. The cut keeps the tetrahedra whose centroid lies at or below the
//! plane `x = xmin + cut · (xmax − xmin)`, so the inside of the mesh shows where
//! the plane crosses it. A colour bar along the bottom runs from the lowest value
//! (left) to the highest (right).

use std::io::Write;

use tetflip_core::Point;

/// How to draw.
#[derive(Clone, Debug)]
pub struct View {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Turn about the z axis, degrees.
    pub azimuth: f64,
    /// Height of the eye above the x-y plane, degrees.
    pub elevation: f64,
    /// Where the cutting plane lies across x, 0 (nothing kept) to 1 (everything).
    pub cut: f64,
}

impl Default for View {
    fn default() -> View {
        View {
            width: 800,
            height: 600,
            azimuth: 35.0,
            elevation: 25.0,
            cut: 0.5,
        }
    }
}

/// Viridis at nine stops (matplotlib's colour map, sampled), for 0 ≤ t ≤ 1.
fn colour(t: f64) -> [f64; 3] {
    const STOPS: [[f64; 3]; 9] = [
        [0.267, 0.005, 0.329],
        [0.279, 0.175, 0.483],
        [0.230, 0.322, 0.546],
        [0.173, 0.449, 0.558],
        [0.128, 0.567, 0.551],
        [0.135, 0.659, 0.518],
        [0.360, 0.786, 0.388],
        [0.659, 0.862, 0.196],
        [0.993, 0.906, 0.144],
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * 8.0;
    let i = (x.floor() as usize).min(7);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [
        a[0] + f * (b[0] - a[0]),
        a[1] + f * (b[1] - a[1]),
        a[2] + f * (b[2] - a[2]),
    ]
}

/// The faces to draw: those of kept tetrahedra not shared with another kept one,
/// each with its tetrahedron's index. With the neighbour array (`neighbors[t][k]`
/// across the face opposite vertex `k`, `NONE` on the hull) this is one pass;
/// without it, the kept tetrahedra's faces are sorted to find the shared ones.
fn exposed_faces(tets: &[[u32; 4]], keep: &[bool], neighbors: Option<&[[u32; 4]]>) -> Vec<([u32; 3], usize)> {
    let face = |tet: &[u32; 4], k: usize| [tet[(k + 1) % 4], tet[(k + 2) % 4], tet[(k + 3) % 4]];
    if let Some(nb) = neighbors.filter(|nb| nb.len() == tets.len()) {
        let mut out = Vec::new();
        for (t, tet) in tets.iter().enumerate().filter(|(t, _)| keep[*t]) {
            for (k, &u) in nb[t].iter().enumerate() {
                if u == tetflip_core::NONE || !keep.get(u as usize).copied().unwrap_or(false) {
                    out.push((face(tet, k), t));
                }
            }
        }
        return out;
    }
    let mut faces: Vec<([u32; 3], usize)> = Vec::new();
    for (t, tet) in tets.iter().enumerate().filter(|(t, _)| keep[*t]) {
        for k in 0..4 {
            let mut f = [tet[(k + 1) % 4], tet[(k + 2) % 4], tet[(k + 3) % 4]];
            f.sort_unstable();
            faces.push((f, t));
        }
    }
    faces.sort_unstable();
    let mut out = Vec::new();
    let mut i = 0;
    while i < faces.len() {
        let mut j = i + 1;
        while j < faces.len() && faces[j].0 == faces[i].0 {
            j += 1;
        }
        if j - i == 1 {
            out.push(faces[i]);
        }
        i = j;
    }
    out
}

/// Render `tets` of `points` coloured by `values` (one per tetrahedron, mapped
/// linearly from `range`) as an RGB image, row-major, top row first.
pub fn render(
    points: &[Point],
    tets: &[[u32; 4]],
    neighbors: Option<&[[u32; 4]]>,
    values: &[f64],
    range: (f64, f64),
    view: &View,
) -> Vec<u8> {
    let (w, h) = (view.width as usize, view.height as usize);
    let mut img = vec![255u8; w * h * 3];
    let mut depth = vec![f64::NEG_INFINITY; w * h];
    let bar = (h / 24).max(4);
    let plot_h = h.saturating_sub(bar + 6);
    let (lo, hi) = tetflip_core::geometry::bounding_box(points);
    if tets.is_empty() || plot_h < 4 || !lo[0].is_finite() {
        return img;
    }
    let cut = lo[0] + view.cut.clamp(0.0, 1.0) * (hi[0] - lo[0]);
    let keep: Vec<bool> = tets
        .iter()
        .map(|t| t.iter().map(|&v| points[v as usize][0]).sum::<f64>() / 4.0 <= cut)
        .collect();
    // Rotation: azimuth about z, then elevation; the eye looks along -z' (z' toward it).
    let (sa, ca) = view.azimuth.to_radians().sin_cos();
    let (se, ce) = view.elevation.to_radians().sin_cos();
    let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, (lo[2] + hi[2]) / 2.0];
    let turn = |p: &Point| {
        let (x, y, z) = (p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]);
        // Looking from azimuth a: screen right is (-sin a, cos a, 0).
        let right = -sa * x + ca * y;
        let toward = ca * x + sa * y;
        let up = ce * z - se * toward;
        let depth = se * z + ce * toward;
        [right, up, depth]
    };
    let proj: Vec<[f64; 3]> = points.iter().map(turn).collect();
    let (mut xl, mut xh, mut yl, mut yh) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in &proj {
        xl = xl.min(p[0]);
        xh = xh.max(p[0]);
        yl = yl.min(p[1]);
        yh = yh.max(p[1]);
    }
    let span = ((xh - xl) / w as f64)
        .max((yh - yl) / plot_h as f64)
        .max(f64::MIN_POSITIVE)
        * 1.08;
    let to_px = |p: &[f64; 3]| {
        [
            w as f64 / 2.0 + (p[0] - (xl + xh) / 2.0) / span,
            plot_h as f64 / 2.0 - (p[1] - (yl + yh) / 2.0) / span,
            p[2],
        ]
    };
    let light = {
        let l: [f64; 3] = [0.3, 0.5, 1.0];
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        [l[0] / n, l[1] / n, l[2] / n]
    };
    let (vmin, vmax) = range;
    let scale = if vmax > vmin { 1.0 / (vmax - vmin) } else { 0.0 };
    for (f, t) in exposed_faces(tets, &keep, neighbors) {
        let [a, b, c] = f.map(|v| to_px(&proj[v as usize]));
        // Screen-space normal from the turned coordinates (for shading only).
        let [pa, pb, pc] = f.map(|v| proj[v as usize]);
        let u = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
        let v = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let shade = if len > 0.0 {
            0.35 + 0.65 * ((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / len).abs()
        } else {
            0.35
        };
        let base = colour((values.get(t).copied().unwrap_or(vmin) - vmin) * scale);
        let rgb = base.map(|c| (c * shade * 255.0).round().clamp(0.0, 255.0) as u8);
        let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let x0 = a[0].min(b[0]).min(c[0]).floor().max(0.0) as usize;
        let x1 = (a[0].max(b[0]).max(c[0]).ceil() as usize).min(w.saturating_sub(1));
        let y0 = a[1].min(b[1]).min(c[1]).floor().max(0.0) as usize;
        let y1 = (a[1].max(b[1]).max(c[1]).ceil() as usize).min(plot_h.saturating_sub(1));
        // Edge distances in pixels: barycentric weight times the opposite height.
        let edge = |p: [f64; 3], q: [f64; 3]| ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
        let (la, lb, lc) = (edge(b, c), edge(c, a), edge(a, b));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let wa = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) / area;
                let wb = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) / area;
                let wc = 1.0 - wa - wb;
                if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                    continue;
                }
                let z = wa * a[2] + wb * b[2] + wc * c[2];
                let i = y * w + x;
                if z < depth[i] {
                    continue;
                }
                depth[i] = z;
                // Distance to the nearest edge, in pixels.
                let d = (wa * area.abs() / la.max(1e-300))
                    .min(wb * area.abs() / lb.max(1e-300))
                    .min(wc * area.abs() / lc.max(1e-300));
                let px_rgb = if d < 0.8 { rgb.map(|c| c / 3) } else { rgb };
                img[i * 3..i * 3 + 3].copy_from_slice(&px_rgb);
            }
        }
    }
    // The colour bar.
    for y in h - bar - 2..h - 2 {
        for x in w / 10..w - w / 10 {
            let t = (x - w / 10) as f64 / ((w - w / 5) as f64).max(1.0);
            let c = colour(t).map(|c| (c * 255.0).round() as u8);
            img[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&c);
        }
    }
    img
}

/// Encode an RGB image as PNG.
pub fn write_png(w: &mut dyn Write, rgb: &[u8], width: u32, height: u32) -> std::io::Result<()> {
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(std::io::Error::other)?;
    writer.write_image_data(rgb).map_err(std::io::Error::other)?;
    writer.finish().map_err(std::io::Error::other)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cube_cut_in_half_is_drawn_in_colour() {
        let pts = tetflip_core::problems::grid(4, 4, 4);
        let tri = tetflip_core::triangulate(&pts, &tetflip_core::Options::default()).unwrap();
        let vals: Vec<f64> = (0..tri.tets.len()).map(|t| t as f64).collect();
        let view = View {
            width: 320,
            height: 240,
            ..View::default()
        };
        let img = render(
            &pts,
            &tri.tets,
            Some(&tri.neighbors),
            &vals,
            (0.0, tri.tets.len() as f64),
            &view,
        );
        let again = render(&pts, &tri.tets, None, &vals, (0.0, tri.tets.len() as f64), &view);
        assert!(img == again, "the neighbour array and the sort draw different faces");
        assert_eq!(img.len(), 320 * 240 * 3);
        let drawn = img.chunks(3).filter(|p| p != &[255, 255, 255]).count();
        assert!(drawn > 320 * 240 / 8, "only {drawn} pixels drawn");
        let mut colours: Vec<&[u8]> = img.chunks(3).collect();
        colours.sort_unstable();
        colours.dedup();
        assert!(colours.len() > 50, "{} colours", colours.len());
        let mut png_bytes = Vec::new();
        write_png(&mut png_bytes, &img, 320, 240).unwrap();
        assert!(png_bytes.starts_with(b"\x89PNG\r\n\x1a\n"));
    }

    #[test]
    fn exposed_faces_of_two_tets_sharing_one() {
        let tets = [[0, 1, 2, 3], [1, 2, 3, 4]];
        assert_eq!(exposed_faces(&tets, &[true, true], None).len(), 6);
        assert_eq!(exposed_faces(&tets, &[true, false], None).len(), 4);
        // The same from the neighbour array (tetrahedron 1 across face 0 of 0).
        let n = tetflip_core::NONE;
        let nb = [[1, n, n, n], [n, n, n, 0]];
        let mut a = exposed_faces(&tets, &[true, true], Some(&nb));
        let mut b = exposed_faces(&tets, &[true, true], None);
        for (f, _) in a.iter_mut().chain(b.iter_mut()) {
            f.sort_unstable();
        }
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b);
    }
}

/// The `render` command's arguments.
#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub points: crate::PointInput,
    /// The mesh of IN to draw (TetGen .ele or .vtu); without it, IN's Delaunay
    /// triangulation is built and drawn.
    pub mesh: Option<std::path::PathBuf>,
    /// The PNG file to write.
    #[arg(short, long, value_name = "PNG")]
    pub output: std::path::PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// Turn of the view about z, degrees.
    #[arg(long, default_value_t = 35.0, allow_negative_numbers = true)]
    pub azimuth: f64,
    /// Height of the eye above the x-y plane, degrees.
    #[arg(long, default_value_t = 25.0, allow_negative_numbers = true)]
    pub elevation: f64,
    /// Where the cutting plane crosses x: 0 keeps nothing, 1 everything.
    #[arg(long, default_value_t = 0.5)]
    pub cut: f64,
    /// The measure the colours show (tetflip_core::quality).
    #[arg(long, value_enum, default_value_t = Colour::MinSolidAngle)]
    pub color: Colour,
}

/// What `render --color` colours the tetrahedra by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Colour {
    /// The smallest solid angle at a vertex.
    MinSolidAngle,
    /// 3 · inradius / circumradius.
    RadiusRatio,
    /// The smallest dihedral angle.
    MinDihedral,
    /// The volume.
    Volume,
}

pub const RENDER_HELP: &str = "\
Examples:
  tetflip render scan.ply -o scan.png
  tetflip render cube.xyz cube.vtu -o cube.png --width 1200 --height 900 --cut 0.6

The tetrahedra whose centroid lies at or below the plane x = xmin + CUT (xmax - xmin)
are kept; their exposed faces are drawn, coloured by the tetrahedron's minimum
solid angle (or --color radius-ratio, min-dihedral, volume; viridis: dark purple
the smallest, yellow the largest of the mesh; the bar along the bottom runs from
the smallest to the largest), with dark edges.";

pub fn run(args: &RenderArgs) -> Result<std::process::ExitCode, crate::Failure> {
    use tetflip_core::quality;
    use tetflip_io::Error;
    if args.width < 16 || args.height < 16 || args.width > 16384 || args.height > 16384 {
        return Err(Error::Input(format!(
            "--width and --height must be 16 to 16384 pixels, found {} x {}",
            args.width, args.height
        ))
        .into());
    }
    if tetflip_io::extension(&args.output) != "png" {
        return Err(tetflip_io::unknown_type(&args.output, "image", ".png").into());
    }
    let set = args.points.read()?;
    let (tets, neighbors) = match &args.mesh {
        Some(mesh) => (crate::read_mesh(&args.points.input, mesh, &set)?, None),
        None => {
            let stage = crate::progress::get().stage("triangulating", None);
            let tri = tetflip_core::triangulate(&set.points, &tetflip_core::Options::default())
                .map_err(|e| Error::in_file(&tetflip_io::points::display_path(&args.points.input), e))?;
            stage.finish(&format!("{} tetrahedra", tri.tets.len()));
            (tri.tets, Some(tri.neighbors))
        }
    };
    let p = &set.points;
    let values: Vec<f64> = tets
        .iter()
        .map(|t| {
            let t = [
                &p[t[0] as usize],
                &p[t[1] as usize],
                &p[t[2] as usize],
                &p[t[3] as usize],
            ];
            match args.color {
                Colour::MinSolidAngle => quality::min_solid_angle(t),
                Colour::RadiusRatio => quality::radius_ratio(t),
                Colour::MinDihedral => quality::dihedral_angles(t).into_iter().fold(f64::INFINITY, f64::min),
                Colour::Volume => quality::volume(t),
            }
        })
        .collect();
    let lo = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let hi = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let view = View {
        width: args.width,
        height: args.height,
        azimuth: args.azimuth,
        elevation: args.elevation,
        cut: args.cut,
    };
    let stage = crate::progress::get().stage("drawing", None);
    let img = render(p, &tets, neighbors.as_deref(), &values, (lo, hi), &view);
    stage.finish(&format!("{} x {} pixels", args.width, args.height));
    let mut out = tetflip_io::OutputSet::new();
    out.write(&args.output, |w| write_png(w, &img, args.width, args.height))?;
    out.commit()?;
    Ok(std::process::ExitCode::SUCCESS)
}
