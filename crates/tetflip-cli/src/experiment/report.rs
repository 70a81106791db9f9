//! The reproduction document (Markdown) and Fig. 7 (SVG) built from [`Results`].

use std::fmt::Write;

use tetflip_core::problems::{paper_sizes, TABLE1, TABLE2_LEFT, TABLE2_RIGHT, TABLE3};
use tetflip_core::{PaperSwitches, Repush};

use super::fit::exponent;
use super::paper_data as paper;
use super::svg::{self, Marker, Panel, Series};
use super::tables::{num, pair, Fmt, Table};
use super::{
    label, PaperProblem, Results, ScaleRec, FULL_P11, FULL_P12, FULL_RANDOM, PAPER_TOLERANCE, QUICK_P11, QUICK_P12,
    QUICK_RANDOM, RUNS, TOLERANCES,
};

/// File name of the figure, written next to the document.
pub const FIG7_FILE: &str = "fig7.svg";

const VBEGIN: &str = "<!-- volatile:begin -->\n";
const VEND: &str = "<!-- volatile:end -->\n";

/// Wrap a part of the document that depends on the clock, the machine or the
/// command line.
fn volatile(s: &str) -> String {
    format!("{VBEGIN}{s}{VEND}")
}

/// Where and how the document was produced.
pub struct Environment {
    pub cpu: String,
    pub cores: usize,
    pub date: String,
    pub command: String,
    pub profile: String,
    pub wall_s: f64,
    /// 1-minute load averages (from /proc/loadavg) before and after the measurements.
    pub load: (String, String),
}

/// The 1-minute load average, or "?" where /proc/loadavg is missing.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".to_string())
}

impl Environment {
    pub fn detect(command: String, wall_s: f64, load_before: String) -> Environment {
        let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let cpu = info
            .lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
            .unwrap_or_else(|| "unknown CPU".to_string());
        let listed = info.lines().filter(|l| l.starts_with("processor")).count();
        let cores = if listed > 0 {
            listed
        } else {
            std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
        };
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        let profile = if cfg!(debug_assertions) {
            "debug (dev profile: opt-level 1, dependencies opt-level 3)".to_string()
        } else {
            "release (opt-level 3, codegen-units 4)".to_string()
        };
        Environment {
            cpu,
            cores,
            date: utc_date(secs),
            command,
            profile,
            wall_s,
            load: (load_before, load_average()),
        }
    }
}

/// `YYYY-MM-DD HH:MM UTC` for `secs` since the Unix epoch (proleptic Gregorian).
pub fn utc_date(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Shift the epoch to 0000-03-01 so that leap days end each 4/100/400-year cycle.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", rem / 3600, (rem % 3600) / 60)
}

/// The three categories of §7.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Cat {
    Random,
    P11,
    P12,
}

impl Cat {
    /// Its problem numbers (P1–P10, P11, P12).
    fn problems(self) -> std::ops::RangeInclusive<u8> {
        match self {
            Cat::Random => 1..=10,
            Cat::P11 => 11..=11,
            Cat::P12 => 12..=12,
        }
    }
    fn sizes(self) -> [usize; 5] {
        paper_sizes(if self == Cat::P12 { 12 } else { 1 })
    }
    fn name(self) -> &'static str {
        match self {
            Cat::Random => "average of P1–P10",
            Cat::P11 => "P11",
            Cat::P12 => "P12",
        }
    }
    fn count_fmt(self) -> Fmt {
        if self == Cat::Random {
            Fmt::Dec(1)
        } else {
            Fmt::Int
        }
    }
}

fn problem(r: &Results, k: u8, n: usize) -> Option<&PaperProblem> {
    r.problems.iter().find(|p| p.k == k && p.n == n)
}

/// A quantity of the category at size `n`: the average over P1–P10 or the one problem.
fn value(r: &Results, cat: Cat, n: usize, f: &dyn Fn(&PaperProblem) -> f64) -> f64 {
    let vals: Vec<f64> = cat.problems().filter_map(|k| problem(r, k, n)).map(f).collect();
    if vals.is_empty() {
        f64::NAN
    } else {
        vals.iter().sum::<f64>() / vals.len() as f64
    }
}

/// The quantities of the ratio tables.
#[derive(Clone, Copy)]
enum Qty {
    Nfac,
    Nbfc,
    Tinit,
    Tim(usize),
    Lop,
    Ltp,
    Ntf,
}

fn qty(p: &PaperProblem, q: Qty) -> f64 {
    let s = &p.sph(0).stats;
    match q {
        Qty::Nfac => s.nfac as f64,
        Qty::Nbfc => s.nbfc as f64,
        Qty::Tinit => s.tinit,
        Qty::Tim(i) => paper_tim(&p.sph(i).stats),
        Qty::Lop => s.lop as f64,
        Qty::Ltp => s.ltp as f64,
        Qty::Ntf => s.ntf as f64,
    }
}

struct RatioCol {
    label: &'static str,
    q: Qty,
    exp: f64,
    /// Column of the paper's table, if it has one.
    paper: Option<usize>,
    timing: bool,
}

const fn rc(label: &'static str, q: Qty, exp: f64, paper: Option<usize>, timing: bool) -> RatioCol {
    RatioCol {
        label,
        q,
        exp,
        paper,
        timing,
    }
}

fn ratio_cols(cat: Cat) -> Vec<RatioCol> {
    const T: f64 = 4.0 / 3.0;
    match cat {
        Cat::Random => vec![
            rc("NFAC1/n", Qty::Nfac, 1.0, Some(0), false),
            rc("NBFC1/n^(1/3)", Qty::Nbfc, 1.0 / 3.0, Some(1), false),
            rc("LOP1/n^(4/3)", Qty::Lop, T, Some(4), false),
            rc("LTP1/n^(4/3)", Qty::Ltp, T, Some(5), false),
            rc("NTF1/n^(4/3)", Qty::Ntf, T, Some(6), false),
            rc("TInit/n^(4/3)", Qty::Tinit, T, Some(2), true),
            rc("TIM1/n^(4/3)", Qty::Tim(0), T, Some(3), true),
            rc("TIM2/n^(4/3)", Qty::Tim(1), T, None, true),
            rc("TIM3/n^(4/3)", Qty::Tim(2), T, None, true),
        ],
        Cat::P11 => vec![
            rc("NFAC1/n", Qty::Nfac, 1.0, Some(0), false),
            rc("NBFC1/n^0.8", Qty::Nbfc, 0.8, Some(1), false),
            rc("LOP1/n^2", Qty::Lop, 2.0, Some(4), false),
            rc("LTP1/n^2", Qty::Ltp, 2.0, Some(5), false),
            rc("NTF1/n^2", Qty::Ntf, 2.0, Some(6), false),
            rc("TInit/n^1.8", Qty::Tinit, 1.8, Some(2), true),
            rc("TIM1/n^2", Qty::Tim(0), 2.0, Some(3), true),
            rc("TIM2/n^2", Qty::Tim(1), 2.0, None, true),
            rc("TIM3/n^2", Qty::Tim(2), 2.0, None, true),
        ],
        Cat::P12 => vec![
            rc("NFAC1/n^2", Qty::Nfac, 2.0, Some(0), false),
            rc("LOP1/n^2", Qty::Lop, 2.0, Some(3), false),
            rc("LTP1/n^2", Qty::Ltp, 2.0, Some(4), false),
            rc("TInit/n^2", Qty::Tinit, 2.0, Some(1), true),
            rc("TIM1/n^2", Qty::Tim(0), 2.0, Some(2), true),
            rc("TIM2/n^2", Qty::Tim(1), 2.0, None, true),
            rc("TIM3/n^2", Qty::Tim(2), 2.0, None, true),
        ],
    }
}

fn paper_ratio(cat: Cat, row: usize, col: usize) -> f64 {
    match cat {
        Cat::Random => paper::TABLE6[row][col],
        Cat::P11 => paper::TABLE9[row][col],
        Cat::P12 => paper::TABLE12[row][col],
    }
}

fn counts_rows(cat: Cat) -> &'static [paper::CountsRow; 5] {
    match cat {
        Cat::Random => &paper::TABLE4,
        Cat::P11 => &paper::TABLE7,
        Cat::P12 => &paper::TABLE10,
    }
}

fn tests_rows(cat: Cat) -> &'static [paper::TestsRow; 5] {
    match cat {
        Cat::Random => &paper::TABLE5,
        Cat::P11 => &paper::TABLE8,
        Cat::P12 => &paper::TABLE11,
    }
}

fn sa_rows(cat: Cat) -> &'static [paper::SaRow; 5] {
    match cat {
        Cat::Random => &paper::TABLE14,
        Cat::P11 => &paper::TABLE15,
        Cat::P12 => &paper::TABLE16,
    }
}

/// Our TIM as the paper measures it: the whole construction less the final
/// sweep, which the paper's algorithms do not have (reported apart).
fn paper_tim(s: &tetflip_core::Stats) -> f64 {
    s.tim - s.tsweep
}

/// Seconds, as printed for our timings.
fn secs(v: f64) -> String {
    num(v, Fmt::Sig(3))
}

/// Tables 4/7/10 (counts part and timing part).
fn counts_tables(r: &Results, cat: Cat, no: u32) -> String {
    let mut s = String::new();
    let f = cat.count_fmt();
    let mut t = Table::new(&["n", "NTET1", "NFAC1", "NBFC1"]);
    for row in counts_rows(cat) {
        let n = row.n;
        let v = |g: &dyn Fn(&PaperProblem) -> f64| value(r, cat, n, g);
        t.row(vec![
            n.to_string(),
            pair(v(&|p| p.sph(0).stats.ntet as f64), row.ntet, f),
            pair(v(&|p| p.sph(0).stats.nfac as f64), row.nfac, f),
            pair(v(&|p| p.sph(0).stats.nbfc as f64), row.nbfc, f),
        ]);
    }
    let _ = writeln!(
        s,
        "**Table {no}** ({}, TRSPH*i*): number of tetrahedra and faces in the Delaunay triangulation (ours / paper).\n",
        cat.name()
    );
    s.push_str(&t.render());
    s.push('\n');
    let mut t = Table::new(&[
        "n",
        "TInit paper",
        "TInit ours",
        "TIM1 paper",
        "TIM1 ours",
        "TIM2 paper",
        "TIM2 ours",
        "TIM3 paper",
        "TIM3 ours",
    ]);
    for row in counts_rows(cat) {
        let n = row.n;
        let mut cells = vec![
            n.to_string(),
            num(row.tinit, Fmt::Dec(2)),
            secs(value(r, cat, n, &|p| p.sph(0).stats.tinit)),
        ];
        for i in 0..3 {
            cells.push(num(row.tim[i], Fmt::Dec(2)));
            cells.push(secs(value(r, cat, n, &|p| paper_tim(&p.sph(i).stats))));
        }
        t.row(cells);
    }
    let mut v = format!(
        "**Table {no}, times** ({}): paper = Sun 3/50 CPU seconds, ours = seconds on this machine.\n\n",
        cat.name()
    );
    v.push_str(&t.render());
    v.push('\n');
    s.push_str(&volatile(&v));
    s.push('\n');
    s
}

/// Tables 5/8/11.
fn tests_table(r: &Results, cat: Cat, no: u32) -> String {
    let mut head = vec!["n".to_string()];
    for i in 1..=3 {
        for q in ["LOP", "LTP", "NTF"] {
            head.push(format!("{q}{i}"));
        }
    }
    let mut t = Table::new(&head);
    for row in tests_rows(cat) {
        let n = row.n;
        let mut cells = vec![n.to_string()];
        for i in 0..3 {
            cells.push(pair(
                value(r, cat, n, &|p| p.sph(i).stats.lop as f64),
                row.lop[i],
                Fmt::Int,
            ));
            cells.push(pair(
                value(r, cat, n, &|p| p.sph(i).stats.ltp as f64),
                row.ltp[i],
                Fmt::Int,
            ));
            cells.push(pair(
                value(r, cat, n, &|p| p.sph(i).stats.ntf as f64),
                row.ntf[i],
                Fmt::Int,
            ));
        }
        t.row(cells);
    }
    format!(
        "**Table {no}** ({}, TRSPH*i*): number of faces tested for local optimality (ours / paper).\n\n{}\n",
        cat.name(),
        t.render()
    )
}

/// Tables 6/9/12, computed from our data (deterministic part and timing part).
fn ratio_tables(r: &Results, cat: Cat, no: u32) -> String {
    let cols = ratio_cols(cat);
    let mut s = String::new();
    for timing in [false, true] {
        let sel: Vec<&RatioCol> = cols.iter().filter(|c| c.timing == timing).collect();
        let mut head = vec!["n".to_string()];
        for c in &sel {
            if timing {
                if c.paper.is_some() {
                    head.push(format!("{} paper", c.label));
                }
                head.push(format!("{} ours", c.label));
            } else {
                head.push(c.label.to_string());
            }
        }
        let mut t = Table::new(&head);
        for (row, &n) in cat.sizes().iter().enumerate() {
            let mut cells = vec![n.to_string()];
            for c in &sel {
                let ours = value(r, cat, n, &|p| qty(p, c.q)) / (n as f64).powf(c.exp);
                let pap = c.paper.map(|i| paper_ratio(cat, row, i));
                if timing {
                    if let Some(pv) = pap {
                        cells.push(num(pv, Fmt::Sig(3)));
                    }
                    cells.push(num(ours, Fmt::Sig(3)));
                } else {
                    cells.push(pair(ours, pap.unwrap_or(f64::NAN), Fmt::Sig(3)));
                }
            }
            t.row(cells);
        }
        if timing {
            let v = format!(
                "**Table {no}, times** ({}): time ratios; ours from seconds on this machine, so only their trend \
                 along a column is comparable with the paper's.\n\n{}\n",
                cat.name(),
                t.render()
            );
            s.push_str(&volatile(&v));
        } else {
            let _ = writeln!(
                s,
                "**Table {no}** ({}, TRSPH1): complexity of the number of faces and tests (ours / paper).\n\n{}",
                cat.name(),
                t.render()
            );
        }
    }
    s.push('\n');
    s
}

