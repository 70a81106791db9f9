//! `tetflip voronoi IN -o OUT.vtu --box x0 y0 z0 x1 y1 z1`: the Voronoi cells of a
//! point set clipped to a box (exact combinatorics, `tetflip_core::voronoi::cells`),
//! as VTK polyhedra, with a CSV of the per-cell measures; or, with `-o OUT.csv` or
//! `OUT.npz`, the measures alone (`tetflip_core::voronoi::measures`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use tetflip_core::voronoi::{cells, measures, periodic, Voronoi};
use tetflip_core::Options;
use tetflip_io::npz::{write_arrays, NpzArray};
use tetflip_io::points::display_path;
use tetflip_io::polyhedra::{write_measures_csv, write_vtu, Polyhedra};
use tetflip_io::{extension, Error, OutputSet};

use crate::progress;
use crate::{Failure, PointInput};

pub const VORONOI_HELP: &str = "\
Examples:
  tetflip voronoi grains.xyz -o cells.vtu --box 0 0 0 1 1 1 --measures cells.csv
  tetflip voronoi scan.ply -o cells.vtu            (the box: the points' bounding box)
  tetflip voronoi atoms.xyz -o cells.vtu --box 0 0 0 10 10 10 --periodic xyz
  tetflip voronoi atoms.xyz -o cells.vtu --box 0 0 0 10 10 10 --periodic xyz --tilt 2 0 -1
  tetflip voronoi grains.xyz -o cells.csv --box 0 0 0 1 1 1   (the measures alone)

Each cell is clipped to the box; every point must be inside it (closed). Which
faces, vertices and neighbours a cell has is exact (the cells of co-spherical or
grid points are exact cubes, not clusters of nearly equal vertices); coordinates,
areas and volumes are floating point.

OUT.vtu holds one VTK_POLYHEDRON (type 42) per distinct point, with cell data
`point_id` (the input point) and `volume`; a duplicate point has no cell (the point
it repeats has it). --measures writes a CSV, one row per input point:
`point,x,y,z,volume,faces,area,neighbors`, the neighbours space-separated, the box's
walls as voro++ numbers them (-1/-2 the low/high x wall, -3/-4 y, -5/-6 z). A .npz
instead holds every array of Python's VoronoiCells (volumes, cell_faces,
face_neighbors, face_shifts, face_areas, face_offsets, face_vertices, cell_vertices,
vertices), for numpy.load.

