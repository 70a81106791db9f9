//! `tetflip`: three-dimensional Delaunay triangulation by local transformations
//! (Joe 1989), and an exact certificate for existing meshes.
//!
//! Exit codes: 0 success; 1 verification failed; 2 bad input (parse error,
//! non-finite coordinate, too few / collinear / co-planar points, unknown file
//! type, usage error); 3 I/O error.

// The panic audit (docs/panic-audit.md): bad input is an exit code and a
// message, never a panic; outside tests no `unwrap`, `expect` or panicking macro.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

mod experiment;
mod gen;
mod info;
mod json;
mod progress;
mod quality;
mod render;
mod voronoi;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand, ValueEnum};
use tetflip_core::certificate::{self, Certificate};
use tetflip_core::{Algorithm, Arithmetic, Criterion, Options, Ties, Triangulation};

use tetflip_io as io;
use tetflip_io::points::{read_points, read_points_with, Columns, PointFormat, PointSet, ReadOptions};
use tetflip_io::{tetgen, vtu, Encoding, Error, Field, MeshData, MeshFiles, MeshFormat};

const AFTER_HELP: &str = "\
Exit codes: 0 success, 1 verification failed, 2 bad input (parse error, non-finite
coordinate, fewer than 4 distinct points, all points collinear or co-planar,
unknown file type, usage error), 3 I/O error.

Orientation: every tetrahedron (a, b, c, d) written is positively oriented,
det[b-a, c-a, d-a] > 0, i.e. d lies on the side of triangle abc from which abc is
seen counter-clockwise. This is also VTK's VTK_TETRA convention.";

/// Delaunay tetrahedralization by local transformations (face flips), after
/// B. Joe, "Three-dimensional triangulations from local transformations" (1989).
#[derive(Parser)]
#[command(name = "tetflip", version, after_help = AFTER_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// No progress bars and no notes on stderr (errors still).
    #[arg(short, long, global = true)]
    quiet: bool,
    /// A summary line on stderr for each stage (reading, triangulating, writing,
    /// ...) with its time, also when stderr is not a terminal.
    #[arg(short, long, global = true, conflicts_with = "quiet")]
    verbose: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Triangulate a point set and write the mesh.
    #[command(after_help = TRIANGULATE_HELP)]
    Triangulate(TriangulateArgs),
    /// Certify a mesh of a point set: validity and the Delaunay property (exact).
    #[command(after_help = VERIFY_HELP)]
    Verify(VerifyArgs),
    /// Improve an existing mesh by flips until it is locally optimal under a criterion.
    #[command(after_help = IMPROVE_HELP)]
    Improve(ImproveArgs),
    /// Say what a point or mesh file holds: format, points, duplicates, bounding box, fields.
    #[command(after_help = info::INFO_HELP)]
    Info(info::InfoArgs),
    /// Measure the shape of a mesh's tetrahedra: a table, JSON, histograms as SVG or PNG.
    #[command(after_help = quality::QUALITY_HELP)]
    Quality(quality::QualityArgs),
    /// Draw a mesh (or IN's Delaunay triangulation) as a PNG: a cut-away coloured by quality.
    #[command(after_help = render::RENDER_HELP)]
    Render(render::RenderArgs),
    /// The Voronoi cells of a point set in a box, exact, as VTK polyhedra (and a CSV of measures).
    #[command(after_help = voronoi::VORONOI_HELP)]
    Voronoi(voronoi::VoronoiArgs),
    /// Generate a point set: the paper's problems P1-P12 or a benchmark family.
    #[command(after_help = gen::GEN_HELP)]
    Gen(gen::GenArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) on stdout.
    #[command(
        after_help = "Example:\n  tetflip completions bash > ~/.local/share/bash-completion/completions/tetflip"
    )]
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Reproduce experiments (`experiment paper`: §7 of Joe 1989, Tables 4-16 and Fig. 7).
    #[command(subcommand)]
    Experiment(experiment::ExperimentCommand),
}

const TRIANGULATE_HELP: &str = "\
Example:
  tetflip triangulate scan.ply -o scan.vtu --stats

