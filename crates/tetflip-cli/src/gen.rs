//! `tetflip gen FAMILY -n N -o FILE`: the paper's problems P1–P12 and the
//! benchmark families, written in any point format.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use tetflip_core::problems;
use tetflip_core::{Point, Rng};
use tetflip_io::{point_writer, Error};

use crate::Failure;

pub const GEN_HELP: &str = "\
Examples:
  tetflip gen p5 -n 10000 -o p5.xyz
  tetflip gen gaussian -n 1000000 -o g.ply --seed 7

Families:
  p1 .. p12  the problems of §7 of Joe (1989), with the experiments' seeds
             (P1-P4 random in the unit cube, P5-P7 in half-cubes, P8-P10 about
             sqrt(n) co-planar layers, P11 a grid, P12 a circle and an axis)
  uniform    uniform in the unit cube       gaussian  standard normal
  clusters   100 Gaussian clusters          sphere    on the unit sphere (rounded)
  offset     uniform + (1e6, 1e6, 1e6)      grid      the k^3 <= n integer grid
  cosphere   n integer points exactly on one sphere
  layers     round(sqrt(n)) co-planar layers of uniform points

OUT's extension picks the format: .xyz (.txt, .csv), .node, .ply (binary), .pcd
(binary) or .npy. The same family, n and seed always give the same points.";

/// The families `gen` knows.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Family {
    P1,
    P2,
    P3,
    P4,
    P5,
    P6,
    P7,
    P8,
    P9,
    P10,
    P11,
    P12,
    Uniform,
    Gaussian,
    Clusters,
    Sphere,
    Offset,
    Grid,
    Cosphere,
    Layers,
}

#[derive(Args)]
pub struct GenArgs {
    /// Which point set.
    #[arg(value_enum)]
    family: Family,
    /// Number of points (grid: the largest k^3 not above it).
    #[arg(short, long)]
    n: usize,
    /// Output file; its extension picks the format.
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
    /// Seed of the random families (default: the paper's for p1-p12, 12345 otherwise).
    #[arg(long)]
    seed: Option<u64>,
    /// Add about this fraction of exact duplicates (0.1: 10% more points), shuffled in.
    #[arg(long, default_value_t = 0.0)]
    duplicates: f64,
}

/// The points of `family` (`n` of them, up to the family's rounding).
pub fn points(family: Family, n: usize, seed: Option<u64>) -> Result<Vec<Point>, String> {
    let seed_or = |d: u64| seed.unwrap_or(d);
    let paper = |k: u8| problems::generate(k, n, seed_or(problems::default_seed(k, n)));
    let mut rng = Rng::new(seed_or(12345));
    Ok(match family {
        Family::P1 => paper(1),
        Family::P2 => paper(2),
        Family::P3 => paper(3),
        Family::P4 => paper(4),
        Family::P5 => paper(5),
        Family::P6 => paper(6),
        Family::P7 => paper(7),
        Family::P8 => paper(8),
        Family::P9 => paper(9),
        Family::P10 => paper(10),
        Family::P11 => paper(11),
        Family::P12 => {
            if n < 4 {
                return Err("p12 needs at least 4 points".into());
            }
            paper(12)
        }
        Family::Uniform => problems::uniform(n, seed_or(12345)),
        Family::Offset => problems::offset(&problems::uniform(n, seed_or(12345)), 1e6),
        Family::Gaussian => (0..n).map(|_| [rng.normal(), rng.normal(), rng.normal()]).collect(),
        Family::Clusters => {
            let centres: Vec<(Point, f64)> = (0..100)
                .map(|_| {
                    (
                        [rng.uniform(), rng.uniform(), rng.uniform()],
                        0.01 + 0.04 * rng.uniform(),
                    )
                })
                .collect();
            (0..n)
                .map(|_| {
                    let (c, s) = centres[rng.below(100) as usize];
                    [
                        c[0] + s * rng.normal(),
                        c[1] + s * rng.normal(),
                        c[2] + s * rng.normal(),
                    ]
                })
                .collect()
        }
        Family::Sphere => problems::sphere(n, seed_or(12345)),
        Family::Grid => {
            let mut k = (n as f64).cbrt().round() as usize;
            while k > 0 && k * k * k > n {
                k -= 1;
            }
            problems::grid(k, k, k)
        }
        Family::Cosphere => {
            // An integer sphere with n points (radii growing by a tenth), then n of
            // them, spread evenly over its list.
            if n > 200_000 {
                return Err(format!("cosphere makes at most 200000 points, not {n}"));
            }
            let mut r = 1i64;
            let all = loop {
                let s = problems::cospherical_integer(r);
                if s.len() >= n {
                    break s;
                }
                r = (r + 1).max(r + r / 10);
            };
            (0..n).map(|i| all[i * all.len() / n]).collect()
        }
        Family::Layers => {
            let l = ((n as f64).sqrt().round() as usize).max(1);
            problems::layers(l, n / l, seed_or(12345))
        }
    })
}

pub fn run(args: &GenArgs) -> Result<ExitCode, Failure> {
    point_writer::format_of(&args.output)?;
    if args.n == 0 || args.n > tetflip_core::MAX_POINTS {
        return Err(Error::Input(format!(
            "-n must be 1 to {}, found {}",
            tetflip_core::MAX_POINTS,
            args.n
        ))
        .into());
    }
    if !(0.0..=10.0).contains(&args.duplicates) {
        return Err(Error::Input(format!(
            "--duplicates must be between 0 and 10, found {}",
            args.duplicates
        ))
        .into());
    }
    let mut pts = points(args.family, args.n, args.seed).map_err(Error::Input)?;
    if args.duplicates > 0.0 && !pts.is_empty() {
        // Copies of random points, then a Fisher-Yates shuffle of the whole.
        let mut rng = Rng::new(args.seed.unwrap_or(12345) ^ 0xd0b1e);
        let extra = (pts.len() as f64 * args.duplicates).round() as usize;
        for _ in 0..extra {
            let i = rng.below(pts.len() as u64) as usize;
            pts.push(pts[i]);
        }
        for i in (1..pts.len()).rev() {
            pts.swap(i, rng.below(i as u64 + 1) as usize);
        }
    }
    point_writer::write_points(&args.output, &pts, &[])?;
    Ok(ExitCode::SUCCESS)
}