/// Tables 14/15/16 (TRMMSA1).
fn sa_tables(r: &Results, cat: Cat, no: u32) -> String {
    let f = cat.count_fmt();
    let mut t = Table::new(&["n", "NTET1", "NFAC1", "LOP1", "LTP1", "NTF1", "tests LOP1+LTP1+NTF1"]);
    let mut tt = Table::new(&["n", "TIM1 paper", "TIM1 ours"]);
    for row in sa_rows(cat) {
        let n = row.n;
        let v = |g: &dyn Fn(&PaperProblem) -> f64| value(r, cat, n, g);
        t.row(vec![
            n.to_string(),
            pair(v(&|p| p.sa(0).stats.ntet as f64), row.ntet, f),
            pair(v(&|p| p.sa(0).stats.nfac as f64), row.nfac, f),
            pair(v(&|p| p.sa(0).stats.lop as f64), row.lop, Fmt::Int),
            pair(v(&|p| p.sa(0).stats.ltp as f64), row.ltp, Fmt::Int),
            pair(v(&|p| p.sa(0).stats.ntf as f64), row.ntf, Fmt::Int),
            pair(
                v(&|p| (p.sa(0).stats.lop + p.sa(0).stats.ltp + p.sa(0).stats.ntf) as f64),
                row.lop + row.ltp + row.ntf,
                Fmt::Int,
            ),
        ]);
        tt.row(vec![
            n.to_string(),
            num(row.tim, Fmt::Dec(2)),
            secs(v(&|p| paper_tim(&p.sa(0).stats))),
        ]);
    }
    let mut s = format!(
        "**Table {no}** ({}, TRMMSA1): tetrahedra, faces and tests for transformability (ours / paper).\n\n{}\n",
        cat.name(),
        t.render()
    );
    s.push_str(&volatile(&format!(
        "**Table {no}, times** ({}): paper = Sun 3/50 CPU seconds, ours = seconds on this machine.\n\n{}\n",
        cat.name(),
        tt.render()
    )));
    s.push('\n');
    s
}

/// Non-Delaunay results of TRSPH1/2/3: ours beside the paper's lists.
fn non_delaunay(r: &Results) -> String {
    let mut keys: Vec<(usize, u8)> = Vec::new();
    let ours = |i: usize| -> Vec<(u8, usize, usize)> {
        r.problems
            .iter()
            .filter(|p| !p.sph(i).delaunay)
            .map(|p| (p.k, p.n, p.sph(i).nlo))
            .collect()
    };
    let (o1, o2, o3) = (ours(0), ours(1), ours(2));
    for &(k, n, _) in o1
        .iter()
        .chain(&o2)
        .chain(&o3)
        .chain(&paper::TRSPH2_NON_DELAUNAY)
        .chain(&paper::TRSPH3_NON_DELAUNAY)
    {
        if !keys.contains(&(n, k)) {
            keys.push((n, k));
        }
    }
    // The paper lists by n, then problem (P12's sizes interleave with n = 100..250).
    keys.sort();
    let find = |l: &[(u8, usize, usize)], k: u8, n: usize| -> String {
        l.iter()
            .find(|e| e.0 == k && e.1 == n)
            .map(|e| e.2.to_string())
            .unwrap_or_else(|| "—".into())
    };
    let mut t = Table::new(&[
        "problem",
        "TRSPH2 paper",
        "TRSPH2 ours",
        "TRSPH3 paper",
        "TRSPH3 ours",
        "TRSPH1 ours",
    ]);
    for &(n, k) in &keys {
        t.row(vec![
            label(k, n),
            find(&paper::TRSPH2_NON_DELAUNAY, k, n),
            find(&o2, k, n),
            find(&paper::TRSPH3_NON_DELAUNAY, k, n),
            find(&o3, k, n),
            find(&o1, k, n),
        ]);
    }
    let total = r.problems.len();
    t.row(vec![
        format!("**non-Delaunay, of {total}**"),
        format!("**{}**", paper::TRSPH2_NON_DELAUNAY.len()),
        format!("**{}**", o2.len()),
        format!("**{}**", paper::TRSPH3_NON_DELAUNAY.len()),
        format!("**{}**", o3.len()),
        format!("**{}**", o1.len()),
    ]);
    let both = paper::TRSPH2_NON_DELAUNAY
        .iter()
        .filter(|&&(k, n, _)| o2.iter().any(|e| e.0 == k && e.1 == n))
        .count();
    format!(
        "Each cell is the number of non-locally-optimal interior faces (sphere criterion) of a pseudo-locally \
         optimal, non-Delaunay result; — means the result is Delaunay. The paper: TRSPH1 always Delaunay, TRSPH2 \
         non-Delaunay on 18 of 60 problems, TRSPH3 on 1 (P1_300, 34 faces). Ours: TRSPH1 on {}, TRSPH2 on {}, \
         TRSPH3 on {} of {total}; {both} of the paper's 18 TRSPH2 problems are also non-Delaunay here. Since our \
         random problems are other point sets (see above), the lists cannot coincide problem by problem; the rates \
         can be compared.\n\n{}\n",
        o1.len(),
        o2.len(),
        o3.len(),
        t.render()
    )
}

/// `a` and `b` equal up to rounding of the solid-angle computation.
pub(super) fn msa_eq(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

fn cmp3(a: f64, b: f64) -> usize {
    if msa_eq(a, b) {
        2
    } else if a > b {
        0
    } else {
        1
    }
}

/// Table 13 and the §7 comparison of MSA values.
fn msa_section(r: &Results) -> String {
    let mut t = Table::new(&["problem", "MSA1", "MSA2", "MSADe1", "MSA3a"]);
    for &(k, n, v) in &paper::TABLE13 {
        let Some(p) = problem(r, k, n) else { continue };
        let ours = [p.sa(0).msa, p.sa(1).msa, p.sph(0).msa, p.msa3a().msa];
        let mut cells = vec![label(k, n)];
        for i in 0..4 {
            cells.push(pair(ours[i], v[i], Fmt::Dec(7)));
        }
        t.row(cells);
    }
    let random: Vec<&PaperProblem> = r.problems.iter().filter(|p| p.k <= 10).collect();
    let mut a12 = [0usize; 3];
    let mut de12 = [0usize; 3];
    let (mut m3a_gt_de, mut m12_gt_m3a) = (0, 0);
    for p in &random {
        let (m1, m2, de, m3a) = (p.sa(0).msa, p.sa(1).msa, p.sph(0).msa, p.msa3a().msa);
        let m12 = m1.max(m2);
        a12[cmp3(m1, m2)] += 1;
        de12[cmp3(de, m12)] += 1;
        if cmp3(m3a, de) == 0 {
            m3a_gt_de += 1;
        }
        if cmp3(m12, m3a) == 0 {
            m12_gt_m3a += 1;
        }
    }
    let all = r.problems.len();
    let m3a_ge_m12 = r
        .problems
        .iter()
        .filter(|p| cmp3(p.msa3a().msa, p.sa(0).msa.max(p.sa(1).msa)) != 1)
        .count();
    let m3_eq_m1 = r.problems.iter().filter(|p| msa_eq(p.sa(2).msa, p.sa(0).msa)).count();
    let ps = &paper::MSA_SUMMARY;
    let nr = random.len();
    let mut c = Table::new(&["comparison", "paper", "ours"]);
    let rows: [(&str, usize, usize, usize); 10] = [
        ("MSA1 > MSA2", ps.msa1_vs_msa2[0], a12[0], nr),
        ("MSA1 < MSA2", ps.msa1_vs_msa2[1], a12[1], nr),
        ("MSA1 = MSA2", ps.msa1_vs_msa2[2], a12[2], nr),
        ("MSADe1 > MSA12", ps.msade1_vs_msa12[0], de12[0], nr),
        ("MSADe1 < MSA12", ps.msade1_vs_msa12[1], de12[1], nr),
        ("MSADe1 = MSA12", ps.msade1_vs_msa12[2], de12[2], nr),
        ("MSA3a > MSADe1", ps.msa3a_gt_msade1, m3a_gt_de, nr),
        ("MSA12 > MSA3a", ps.msa12_gt_msa3a, m12_gt_m3a, nr),
        (
            "MSA3a ≥ MSA12 (paper: “MSA3a ≅ MSA12”)",
            ps.msa3a_ge_msa12_of_60,
            m3a_ge_m12,
            all,
        ),
        ("MSA3 = MSA1", ps.msa3_eq_msa1_of_60, m3_eq_m1, all),
    ];
    for (what, pv, ov, of) in rows {
        let pof = if of == all { 60 } else { 50 };
        c.row(vec![
            what.to_string(),
            format!("{pv} of {pof}"),
            format!("{ov} of {of}"),
        ]);
    }
    let mut diffs = String::new();
    for p in &r.problems {
        if let Some(d) = &p.msa_diff {
            diffs.push_str(&msa_difference(p, d));
        }
    }
    format!(
        "MSA*i* is the minimum solid angle (radians) of TRMMSA*i*'s triangulation, MSADe1 that of TRSPH1's \
         Delaunay triangulation, MSA3a that of the Delaunay triangulation improved by the max-min solid angle \
         flips (`tetflip improve --criterion solid-angle`, core `tetflip_core::improve`).\n\n\
         **Table 13**: minimum solid angles for the paper's 30 listed problems (ours / paper).\n\n{}\n\
         **Comparisons of §7** over the random problems P1–P10 (MSA12 = max(MSA1, MSA2)), computed from ours. \
         “=” means equal to a relative 10⁻⁹ (the same minimum tetrahedron); the paper's ≅ reads as ≥ (it writes \
         MSA3a ≅ MSADe1 “is always satisfied”, and 52 = 60 − 8).\n\n{}\n{diffs}",
        t.render(),
        c.render()
    )
}

/// The problem where TRMMSA3 and TRMMSA1 end with different minimum solid
/// angles: both results, their certificates and their smallest tetrahedra.
fn msa_difference(p: &PaperProblem, d: &[super::SmallestTet; 2]) -> String {
    let (a, c) = (p.sa(0), p.sa(2));
    let viol = |x: Option<usize>| x.map_or("—".to_string(), |v| v.to_string());
    let mut s = format!(
        "**Where MSA3 ≠ MSA1: {}.** TRMMSA1 ends with MSA1 = {:.4e} ({} tetrahedra, {} flips), TRMMSA3 with \
         MSA3 = {:.4e} ({} tetrahedra, {} flips). Both are SA-locally optimal: `certificate::sa_violations` \
         (every transformable interior face tested against Definition 7) counts {} and {} violations. So these \
         are two different local optima of the max-min solid-angle criterion, which, unlike the sphere \
         criterion, can stop at different local optima depending on the order of the flips (§6: Lemma 7 \
         gives termination, not a unique result); the paper's 60 of 60 held on its point sets, and on ours \
         one problem has two optima.",
        label(p.k, p.n),
        a.msa,
        a.stats.ntet,
        a.stats.ltp,
        c.msa,
        c.stats.ntet,
        c.stats.ltp,
        viol(a.sa_viol),
        viol(c.sa_viol)
    );
    if (8..=10).contains(&p.k) {
        // The planes of P8–P10 are orthogonal to axis k − 8.
        let ax = (p.k - 8) as usize;
        let pts = tetflip_core::problems::generate(p.k, p.n, tetflip_core::problems::default_seed(p.k, p.n));
        let mut lv: Vec<f64> = pts.iter().map(|q| q[ax]).collect();
        lv.sort_by(f64::total_cmp);
        lv.dedup();
        let gap = lv.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let planes = |t: &super::SmallestTet| {
            let mut v: Vec<f64> = t.points.iter().map(|q| q[ax]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", ")
        };
        let _ = write!(
            s,
            " The problem has {} planes {} = const; the closest two are {:.6} apart. The smallest \
             tetrahedron of TRMMSA1 (solid angle {:.4e}) has its vertices on the planes {} = {{{}}}, that of \
             TRMMSA3 ({:.4e}) on {{{}}}: thin tetrahedra spanning two planes, whose smallest angle each \
             algorithm's flip sequence left at a different local optimum.",
            lv.len(),
            ["x", "y", "z"][ax],
            gap,
            d[0].msa,
            ["x", "y", "z"][ax],
            planes(&d[0]),
            d[1].msa,
            planes(&d[1])
        );
    }
    s.push_str("\n\n");
    s
}

fn scale_family(k: u8) -> &'static str {
    match k {
        11 => "P11",
        12 => "P12",
        _ => "random",
    }
}

/// A quantity of a scaling run.
type Getter<'a> = dyn Fn(&ScaleRec) -> f64 + 'a;
/// Fits a quantity over a family's runs.
type FitFn<'a> = dyn Fn(&Getter) -> String + 'a;