Input formats (by extension, else by content; --input-format overrides; `-` reads
standard input):
  .xyz .txt .csv .pts .asc (and any other extension)
             text: one point per line, numbers separated by whitespace, commas or
             semicolons; `#` and `//` comments; an optional header line naming the
             columns. x y z are the columns named so, else the first three
             (--columns picks others); extra columns (normals, colours, intensity)
             are carried as point data. A headerless .xyz of 6 columns is
             `x y z nx ny nz`.
  .node      TetGen node file: header `<#points> 3 <#attributes> <0|1 markers>`, then
             `<index> <x> <y> <z> [attributes] [marker]`, indices from 0 or 1.
  .ply       PLY, ASCII or binary (either byte order): the vertex element.
  .pcd       PCL point cloud: DATA ascii, binary or binary_compressed.
  .off .obj  the vertices of an OFF or Wavefront OBJ mesh.
  .las .laz  LiDAR: coordinates with the header's scale and offset applied.
  .npy       NumPy array of shape (n, k >= 3).

Output formats (by extension of OUT; encodings by --encoding, first = default):
  .node/.ele TetGen: OUT.node (every input point, duplicates included, 0-based, so
             node indices are input point indices) and OUT.ele (`<i> <n1> <n2> <n3> <n4>`);
             --neigh adds OUT.neigh (neighbour k opposite node k, -1 on the hull),
             --face adds OUT.face (hull triangles, counter-clockwise seen from outside).
             ascii only; no fields.
  .vtu       VTK XML UnstructuredGrid, cells of type 10 (VTK_TETRA).
             binary (appended raw), zlib (appended raw, zlib-compressed), base64
             (inline), ascii.
  .vtk       legacy VTK 4.2 unstructured grid. binary (big-endian), ascii.
  .msh       Gmsh MSH 4.1, element type 4. binary, ascii.
  .mesh      Medit (MeshVersionFormatted 2), 1-based. ascii only; no fields.
  .npz       numpy archive: points (n, 3) float64, tetrahedra (m, 4) int32,
             point_data/NAME, cell_data/NAME. binary only.

Every point is written (duplicates included), in input order. Formats with
fields (.vtu, .vtk, .msh, .npz) get cell data volume (signed, > 0),
min_solid_angle (steradians) and radius_ratio (3 inradius / circumradius, 1 for
the regular tetrahedron), and the input's per-point fields as point data
(--no-cell-data leaves the cell data out).

Tetrahedra are positively oriented: det[b-a, c-a, d-a] > 0 for (a, b, c, d),
which is also the convention of VTK, Gmsh and Medit, so every format gets them
unchanged. Duplicate points are merged into the first occurrence and never
appear in a tetrahedron (see --stats).

Nothing is written unless everything succeeds: files are written to temporary
names and renamed into place at the end. The directory of OUT is created if needed.

Exit codes: 0 success, 2 bad input, 3 I/O error.";

const VERIFY_HELP: &str = "\
Example:
  tetflip verify scan.ply scan.vtu --json

MESH is a TetGen .ele file (node indices are read relative to the first index of
the .node file with the same name if there is one, else of IN if IN is a .node
file, else 0) or a .vtu file in any encoding (ascii, inline base64, appended raw
or base64, zlib-compressed; its connectivity is used with IN's points, and their
numbers must agree).