-o OUT.csv or -o OUT.npz writes the measures alone, without the polyhedra (no
vertices or face cycles; each cell's faces by increasing neighbour): the same
faces and, to rounding, the same numbers, computed straight from the Delaunay
triangulation without the diagram (faster, and far less memory; in a periodic box
the cells that images can reach are searched as with polyhedra). The
.npz then holds volumes, cell_faces, face_neighbors, face_shifts and face_areas.

--periodic AXES (x, y, z or several, as xyz) makes the box periodic along those
axes: it is then one period, and along them a point must be in [low, high). A
face's neighbour may be an image of a point (the CSV names the point).

--tilt XY XZ YZ (with --periodic xyz) makes the box triclinic, as LAMMPS writes
one: the periods are a = (x1 - x0, 0, 0), b = (XY, y1 - y0, 0) and c = (XZ, YZ,
z1 - z0) from the low corner, and every point must be in the box (lo + f0 a + f1 b
+ f2 c with each f in [0, 1), decided exactly), each tilt at most the side it tilts
along (|XY|, |XZ| <= x1 - x0, |YZ| <= y1 - y0). The .npz's face_shifts then count
lattice vectors.";

#[derive(Args)]
pub struct VoronoiArgs {
    #[command(flatten)]
    points: PointInput,
    /// Output: a .vtu of polyhedral cells, or the measures alone as .csv or .npz.
    #[arg(short, long, value_name = "OUT.vtu|OUT.csv|OUT.npz")]
    output: PathBuf,
    /// The box: its low corner, then its high one (default: the points' bounding box).
    #[arg(long = "box", num_args = 6, value_names = ["X0", "Y0", "Z0", "X1", "Y1", "Z1"], allow_negative_numbers = true)]
    bounds: Option<Vec<f64>>,
    /// Periodic along these axes (x, y, z, or several: xyz); needs --box.
    #[arg(long, value_name = "AXES")]
    periodic: Option<String>,
    /// A triclinic box's tilts (LAMMPS's xy, xz, yz); needs --periodic xyz.
    #[arg(long, num_args = 3, value_names = ["XY", "XZ", "YZ"], allow_negative_numbers = true)]
    tilt: Option<Vec<f64>>,
    /// Also write the per-cell measures: a CSV, or a .npz of every array.
    #[arg(long, value_name = "OUT.csv|OUT.npz")]
    measures: Option<PathBuf>,
    /// Threads (default: one per core).
    #[arg(long, short = 'j', value_name = "N")]
    threads: Option<usize>,
}

pub fn run(args: &VoronoiArgs) -> Result<ExitCode, Failure> {
    let mut periodic = [false; 3];
    if let Some(axes) = &args.periodic {
        for ch in axes.chars() {
            match ch {
                'x' | 'X' => periodic[0] = true,
                'y' | 'Y' => periodic[1] = true,
                'z' | 'Z' => periodic[2] = true,
                _ => {
                    return Err(Error::Input(format!(
                        "--periodic {axes}: the axes are letters x, y and z (as in xyz or xz)"
                    ))
                    .into())
                }
            }
        }
        if args.bounds.is_none() {
            return Err(Error::Input("--periodic needs --box (the period cell)".into()).into());
        }
    }
    let tilts = args.tilt.as_ref().map(|t| [t[0], t[1], t[2]]);
    if tilts.is_some() && periodic != [true; 3] {
        return Err(Error::Input(
            "--tilt needs --periodic xyz (a triclinic box is periodic along all three lattice vectors)".into(),
        )
        .into());
    }
    let polyhedra = match extension(&args.output).as_str() {
        "vtu" => true,
        "csv" | "npz" => false,
        _ => {
            return Err(Error::Input(format!(
                "{}: the cells are written as .vtu (VTK polyhedra), or their measures alone as .csv or .npz",
                args.output.display()
            ))
            .into())
        }
    };
    if let (false, Some(m)) = (polyhedra, &args.measures) {
        return Err(Error::Input(format!(
            "--measures {}: -o {} writes the measures already",
            m.display(),
            args.output.display()
        ))
        .into());
    }
    if let Some(m) = &args.measures {
        if !matches!(extension(m).as_str(), "csv" | "npz") {
            return Err(Error::Input(format!("{}: the measures are written as .csv or .npz", m.display())).into());
        }
    }
    let set = args.points.read()?;
    let pts = &set.points;
    let shown = display_path(&args.points.input);
    let (lo, hi) = match &args.bounds {
        Some(b) => ([b[0], b[1], b[2]], [b[3], b[4], b[5]]),
        None => tetflip_core::geometry::bounding_box(pts),
    };
    let input_error = |e: tetflip_core::Error| Failure::from(Error::in_file(&shown, e));
    if tilts.is_none() {
        cells::check_box(pts, &lo, &hi).map_err(input_error)?;
    }
    let mut options = Options::default();
    if let Some(t) = args.threads {
        options = options.threads(t.max(1));
    }
    let c = tetflip_core::with_threads(options.threads, || {
        if let Some(tilts) = tilts {
            let stage = progress::get().stage("voronoi cells", None);
            if !polyhedra {
                let m = periodic::triclinic_measures(pts, &lo, &hi, tilts, options.threads);
                return m.map(|m| (Err(m), stage));
            }
            let c = cells::triclinic_cells(pts, &lo, &hi, tilts, options.threads);
            return c.map(|c| (Ok(c), stage));
        }
        if periodic.contains(&true) {
            let stage = progress::get().stage("voronoi cells", None);
            if !polyhedra {
                let m = periodic::periodic_measures(pts, &lo, &hi, periodic, options.threads);
                return m.map(|m| (Err(m), stage));
            }
            let c = cells::periodic_cells(pts, &lo, &hi, periodic, options.threads);
            return c.map(|c| (Ok(c), stage));
        }
        let stage = progress::get().stage("triangulating", None);
        let tri = tetflip_core::triangulate(pts, &options)?;
        stage.finish(&format!("{} tetrahedra", tri.tets.len()));
        let stage = progress::get().stage("voronoi cells", None);
        if !polyhedra {
            return measures::measures(pts, &tri, &lo, &hi).map(|m| (Err(m), stage));
        }
        let vor = Voronoi::new(pts, &tri);
        cells::cells(pts, &tri, &vor, &lo, &hi).map(|c| (Ok(c), stage))
    });
    // Ok: the cells with their polyhedra; Err: the measures alone.
    let (c, stage) = c.map_err(input_error)?;
    // The measures: the cells' own arrays, or the measures alone.
    let (volumes, cell_faces, neighbors, shifts, areas) = match &c {
        Ok(c) => (
            &c.volumes,
            &c.cell_faces,
            &c.face_neighbors,
            &c.face_shifts,
            &c.face_areas,
        ),
        Err(m) => (
            &m.volumes,
            &m.cell_faces,
            &m.face_neighbors,
            &m.face_shifts,
            &m.face_areas,
        ),
    };
    let total: f64 = volumes.iter().sum();
    stage.finish(&format!(
        "{} cells, {} faces, volume {total}",
        volumes.len(),
        neighbors.len()
    ));
    let stage = progress::get().stage("writing", None);
    let mut out = OutputSet::new();
    // The measures as a CSV, or as a .npz with `more` arrays after them.
    let write_measures = |out: &mut OutputSet, path: &Path, more: Vec<NpzArray>| {
        if extension(path) == "npz" {
            let mut arrays = vec![
                NpzArray::F64("volumes", volumes),
                NpzArray::Offsets("cell_faces", cell_faces),
                NpzArray::I64("face_neighbors", neighbors),
                NpzArray::Shifts("face_shifts", shifts),
                NpzArray::F64("face_areas", areas),
            ];
            arrays.extend(more);
            out.write(path, |w| write_arrays(w, &arrays))
        } else {
            out.write(path, |w| {
                write_measures_csv(w, pts, volumes, cell_faces, neighbors, areas)
            })
        }
    };
    match &c {
        Ok(c) => {
            let poly = Polyhedra {
                cell_faces: &c.cell_faces,
                face_offsets: &c.face_offsets,
                face_vertices: &c.face_vertices,
                cell_vertices: &c.cell_vertices,
                vertices: &c.vertices,
                cell_data: &[("volume", &c.volumes)],
            };
            out.write(&args.output, |w| write_vtu(w, &poly))?;
            if let Some(m) = &args.measures {
                let polyhedra = vec![
                    NpzArray::Offsets("face_offsets", &c.face_offsets),
                    NpzArray::Indices("face_vertices", &c.face_vertices),
                    NpzArray::Offsets("cell_vertices", &c.cell_vertices),
                    NpzArray::Points("vertices", &c.vertices),
                ];
                write_measures(&mut out, m, polyhedra)?;
            }
        }
        Err(_) => write_measures(&mut out, &args.output, Vec::new())?,
    }
    out.commit()?;
    stage.finish(&format!("{}", args.output.display()));
    Ok(ExitCode::SUCCESS)
}