/// The scaling study: counts, times, fitted exponents.
fn scaling_section(r: &Results) -> String {
    let mut s = String::new();
    let p = &r.plan;
    let list = |v: &[usize]| v.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        s,
        "TRSPH1 (sphere criterion) beyond the paper's sizes, each result certified exactly (valid and Delaunay). \
         Sizes ({}; largest n {}):\n\n\
         - P1–P10 (random): n = {}.\n\
         - P11 (grid, `p11_dims(n)`, so the actual n is the grid's size): nominal n = {}. Its time grows as \
           about O(n^2) at the paper's sizes (see *What the time exponents say* for the fits), so it stops at \
           2·10^4 in the full run. These grids are cube-like, not the paper's 5 × m × m, which is continued \
           separately (m = 14, 20, 32).\n\
         - P12 (circle and axis): n = {}. Both its time and its size are O(n^2) (n(n−2)/4 tetrahedra: \
           4·10^6 at n = 4000), so it stops at 4000 in the full run.\n\n\
         The full run's plan is {} for the random problems, {} for P11 and {} for P12; `--max-n` and `--quick` \
         (a few small sizes) trim it. A rough timing before the full run (release build, this machine) gave about 12 s for \
         TRSPH1 on P1_100000 (+0.6 s certification), 11 s for P11_20000 and 2 s for P12_2000, so the plan fits \
         within a few minutes.\n",
        if r.quick { "quick run" } else { "full run" },
        p.max_n,
        list(&p.random),
        list(&p.p11),
        list(&p.p12),
        list(&FULL_RANDOM),
        list(&FULL_P11),
        list(&FULL_P12),
    );
    let mut t = Table::new(&[
        "problem",
        "n",
        "NTET",
        "NFAC",
        "LOP",
        "LTP",
        "NTF",
        "(LOP+LTP+NTF)/n",
        "certified",
    ]);
    let mut tt = Table::new(&["problem", "n", "TInit (s)", "TIM (s)", "final sweep (s)", "certify (s)"]);
    for x in &r.scaling {
        let st = &x.rec.stats;
        t.row(vec![
            format!("P{}", x.k),
            num(x.n as f64, Fmt::Int),
            num(st.ntet as f64, Fmt::Int),
            num(st.nfac as f64, Fmt::Int),
            num(st.lop as f64, Fmt::Int),
            num(st.ltp as f64, Fmt::Int),
            num(st.ntf as f64, Fmt::Int),
            num((st.lop + st.ltp + st.ntf) as f64 / x.n as f64, Fmt::Dec(1)),
            if x.rec.valid && x.rec.delaunay {
                "Delaunay"
            } else {
                "**FAILED**"
            }
            .to_string(),
        ]);
        tt.row(vec![
            format!("P{}", x.k),
            num(x.n as f64, Fmt::Int),
            secs(st.tinit),
            secs(paper_tim(st)),
            secs(st.tsweep),
            secs(x.rec.cert_s),
        ]);
    }
    let _ = writeln!(s, "{}", t.render());
    s.push_str(&volatile(&format!(
        "Times of the scaling runs (seconds on this machine):\n\n{}\n",
        tt.render()
    )));
    // Fits.
    let fam_rows: Vec<(String, Vec<&ScaleRec>)> = {
        let mut v: Vec<(String, Vec<&ScaleRec>)> = (1..=12u8)
            .map(|k| (format!("P{k}"), r.scaling.iter().filter(|x| x.k == k).collect()))
            .collect();
        v.retain(|(_, xs)| !xs.is_empty());
        v
    };
    let fitq = |xs: &[&ScaleRec], f: &dyn Fn(&ScaleRec) -> f64| -> String {
        exponent(&xs.iter().map(|x| (x.n as f64, f(x))).collect::<Vec<_>>())
            .map(|e| format!("{e:.2}"))
            .unwrap_or_else(|| "—".into())
    };
    // The random average: mean over P1..P10 at each nominal n.
    let avg_fit = |f: &dyn Fn(&ScaleRec) -> f64| -> String {
        let pts: Vec<(f64, f64)> = p
            .random
            .iter()
            .map(|&n| {
                let xs: Vec<&ScaleRec> = r.scaling.iter().filter(|x| x.k <= 10 && x.nominal == n).collect();
                let m = xs.len().max(1) as f64;
                (
                    xs.iter().map(|x| x.n as f64).sum::<f64>() / m,
                    xs.iter().map(|x| f(x)).sum::<f64>() / m,
                )
            })
            .collect();
        exponent(&pts).map(|e| format!("{e:.2}")).unwrap_or_else(|| "—".into())
    };
    let stated = |k: u8| -> (&'static str, &'static str) {
        match scale_family(k) {
            "random" => ("1", "4/3 ≈ 1.33"),
            "P11" => ("1", "2"),
            _ => ("2", "2"),
        }
    };
    let q_ntet = |x: &ScaleRec| x.rec.stats.ntet as f64;
    let q_lop = |x: &ScaleRec| x.rec.stats.lop as f64;
    let q_ltp = |x: &ScaleRec| x.rec.stats.ltp as f64;
    let q_ntf = |x: &ScaleRec| x.rec.stats.ntf as f64;
    let q_tim = |x: &ScaleRec| paper_tim(&x.rec.stats);
    let mut e = Table::new(&["problem", "NTET", "LOP", "LTP", "NTF", "paper: size / time exponent"]);
    let mut et = Table::new(&["problem", "TIM (ours)", "paper's time exponent"]);
    let mut add = |name: String, k: u8, f: &FitFn| {
        let (sz, tm) = stated(k);
        e.row(vec![
            name.clone(),
            f(&q_ntet),
            f(&q_lop),
            f(&q_ltp),
            f(&q_ntf),
            format!("{sz} / {tm}"),
        ]);
        et.row(vec![name, f(&q_tim), tm.to_string()]);
    };
    for (name, xs) in &fam_rows {
        let k: u8 = name[1..].parse().unwrap_or(1);
        add(name.clone(), k, &|q| fitq(xs, q));
        if k == 10 {
            add("**P1–P10 average**".to_string(), 1, &|q| avg_fit(q));
        }
    }
    let _ = writeln!(
        s,
        "**Fitted exponents** b of y ≈ c·n^b (least squares on log y against log n over the sizes above), per \
         problem, for the counts; the paper's stated complexities beside them (§7: the faces, hence NTET, are \
         O(n) for the random problems and P11 and O(n^2) for P12; TRSPH1's time is about O(n^(4/3)) for the \
         random problems and O(n^2) for P11 and P12). The paper fits only n ≤ 500 (and mentions runs to n = 5000).\n\n{}",
        e.render()
    );
    s.push_str(&volatile(&format!(
        "**Fitted time exponents** (from our timings):\n\n{}\n",
        et.render()
    )));
    s
}

/// The time exponent of TRSPH1 (or TRMMSA1) over the paper's five sizes: ours,
/// and the same fit of the paper's table.
fn paper_size_time_fit(r: &Results, cat: Cat, sa: bool) -> (Option<f64>, Option<f64>) {
    let ns = cat.sizes();
    let ours = exponent(
        &ns.iter()
            .map(|&n| (n as f64, value(r, cat, n, &|p| fig7_tim(p, sa))))
            .collect::<Vec<_>>(),
    );
    let paper = exponent(&paper_tim1(cat, sa));
    (ours, paper)
}

/// The time exponent of TRSPH1 over the scaling study's sizes (the random
/// problems: of the P1–P10 average at each nominal n).
fn beyond_time_fit(xs: &[&ScaleRec]) -> Option<f64> {
    let mut ns: Vec<usize> = xs.iter().map(|x| x.nominal).collect();
    ns.sort_unstable();
    ns.dedup();
    let pts: Vec<(f64, f64)> = ns
        .iter()
        .map(|&n| {
            let g: Vec<&&ScaleRec> = xs.iter().filter(|x| x.nominal == n).collect();
            let m = g.len().max(1) as f64;
            (
                g.iter().map(|x| x.n as f64).sum::<f64>() / m,
                g.iter().map(|x| paper_tim(&x.rec.stats)).sum::<f64>() / m,
            )
        })
        .collect();
    exponent(&pts)
}

/// What the fitted time exponents say, at the paper's sizes and beyond, set
/// beside the exponents the paper states (§7) and those its own tables give.
fn exponent_summary(r: &Results) -> String {
    let f = |e: Option<f64>| e.map_or("—".to_string(), |e| format!("{e:.2}"));
    let verdict = |e: Option<f64>, stated: f64| match e {
        None => "not measured".to_string(),
        Some(e) if (e - stated).abs() <= 0.1 => format!("≈ {stated:.2}, within 0.1"),
        Some(e) if e < stated => format!("below {stated:.2} by {:.2}", stated - e),
        Some(e) => format!("above {stated:.2} by {:.2}", e - stated),
    };
    let range = |xs: &[&ScaleRec]| {
        let lo = xs.iter().map(|x| x.n).min().unwrap_or(0);
        let hi = xs.iter().map(|x| x.n).max().unwrap_or(0);
        format!("n = {} … {}", num(lo as f64, Fmt::Int), num(hi as f64, Fmt::Int))
    };
    let random: Vec<&ScaleRec> = r.scaling.iter().filter(|x| x.k <= 10).collect();
    let p11: Vec<&ScaleRec> = r.scaling.iter().filter(|x| x.k == 11).collect();
    let p12: Vec<&ScaleRec> = r.scaling.iter().filter(|x| x.k == 12).collect();
    let slab: Vec<&ScaleRec> = r.slab.iter().collect();
    let mut s = String::from(
        "Time exponents b (TIM ≈ c·n^b, least squares in log–log; TIM less the final sweep), fitted \
         separately at the paper's sizes and beyond them, beside the paper's stated exponent and the same fit \
         of the paper's own table:\n\n",
    );
    let mut t = Table::new(&[
        "problems",
        "algorithm",
        "paper states",
        "paper's table fits",
        "ours, paper's sizes",
        "ours, beyond (sizes)",
    ]);
    let (o, p) = paper_size_time_fit(r, Cat::Random, false);
    let br = beyond_time_fit(&random);
    t.row(vec![
        "P1–P10".into(),
        "TRSPH1".into(),
        "4/3".into(),
        f(p),
        f(o),
        format!("{} ({})", f(br), range(&random)),
    ]);
    let (o11, p11f) = paper_size_time_fit(r, Cat::P11, false);
    let b11 = beyond_time_fit(&p11);
    let bslab = beyond_time_fit(&slab);
    t.row(vec![
        "P11".into(),
        "TRSPH1".into(),
        "2".into(),
        f(p11f),
        f(o11),
        format!(
            "{} (cube-like grids, {}); {} (5 × m × m grids, {})",
            f(b11),
            range(&p11),
            f(bslab),
            range(&slab)
        ),
    ]);
    let (o12, p12f) = paper_size_time_fit(r, Cat::P12, false);
    let b12 = beyond_time_fit(&p12);
    t.row(vec![
        "P12".into(),
        "TRSPH1".into(),
        "2".into(),
        f(p12f),
        f(o12),
        format!("{} ({})", f(b12), range(&p12)),
    ]);
    let mut sa_rows_v = Vec::new();
    for (cat, name, stated) in [
        (Cat::Random, "P1–P10", "1.1"),
        (Cat::P11, "P11", "1.5"),
        (Cat::P12, "P12", "2"),
    ] {
        let (o, p) = paper_size_time_fit(r, cat, true);
        t.row(vec![
            name.into(),
            "TRMMSA1".into(),
            stated.into(),
            f(p),
            f(o),
            "— (not run)".into(),
        ]);
        sa_rows_v.push((name, stated, o, p));
    }
    s.push_str(&t.render());
    let _ = writeln!(
        s,
        "\nWhat holds:\n\n\
         - **Random points, TRSPH1.** The paper states O(n^(4/3)); its Table 4 itself fits {}. Ours: {} at its \
           sizes ({}), {} beyond ({}). The 4/3 is the paper's reading of n ≤ 500; beyond n = 500 the time \
           here grows {}.\n\
         - **P11, TRSPH1.** The paper states O(n^2); its Table 7 fits {}, ours {} at its sizes ({}). Beyond \
           n = 500 `p11_dims` switches from the paper's 5 × m × m family to cube-like grids, whose fit is {} \
           ({}), so that number is about another family; continuing the paper's own family (5 × m × m) gives \
           {} ({}): {}.\n\
         - **P12, TRSPH1.** The paper states O(n^2) (the output itself is Θ(n^2)); its Table 10 fits {}, ours \
           {} at its sizes, {} beyond ({}).",
        f(p),
        f(o),
        verdict(o, 4.0 / 3.0),
        f(br),
        verdict(br, 4.0 / 3.0),
        match br {
            Some(b) if b < 4.0 / 3.0 - 0.1 => "more slowly than n^(4/3)",
            Some(b) if b > 4.0 / 3.0 + 0.1 => "faster than n^(4/3)",
            Some(_) => "as n^(4/3)",
            None => "(not measured)",
        },
        f(p11f),
        f(o11),
        verdict(o11, 2.0),
        f(b11),
        verdict(b11, 2.0),
        f(bslab),
        verdict(bslab, 2.0),
        match (b11, bslab) {
            (Some(a), Some(b)) if a < 1.9 && b < 1.9 => {
                "beyond the paper's sizes P11's time grows more slowly than n^2 in both families, so the paper's \
                 O(n^2) is a reading of n ≤ 500 (where its own table fits the exponent above), not an asymptote"
            }
            (_, Some(b)) if (b - 2.0).abs() <= 0.1 => "the paper's own family keeps about O(n^2) beyond its sizes",
            _ => "see the numbers",
        },
        f(p12f),
        f(o12),
        f(b12),
        verdict(b12, 2.0),
    );
    for (name, stated, o, p) in sa_rows_v {
        let st: f64 = stated.parse().unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "- **{name}, TRMMSA1.** The paper states O(n^{stated}); its own table fits {} ({}); ours {} ({}).",
            f(p),
            verdict(p, st),
            f(o),
            verdict(o, st)
        );
    }
    s.push('\n');
    volatile(&s)
}