The certificate checks exactly that the tetrahedra form a valid triangulation of
the convex hull of IN (positively oriented, face-to-face, convex boundary, every
distinct point a vertex) and whether it is Delaunay (every interior face locally
optimal). Positive orientation means det[b-a, c-a, d-a] > 0 (VTK's convention);
--reorient fixes negatively oriented tetrahedra first.

Exit codes: 0 valid and Delaunay (or valid, with --allow-non-delaunay),
1 verification failed, 2 bad input, 3 I/O error.";

const IMPROVE_HELP: &str = "\
Example:
  tetflip improve --criterion solid-angle scan.ply scan.vtu -o better.vtu --stats

MESH is read as by `verify` (TetGen .ele, or .vtu connectivity with IN's points);
its tetrahedra must be positively oriented and form a valid mesh. All interior
faces are pushed on the stack and the local transformation procedure is applied
until every transformable face is locally optimal under --criterion. Starting
from TRSPH1's Delaunay triangulation with the solid-angle criterion this is the
paper's MSA3a triangulation (§7).

OUT is written as by `triangulate` (.node/.ele, .vtu, .vtk, .msh, .mesh, .npz;
--encoding, --neigh, --face), all or nothing.

Exit codes: 0 success, 2 bad input (including an invalid mesh), 3 I/O error.";

/// The point file a command reads, and how to read it.
#[derive(Args)]
pub(crate) struct PointInput {
    /// Input points: text (`x y z` per line), .node, .ply, .pcd, .off, .obj, .las/.laz
    /// or .npy (see the formats below); `-` reads standard input.
    input: PathBuf,
    /// Read IN as this format instead of by its extension: xyz (text), node, ply,
    /// pcd, off, obj, las, npy.
    #[arg(long, value_name = "FORMAT")]
    input_format: Option<PointFormat>,
    /// Where x, y and z are: three 1-based column numbers (`4,5,6`) or names
    /// (`X,Y,Z`) of text columns, PLY vertex properties or PCD fields.
    #[arg(long, value_name = "X,Y,Z")]
    columns: Option<Columns>,
    /// Drop points with a NaN or infinite coordinate (PCL's marker of a missing
    /// return) instead of refusing the file; the count dropped is reported.
    #[arg(long)]
    skip_non_finite: bool,
}

impl PointInput {
    /// Read the points, reporting on stderr what the reader left out.
    fn read(&self) -> Result<PointSet, Error> {
        let opts = ReadOptions {
            format: self.input_format,
            columns: self.columns.clone(),
            skip_non_finite: self.skip_non_finite,
        };
        let shown = io::points::display_path(&self.input);
        let stage = progress::get().stage("reading", None);
        let set = read_points_with(&self.input, &opts)?;
        stage.finish(&format!("{} points from {}", set.points.len(), shown.display()));
        if progress::get().notes() {
            for note in &set.notes {
                eprintln!("tetflip: note: {}: {note}", shown.display());
            }
        }
        Ok(set)
    }
}

#[derive(Args)]
struct TriangulateArgs {
    #[command(flatten)]
    points: PointInput,
    #[command(flatten)]
    out: MeshOutput,
    /// Construction to run (the paper's ones with --criterion solid-angle: TRMMSA1/2/3).
    #[arg(long, value_enum, default_value_t = AlgorithmArg::Fast)]
    algorithm: AlgorithmArg,
    /// Local optimality criterion: the sphere (Delaunay) or max-min solid angle (§6).
    #[arg(long, value_enum, default_value_t = CriterionArg::Sphere)]
    criterion: CriterionArg,
    /// Which Delaunay triangulation of co-spherical points the fast engines build
    /// (--algorithm fast or fast-flips; fast-flips takes auto or strict).
    #[arg(long, value_enum, default_value_t = TiesArg::Auto)]
    ties: TiesArg,
    /// Seed of the fast engines' BRIO rounds and walk (the output is a function
    /// of the points and the options).
    #[arg(long)]
    seed: Option<u64>,
    /// Threads of the fast engine (0: one per core). With strict ties (--ties
    /// strict, and auto on structured input) any count of 2 or more writes the
    /// same files, and 1 runs the sequential engine, whose tetrahedra are the
    /// same set where the Delaunay triangulation is unique; with pulled ties
    /// (--ties pull, and auto elsewhere) every count writes the same
    /// tetrahedra, perhaps in another order.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// The paper's arithmetic, for experiments: an in-sphere determinant within
    /// EPS of zero (relative to its scale) is a tie, a point on the sphere. NOT
    /// exact; TRSPH1/2/3 and TRMMSA1/2/3 only (the default is exact predicates).
    #[arg(long, value_name = "EPS")]
    tolerance: Option<f64>,
}

/// The `--ties` values; each maps to one [`Ties`] of the core.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TiesArg {
    /// `strict` on structured input (grids, planes, quantized coordinates), `pull` on points all on one sphere or that look free of exact ties.
    Auto,
    /// A point on a circumsphere counts as outside it: the fastest.
    Strict,
    /// Symbolic perturbation: the pulling triangulation of co-spherical points (fewest tetrahedra).
    Pull,
}

impl From<TiesArg> for Ties {
    fn from(t: TiesArg) -> Ties {
        match t {
            TiesArg::Auto => Ties::Auto,
            TiesArg::Strict => Ties::Strict,
            TiesArg::Pull => Ties::Pull,
        }
    }
}

/// The `--algorithm` values; each maps to one [`Algorithm`] of the core.
#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    /// The fast engine: BRIO/Hilbert order, walking point location, Bowyer–Watson
    /// insertion (exact); with --criterion solid-angle, then improved by solid-angle flips.
    Fast,
    /// TRSPH1: sorted insertion outside the hull, flips after each point.
    Trsph1,
    /// TRSPH2: initial triangulation first, then its interior faces, newest on top.
    Trsph2,
    /// TRSPH3: as TRSPH2 with the oldest face on top.
    Trsph3,
    /// The fast engine's order and walk with insertion by flips (for comparison).
    FastFlips,
}

