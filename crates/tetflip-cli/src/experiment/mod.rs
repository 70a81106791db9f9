//! `tetflip experiment paper`: re-runs the experiments of §7 of Joe (1989) on this
//! machine and writes a Markdown document comparing every measured quantity with
//! the paper's published value (Tables 4–16, the non-Delaunay lists, the MSA
//! comparisons, Fig. 7), plus a scaling study beyond the paper's sizes.
//!
//! Everything except timings is deterministic: the problems come from
//! `tetflip_core::problems` with their default seeds and the core uses exact
//! predicates. Parts of the document that depend on the clock, the machine or
//! the command line are enclosed in `<!-- volatile:begin -->` /
//! `<!-- volatile:end -->`, so two runs agree outside those regions.

mod fit;
mod paper_data;
mod progress;
mod report;
mod svg;
mod tables;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Subcommand};
use tetflip_core::certificate::{certify, sa_violations};
use tetflip_core::geometry::solid_angle::{min_solid_angle, msa};
use tetflip_core::improve;
use tetflip_core::problems::{self, default_seed, paper_sizes};
use tetflip_core::{
    triangulate, Algorithm, Arithmetic, BoundaryList, Criterion, Drawn, Options, PaperSwitches, Point, Repush, Stats,
    Triangulation,
};

use crate::Failure;
use tetflip_io::{Error, OutputSet};

use progress::Progress;

#[derive(Subcommand)]
pub enum ExperimentCommand {
    /// Reproduce §7 of the paper (Tables 4–16, Fig. 7) and scale TRSPH1 beyond it.
    Paper(PaperArgs),
}

#[derive(Args)]
pub struct PaperArgs {
    /// A reduced run: the 60 paper problems, and the scaling study only at a few sizes up to n = 2000.
    #[arg(long)]
    quick: bool,
    /// The Markdown document to write; `fig7.svg` is written next to it.
    #[arg(long, value_name = "FILE", default_value = "docs/paper-reproduction.md")]
    out: PathBuf,
    /// Largest n of the scaling study.
    #[arg(long, value_name = "N", default_value_t = 100_000)]
    max_n: usize,
}

/// The seven runs of one paper problem, in this order.
pub const RUNS: [&str; 7] = ["TRSPH1", "TRSPH2", "TRSPH3", "TRMMSA1", "TRMMSA2", "TRMMSA3", "MSA3a"];
pub const ALGS: [Algorithm; 3] = [Algorithm::Trsph1, Algorithm::Trsph2, Algorithm::Trsph3];

/// One triangulation and its certificate.
#[derive(Clone, Debug)]
pub struct Rec {
    pub stats: Stats,
    pub valid: bool,
    pub delaunay: bool,
    pub pseudo: bool,
    /// Interior faces not locally optimal under the sphere criterion.
    pub nlo: usize,
    pub msa: f64,
    /// Transformable faces that are not SA-locally optimal (solid-angle runs only).
    pub sa_viol: Option<usize>,
    pub cert_s: f64,
}

/// The seven runs of problem `Pk_n`, indexed as [`RUNS`].
pub struct PaperProblem {
    pub k: u8,
    pub n: usize,
    pub runs: Vec<Rec>,
    /// Where TRMMSA3 and TRMMSA1 end with different minimum solid angles: the
    /// smallest tetrahedron of each (TRMMSA1 first).
    pub msa_diff: Option<[SmallestTet; 2]>,
}

/// The tetrahedron with the smallest solid angle of a triangulation.
#[derive(Clone, Debug)]
pub struct SmallestTet {
    /// Its minimum solid angle.
    pub msa: f64,
    /// Its vertices' coordinates.
    pub points: [Point; 4],
}

