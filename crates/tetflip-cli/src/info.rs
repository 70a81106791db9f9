//! `tetflip info FILE`: what a file holds. For a point file: its format, the
//! points, the exact duplicates among them, the bounding box and the per-point
//! fields; for a mesh (`.ele`, `.vtu`): the tetrahedra and the points they use.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use tetflip_io::points::{display_path, PointFormat};
use tetflip_io::{extension, tetgen, vtu, Error};

use crate::json;
use crate::{Failure, PointInput};

pub const INFO_HELP: &str = "\
Examples:
  tetflip info scan.pcd
  tetflip info mesh.vtu --json

A point file is read as `triangulate` reads it (the same --input-format,
--columns and --skip-non-finite). Duplicates are exact: equal coordinates,
-0.0 equal to 0.0.";

#[derive(Args)]
pub struct InfoArgs {
    #[command(flatten)]
    points: PointInput,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &InfoArgs) -> Result<ExitCode, Failure> {
    let path = &args.points.input;
    let shown = display_path(path);
    let ext = extension(path);
    let start = Instant::now();
    if ext == "ele" || ext == "vtu" {
        return mesh(path, &ext, args.json, start);
    }
    let set = args.points.read()?;
    let read_s = start.elapsed().as_secs_f64();
    let format = args
        .points
        .input_format
        .or_else(|| PointFormat::from_extension(&ext))
        .map_or_else(|| "detected from the content".to_string(), |f| f.to_string());
    let n = set.points.len();
    let (lo, hi) = tetflip_core::geometry::bounding_box(&set.points);
    // Exact duplicates: sort the coordinates (with -0.0 as 0.0) and count repeats.
    let mut keys: Vec<[u64; 3]> = set.points.iter().map(|p| p.map(|c| (c + 0.0).to_bits())).collect();
    keys.sort_unstable();
    let dups = keys.windows(2).filter(|w| w[0] == w[1]).count();
    drop(keys);
    if args.json {
        let fields = json::array(set.fields.iter().map(|f| {
            json::Object::new()
                .str("name", &f.name)
                .int("components", f.components as u64)
                .compact()
        }));
        let obj = json::Object::new()
            .str("file", &shown.display().to_string())
            .str("kind", "points")
            .str("format", &format)
            .int("points", n as u64)
            .int("duplicates", dups as u64)
            .raw("min", json::array(lo.iter().map(|v| json::number(*v))))
            .raw("max", json::array(hi.iter().map(|v| json::number(*v))))
            .raw("fields", fields)
            .raw("notes", json::array(set.notes.iter().map(|s| json::string(s))))
            .num("read_seconds", read_s);
        println!("{}", obj.pretty());
    } else {
        println!("file: {}", shown.display());
        println!("format: {format}");
        println!("points: {n} ({dups} exact duplicates)");
        println!(
            "bounding box: ({}, {}, {}) .. ({}, {}, {})",
            lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
        );
        if set.fields.is_empty() {
            println!("fields: none");
        } else {
            let f: Vec<String> = set
                .fields
                .iter()
                .map(|f| format!("{} ({})", f.name, f.components))
                .collect();
            println!("fields: {}", f.join(", "));
        }
        println!("read in {read_s:.3} s");
    }
    Ok(ExitCode::SUCCESS)
}

fn mesh(path: &Path, ext: &str, as_json: bool, start: Instant) -> Result<ExitCode, Failure> {
    let (n_points, tets) = if ext == "vtu" {
        let m = vtu::read_vtu(path)?;
        (Some(m.n_points), m.tets)
    } else {
        (
            None,
            tetgen::read_ele(path, 0, u32::MAX as usize).or_else(|_| tetgen::read_ele(path, 1, u32::MAX as usize))?,
        )
    };
    let read_s = start.elapsed().as_secs_f64();
    let mut used: Vec<u32> = tets.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    if tets.is_empty() {
        return Err(Error::in_file(path, "the mesh has no tetrahedra").into());
    }
    if as_json {
        let mut obj = json::Object::new()
            .str("file", &path.display().to_string())
            .str("kind", "mesh")
            .str("format", ext)
            .int("tetrahedra", tets.len() as u64)
            .int("vertices_used", used.len() as u64);
        if let Some(n) = n_points {
            obj = obj.int("points", n as u64);
        }
        println!("{}", obj.num("read_seconds", read_s).pretty());
    } else {
        println!("file: {}", path.display());
        println!("format: {ext} (mesh)");
        println!("tetrahedra: {}", tets.len());
        if let Some(n) = n_points {
            println!("points: {n}");
        }
        println!("vertices used: {}", used.len());
        println!("read in {read_s:.3} s");
    }
    Ok(ExitCode::SUCCESS)
}