impl From<AlgorithmArg> for Algorithm {
    fn from(a: AlgorithmArg) -> Algorithm {
        match a {
            AlgorithmArg::Fast => Algorithm::Fast,
            AlgorithmArg::Trsph1 => Algorithm::Trsph1,
            AlgorithmArg::Trsph2 => Algorithm::Trsph2,
            AlgorithmArg::Trsph3 => Algorithm::Trsph3,
            AlgorithmArg::FastFlips => Algorithm::FastFlips,
        }
    }
}

/// The `--criterion` values.
#[derive(Clone, Copy, ValueEnum)]
enum CriterionArg {
    /// Sphere criterion (TRSPHi): Delaunay.
    Sphere,
    /// Max-min solid angle criterion (TRMMSAi).
    SolidAngle,
}

impl From<CriterionArg> for Criterion {
    fn from(c: CriterionArg) -> Criterion {
        match c {
            CriterionArg::Sphere => Criterion::Sphere,
            CriterionArg::SolidAngle => Criterion::SolidAngle,
        }
    }
}

#[derive(Args)]
struct ImproveArgs {
    #[command(flatten)]
    points: PointInput,
    /// The mesh to improve: TetGen `.ele` or VTK `.vtu`.
    mesh: PathBuf,
    #[command(flatten)]
    out: MeshOutput,
    /// Local optimality criterion to improve under.
    #[arg(long, value_enum, default_value_t = CriterionArg::SolidAngle)]
    criterion: CriterionArg,
}

/// Where and how `triangulate` and `improve` write their mesh.
#[derive(Args)]
struct MeshOutput {
    /// Output mesh: `NAME.node` or `NAME.ele` (TetGen files NAME.node + NAME.ele),
    /// `NAME.vtu`, `NAME.vtk`, `NAME.msh`, `NAME.mesh` or `NAME.npz`.
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
    /// How numbers are stored: binary (the default where the format has it),
    /// zlib (.vtu only), base64 (.vtu only), ascii.
    #[arg(long, value_enum)]
    encoding: Option<EncodingArg>,
    /// Leave out the cell data (volume, min_solid_angle, radius_ratio).
    #[arg(long)]
    no_cell_data: bool,
    /// Print the counters (NTET, NFAC, LOP, LTP, NTF, flips, timings, duplicates) as JSON on stdout.
    #[arg(long)]
    stats: bool,
    /// Also write NAME.neigh (TetGen output only).
    #[arg(long)]
    neigh: bool,
    /// Also write NAME.face with the hull faces, oriented outwards (TetGen output only).
    #[arg(long)]
    face: bool,
}

/// The `--encoding` values; each maps to one [`Encoding`].
#[derive(Clone, Copy, ValueEnum)]
enum EncodingArg {
    /// Native binary (.vtu appended raw, .vtk big-endian, .msh binary, .npz).
    Binary,
    /// .vtu appended raw, zlib-compressed.
    Zlib,
    /// .vtu inline base64.
    Base64,
    /// Text.
    Ascii,
}

impl From<EncodingArg> for Encoding {
    fn from(e: EncodingArg) -> Encoding {
        match e {
            EncodingArg::Binary => Encoding::Binary,
            EncodingArg::Zlib => Encoding::Zlib,
            EncodingArg::Base64 => Encoding::Base64,
            EncodingArg::Ascii => Encoding::Ascii,
        }
    }
}