/// The tetrahedron of `tets` with the smallest solid angle.
fn smallest_tet(points: &[Point], tets: &[[u32; 4]]) -> Option<SmallestTet> {
    tets.iter()
        .map(|t| {
            let p = t.map(|v| points[v as usize]);
            (min_solid_angle([&p[0], &p[1], &p[2], &p[3]]), p)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(msa, points)| SmallestTet { msa, points })
}

impl PaperProblem {
    pub fn sph(&self, i: usize) -> &Rec {
        &self.runs[i]
    }
    pub fn sa(&self, i: usize) -> &Rec {
        &self.runs[3 + i]
    }
    pub fn msa3a(&self) -> &Rec {
        &self.runs[6]
    }
}

/// One TRSPH1 run of the scaling study.
pub struct ScaleRec {
    pub k: u8,
    /// Nominal size asked for.
    pub nominal: usize,
    /// Actual number of points (P11's grid rounds).
    pub n: usize,
    pub rec: Rec,
}

/// One run of P12 in the paper's arithmetic (a tolerance on the in-sphere test).
pub struct ArithRec {
    pub n: usize,
    pub tol: f64,
    /// [`PaperSwitches::repush`] (only at [`PAPER_TOLERANCE`] other than `Never`).
    pub repush: Repush,
    /// Index into [`ALGS`].
    pub alg: usize,
    pub stats: Stats,
    /// Interior faces not locally optimal in exact arithmetic (the near-ties left).
    pub nlo: usize,
}

/// One run with experiment-only switches on (see [`PaperSwitches`]).
pub struct SwitchRec {
    pub k: u8,
    pub n: usize,
    /// Index into [`RUNS`] (0–2 TRSPH*i*, 3–5 TRMMSA*i*).
    pub run: usize,
    pub switches: PaperSwitches,
    pub stats: Stats,
}

/// The counting and order switches tried with TRMMSA1 beside the default (all off).
pub const SWITCHES: [PaperSwitches; 3] = [
    PaperSwitches {
        fig6iii_ntf: true,
        ..PaperSwitches::OFF
    },
    PaperSwitches {
        reverse_hull_push: true,
        ..PaperSwitches::OFF
    },
    PaperSwitches {
        fig6iii_ntf: true,
        reverse_hull_push: true,
        ..PaperSwitches::OFF
    },
];

/// TRSPH*i* with statement (D) pushing faces that are on S already: after the
/// co-planar swaps of §5 only, and after every swap ([`Repush`]).
pub const REPUSH: [PaperSwitches; 2] = [
    PaperSwitches {
        repush: Repush::Coplanar,
        ..PaperSwitches::OFF
    },
    PaperSwitches {
        repush: Repush::Always,
        ..PaperSwitches::OFF
    },
];

/// Every combination of the order choices the paper leaves open for TRSPH*i*
/// (24, the default first): step (A)'s hull order (the mesh's, or a boundary list
/// with new faces at the tail or the head) and its direction, statement (D)'s
/// labelling, and whether step (A) pushes the new side faces.
pub fn order_switches() -> Vec<PaperSwitches> {
    let mut v = Vec::new();
    for side_faces in [false, true] {
        for record_order in [false, true] {
            for boundary_list in [BoundaryList::Mesh, BoundaryList::Tail, BoundaryList::Head] {
                for reverse_hull_push in [false, true] {
                    v.push(PaperSwitches {
                        reverse_hull_push,
                        side_faces,
                        record_order,
                        boundary_list,
                        ..PaperSwitches::OFF
                    });
                }
            }
        }
    }
    v
}

/// How many draws of the orders the paper leaves open
/// ([`PaperSwitches::order_seed`], seeds 1, 2, …) each of TRSPH1–3 gets on P11
/// and P12 at every size.
pub fn order_draws(quick: bool) -> u64 {
    if quick {
        3
    } else {
        40
    }
}

/// How many draws of each one part of the open orders alone
/// ([`PaperSwitches::drawn`]) TRSPH1–3 get on P11 and P12 at every size.
pub fn part_draws(quick: bool) -> u64 {
    if quick {
        2
    } else {
        12
    }
}

/// How many draws of the open orders TRSPH1–3 get on each of P1–P10 (whose
/// tables give averages over the ten problems).
pub fn random_draws(quick: bool) -> u64 {
    if quick {
        1
    } else {
        8
    }
}

/// Seeds 1 ..= `seeds` of the open orders, drawing `drawn`.
pub fn drawn_switches(seeds: u64, drawn: Drawn) -> impl Iterator<Item = PaperSwitches> {
    (1..=seeds).map(move |seed| PaperSwitches {
        order_seed: Some(seed),
        drawn,
        ..PaperSwitches::OFF
    })
}

/// The parts of the open orders drawn alone.
pub const PARTS: [Drawn; 3] = [Drawn::HullOrder, Drawn::SideOrder, Drawn::Labels];

/// The paper problems with the switches: TRMMSA1 with [`SWITCHES`] on all 60
/// (Tables 14–16), TRSPH1–3 with [`REPUSH`] on all 60 and with every
/// [`order_switches`] combination and [`order_draws`] draws of the open orders
/// on P11 and P12 (Tables 8 and 11), [`random_draws`] on P1–P10. Each result
/// is checked valid.
fn switch_runs(quick: bool, failures: &mut Vec<String>) -> Vec<SwitchRec> {
    let mut orders = order_switches();
    orders.extend(drawn_switches(order_draws(quick), Drawn::All));
    for drawn in PARTS {
        orders.extend(drawn_switches(part_draws(quick), drawn));
    }
    let random: Vec<PaperSwitches> = drawn_switches(random_draws(quick), Drawn::All).collect();
    let mut v = Vec::new();
    for k in 1..=12u8 {
        for n in paper_sizes(k) {
            let pts = problems::generate(k, n, default_seed(k, n));
            for run in 0..4 {
                // TRSPH*i*: the re-push rules on all 60; on P11 and P12 the
                // order combinations (less the default, run already) and the
                // drawn orders, on P1–P10 fewer draws.
                let (a, c, sws): (_, _, Vec<PaperSwitches>) = if run < 3 {
                    let orders = if k <= 10 { &random[..] } else { &orders[1..] };
                    (ALGS[run], Criterion::Sphere, [orders, &REPUSH].concat())
                } else {
                    (Algorithm::Trsph1, Criterion::SolidAngle, SWITCHES.to_vec())
                };
                for sw in sws {
                    match triangulate(&pts, &Options::new(a).criterion(c).switches(sw)) {
                        Ok(tri) => {
                            if !certify(&pts, &tri.tets).valid {
                                failures.push(format!("{} {} {sw:?}: not valid", label(k, n), RUNS[run]));
                            }
                            v.push(SwitchRec {
                                k,
                                n,
                                run,
                                switches: sw,
                                stats: tri.stats,
                            });
                        }
                        Err(e) => failures.push(format!("{} {} {sw:?}: {e}", label(k, n), RUNS[run])),
                    }
                }
            }
        }
    }
    v
}

/// The tolerances of the paper-arithmetic study of Table 11 (TRSPH1).
pub const TOLERANCES: [f64; 8] = [1e-17, 1e-16, 1e-15, 1e-12, 1e-10, 1e-7, 1e-6, 1e-4];
/// The tolerance at which all of Tables 10 and 11 are re-run (TRSPH1, 2, 3).
pub const PAPER_TOLERANCE: f64 = 1e-10;

/// Everything measured.
pub struct Results {
    pub quick: bool,
    pub problems: Vec<PaperProblem>,
    /// P12 at the paper's sizes in the paper's arithmetic.
    pub arith: Vec<ArithRec>,
    /// The paper problems with experiment-only switches.
    pub switched: Vec<SwitchRec>,
    /// P11 in the paper's arithmetic (EPS = [`PAPER_TOLERANCE`]): (n, index
    /// into [`ALGS`], counters).
    pub p11_arith: Vec<(usize, usize, Stats)>,
    pub scaling: Vec<ScaleRec>,
    /// P11's own family continued: 5 × m × m grids (the paper's n = 500 is
    /// 5 × 10 × 10), TRSPH1, where the scaling study's P11 grids are cube-like.
    pub slab: Vec<ScaleRec>,
    pub plan: ScalePlan,
    pub failures: Vec<String>,
}

/// The sizes of the scaling study.
pub struct ScalePlan {
    pub random: Vec<usize>,
    pub p11: Vec<usize>,
    pub p12: Vec<usize>,
    pub max_n: usize,
}

/// Sizes of the full scaling study: the random families to 10^5; P11 (O(n^2)
/// time) to 2·10^4; P12 (O(n^2) time and size: 4000 points give ~4·10^6
/// tetrahedra) to 4000.
pub const FULL_RANDOM: [usize; 5] = [1000, 3000, 10_000, 30_000, 100_000];
pub const FULL_P11: [usize; 5] = [1000, 2000, 5000, 10_000, 20_000];
pub const FULL_P12: [usize; 4] = [500, 1000, 2000, 4000];
pub const QUICK_MAX_N: usize = 3000;
pub const QUICK_RANDOM: [usize; 2] = [1000, 2000];
pub const QUICK_P11: [usize; 2] = [1000, 2000];
pub const QUICK_P12: [usize; 2] = [500, 750];
/// The `m` of the 5 × m × m grids continuing P11's family (full run; quick: the first two).
pub const SLAB_M: [usize; 3] = [14, 20, 32];

impl ScalePlan {
    fn new(quick: bool, max_n: usize) -> ScalePlan {
        let cap = if quick { max_n.min(QUICK_MAX_N) } else { max_n };
        let keep = |v: &[usize]| v.iter().copied().filter(|&n| n <= cap).collect::<Vec<_>>();
        if quick {
            ScalePlan {
                random: keep(&QUICK_RANDOM),
                p11: keep(&QUICK_P11),
                p12: keep(&QUICK_P12),
                max_n: cap,
            }
        } else {
            ScalePlan {
                random: keep(&FULL_RANDOM),
                p11: keep(&FULL_P11),
                p12: keep(&FULL_P12),
                max_n: cap,
            }
        }
    }

    /// (problem, nominal n) of every run, in order.
    fn runs(&self) -> Vec<(u8, usize)> {
        let mut v = Vec::new();
        for &n in &self.random {
            for k in 1..=10u8 {
                v.push((k, n));
            }
        }
        v.extend(self.p11.iter().map(|&n| (11u8, n)));
        v.extend(self.p12.iter().map(|&n| (12u8, n)));
        v
    }
}

fn record(points: &[Point], tri: &Triangulation, solid_angle: bool) -> Rec {
    let t = Instant::now();
    let c = certify(points, &tri.tets);
    let sa_viol = if solid_angle {
        Some(sa_violations(points, &tri.tets).unwrap_or(usize::MAX))
    } else {
        None
    };
    let cert_s = t.elapsed().as_secs_f64();
    Rec {
        stats: tri.stats.clone(),
        valid: c.valid,
        delaunay: c.delaunay,
        pseudo: c.pseudo_locally_optimal,
        nlo: c.non_locally_optimal,
        msa: msa(points, &tri.tets),
        sa_viol,
        cert_s,
    }
}

/// Problem label `Pk_n`.
pub fn label(k: u8, n: usize) -> String {
    format!("P{k}_{n}")
}

fn run_problem(k: u8, n: usize, reps: usize, failures: &mut Vec<String>) -> PaperProblem {
    let pts = problems::generate(k, n, default_seed(k, n));
    let mut runs = Vec::with_capacity(7);
    let mut de1 = None;
    let mut sa_tets: [Vec<[u32; 4]>; 2] = Default::default();
    for (ci, crit) in [Criterion::Sphere, Criterion::SolidAngle].into_iter().enumerate() {
        for (ai, &a) in ALGS.iter().enumerate() {
            let name = RUNS[3 * ci + ai];
            match triangulate(&pts, &Options::new(a).criterion(crit)) {
                Ok(tri) => {
                    let mut r = record(&pts, &tri, crit == Criterion::SolidAngle);
                    best_time(
                        &pts,
                        a,
                        crit,
                        reps,
                        &mut r.stats,
                        &format!("{} {name}", label(k, n)),
                        failures,
                    );
                    if ci == 0 && ai == 0 {
                        de1 = Some(tri.tets.clone());
                    }
                    if ci == 1 && ai != 1 {
                        sa_tets[ai / 2] = tri.tets.clone();
                    }
                    runs.push(r);
                }
                Err(e) => {
                    failures.push(format!("{} {name}: {e}", label(k, n)));
                    runs.push(failed_rec());
                }
            }
        }
    }
    let m3a = de1
        .ok_or_else(|| "no TRSPH1 triangulation".to_string())
        .and_then(|tets| improve(&pts, &tets, Criterion::SolidAngle).map_err(|e| e.to_string()));
    match m3a {
        Ok(tri) => runs.push(record(&pts, &tri, true)),
        Err(e) => {
            failures.push(format!("{} MSA3a: {e}", label(k, n)));
            runs.push(failed_rec());
        }
    }
    let msa_diff = if runs[3].msa.is_finite() && runs[5].msa.is_finite() && !report::msa_eq(runs[5].msa, runs[3].msa) {
        smallest_tet(&pts, &sa_tets[0])
            .zip(smallest_tet(&pts, &sa_tets[1]))
            .map(|(a, b)| [a, b])
    } else {
        None
    };
    let p = PaperProblem { k, n, runs, msa_diff };
    check(&p, failures);
    p
}

/// Re-run a construction until it has run `reps` times in all, and keep in
/// `stats` the median TIM, TInit and final-sweep time (each its own median): the
/// runs take milliseconds, so a single one is at the mercy of the scheduler, and
/// the median, unlike the minimum, is neither the luckiest run nor moved by one
/// slow outlier. The counters must repeat exactly.
fn best_time(
    pts: &[Point],
    a: Algorithm,
    crit: Criterion,
    reps: usize,
    stats: &mut Stats,
    what: &str,
    failures: &mut Vec<String>,
) {
    let mut times = vec![(stats.tim, stats.tinit, stats.tsweep)];
    for _ in 1..reps {
        let Ok(t) = triangulate(pts, &Options::new(a).criterion(crit)) else {
            return;
        };
        let (mut x, mut y) = (t.stats.clone(), stats.clone());
        (x.tim, x.tinit, x.tsweep, y.tim, y.tinit, y.tsweep) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        if x != y {
            failures.push(format!("{what}: counters differ between two runs of the same problem"));
            return;
        }
        times.push((t.stats.tim, t.stats.tinit, t.stats.tsweep));
    }
    stats.tim = median(times.iter().map(|t| t.0).collect());
    stats.tinit = median(times.iter().map(|t| t.1).collect());
    stats.tsweep = median(times.iter().map(|t| t.2).collect());
}

/// The median of `v` (the mean of the middle two for an even count; NaN if empty).
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn failed_rec() -> Rec {
    Rec {
        stats: Stats::default(),
        valid: false,
        delaunay: false,
        pseudo: false,
        nlo: 0,
        msa: f64::NAN,
        sa_viol: None,
        cert_s: 0.0,
    }
}

/// The certificate requirements: every result valid; TRSPH*i* pseudo-locally
/// optimal and TRSPH1 Delaunay (Joe's Conjecture 2, proved in the note added in
/// proof); TRMMSA*i* and MSA3a SA-locally optimal; MSA3a ≥ MSADe1.
fn check(p: &PaperProblem, failures: &mut Vec<String>) {
    let l = label(p.k, p.n);
    for (i, r) in p.runs.iter().enumerate() {
        if r.stats.algorithm.is_empty() {
            continue; // already reported
        }
        if !r.valid {
            failures.push(format!("{l} {}: not a valid triangulation", RUNS[i]));
        }
        if i < 3 && !r.pseudo {
            failures.push(format!("{l} {}: not pseudo-locally optimal", RUNS[i]));
        }
        if i >= 3 && r.sa_viol != Some(0) {
            failures.push(format!(
                "{l} {}: not SA-locally optimal ({:?} violations)",
                RUNS[i], r.sa_viol
            ));
        }
    }
    if !p.sph(0).delaunay {
        failures.push(format!(
            "{l} TRSPH1: not Delaunay ({} non-locally-optimal faces)",
            p.sph(0).nlo
        ));
    }
    if p.msa3a().msa < p.sph(0).msa {
        failures.push(format!("{l} MSA3a {} < MSADe1 {}", p.msa3a().msa, p.sph(0).msa));
    }
}

fn run_scale(k: u8, nominal: usize, reps: usize, failures: &mut Vec<String>) -> ScaleRec {
    let pts = problems::generate(k, nominal, default_seed(k, nominal));
    scale_points(k, nominal, &pts, reps, failures)
}

/// TRSPH1 on `pts` for the scaling study, timed `reps` times and certified.
fn scale_points(k: u8, nominal: usize, pts: &[Point], reps: usize, failures: &mut Vec<String>) -> ScaleRec {
    let pts = pts.to_vec();
    let n = pts.len();
    let rec = match triangulate(&pts, &Options::new(Algorithm::Trsph1).criterion(Criterion::Sphere)) {
        Ok(tri) => {
            let mut r = record(&pts, &tri, false);
            let what = format!("{} TRSPH1 (scaling)", label(k, n));
            best_time(
                &pts,
                Algorithm::Trsph1,
                Criterion::Sphere,
                reps,
                &mut r.stats,
                &what,
                failures,
            );
            if !(r.valid && r.delaunay) {
                failures.push(format!(
                    "{} TRSPH1 (scaling): valid {}, Delaunay {}",
                    label(k, n),
                    r.valid,
                    r.delaunay
                ));
            }
            r
        }
        Err(e) => {
            failures.push(format!("{} TRSPH1 (scaling): {e}", label(k, n)));
            failed_rec()
        }
    };
    ScaleRec { k, nominal, n, rec }
}

/// Timed runs per construction at the paper's sizes (the median time is kept).
pub fn paper_reps(quick: bool) -> usize {
    if quick {
        1
    } else {
        5
    }
}

/// Timed runs per scaling run: 3 up to n = 3000 in the full run, else 1.
pub fn scale_reps(quick: bool, n: usize) -> usize {
    if quick || n > 3000 {
        1
    } else {
        3
    }
}

/// P12 at the paper's sizes with a tolerance on the in-sphere test
/// ([`Arithmetic::Tolerance`], not exact): TRSPH1 at every tolerance of
/// [`TOLERANCES`], TRSPH2 and TRSPH3 at [`PAPER_TOLERANCE`]. Each result is
/// checked valid exactly.
fn paper_arithmetic(failures: &mut Vec<String>) -> Vec<ArithRec> {
    let mut v = Vec::new();
    for n in paper_sizes(12) {
        let pts = problems::generate(12, n, default_seed(12, n));
        let repushes = [Repush::Never, Repush::Coplanar, Repush::Always];
        for (&tol, &repush) in TOLERANCES.iter().flat_map(|t| repushes.iter().map(move |r| (t, r))) {
            if repush != Repush::Never && tol != PAPER_TOLERANCE {
                continue;
            }
            for (alg, &a) in ALGS.iter().enumerate() {
                if alg > 0 && tol != PAPER_TOLERANCE {
                    continue;
                }
                let o = Options::new(a)
                    .arithmetic(Arithmetic::Tolerance(tol))
                    .switches(PaperSwitches {
                        repush,
                        ..PaperSwitches::OFF
                    });
                match triangulate(&pts, &o) {
                    Ok(tri) => {
                        let c = certify(&pts, &tri.tets);
                        if !c.valid {
                            failures.push(format!(
                                "{} {} tolerance {tol:e} {repush:?}: not valid",
                                label(12, n),
                                RUNS[alg]
                            ));
                        }
                        v.push(ArithRec {
                            n,
                            tol,
                            repush,
                            alg,
                            stats: tri.stats,
                            nlo: c.non_locally_optimal,
                        });
                    }
                    Err(e) => failures.push(format!(
                        "{} {} tolerance {tol:e} {repush:?}: {e}",
                        label(12, n),
                        RUNS[alg]
                    )),
                }
            }
        }
    }
    v
}

/// TRSPH1–3 on P11 in the paper's arithmetic (EPS = [`PAPER_TOLERANCE`]): on its
/// integer coordinates floating point decides every test exactly, so the
/// counts should be the exact ones.
fn p11_arithmetic(failures: &mut Vec<String>) -> Vec<(usize, usize, Stats)> {
    let mut v = Vec::new();
    for n in paper_sizes(11) {
        let pts = problems::generate(11, n, default_seed(11, n));
        for (alg, &a) in ALGS.iter().enumerate() {
            let o = Options::new(a).arithmetic(Arithmetic::Tolerance(PAPER_TOLERANCE));
            match triangulate(&pts, &o) {
                Ok(tri) if certify(&pts, &tri.tets).valid => v.push((n, alg, tri.stats)),
                Ok(_) => failures.push(format!("{} {} tolerance: not valid", label(11, n), RUNS[alg])),
                Err(e) => failures.push(format!("{} {} tolerance: {e}", label(11, n), RUNS[alg])),
            }
        }
    }
    v
}

/// Run every experiment (quick or full).
pub fn measure(quick: bool, max_n: usize) -> Results {
    let plan = ScalePlan::new(quick, max_n);
    let paper: Vec<(u8, usize)> = (1..=12u8)
        .flat_map(|k| paper_sizes(k).into_iter().map(move |n| (k, n)))
        .collect();
    let scale = plan.runs();
    let mut progress = Progress::new(paper.len() + scale.len());
    let mut failures = Vec::new();
    let mut problems = Vec::with_capacity(paper.len());
    for &(k, n) in &paper {
        progress.step(&format!("P{k} n={n} (paper, 7 runs)"));
        problems.push(run_problem(k, n, paper_reps(quick), &mut failures));
    }
    let mut scaling = Vec::with_capacity(scale.len());
    for &(k, n) in &scale {
        progress.step(&format!("P{k} n={n} (scaling, TRSPH1)"));
        scaling.push(run_scale(k, n, scale_reps(quick, n), &mut failures));
    }
    let slab_m: &[usize] = if quick { &SLAB_M[..2] } else { &SLAB_M };
    let slab = slab_m
        .iter()
        .map(|&m| {
            let pts = problems::grid(5, m, m);
            scale_points(11, pts.len(), &pts, scale_reps(quick, pts.len()), &mut failures)
        })
        .collect();
    progress.finish();
    let arith = paper_arithmetic(&mut failures);
    let switched = switch_runs(quick, &mut failures);
    let p11_arith = p11_arithmetic(&mut failures);
    Results {
        quick,
        problems,
        arith,
        switched,
        p11_arith,
        slab,
        scaling,
        plan,
        failures,
    }
}

/// `tetflip experiment ...`.
pub fn run(cmd: &ExperimentCommand) -> Result<ExitCode, Failure> {
    match cmd {
        ExperimentCommand::Paper(args) => paper(args),
    }
}

fn paper(args: &PaperArgs) -> Result<ExitCode, Failure> {
    if tetflip_io::extension(&args.out) != "md" {
        return Err(Error::Input(format!("{}: the document must be a .md file", args.out.display())).into());
    }
    let load_before = report::load_average();
    let start = Instant::now();
    let results = measure(args.quick, args.max_n);
    let wall = start.elapsed().as_secs_f64();
    let command = std::iter::once("tetflip".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let env = report::Environment::detect(command, wall, load_before);
    let doc = report::document(&results, &env);
    let fig = report::fig7(&results);
    let svg_path = args.out.with_file_name(report::FIG7_FILE);
    let mut out = OutputSet::new();
    out.write(&args.out, |w| std::io::Write::write_all(w, doc.as_bytes()))?;
    out.write(&svg_path, |w| std::io::Write::write_all(w, fig.as_bytes()))?;
    out.commit()?;
    eprintln!(
        "tetflip: wrote {} and {} ({} paper problems, {} scaling runs, {wall:.1} s)",
        args.out.display(),
        svg_path.display(),
        results.problems.len(),
        results.scaling.len()
    );
    if results.failures.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Err(Failure::Verification(format!(
            "{} certification failure(s), listed in {}: {}",
            results.failures.len(),
            args.out.display(),
            results.failures[0]
        )))
    }
}