/// Exponents fitted at the paper's sizes, ours beside a fit of the paper's own table values.
fn paper_size_exponents(r: &Results) -> String {
    let cats = [Cat::Random, Cat::P11, Cat::P12];
    let mut t = Table::new(&["problems", "algorithm", "NFAC", "LOP", "LTP", "NTF"]);
    let mut tt = Table::new(&[
        "problems",
        "algorithm",
        "TIM ours",
        "TIM paper (fit of its table)",
        "paper's stated",
    ]);
    let fit = |v: Vec<(f64, f64)>| exponent(&v).map(|e| format!("{e:.2}")).unwrap_or_else(|| "—".into());
    for cat in cats {
        let ns = cat.sizes();
        let ours =
            |f: &dyn Fn(&PaperProblem) -> f64| fit(ns.iter().map(|&n| (n as f64, value(r, cat, n, f))).collect());
        let pap = |v: Vec<f64>| fit(ns.iter().zip(v).map(|(&n, y)| (n as f64, y)).collect());
        let c = counts_rows(cat);
        let tr = tests_rows(cat);
        let sa = sa_rows(cat);
        let cell = |o: String, p: String| format!("{o} / {p}");
        t.row(vec![
            cat.name().to_string(),
            "TRSPH1".into(),
            cell(
                ours(&|p| p.sph(0).stats.nfac as f64),
                pap(c.iter().map(|x| x.nfac).collect()),
            ),
            cell(
                ours(&|p| p.sph(0).stats.lop as f64),
                pap(tr.iter().map(|x| x.lop[0]).collect()),
            ),
            cell(
                ours(&|p| p.sph(0).stats.ltp as f64),
                pap(tr.iter().map(|x| x.ltp[0]).collect()),
            ),
            if cat == Cat::P12 {
                "— (NTF = 0)".into()
            } else {
                cell(
                    ours(&|p| p.sph(0).stats.ntf as f64),
                    pap(tr.iter().map(|x| x.ntf[0]).collect()),
                )
            },
        ]);
        t.row(vec![
            cat.name().to_string(),
            "TRMMSA1".into(),
            cell(
                ours(&|p| p.sa(0).stats.nfac as f64),
                pap(sa.iter().map(|x| x.nfac).collect()),
            ),
            cell(
                ours(&|p| p.sa(0).stats.lop as f64),
                pap(sa.iter().map(|x| x.lop).collect()),
            ),
            cell(
                ours(&|p| p.sa(0).stats.ltp as f64),
                pap(sa.iter().map(|x| x.ltp).collect()),
            ),
            cell(
                ours(&|p| p.sa(0).stats.ntf as f64),
                pap(sa.iter().map(|x| x.ntf).collect()),
            ),
        ]);
        let idx = match cat {
            Cat::Random => 0,
            Cat::P11 => 1,
            Cat::P12 => 2,
        };
        tt.row(vec![
            cat.name().to_string(),
            "TRSPH1".into(),
            ours(&|p| paper_tim(&p.sph(0).stats)),
            pap(c.iter().map(|x| x.tim[0]).collect()),
            paper::TRSPH1_TIME_EXPONENT[idx].1.to_string(),
        ]);
        tt.row(vec![
            cat.name().to_string(),
            "TRMMSA1".into(),
            ours(&|p| paper_tim(&p.sa(0).stats)),
            pap(sa.iter().map(|x| x.tim).collect()),
            paper::TRMMSA1_TIME_EXPONENT[idx].1.to_string(),
        ]);
    }
    let mut s = format!(
        "Exponents fitted over the paper's five sizes (ours / the same fit applied to the paper's table values):\n\n{}\n",
        t.render()
    );
    s.push_str(&volatile(&format!(
        "Time exponents at the paper's sizes:\n\n{}\n",
        tt.render()
    )));
    s
}

/// Facts about the deterministic problems P11 and P12 used in the explanation.
fn deterministic_facts(r: &Results) -> String {
    let mut s = String::new();
    let cmp =
        |k: u8, rows: &[paper::CountsRow; 5], tests: &[paper::TestsRow; 5]| -> (usize, usize, usize, Vec<String>) {
            let (mut ntet, mut ltp, mut lop) = (0, 0, 0);
            let mut diffs = Vec::new();
            for (c, t) in rows.iter().zip(tests.iter()) {
                if let Some(p) = problem(r, k, c.n) {
                    let st = &p.sph(0).stats;
                    if st.ntet as f64 == c.ntet {
                        ntet += 1;
                    }
                    if st.ltp as f64 == t.ltp[0] {
                        ltp += 1;
                    } else {
                        diffs.push(format!("n = {}: {} vs {}", c.n, st.ltp, t.ltp[0]));
                    }
                    if st.lop as f64 == t.lop[0] {
                        lop += 1;
                    }
                }
            }
            (ntet, ltp, lop, diffs)
        };
    let (a, b, c, _) = cmp(11, &paper::TABLE7, &paper::TABLE8);
    let _ = writeln!(
        s,
        "- P11: TRSPH1's NTET1 equals Table 7's at {a} of 5 sizes and LTP1 equals Table 8's at {b} of 5 \
         (LOP1 at {c} of 5)."
    );
    let (a, b, c, d) = cmp(12, &paper::TABLE10, &paper::TABLE11);
    let _ = writeln!(
        s,
        "- P12: NTET1 equals Table 10's (n(n−2)/4) at {a} of 5 sizes; LTP1 equals Table 11's at {b} of 5 \
         (LOP1 at {c} of 5){}.",
        if d.is_empty() {
            String::new()
        } else {
            format!("; where it differs, ours vs paper: {}", d.join(", "))
        }
    );
    let mut m_eq = 0;
    let mut m_all = 0;
    for &(k, n, v) in paper::TABLE13.iter().filter(|e| e.0 >= 11) {
        if let Some(p) = problem(r, k, n) {
            let ours = [p.sa(0).msa, p.sa(1).msa, p.sph(0).msa, p.msa3a().msa];
            for i in 0..4 {
                m_all += 1;
                if format!("{:.7}", ours[i]) == format!("{:.7}", v[i]) {
                    m_eq += 1;
                }
            }
        }
    }
    let _ = writeln!(
        s,
        "- Table 13's MSA1, MSA2, MSADe1 and MSA3a of P11 and P12: {m_eq} of {m_all} values agree with the \
         paper to all 7 printed digits."
    );
    s
}

/// Table 11 (P12) in the paper's arithmetic: LTP1 per tolerance, and Tables 10
/// and 11 whole at [`PAPER_TOLERANCE`].
fn paper_arithmetic(r: &Results) -> String {
    let mut s = String::from(
        "The paper's programs computed in double precision, where a point within rounding of a circumsphere \
         is *on* it; ours decide every sign exactly. `tetflip triangulate --algorithm trsph1 --tolerance EPS` \
         (`Options::arithmetic(Arithmetic::Tolerance(EPS))`) imitates the paper: an in-sphere determinant \
         whose floating-point value is within EPS of zero, relative to its scale `L·Mx·My·Mz` (largest lift and \
         coordinate differences), is a tie, and a tie is locally optimal; every other sign, and every \
         co-planarity decision (Fig. 6), stays exact, so the flips tile exactly and the mesh stays valid. This \
         is **not exact** and is for this experiment only; the default is unchanged. LTP1 of P12 (Table 11) \
         per tolerance:\n\n",
    );
    let mut head = vec!["n".to_string(), "paper".to_string(), "exact (default)".to_string()];
    head.extend(TOLERANCES.iter().map(|t| format!("EPS = {t:e}")));
    let mut t = Table::new(&head);
    for row in &paper::TABLE11 {
        let n = row.n;
        let exact = problem(r, 12, n).map_or(f64::NAN, |p| p.sph(0).stats.ltp as f64);
        let mut cells = vec![n.to_string(), num(row.ltp[0], Fmt::Int), num(exact, Fmt::Int)];
        for &tol in &TOLERANCES {
            let v = r
                .arith
                .iter()
                .find(|a| a.n == n && a.alg == 0 && a.tol == tol && a.repush == Repush::Never)
                .map_or(f64::NAN, |a| a.stats.ltp as f64);
            cells.push(num(v, Fmt::Int));
        }
        t.row(cells);
    }
    s.push_str(&t.render());
    let within = |tol: f64| {
        paper::TABLE11.iter().all(|row| {
            r.arith.iter().any(|a| {
                a.n == row.n
                    && a.alg == 0
                    && a.tol == tol
                    && a.repush == Repush::Never
                    && (a.stats.ltp as f64 - row.ltp[0]).abs() <= 1.0
            })
        })
    };
    let ok: Vec<String> = TOLERANCES
        .iter()
        .filter(|&&t| within(t))
        .map(|t| format!("{t:e}"))
        .collect();
    let off: Vec<String> = paper::TABLE11
        .iter()
        .filter_map(|row| {
            let a = r
                .arith
                .iter()
                .find(|a| a.n == row.n && a.alg == 0 && a.tol == PAPER_TOLERANCE && a.repush == Repush::Never)?;
            (a.stats.ltp as f64 != row.ltp[0]).then(|| format!("{} vs {} at n = {}", a.stats.ltp, row.ltp[0], row.n))
        })
        .collect();
    let _ = writeln!(
        s,
        "\nLTP1 is within 1 of Table 11 at all five sizes for EPS in {{{}}}: the paper's flips are reproduced \
         by its arithmetic over many decades of tolerance, so the exact counts (+3…+5 %) come from flipping \
         near-ties that rounding put within ~1e-16 (relative) of co-sphericity. Too small a tolerance \
         (≤ 1e-16) leaves some rounding-decided ties; too large (1e-4) hides real differences. At EPS = \
         {PAPER_TOLERANCE:e} LTP1 differs from the paper's {}.\n",
        ok.join(", "),
        if off.is_empty() {
            "nowhere".to_string()
        } else {
            format!("by one flip only: {} (no tolerance tried closes it)", off.join(", "))
        }
    );
    let all_delaunay = r
        .arith
        .iter()
        .filter(|a| a.tol == PAPER_TOLERANCE && a.repush == Repush::Never)
        .all(|a| a.nlo == 0);
    let _ = writeln!(
        s,
        "Tables 10 and 11 whole at EPS = {PAPER_TOLERANCE:e} (ours / paper); “exact NLO” counts the interior \
         faces the exact checker finds not locally optimal in the result{}:\n",
        if all_delaunay {
            ": none, so these results are exactly Delaunay as well (Theorem 1) and the tolerance only spared the \
             flips that exact arithmetic spends on near-ties. LOP2 stays 13–16 % below the paper's: not the \
             arithmetic, but the order in which TRSPH2 meets T_I's faces (see *The open orders drawn at \
             random*)"
        } else {
            ""
        }
    );
    let mut head = vec!["n".to_string(), "NTET1".to_string()];
    for i in 1..=3 {
        for q in ["LOP", "LTP", "NTF"] {
            head.push(format!("{q}{i}"));
        }
    }
    head.push("exact NLO 1/2/3".to_string());
    let mut t = Table::new(&head);
    for (row, c) in paper::TABLE11.iter().zip(&paper::TABLE10) {
        let n = row.n;
        let get = |alg: usize| {
            r.arith
                .iter()
                .find(|a| a.n == n && a.alg == alg && a.tol == PAPER_TOLERANCE && a.repush == Repush::Never)
        };
        let f = |alg: usize, g: &dyn Fn(&tetflip_core::Stats) -> u64| get(alg).map_or(f64::NAN, |a| g(&a.stats) as f64);
        let mut cells = vec![n.to_string(), pair(f(0, &|x| x.ntet as u64), c.ntet, Fmt::Int)];
        for i in 0..3 {
            cells.push(pair(f(i, &|x| x.lop), row.lop[i], Fmt::Int));
            cells.push(pair(f(i, &|x| x.ltp), row.ltp[i], Fmt::Int));
            cells.push(pair(f(i, &|x| x.ntf), row.ntf[i], Fmt::Int));
        }
        let nlo: Vec<String> = (0..3)
            .map(|i| get(i).map_or("—".to_string(), |a| a.nlo.to_string()))
            .collect();
        cells.push(nlo.join(" / "));
        t.row(cells);
    }
    s.push_str(&t.render());
    s.push('\n');
    s
}