impl MeshOutput {
    /// The output's kind, checked against the extras asked for (before any work).
    fn kind(&self) -> Result<MeshFiles, Error> {
        let files = MeshFiles::new(&self.output, self.neigh, self.face)?;
        match self.encoding {
            Some(e) => files.encoding(e.into()),
            None => Ok(files),
        }
    }

    /// Write `tri` (of `points`, with per-point `fields`) as `kind`, all or
    /// nothing, then the counters if asked (with the seconds spent reading the
    /// input, computing the cell data and writing).
    fn emit(
        &self,
        kind: &MeshFiles,
        points: &[[f64; 3]],
        fields: &[Field],
        tri: &Triangulation,
        read_seconds: f64,
    ) -> Result<(), Error> {
        let stage = progress::get().stage("writing", None);
        let hull = if self.face { tri.hull_faces() } else { Vec::new() };
        let has_fields = !matches!(kind.mesh_format(), MeshFormat::TetGen | MeshFormat::Medit);
        let t0 = Instant::now();
        let cell_data = if has_fields && !self.no_cell_data {
            let [vol, msa, rho] = tetflip_core::quality::cell_measures(points, &tri.tets, 0);
            vec![
                Field::new("volume", 1, vol),
                Field::new("min_solid_angle", 1, msa),
                Field::new("radius_ratio", 1, rho),
            ]
        } else {
            Vec::new()
        };
        let point_data = if has_fields { fields } else { &[] };
        let t1 = Instant::now();
        let mesh = MeshData {
            points,
            tets: &tri.tets,
            point_data,
            cell_data: &cell_data,
        };
        let written = kind.write(&mesh, &tri.neighbors, &hull)?;
        let t2 = Instant::now();
        let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        stage.finish(&format!("{} tetrahedra to {}", tri.tets.len(), names.join(", ")));
        if self.stats {
            let o = stats_json(tri)
                .num("read_seconds", read_seconds)
                .num("cell_data_seconds", (t1 - t0).as_secs_f64())
                .num("write_seconds", (t2 - t1).as_secs_f64());
            println!("{}", o.pretty());
        }
        Ok(())
    }
}

#[derive(Args)]
struct VerifyArgs {
    #[command(flatten)]
    points: PointInput,
    /// The mesh: TetGen `.ele` or VTK `.vtu`.
    mesh: PathBuf,
    /// Succeed for a valid triangulation even if it is not Delaunay.
    #[arg(long)]
    allow_non_delaunay: bool,
    /// Orient negatively oriented tetrahedra positively before certifying.
    #[arg(long)]
    reorient: bool,
    /// Print the certificate as JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// A failure and its exit code.
#[derive(Debug)]
pub(crate) enum Failure {
    /// Exit 1.
    Verification(String),
    /// Exit 2 or 3.
    File(Error),
}

impl From<Error> for Failure {
    fn from(e: Error) -> Failure {
        Failure::File(e)
    }
}

fn main() -> ExitCode {
    // clap exits with 2 on usage errors and 0 for --help / --version.
    let cli = Cli::parse();
    progress::init(if cli.quiet {
        progress::Verbosity::Quiet
    } else if cli.verbose {
        progress::Verbosity::Verbose
    } else {
        progress::Verbosity::Normal
    });
    // Ctrl-C while writing leaves no temporary file behind.
    tetflip_io::remove_temporaries_on_interrupt();
    let result = match cli.command {
        Command::Triangulate(args) => triangulate(&args),
        Command::Verify(args) => verify(&args),
        Command::Improve(args) => improve(&args),
        Command::Info(args) => info::run(&args),
        Command::Gen(args) => gen::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Quality(args) => quality::run(&args),
        Command::Voronoi(args) => voronoi::run(&args),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            clap_complete::generate(shell, &mut Cli::command(), "tetflip", &mut std::io::stdout());
            Ok(ExitCode::SUCCESS)
        }
        Command::Experiment(cmd) => experiment::run(&cmd),
    };
    match result {
        Ok(code) => code,
        Err(f) => {
            let (msg, code) = match f {
                Failure::Verification(m) => (m, 1),
                Failure::File(e @ Error::Input(_)) => (e.to_string(), 2),
                Failure::File(e @ Error::Io(_)) => (e.to_string(), 3),
            };
            eprintln!("tetflip: error: {msg}");
            ExitCode::from(code)
        }
    }
}

fn triangulate(args: &TriangulateArgs) -> Result<ExitCode, Failure> {
    let kind = args.out.kind()?;
    let t0 = Instant::now();
    let PointSet { points, fields, .. } = args.points.read()?;
    let read_seconds = t0.elapsed().as_secs_f64();
    let options = Options {
        algorithm: args.algorithm.into(),
        criterion: args.criterion.into(),
        ties: args.ties.into(),
        seed: args.seed.unwrap_or(Options::default().seed),
        threads: args.threads,
        arithmetic: args.tolerance.map_or(Arithmetic::Exact, Arithmetic::Tolerance),
        switches: Default::default(),
    };
    let counted = (options.algorithm == Algorithm::Fast).then_some(points.len() as u64);
    let (result, stage) = progress::get().counted("triangulating", counted, |done| {
        let watch = tetflip_core::Watch {
            cancel: None,
            progress: Some(done),
        };
        tetflip_core::triangulate_watched(&points, &options, &watch)
    });
    if let Ok(t) = &result {
        stage.finish(&format!("{} tetrahedra", t.tets.len()));
    }
    let tri = match result {
        Ok(t) => t,
        Err(e @ tetflip_core::Error::Unsupported { .. }) => return Err(Error::Input(e.to_string()).into()),
        Err(e) => return Err(Error::in_file(&io::points::display_path(&args.points.input), e).into()),
    };
    args.out.emit(&kind, &points, &fields, &tri, read_seconds)?;
    Ok(ExitCode::SUCCESS)
}

fn improve(args: &ImproveArgs) -> Result<ExitCode, Failure> {
    let kind = args.out.kind()?;
    let t0 = Instant::now();
    let input = args.points.read()?;
    let tets = read_mesh(&args.points.input, &args.mesh, &input)?;
    let read_seconds = t0.elapsed().as_secs_f64();
    let stage = progress::get().stage("improving", None);
    let tri = tetflip_core::improve(&input.points, &tets, args.criterion.into())
        .map_err(|e| Error::in_file(&args.mesh, e))?;
    stage.finish(&format!("{} tetrahedra", tri.tets.len()));
    args.out.emit(&kind, &input.points, &input.fields, &tri, read_seconds)?;
    Ok(ExitCode::SUCCESS)
}

fn stats_json(tri: &Triangulation) -> json::Object {
    let dups = json::array(tri.duplicates().map(|(i, v)| format!("[{i}, {v}]")));
    json::Object::new().fields(&tri.stats.fields()).raw("duplicates", dups)
}