/// Tables 1–3, the five points of §2 and Conjecture 2 (the note added in proof),
/// all recomputed here with the exact checker and the library's algorithms.
fn paper_examples() -> String {
    use tetflip_core::certificate::{as_sets, certify, orient_tets};
    use tetflip_core::geometry::solid_angle::msa;
    use tetflip_core::{triangulate, Algorithm, Criterion, Options};
    let yes = |b: bool| if b { "yes" } else { "no" };
    let mut s = String::from(
        "**Table 1** (the paper's eight vertices) and **Table 2** (two triangulations of them), checked here \
         with `certificate::certify` (exact):\n\n",
    );
    let mut t = Table::new(&["vertex", "x", "y", "z"]);
    for (i, p) in TABLE1.iter().enumerate() {
        t.row(vec![
            (i + 1).to_string(),
            format!("{:.3}", p[0]),
            format!("{:.3}", p[1]),
            format!("{:.3}", p[2]),
        ]);
    }
    s.push_str(&t.render());
    s.push('\n');
    let pts: Vec<tetflip_core::Point> = TABLE1.to_vec();
    let zero = |t: &[[u32; 4]]| {
        let mut v: Vec<[u32; 4]> = t.iter().map(|q| q.map(|x| x - 1)).collect();
        let flat = orient_tets(&pts, &mut v).is_err();
        (v, flat)
    };
    let (left, lflat) = zero(&TABLE2_LEFT);
    let (right, rflat) = zero(&TABLE2_RIGHT);
    let cl = certify(&pts, &left);
    let cr = certify(&pts, &right);
    let run = |a: Algorithm, c: Criterion| triangulate(&pts, &Options::new(a).criterion(c)).ok();
    let builds = |a: Algorithm| {
        run(a, Criterion::Sphere).map_or("—".to_string(), |tri| {
            let sets = as_sets(&tri.tets);
            if sets == as_sets(&right) {
                "Table 2 (right)".to_string()
            } else if sets == as_sets(&left) {
                "Table 2 (left)".to_string()
            } else {
                format!("another ({} tetrahedra)", sets.len())
            }
        })
    };
    let mut t = Table::new(&[
        "",
        "tetrahedra",
        "valid",
        "Delaunay",
        "pseudo-locally optimal",
        "non-locally-optimal faces",
    ]);
    for (name, tets, c, flat) in [
        ("Table 2, left", &left, &cl, lflat),
        ("Table 2, right", &right, &cr, rflat),
    ] {
        t.row(vec![
            name.to_string(),
            tets.len().to_string(),
            yes(c.valid && !flat).to_string(),
            yes(c.delaunay).to_string(),
            yes(c.pseudo_locally_optimal).to_string(),
            c.non_locally_optimal.to_string(),
        ]);
    }
    s.push_str(&t.render());
    let found = TABLE3
        .iter()
        .filter(|[a, b, c, d, e]| {
            cl.nlont
                .iter()
                .any(|n| n.matches(a - 1, b - 1, c - 1, d - 1, e - 1) && !n.coplanar)
        })
        .count();
    let _ = writeln!(
        s,
        "\nThe left one is the paper's counterexample: pseudo-locally optimal (every non-locally optimal face \
         non-transformable) but not Delaunay. Its non-locally optimal faces are {} NLONT configurations \
         (Definition 4); **Table 3**'s six (`abc|de`: {}) are {}. TRSPH1 on these points builds {}; \
         TRSPH2 {}; TRSPH3 {}.\n",
        cl.nlont.len(),
        TABLE3
            .iter()
            .map(|[a, b, c, d, e]| format!("{a}{b}{c}|{d}{e}"))
            .collect::<Vec<_>>()
            .join(", "),
        if found == TABLE3.len() {
            "exactly these".to_string()
        } else {
            format!("{found} of 6 among them")
        },
        builds(Algorithm::Trsph1),
        builds(Algorithm::Trsph2),
        builds(Algorithm::Trsph3),
    );
    // §2: the five points showing that Delaunay is not max-min solid angle.
    let five: Vec<tetflip_core::Point> = vec![
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 2.0, 0.0],
        [1.5, 0.5, 2.0],
        [1.5, 0.5, -0.5],
    ];
    let mut two = vec![[0, 1, 2, 3], [0, 1, 2, 4]];
    let _ = orient_tets(&five, &mut two);
    let mut three = vec![[0, 1, 3, 4], [0, 2, 3, 4], [1, 2, 3, 4]];
    let _ = orient_tets(&five, &mut three);
    let (c2, c3) = (certify(&five, &two), certify(&five, &three));
    let which = |c: Criterion| {
        triangulate(&five, &Options::new(Algorithm::Trsph1).criterion(c)).map_or("—", |tri| {
            let sets = as_sets(&tri.tets);
            if sets == as_sets(&two) {
                "(i)"
            } else if sets == as_sets(&three) {
                "(ii)"
            } else {
                "another"
            }
        })
    };
    let _ = writeln!(
        s,
        "**The five points of §2** (a, b, c, d, e = (0,0,0), (2,0,0), (2,2,0), (1.5,0.5,2), (1.5,0.5,−0.5)), \
         Field's conjecture refuted: Fig. 1(i) abcd, abce has minimum solid angle {:.6} and is Delaunay: {}; \
         Fig. 1(ii) abde, acde, bcde has {:.6} and is Delaunay: {}. So the Delaunay triangulation is not the \
         max-min solid-angle one. TRSPH1 builds Fig. 1{}, TRMMSA1 Fig. 1{}.\n",
        msa(&five, &two),
        yes(c2.delaunay),
        msa(&five, &three),
        yes(c3.delaunay),
        which(Criterion::Sphere),
        which(Criterion::SolidAngle),
    );
    s.push_str(
        "**Conjecture 2 and the note added in proof.** §4 conjectures that TRSPH1 constructs a Delaunay \
         triangulation for every point set; the note added in proof says Joe has proved it (published as \
         B. Joe, *Construction of three-dimensional Delaunay triangulations using local transformations*, \
         Comput. Aided Geom. Design 8 (1991) 123–142). For TRSPH1 this means the counterexample above cannot \
         arise: inserting the sorted points one at a time outside the hull and flipping after each, every \
         T_i is Delaunay, so pseudo-local optimality (where TRSPH1 stops) implies Delaunay for TRSPH1, though \
         not for TRSPH2/3 (see the non-Delaunay lists below). Here that theorem is a checked requirement: \
         every TRSPH1 result of this document is certified Delaunay (see Certification), and the core's \
         per-insertion test (`invariant_after_every_insertion`) checks every T_i. The core's final sweep \
         (see Certification for what it re-pushed) is, by the theorem, never needed by TRSPH1.\n\n",
    );
    s
}

/// The range over the five sizes of `(ours − paper) / paper`, in percent.
fn diff_range(pairs: &[(f64, f64)]) -> String {
    let d: Vec<f64> = pairs
        .iter()
        .filter(|(o, p)| o.is_finite() && p.is_finite() && *p != 0.0)
        .map(|(o, p)| 100.0 * (o - p) / p)
        .collect();
    if d.is_empty() {
        return "—".to_string();
    }
    let lo = d.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = d.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    pct_range(lo, hi)
}

/// A range of per-cent differences, one value where its ends agree to 0.1.
fn pct_range(lo: f64, hi: f64) -> String {
    if (hi - lo).abs() < 0.05 {
        format!("{lo:+.1} %")
    } else {
        format!("{lo:+.1} … {hi:+.1} %")
    }
}

/// A switch combination in words.
fn switch_name(sw: tetflip_core::PaperSwitches) -> &'static str {
    match (sw.fig6iii_ntf, sw.reverse_hull_push) {
        (false, false) => "default",
        (true, false) => "Fig. 6(iii) → NTF",
        (false, true) => "reversed step (A) push",
        (true, true) => "both",
    }
}

/// One TRSPH*i* counter of P11 or P12 at size `n` under switches `sw` (the
/// default from the main runs, the others from [`Results::switched`]).
fn trsph_count(
    r: &Results,
    k: u8,
    n: usize,
    i: usize,
    sw: tetflip_core::PaperSwitches,
    f: fn(&tetflip_core::Stats) -> u64,
) -> f64 {
    if sw == tetflip_core::PaperSwitches::default() {
        return problem(r, k, n).map_or(f64::NAN, |p| f(&p.sph(i).stats) as f64);
    }
    r.switched
        .iter()
        .find(|x| x.k == k && x.n == n && x.run == i && x.switches == sw)
        .map_or(f64::NAN, |x| f(&x.stats) as f64)
}

/// A counter of the tests tables (Tables 5, 8, 11): name, ours, its index.
type Counter = fn(&tetflip_core::Stats) -> u64;
const TEST_COUNTERS: [(&str, Counter, usize); 3] =
    [("LOP", |x| x.lop, 0), ("LTP", |x| x.ltp, 1), ("NTF", |x| x.ntf, 2)];

/// The rows of the tests tables (Tables 5, 8, 11) for the categories `cats`:
/// (category, TRSPH index, counter name, counter, its index), leaving out a
/// counter the paper gives as zero at every size (P12 has no NTF).
fn test_cells(cats: &[Cat]) -> Vec<(Cat, usize, &'static str, Counter, usize)> {
    let mut v = Vec::new();
    for &cat in cats {
        for i in 0..3 {
            for (name, f, c) in TEST_COUNTERS {
                if tests_rows(cat).iter().any(|row| tests_value(row, c, i) != 0.0) {
                    v.push((cat, i, name, f, c));
                }
            }
        }
    }
    v
}

/// The lowest and highest of `vals` as (ours − paper) / paper in per cent, and
/// whether `paper` lies between them.
fn spread(vals: &[f64], paper: f64) -> (f64, f64, bool) {
    let (mn, mx) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let pct = |o: f64| 100.0 * (o - paper) / paper;
    (pct(mn), pct(mx), mn <= paper && paper <= mx)
}

/// The paper's value of counter `c` (0 LOP, 1 LTP, 2 NTF) for algorithm `i`.
fn tests_value(row: &paper::TestsRow, c: usize, i: usize) -> f64 {
    match c {
        0 => row.lop[i],
        1 => row.ltp[i],
        _ => row.ntf[i],
    }
}

/// A combination of [`super::order_switches`] in words.
fn order_name(sw: tetflip_core::PaperSwitches) -> String {
    let mut v = Vec::new();
    match sw.boundary_list {
        tetflip_core::BoundaryList::Mesh => {}
        tetflip_core::BoundaryList::Tail => v.push("list, tail"),
        tetflip_core::BoundaryList::Head => v.push("list, head"),
    }
    if sw.reverse_hull_push {
        v.push("(A) reversed");
    }
    if sw.record_order {
        v.push("(D) record order");
    }
    if sw.side_faces {
        v.push("side faces");
    }
    if v.is_empty() {
        "default".to_string()
    } else {
        v.join(" + ")
    }
}

/// Tables 8 and 11 (TRSPH*i*, P11 and P12) under every combination of the order
/// choices the paper leaves open: where the paper's values fall among them.
fn trsph_orders(r: &Results) -> String {
    use tetflip_core::PaperSwitches;
    let orders = super::order_switches();
    let one = |f: fn(&mut PaperSwitches)| {
        let mut sw = PaperSwitches::default();
        f(&mut sw);
        sw
    };
    let rec = one(|s| s.record_order = true);
    let side = one(|s| s.side_faces = true);
    let mut s = String::from(
        "\n**TRSPH*i* on P11 and P12 (Tables 8 and 11)** under every combination (24) of four order choices \
         the paper leaves open: the order in which step (A) meets the hull faces (the mesh's, or the paper's \
         doubly linked list of boundary faces with new faces added at its **tail** or its **head**; for \
         TRSPH2/3 this also fixes the FC order of T_I's faces), whether step (A)'s pushes are **reversed**, \
         whether statement (D) labels the flipped faces as the paper's face records do (**record order**: \
         a < b < c and d < e by index, where the default keeps the orientation's labels), and whether step (A) \
         also pushes the new faces v_a v_b v_i between two new tetrahedra (**side faces**, as TRMMSA must; §4 \
         says TRSPH need not). Each cell is the range over the five sizes of (ours − paper) / paper; *all 24* is \
         the envelope over the combinations, and *inside* counts the sizes at which the paper's value lies \
         between the lowest and highest of the 24; *closest* is the single combination with the smallest \
         largest |difference| over the five sizes.\n\n",
    );
    let mut t = Table::new(&[
        "problems",
        "algorithm",
        "counter",
        "default",
        "record order",
        "side faces",
        "all 24",
        "inside",
        "closest",
    ]);
    for (cat, i, name, f, c) in test_cells(&[Cat::P11, Cat::P12]) {
        let (k, rows) = (*cat.problems().start(), tests_rows(cat));
        let pv = |row: &paper::TestsRow| tests_value(row, c, i);
        let col = |sw| {
            diff_range(
                &rows
                    .iter()
                    .map(|row| (trsph_count(r, k, row.n, i, sw, f), pv(row)))
                    .collect::<Vec<_>>(),
            )
        };
        let pct = |o: f64, p: f64| 100.0 * (o - p) / p;
        let (mut lo, mut hi, mut inside) = (f64::INFINITY, f64::NEG_INFINITY, 0);
        for row in rows {
            let vals: Vec<f64> = orders.iter().map(|&sw| trsph_count(r, k, row.n, i, sw, f)).collect();
            let (l, h, hit) = spread(&vals, pv(row));
            inside += hit as usize;
            lo = lo.min(l);
            hi = hi.max(h);
        }
        let worst = |sw: PaperSwitches| {
            rows.iter()
                .map(|row| pct(trsph_count(r, k, row.n, i, sw, f), pv(row)).abs())
                .fold(0.0, f64::max)
        };
        let best = orders
            .iter()
            .copied()
            .min_by(|&x, &y| worst(x).total_cmp(&worst(y)))
            .unwrap_or_default();
        t.row(vec![
            cat.name().to_string(),
            format!("TRSPH{}", i + 1),
            name.to_string(),
            col(PaperSwitches::default()),
            col(rec),
            col(side),
            format!("{lo:+.1} … {hi:+.1} %"),
            format!("{inside} of 5"),
            format!("{} (≤ {:.1} %)", order_name(best), worst(best)),
        ]);
    }
    s.push_str(&t.render());
    s
}