fn verify(args: &VerifyArgs) -> Result<ExitCode, Failure> {
    let input = args.points.read()?;
    let points = &input.points;
    let mut tets = read_mesh(&args.points.input, &args.mesh, &input)?;
    let reoriented = if args.reorient {
        match certificate::orient_tets(points, &mut tets) {
            Ok(n) => Some(n),
            Err(t) => {
                return Err(Failure::Verification(format!(
                    "{}: tetrahedron {t} is flat (its four points are co-planar); it cannot be reoriented",
                    args.mesh.display()
                )))
            }
        }
    } else {
        None
    };
    let stage = progress::get().stage("certifying", None);
    let cert = certificate::certify(points, &tets);
    stage.finish(&format!("{} tetrahedra", tets.len()));
    let ok = cert.valid && (cert.delaunay || args.allow_non_delaunay);
    if args.json {
        println!("{}", certificate_json(&cert, reoriented, ok).pretty());
    } else {
        print!("{}", certificate_text(&cert, reoriented, ok, args.allow_non_delaunay));
    }
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// The tetrahedra of `mesh` (TetGen `.ele` or `.vtu`), a mesh of `input` (read from `input_path`).
pub(crate) fn read_mesh(input_path: &Path, mesh: &Path, input: &PointSet) -> Result<Vec<[u32; 4]>, Error> {
    let points = &input.points;
    let tets = match io::extension(mesh).as_str() {
        "ele" => {
            let base = ele_node_base(mesh, input_path, input)?;
            tetgen::read_ele(mesh, base, points.len())?
        }
        "vtu" => {
            let m = vtu::read_vtu(mesh)?;
            if m.n_points != points.len() {
                return Err(Error::Input(format!(
                    "{} has {} points but {} has {}",
                    mesh.display(),
                    m.n_points,
                    input_path.display(),
                    points.len()
                )));
            }
            m.tets
        }
        _ => return Err(io::unknown_type(mesh, "mesh", ".ele or .vtu")),
    };
    Ok(tets)
}

/// The first node index of the `.node` file a `.ele` refers to: the sibling `.node`
/// with the same stem if it exists, else IN if IN is a `.node`, else 0.
fn ele_node_base(mesh: &Path, input_path: &Path, input: &PointSet) -> Result<u64, Error> {
    let sibling = mesh.with_extension("node");
    if sibling.is_file() {
        if same_file(&sibling, input_path) {
            return Ok(input.index_base);
        }
        return Ok(read_points(&sibling)?.index_base);
    }
    if io::extension(input_path) == "node" {
        return Ok(input.index_base);
    }
    Ok(0)
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

fn nlont_label(n: &certificate::Nlont) -> String {
    format!("{} {} {} | {} {}", n.a, n.b, n.c, n.d, n.e)
}

fn certificate_text(cert: &Certificate, reoriented: Option<usize>, ok: bool, allow_non_delaunay: bool) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let mut line = |k: &str, v: String| {
        let _ = writeln!(s, "{k:<36}{v}");
    };
    if let Some(n) = reoriented {
        line("reoriented tetrahedra:", n.to_string());
    }
    line("points:", cert.n_points.to_string());
    line("vertices:", cert.n_vertices.to_string());
    line("tetrahedra (NTET):", cert.ntet.to_string());
    line("faces (NFAC):", cert.nfac.to_string());
    line("boundary faces (NBFC):", cert.nbfc.to_string());
    line("interior faces:", cert.n_interior_faces.to_string());
    line("valid triangulation:", yes(cert.valid).to_string());
    line("non-locally-optimal faces:", cert.non_locally_optimal.to_string());
    line("delaunay:", yes(cert.delaunay).to_string());
    line("pseudo-locally optimal:", yes(cert.pseudo_locally_optimal).to_string());
    line(
        "transformable non-locally-optimal:",
        cert.transformable_non_locally_optimal.to_string(),
    );
    line("NLONT configurations:", cert.nlont.len().to_string());
    if !cert.errors.is_empty() {
        let _ = writeln!(s, "errors:");
        for e in &cert.errors {
            let _ = writeln!(s, "  {e}");
        }
    }
    const SHOWN: usize = 20;
    if !cert.nlont.is_empty() {
        let _ = writeln!(s, "NLONT configurations (abc | de):");
        for n in cert.nlont.iter().take(SHOWN) {
            let kind = if n.coplanar { " (co-planar)" } else { "" };
            let _ = writeln!(s, "  {}{kind}", nlont_label(n));
        }
        if cert.nlont.len() > SHOWN {
            let _ = writeln!(s, "  ... and {} more", cert.nlont.len() - SHOWN);
        }
    }
    let verdict = if ok {
        if cert.delaunay {
            "OK: valid Delaunay triangulation".to_string()
        } else {
            "OK: valid triangulation (not Delaunay; allowed)".to_string()
        }
    } else if !cert.valid {
        "FAILED: not a valid triangulation of the points".to_string()
    } else {
        let hint = if allow_non_delaunay {
            ""
        } else {
            " (use --allow-non-delaunay to accept)"
        };
        format!("FAILED: valid but not Delaunay{hint}")
    };
    let _ = writeln!(s, "{verdict}");
    s
}

fn certificate_json(cert: &Certificate, reoriented: Option<usize>, ok: bool) -> json::Object {
    let errors = json::array(cert.errors.iter().map(|e| json::string(e)));
    let nlont = json::array(cert.nlont.iter().map(|n| {
        json::Object::new()
            .int("a", n.a.into())
            .int("b", n.b.into())
            .int("c", n.c.into())
            .int("d", n.d.into())
            .int("e", n.e.into())
            .bool("coplanar", n.coplanar)
            .compact()
    }));
    let mut o = json::Object::new().bool("ok", ok);
    if let Some(n) = reoriented {
        o = o.int("reoriented", n as u64);
    }
    o.fields(&cert.fields()).raw("errors", errors).raw("nlont", nlont)
}