/// Tables 8 and 11 (TRSPH*i*, P11 and P12) under random draws of the orders
/// the paper leaves open ([`tetflip_core::PaperSwitches::order_seed`]): how far
/// the order alone moves each counter, size by size, and whether the paper's
/// value is among the draws' range.
fn drawn_orders(r: &Results) -> String {
    use super::drawn_switches;
    use tetflip_core::{Drawn, PaperSwitches};
    let (draws, rdraws, parts) = (
        super::order_draws(r.quick),
        super::random_draws(r.quick),
        super::part_draws(r.quick),
    );
    // A counter under `sw`: the problem's, or the average over P1–P10.
    let value = |cat: Cat, n: usize, i: usize, sw: PaperSwitches, f: Counter| {
        let v: Vec<f64> = cat.problems().map(|k| trsph_count(r, k, n, i, sw, f)).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    // The counter at size `n` under `seeds` draws of `drawn` (none: the default).
    let values = |cat: Cat, n: usize, i: usize, f: Counter, seeds: Option<(u64, Drawn)>| -> Vec<f64> {
        let sws: Vec<PaperSwitches> = match seeds {
            None => vec![PaperSwitches::OFF],
            Some((k, drawn)) => drawn_switches(k, drawn).collect(),
        };
        sws.iter()
            .map(|&sw| value(cat, n, i, sw, f))
            .filter(|v| v.is_finite())
            .collect()
    };
    let mut s = format!(
        "\n**The open orders drawn at random.** The combinations above are a few fixed orders; this draws \
         them instead ({draws} draws on P11 and P12, seeds 1–{draws}, and {rdraws} on each of P1–P10, \
         `PaperSwitches::order_seed`): step (A) meets the hull \
         faces a new vertex sees in a random order and gives each new tetrahedron's three side faces their \
         places in a random order (for TRSPH2/3 that is the FC order of T_I's faces, and so the order S is \
         seeded in), and statement (D) names the faces of each flipped polyhedron under a random labelling \
         (any a, b, c and d, e for which the paper's lists apply). The triangulation's validity is checked \
         for every draw. Each cell is the range over the draws of (ours − paper) / paper at that size, ✓ when \
         the paper's value lies inside it (for P1–P10 the range of the draws' averages over the ten problems, \
         seed by seed, as Table 5 gives averages); *within 10 %* is the share of all draws at all sizes within \
         ±10 % of the paper. Sizes n₁…n₅: P1–P11 100–500, P12 50–250.\n\n"
    );
    let mut t = Table::new(&[
        "problems",
        "algorithm",
        "counter",
        "n₁",
        "n₂",
        "n₃",
        "n₄",
        "n₅",
        "inside",
        "within 10 %",
    ]);
    for (cat, i, name, f, c) in test_cells(&[Cat::Random, Cat::P11, Cat::P12]) {
        let seeds = (if cat == Cat::Random { rdraws } else { draws }, Drawn::All);
        let mut cells = vec![cat.name().to_string(), format!("TRSPH{}", i + 1), name.to_string()];
        let (mut inside, mut near, mut all) = (0, 0, 0);
        for row in tests_rows(cat) {
            let p = tests_value(row, c, i);
            let vals = values(cat, row.n, i, f, Some(seeds));
            let (lo, hi, hit) = spread(&vals, p);
            inside += hit as usize;
            near += vals.iter().filter(|&&v| (100.0 * (v - p) / p).abs() <= 10.0).count();
            all += vals.len();
            let range = pct_range(lo, hi);
            cells.push(if hit { format!("{range} ✓") } else { range });
        }
        cells.push(format!("{inside} of 5"));
        cells.push(if all == 0 {
            "—".to_string()
        } else {
            format!("{:.0} %", 100.0 * near as f64 / all as f64)
        });
        t.row(cells);
    }
    s.push_str(&t.render());
    // Each part alone: the envelope over its draws and the five sizes.
    let _ = write!(
        s,
        "\nWhich part of the draw moves a counter: each part drawn alone ({parts} draws each, \
         `PaperSwitches::drawn`), the others as by default; each cell is the range over those draws and \
         the five sizes of (ours − paper) / paper, *all three* that of the draws above.\n\n"
    );
    let mut t = Table::new(&[
        "problems",
        "algorithm",
        "counter",
        "default",
        "hull order alone",
        "side order alone",
        "labels alone",
        "all three",
    ]);
    for (cat, i, name, f, c) in test_cells(&[Cat::P11, Cat::P12]) {
        let envelope = |seeds: Option<(u64, Drawn)>| {
            let pairs: Vec<(f64, f64)> = tests_rows(cat)
                .iter()
                .flat_map(|row| {
                    let p = tests_value(row, c, i);
                    values(cat, row.n, i, f, seeds).into_iter().map(move |v| (v, p))
                })
                .collect();
            diff_range(&pairs)
        };
        let mut cells = vec![cat.name().to_string(), format!("TRSPH{}", i + 1), name.to_string()];
        cells.push(envelope(None));
        for part in super::PARTS {
            cells.push(envelope(Some((parts, part))));
        }
        cells.push(envelope(Some((draws, Drawn::All))));
        t.row(cells);
    }
    s.push_str(&t.render());
    // The ranges the conclusion quotes: (lo, hi) of (ours − paper) / paper in
    // per cent over `seeds` draws (none: the default) at the sizes `at`
    // (indices into the five), and how many of those sizes hold the paper's
    // value inside the draws' range.
    let span = |cat: Cat, i: usize, c: usize, at: std::ops::Range<usize>, seeds: Option<(u64, Drawn)>| {
        let (mut lo, mut hi, mut inside) = (f64::INFINITY, f64::NEG_INFINITY, 0);
        for row in &tests_rows(cat)[at] {
            let (l, h, hit) = spread(
                &values(cat, row.n, i, TEST_COUNTERS[c].1, seeds),
                tests_value(row, c, i),
            );
            inside += hit as usize;
            lo = lo.min(l);
            hi = hi.max(h);
        }
        (lo, hi, inside)
    };
    let pc = |(lo, hi, _): (f64, f64, usize)| format!("{lo:+.1} … {hi:+.1} %");
    let all = Some((draws, Drawn::All));
    let part = |d| Some((parts, d));
    let (lop2, lop2_draw) = (span(Cat::P12, 1, 0, 0..5, None), span(Cat::P12, 1, 0, 0..5, all));
    let lop2_hull = span(Cat::P12, 1, 0, 0..5, part(Drawn::HullOrder));
    let lop2_labels = span(Cat::P12, 1, 0, 0..5, part(Drawn::Labels));
    // How far `seeds` draws move counter `c` of TRSPH(i+1) from our default:
    // the largest |draw − default| / default in per cent over the five sizes.
    let moved = |cat: Cat, i: usize, c: usize, seeds: u64| {
        let f = TEST_COUNTERS[c].1;
        let mut m: f64 = 0.0;
        for row in tests_rows(cat) {
            let d = value(cat, row.n, i, PaperSwitches::OFF, f);
            for sw in drawn_switches(seeds, Drawn::All) {
                let v = value(cat, row.n, i, sw, f);
                if d != 0.0 && v.is_finite() {
                    m = m.max((100.0 * (v - d) / d).abs());
                }
            }
        }
        m
    };
    let p12_others = [(0, 0), (2, 0), (0, 1), (1, 1), (2, 1)]
        .iter()
        .map(|&(i, c)| moved(Cat::P12, i, c, draws))
        .fold(0.0, f64::max);
    let random2 = (0..3).map(|c| moved(Cat::Random, 1, c, rdraws)).fold(0.0, f64::max);
    let ntf3 = span(Cat::P11, 2, 2, 1..5, all);
    let ltp3 = span(Cat::P11, 2, 1, 0..5, all);
    let exact_p11 = !r.p11_arith.is_empty()
        && r.p11_arith.iter().all(|(n, i, st)| {
            problem(r, 11, *n).is_some_and(|p| {
                let e = &p.sph(*i).stats;
                (e.lop, e.ltp, e.ntf) == (st.lop, st.ltp, st.ntf)
            })
        });
    let _ = writeln!(
        s,
        "\nWhat this shows: **P12's LOP2** goes from {} by default to {} under the draws (the paper's value \
         inside the draws' range at {} of 5 sizes), while they move every other P12 counter of TRSPH1–3 \
         (LOP1, LOP3 and the LTPs, whose small differences the arithmetic explains) by at most \
         {p12_others:.1} % from our default, and the random problems' TRSPH2 averages by at most \
         {random2:.1} %. Neither part alone does it (hull order alone {}, labels alone {}): both orders \
         together, with the text's rule (\"not yet in S\") unchanged. So Table 11's LOP2 is TRSPH2 with its \
         T_I met and its flipped polyhedra labelled in another order than ours, which §4 leaves to the \
         implementation (its doubly linked list of boundary faces and its face records); TRSPH2, which \
         seeds S with the newest faces on top, is the one algorithm of the three that order moves on P12. \
         **P11's NTF3** stays {} at n = 200–500 under every draw (inside at {} of 4 sizes), with LTP3 within \
         {}: not an effect of the order. Nor of the arithmetic: P11's coordinates are small integers, on which \
         the paper's floating point decides every test exactly, and in the paper's arithmetic (EPS = \
         {PAPER_TOLERANCE:e}) TRSPH1–3 give {} counts on P11 as exactly. It stays unexplained (see *Not \
         reproduced, or not explained*).",
        pc(lop2),
        pc(lop2_draw),
        lop2_draw.2,
        pc(lop2_hull),
        pc(lop2_labels),
        pc(ntf3),
        ntf3.2,
        pc(ltp3),
        if exact_p11 { "the same" } else { "other" },
    );
    s
}

/// TRSPH*i* with statement (D) pushing faces that are on S already
/// ([`Repush`]): Tables 5, 8 and 11, exact and (P12) in the paper's arithmetic.
fn repush_section(r: &Results) -> String {
    let repushes = [Repush::Never, Repush::Coplanar, Repush::Always];
    let sw = |repush| PaperSwitches {
        repush,
        ..PaperSwitches::OFF
    };
    // The count under `repush` at size n: the average over P1–P10, the one
    // problem, or (`eps`) P12 at the paper's tolerance.
    let count = |cat: Cat, eps: bool, n: usize, i: usize, repush: Repush, f: fn(&tetflip_core::Stats) -> u64| {
        if eps {
            return r
                .arith
                .iter()
                .find(|a| a.n == n && a.alg == i && a.tol == PAPER_TOLERANCE && a.repush == repush)
                .map_or(f64::NAN, |a| f(&a.stats) as f64);
        }
        let v: Vec<f64> = cat.problems().map(|k| trsph_count(r, k, n, i, sw(repush), f)).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let mut s = String::from(
        "\n**Faces pushed again while on S.** Statement (D) pushes a face of the flipped polyhedron \"if it is an \
         interior face and it is not yet in S\". A third switch (`PaperSwitches::repush`) pushes it even when it \
         is, so that it is tested once more: never (the text, default), only after the co-planar swaps of §5 (2-2 \
         on the hull, 4-4), whose lists of faces to put on S the paper gives apart from statement (D), or after \
         every swap. Everything else is the default order. Each cell is the range over the five sizes of (ours − \
         paper) / paper; *P12, EPS* is P12 in the paper's arithmetic (EPS = 1e-10, see *P12 in the paper's \
         arithmetic*).\n\n",
    );
    let mut t = Table::new(&[
        "problems",
        "algorithm",
        "counter",
        "never (default)",
        "after co-planar swaps",
        "after every swap",
    ]);
    for (cat, eps) in [
        (Cat::Random, false),
        (Cat::P11, false),
        (Cat::P12, false),
        (Cat::P12, true),
    ] {
        for (cat, i, name, f, c) in test_cells(&[cat]) {
            let mut cells = vec![
                if eps {
                    "P12, EPS".to_string()
                } else {
                    cat.name().to_string()
                },
                format!("TRSPH{}", i + 1),
                name.to_string(),
            ];
            for &rp in &repushes {
                cells.push(diff_range(
                    &tests_rows(cat)
                        .iter()
                        .map(|row| (count(cat, eps, row.n, i, rp, f), tests_value(row, c, i)))
                        .collect::<Vec<_>>(),
                ));
            }
            t.row(cells);
        }
    }
    s.push_str(&t.render());
    // P12 in the paper's arithmetic, LOP per size under each choice.
    let _ = writeln!(
        s,
        "\nP12 at EPS = 1e-10, LOP*i* (ours under never / after co-planar swaps / after every swap, and the \
         paper's):\n"
    );
    let mut t = Table::new(&["n", "LOP1", "paper", "LOP2", "paper", "LOP3", "paper"]);
    let mut exact1 = 0;
    for row in &paper::TABLE11 {
        let mut cells = vec![row.n.to_string()];
        for i in 0..3 {
            let v: Vec<String> = repushes
                .iter()
                .map(|&rp| num(count(Cat::P12, true, row.n, i, rp, |x| x.lop), Fmt::Int))
                .collect();
            if i == 0 && count(Cat::P12, true, row.n, 0, Repush::Coplanar, |x| x.lop) == row.lop[0] {
                exact1 += 1;
            }
            cells.push(v.join(" / "));
            cells.push(num(row.lop[i], Fmt::Int));
        }
        t.row(cells);
    }
    s.push_str(&t.render());
    let _ = writeln!(
        s,
        "\nWhat this shows: pushing again after the co-planar swaps reproduces Table 11's LOP1 **exactly** at {exact1} \
         of 5 sizes in the paper's arithmetic (at n = 200 it is off by the one extra flip of LTP1, 4801 against \
         4800, and the two tests that flip brings), moves the random problems' LOP1 by less than 0.3 % (only P8–P10, \
         whose points lie on planes, have co-planar swaps) and brings P11's LOP1 from −10…−12 % to −2…−4 % with \
         LTP1 and NTF1 unchanged: the paper's TRSPH1 evidently put the faces of §5's lists on S without the \
         \"not yet in S\" test. Pushing again after every swap is ruled out for TRSPH1 by the random problems \
         (LOP1 +8…+11 %, where the default agrees within 3.1 %). For TRSPH2 on P12, pushing again after every swap \
         also brings LOP2 near the paper's (within +1…+6 % in its arithmetic, from −12…−16 %; TRSPH1 and TRSPH3 \
         stay within 0.2 % under it there), but on P11 and the random problems it moves TRSPH2 and TRSPH3 away \
         from Tables 5 and 8, so no one re-push rule fits every table; the draws of the open orders above bring \
         P12's LOP2 as near with the text's rule and leave the other tables where they were, which makes the \
         order, not a re-push, the explanation. The default stays the text's rule."
    );
    s
}

/// Tables 14–16 (TRMMSA1) and 8, 11 (TRSPH*i*, P11 and P12) under the
/// experiment-only switches: the counting of Fig. 6(iii) faces and the order of
/// step (A)'s pushes.
fn switches_section(r: &Results) -> String {
    use tetflip_core::PaperSwitches;
    let all = std::iter::once(PaperSwitches::default()).chain(super::SWITCHES);
    let mut s = String::from(
        "Two choices the paper leaves open, made switchable for this experiment \
         (`tetflip_core::PaperSwitches`; the default is the documented behaviour): **Fig. 6(iii) → NTF** counts a \
         face whose four points a, b, d, e are co-planar with the quadrilateral adbe not convex (one \
         triangulation only) as non-transformable, where by default TRMMSA counts it locally optimal; \
         **reversed step (A) push** pushes the faces a new vertex sees in the reverse of the order they are \
         found. Each cell is the range over the paper's five sizes of (ours − paper) / paper.\n\n\
         **TRMMSA1 (Tables 14–16)**:\n\n",
    );
    let mut t = Table::new(&["problems", "switches", "NTET1", "LOP1", "LTP1", "NTF1"]);
    for cat in [Cat::Random, Cat::P11, Cat::P12] {
        for sw in all.clone() {
            let get = |n: usize, f: &dyn Fn(&tetflip_core::Stats) -> u64| {
                value(r, cat, n, &|p| {
                    if sw == PaperSwitches::default() {
                        f(&p.sa(0).stats) as f64
                    } else {
                        r.switched
                            .iter()
                            .find(|x| x.k == p.k && x.n == p.n && x.run == 3 && x.switches == sw)
                            .map_or(f64::NAN, |x| f(&x.stats) as f64)
                    }
                })
            };
            let rows = sa_rows(cat);
            let col = |f: &dyn Fn(&tetflip_core::Stats) -> u64, pv: &dyn Fn(&paper::SaRow) -> f64| {
                diff_range(&rows.iter().map(|row| (get(row.n, f), pv(row))).collect::<Vec<_>>())
            };
            t.row(vec![
                cat.name().to_string(),
                switch_name(sw).to_string(),
                col(&|x| x.ntet as u64, &|row| row.ntet),
                col(&|x| x.lop, &|row| row.lop),
                col(&|x| x.ltp, &|row| row.ltp),
                col(&|x| x.ntf, &|row| row.ntf),
            ]);
        }
    }
    s.push_str(&t.render());
    s.push_str(&trsph_orders(r));
    s.push_str(
        "\nWhat this shows (all counts are deterministic): on **P11, Table 15**, counting the Fig. 6(iii) faces \
         as non-transformable moves LOP1 from +18…+39 % to within −4…+8 % of the paper and NTF1 from −49…−57 % \
         to −21…+10 %, and together with the reversed push order LTP1 comes within −0.5…+1.9 % (NTET1 within \
         0.4 %): the paper's code evidently counted those faces as NTF, and Table 15 is explained by that \
         counting and the push order, not by a different triangulation. On the random problems (Table 14) \
         the same counting brings LOP1 from +0.5…+5.2 % to −4.2…−0.2 %; P12 (Table 16) has next to no \
         Fig. 6(iii) faces and is unchanged. The default stays the paper's own reading (Lemma 1(c), §5: such a \
         face has one triangulation, so it is locally optimal); the switch changes only which counter a face \
         goes to. For TRSPH*i* (second table) the order choices move LOP and NTF by up to ±15 % \
         while TRSPH1's LTP1 on P11 stays Table 8's under all 24 (the same flips, tested in another order): P11's \
         LOP1 (−10…−12 % by default) comes within 3.0 % under one combination (boundary list with new faces at \
         the tail, (D) in record order, side faces pushed) and NTF1 (−15…−23 %) within 10.2 % under another, and \
         the paper's NTF1 lies inside the range the 24 orders span at all five sizes: P11's differences are \
         push-order effects, not a different triangulation. Pushing the side faces is ruled out for the paper's \
         TRSPH1 by P12, where it puts LOP1 21–23 % above the paper while the default agrees within 0.2 %; \
         without it, statement (D) in record order alone brings P11's NTF1 to +2…+17 % and LOP1 to −7 %. **P12's \
         LOP2** (−12…−16 %) moves by less than 0.5 % under every combination and under the paper's arithmetic \
         (see *P12 in the paper's arithmetic*), while TRSPH3, the same T_I with its faces stacked the other way, \
         agrees within 1 % and LTP2 agrees: T_I and the flips are the paper's, and none of these fixed orders is the paper's \
         (two more seedings of S tried outside this report, a face's FC place taken from when it became \
         interior or from its latest appearance, gave 1,442 and 1,413 at n = 50 against the paper's 1,608); \
         the draws of the next table find it in the order. **P11's NTF3** (+9…+29 %) comes within 16 % at \
         best.\n",
    );
    s.push_str(&drawn_orders(r));
    s.push_str(&repush_section(r));
    s.push('\n');
    s
}

/// The final sweep's time, apart from TIM (which the tables give without it).
fn sweep_times(r: &Results) -> String {
    let mut t = Table::new(&["problems", "algorithm", "n₁", "n₂", "n₃", "n₄", "n₅", "all sizes"]);
    let cats = [("P1–P10", Cat::Random), ("P11", Cat::P11), ("P12", Cat::P12)];
    for (name, cat) in cats {
        for (alg, run) in [("TRSPH1", 0usize), ("TRSPH2", 1), ("TRSPH3", 2), ("TRMMSA1", 3)] {
            let ps: Vec<&PaperProblem> = r
                .problems
                .iter()
                .filter(|p| match cat {
                    Cat::Random => p.k <= 10,
                    Cat::P11 => p.k == 11,
                    Cat::P12 => p.k == 12,
                })
                .collect();
            let share = |f: &dyn Fn(&PaperProblem) -> bool| {
                let (sw, tim) = ps
                    .iter()
                    .filter(|p| f(p))
                    .map(|p| (p.runs[run].stats.tsweep, p.runs[run].stats.tim))
                    .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
                if tim > 0.0 {
                    format!("{:.1} %", 100.0 * sw / tim)
                } else {
                    "—".to_string()
                }
            };
            let mut cells = vec![name.to_string(), alg.to_string()];
            let sizes = paper_sizes(match cat {
                Cat::Random => 1,
                Cat::P11 => 11,
                Cat::P12 => 12,
            });
            for n in sizes {
                cells.push(share(&|p| p.n == n));
            }
            cells.push(share(&|_| true));
            t.row(cells);
        }
    }
    let head = "The core ends every TRSPH*i* / TRMMSA*i* run with a sweep over all interior faces that the \
                paper's algorithms do not have (it re-pushes a face only if statement (D) missed one; see \
                Certification for how many it found). It costs a scan of every face, so the TIM columns of \
                the tables, Fig. 7 and the fits are **TIM less the sweep** (the paper's TIM), and the sweep is \
                given here, as a share of the whole run (sum of the sweep times over the sum of the run times, \
                medians of the repeated runs). The sizes n₁…n₅ are the paper's: 100…500 for P1–P11, \
                50…250 for P12:\n\n";
    volatile(&format!("{head}{}\n", t.render()))
}

/// The certification summary.
fn certification(r: &Results) -> String {
    let runs = r.problems.len() * RUNS.len() + r.scaling.len();
    let sweeps: u64 = r
        .problems
        .iter()
        .flat_map(|p| p.runs.iter())
        .chain(r.scaling.iter().map(|x| &x.rec))
        .map(|x| x.stats.nsweep)
        .sum();
    let mut s = format!(
        "Every result was certified with `tetflip_core::certificate::certify` (exact predicates): {runs} \
         triangulations ({} paper problems × {} runs: {}; plus {} scaling runs). Requirements: valid \
         triangulation of the convex hull; TRSPH*i* pseudo-locally optimal and TRSPH1 Delaunay; TRMMSA*i* and \
         MSA3a SA-locally optimal (`sa_violations` = 0); MSA3a ≥ MSADe1.\n\n",
        r.problems.len(),
        RUNS.len(),
        RUNS.join(", "),
        r.scaling.len()
    );
    if r.failures.is_empty() {
        s.push_str("**Result: all requirements hold.**\n");
    } else {
        let _ = writeln!(s, "**Result: {} failure(s):**\n", r.failures.len());
        for f in &r.failures {
            let _ = writeln!(s, "- {f}");
        }
    }
    let _ = writeln!(
        s,
        "\nThe core's final safety sweep (faces re-pushed after the paper's algorithm stopped) re-pushed {sweeps} \
         face(s) in total over all these runs{}.",
        if sweeps == 0 {
            " (so the paper's algorithms alone reached every result)"
        } else {
            ""
        }
    );
    s
}

/// The whole document.
pub fn document(r: &Results, env: &Environment) -> String {
    let mut d = String::new();
    d.push_str("# Reproduction of §7 of Joe (1989)\n\n");
    d.push_str(
        "B. Joe, *Three-dimensional triangulations from local transformations*, SIAM J. Sci. Stat. Comput. 10 \
         (1989), 718–741, §7 (Tables 4–16, Fig. 7), re-run with tetflip on this machine. This file is generated \
         by `tetflip experiment paper`; do not edit it by hand.\n\n",
    );
    d.push_str(&volatile(&format!(
        "- Machine: {} ({} logical cores as listed in /proc/cpuinfo; the runs are single-threaded)\n\
         - Date: {}\n\
         - Command: `{}`\n\
         - Build profile: {}\n\
         - Wall time of the measurements: {:.1} s\n\
         - Load average (1 min) before / after: {} / {} (other work on the machine slows the timings)\n",
        env.cpu, env.cores, env.date, env.command, env.profile, env.wall_s, env.load.0, env.load.1
    )));
    let _ = writeln!(
        d,
        "- Mode: {}\n",
        if r.quick {
            format!(
                "**quick** (`--quick`: the 60 paper problems with all seven runs, scaling study only at n = {:?} \
                 (P1–P10), {:?} (P11), {:?} (P12))",
                QUICK_RANDOM, QUICK_P11, QUICK_P12
            )
        } else {
            "full".to_string()
        }
    );
    d.push_str(
        "## How to read this\n\n\
         - Cells of the form `ours / paper` show our value first and the paper's second.\n\
         - Averages “of P1–P10” are over the ten random problems at each n, as in the paper.\n\
         - Timing columns are in separate tables marked “times”: the paper's are CPU seconds on a Sun 3/50 \
           (MC68881, f77 without optimization); ours are seconds of wall time on this machine (see the header), \
           each the median of several runs (5 at the paper's sizes, 3 for the scaling runs up to n = 3000, \
           1 above and in `--quick`) since single runs of a few milliseconds are at the mercy of the scheduler, \
           and less the core's final sweep, which the paper does not have (its time is reported apart, under \
           *The final sweep's time*); \
           so only trends (the ratio tables and the fitted exponents) are comparable. The time ratios of \
           Tables 6, 9 and 12 are computed from our data.\n\
         - Everything outside the timing tables and the header is deterministic: re-running the command \
           reproduces it exactly (the timing parts are delimited by `volatile` HTML comments).\n\
         - Names: TRSPH*i* = sphere criterion, TRMMSA*i* = max-min solid-angle criterion (§6); *i* = 1 \
           inserts the points one at a time and flips after each, 2/3 flip the initial triangulation T_I with \
           its faces stacked newest-first / oldest-first. LOP = faces found locally optimal, LTP = flips (a 4-4 \
           swap counts once), NTF = faces found non-transformable.\n\n",
    );
    d.push_str("## Why our values differ from the paper's\n\n");
    d.push_str(
        "- **P1–P10 are other point sets.** The random problems use our own seeded generator \
           (`tetflip_core::problems`, SplitMix64, seed `default_seed(k, n)`), not the paper's pseudo-random \
           numbers, which are not published. Per-problem values (e.g. a given P5_300 being non-Delaunay under \
           TRSPH2, or the MSA values of Table 13) therefore differ, and only averages, rates and trends are \
           comparable. P8–P10 also draw the plane positions and the plane of each point with our generator.\n\
         - **P11 and P12 are deterministic** and are compared value by value.\n\
         - **Ties.** P11 (a grid) has no unique Delaunay triangulation, and P12's circle points \
           (cos(iα), sin(iα), 0) are co-circular in exact arithmetic but, rounded to floating point, are not \
           exactly co-circular: many of the in-sphere tests are decided by the rounding. Our predicates are \
           exact on the floating-point coordinates, whereas the paper's tests were computed in floating point, \
           so near-ties break differently and the flip sequence can differ (hence a different LTP1/LOP1 for P12 \
           at equal NTET1). The section *P12 in the paper's arithmetic* shows it: with a tolerance on the \
           in-sphere test, Table 11's LTP1 is reproduced. Nothing else here is tuned to match the paper.\n\
         - **Counting conventions.** LOP and NTF depend on the order in which faces are pushed and tested and on \
           details the paper leaves open (which faces of a flip are pushed, in what order); LTP depends less on \
           them. For TRMMSA*i* a face whose five points admit only one triangulation (Fig. 3, Fig. 6(ii), 6(iii)) \
           counts as locally optimal, as Lemma 1(c) and §5 say it is; only a face whose other triangulation \
           exists but lacks its third tetrahedron (Definition 2(ii)) or its 4-4 partner (Definition 5(ii)) \
           counts as non-transformable. With that reading Table 16 (P12) agrees within 2 % in LOP1, LTP1 and \
           NTF1 and exactly in NTET1 and NFAC1; the paper's code evidently counted the Fig. 6(iii) faces as \
           non-transformable instead, which explains Table 15 (see *Counting and push order switched*). The core's final sweep (see Certification) would add tests the paper does not make; it found \
           nothing to do if its count below is 0.\n\n\
         Checks on the deterministic problems:\n\n",
    );
    d.push_str(&deterministic_facts(r));
    d.push('\n');
    d.push_str("## The paper's examples (Tables 1–3, §2, Conjecture 2)\n\n");
    d.push_str(&paper_examples());
    d.push_str("## Certification\n\n");
    d.push_str(&certification(r));
    d.push('\n');
    d.push_str("## TRSPH*i* on the random problems (Tables 4–6)\n\n");
    d.push_str(&counts_tables(r, Cat::Random, 4));
    d.push_str(&tests_table(r, Cat::Random, 5));
    d.push_str(&ratio_tables(r, Cat::Random, 6));
    d.push_str("## TRSPH*i* on P11 (Tables 7–9)\n\n");
    d.push_str(&counts_tables(r, Cat::P11, 7));
    d.push_str(&tests_table(r, Cat::P11, 8));
    d.push_str(&ratio_tables(r, Cat::P11, 9));
    d.push_str("## TRSPH*i* on P12 (Tables 10–12)\n\n");
    d.push_str(&counts_tables(r, Cat::P12, 10));
    d.push_str(&tests_table(r, Cat::P12, 11));
    d.push_str(&ratio_tables(r, Cat::P12, 12));
    d.push_str("## P12 in the paper's arithmetic (Table 11 with a tolerance)\n\n");
    d.push_str(&paper_arithmetic(r));
    d.push_str("## Problems where TRSPH2 and TRSPH3 do not end Delaunay\n\n");
    d.push_str(&non_delaunay(r));
    d.push_str("## Minimum solid angles (Table 13 and the comparisons of §7)\n\n");
    d.push_str(&msa_section(r));
    d.push_str("## TRMMSA1 (Tables 14–16)\n\n");
    d.push_str(&sa_tables(r, Cat::Random, 14));
    d.push_str(&sa_tables(r, Cat::P11, 15));
    d.push_str(&sa_tables(r, Cat::P12, 16));
    d.push_str("## Counting and push order switched (Tables 8, 11, 14–16)\n\n");
    d.push_str(&switches_section(r));
    d.push_str("## The final sweep's time\n\n");
    d.push_str(&sweep_times(r));
    d.push('\n');
    d.push_str("## Empirical exponents at the paper's sizes\n\n");
    d.push_str(&paper_size_exponents(r));
    d.push('\n');
    d.push_str("## Fig. 7: n versus TIM1\n\n");
    let _ = writeln!(
        d,
        "Redrawn from our timings (milliseconds on this machine, TIM less the final sweep, medians): left \
         TRSPH1, right TRMMSA1; ○ average of P1–P10, □ P11, + P12. Dashed, in lighter colours: the paper's \
         TIM1 columns of Tables 4, 7, 10 and 14–16, multiplied by one factor per panel (shown in the legend) \
         that makes its P1–P10 average at n = 500 meet ours, so that the shapes and the relative positions of \
         the curves can be compared.\n\n\
         ![Fig. 7]({FIG7_FILE})\n"
    );
    d.push_str(&fig7_text(r));
    d.push('\n');
    d.push_str("## Not reproduced, or not explained\n\n");
    d.push_str(
        "- **The §4 face hash table's statistics on P12.** The table itself is built \
           (`tetflip_core::paper::hash_table`: HT with direct chaining, FC records, h(a, b, c) = (a n² + b n + c) \
           mod M with M the smallest prime ≥ 1.5 n, the avail list), replayed with every tetrahedron a run makes \
           and unmakes and every face the algorithm reads (statement (D)'s faces, a popped face's configuration); \
           `docs/face-hash-table.md` (from `cargo run --release -p tetflip-core --example face_hash`) gives its \
           averages: on P1–P11 1.79 / 2.83 / 3.43 for TRSPH1–3 and 1.77 / 3.78 / 4.61 for TRMMSA1–3, within the \
           paper's ≤ 2.0 / 4.7 / 6.1. On P12 at n = 250 the replay gives 10.9–11.2 for TRSPH1–3 and 9.2 for \
           TRMMSA1 where the paper reports up to 8.2, and 16.4 / 11.5 for TRMMSA2/3 against 19.7; replaying the \
           swaps as record updates in place gives 4.3–7.3, 4.4 and 16.6 / 10.7 instead: the paper's 8.2 lies \
           between the two models, its 19.7 is 16 % above both for TRMMSA2 and nearly twice both for TRMMSA3; \
           which searches its swap made the text does not say.\n\
         - **LTP1 of P12 at n = 200** is 4801 against the paper's 4800 in the paper's arithmetic, at every \
           tolerance tried (exact: 4886): within 1, as at the other four sizes exactly.\n\
         - **TRSPH3's NTF3 on P11** (+9…+29 %) comes within 16 % at best under the fixed order choices, \
           moves away under the re-push rules, and stays 16–33 % above the paper at n = 200–500 under every \
           draw of the open orders (*The open orders drawn at random*), with LTP3 within −1…+4 % and LOP3 \
           within −4…+1 % of the paper; P11's integer coordinates make the paper's floating point exact, and \
           its arithmetic with a tolerance gives our counts. Not the order and not the arithmetic: the paper's \
           TRSPH3 met 16–33 % fewer non-transformable faces on the same grid by a path we could not find. \
           (TRSPH2's LOP2 on P12, −12…−16 % by default and listed here before, is the order: see that \
           section.)\n\n",
    );
    d.push_str("## Scaling beyond the paper\n\n");
    d.push_str(&scaling_section(r));
    d.push_str("## What the time exponents say\n\n");
    d.push_str(&exponent_summary(r));
    d
}

/// Fig. 7 from our TIM1 values, in milliseconds.
pub fn fig7(r: &Results) -> String {
    let panels: Vec<Panel> = [false, true]
        .into_iter()
        .map(|sa| {
            let f = fig7_scale(r, sa);
            let mut series = Vec::new();
            for (cat, marker, color, light) in [
                (Cat::Random, Marker::Circle, "#1f4e9c", "#7f9fd0"),
                (Cat::P11, Marker::Square, "#b8400e", "#e0a080"),
                (Cat::P12, Marker::Plus, "#1b7a2e", "#80c090"),
            ] {
                let ours: Vec<(f64, f64)> = cat
                    .sizes()
                    .iter()
                    .map(|&n| (n as f64, 1e3 * value(r, cat, n, &|p| fig7_tim(p, sa))))
                    .filter(|q| q.1.is_finite())
                    .collect();
                let paper: Vec<(f64, f64)> = paper_tim1(cat, sa).into_iter().map(|(n, t)| (n, t * f)).collect();
                series.push(Series {
                    label: format!("{} (ours)", cat.name()),
                    marker,
                    color,
                    points: ours,
                    dashed: false,
                });
                if f.is_finite() {
                    series.push(Series {
                        label: format!("{} (paper × {f:.3})", cat.name()),
                        marker,
                        color: light,
                        points: paper,
                        dashed: true,
                    });
                }
            }
            Panel {
                title: if sa { "TRMMSA1" } else { "TRSPH1" }.into(),
                series,
            }
        })
        .collect();
    svg::figure(
        &panels,
        "n",
        "TIM1 (ms, this machine)",
        "Fig. 7 of Joe (1989) redrawn: n versus TIM1. ○ average of P1–P10, □ P11, + P12; dashed: the paper's \
         (Sun 3/50 seconds), scaled so its P1–P10 average at n = 500 meets ours.",
    )
}

/// Our TIM1 (TRSPH1 or TRMMSA1, without the final sweep), in seconds.
fn fig7_tim(p: &PaperProblem, sa: bool) -> f64 {
    if sa {
        paper_tim(&p.sa(0).stats)
    } else {
        paper_tim(&p.sph(0).stats)
    }
}

/// The paper's TIM1 (seconds) of a category, TRSPH1 or TRMMSA1: `(n, TIM1)`.
fn paper_tim1(cat: Cat, sa: bool) -> Vec<(f64, f64)> {
    if sa {
        sa_rows(cat).iter().map(|x| (x.n as f64, x.tim)).collect()
    } else {
        counts_rows(cat).iter().map(|x| (x.n as f64, x.tim[0])).collect()
    }
}

/// Milliseconds of ours per second of the paper's: the ratio of the P1–P10
/// averages of TIM1 at n = 500 (NaN where ours is missing).
fn fig7_scale(r: &Results, sa: bool) -> f64 {
    let ours = 1e3 * value(r, Cat::Random, 500, &|p| fig7_tim(p, sa));
    let paper = paper_tim1(Cat::Random, sa)
        .into_iter()
        .find(|q| q.0 == 500.0)
        .map_or(f64::NAN, |q| q.1);
    ours / paper
}

/// The text under Fig. 7: where P11 sits against the random average at n = 500,
/// in time and in faces tested, ours and the paper's.
fn fig7_text(r: &Results) -> String {
    let tests = |p: &PaperProblem, sa: bool| {
        let s = if sa { &p.sa(0).stats } else { &p.sph(0).stats };
        (s.lop + s.ltp + s.ntf) as f64
    };
    let mut s = String::new();
    for sa in [false, true] {
        let name = if sa { "TRMMSA1" } else { "TRSPH1" };
        let ours_t = value(r, Cat::P11, 500, &|p| fig7_tim(p, sa)) / value(r, Cat::Random, 500, &|p| fig7_tim(p, sa));
        let pt = |cat: Cat| {
            paper_tim1(cat, sa)
                .into_iter()
                .find(|q| q.0 == 500.0)
                .map_or(f64::NAN, |q| q.1)
        };
        let paper_t = pt(Cat::P11) / pt(Cat::Random);
        let ours_c = value(r, Cat::P11, 500, &|p| tests(p, sa)) / value(r, Cat::Random, 500, &|p| tests(p, sa));
        let pc = |cat: Cat| {
            if sa {
                sa_rows(cat)
                    .iter()
                    .find(|x| x.n == 500)
                    .map_or(f64::NAN, |x| x.lop + x.ltp + x.ntf)
            } else {
                tests_rows(cat)
                    .iter()
                    .find(|x| x.n == 500)
                    .map_or(f64::NAN, |x| x.lop[0] + x.ltp[0] + x.ntf[0])
            }
        };
        let paper_c = pc(Cat::P11) / pc(Cat::Random);
        let (ours_pt, paper_pt) = (ours_t / ours_c, paper_t / paper_c);
        let _ = writeln!(
            s,
            "- {name} at n = 500: P11's TIM1 is {ours_t:.2}× the P1–P10 average here, {paper_t:.2}× in the paper; \
             its faces tested (LOP + LTP + NTF) are {ours_c:.2}× the average here, {paper_c:.2}× in the paper; so \
             one test costs {ours_pt:.2}× as much on P11 as on the random problems here, {paper_pt:.2}× in the \
             paper. {}",
            if (ours_pt / paper_pt - 1.0).abs() <= 0.2 {
                "Within 20 %, P11 sits where the paper puts it, and for the reason the counts give."
            } else if ours_pt > paper_pt {
                "A test costs relatively more on P11 here. A likely cause (not separately timed): on the grid \
                 many orientation and in-sphere determinants are exactly zero, which the floating-point filter \
                 cannot certify, so they fall through to exact arithmetic, where the paper's floating-point \
                 tests cost the same on every input."
            } else {
                "A test costs relatively less on P11 here than in the paper."
            }
        );
    }
    volatile(&s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(utc_date(0), "1970-01-01 00:00 UTC");
        assert_eq!(utc_date(951_782_400), "2000-02-29 00:00 UTC");
        assert_eq!(utc_date(1_700_000_000), "2023-11-14 22:13 UTC");
    }

    #[test]
    fn volatile_regions() {
        assert_eq!(volatile("x\n"), "<!-- volatile:begin -->\nx\n<!-- volatile:end -->\n");
    }
}
