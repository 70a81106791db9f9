//! `tetflip experiment paper --quick`: the document is complete, the figure is
//! written next to it, and everything outside the timing parts is reproducible.

use std::fs;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_tetflip");

/// The document without its volatile (timing, machine, command) regions.
fn masked(doc: &str) -> String {
    let mut out = String::new();
    let mut skip = false;
    for line in doc.lines() {
        match line {
            "<!-- volatile:begin -->" => {
                assert!(!skip, "nested volatile region");
                skip = true;
            }
            "<!-- volatile:end -->" => {
                assert!(skip, "unbalanced volatile region");
                skip = false;
            }
            _ if !skip => {
                out.push_str(line);
                out.push('\n');
            }
            _ => {}
        }
    }
    assert!(!skip, "unterminated volatile region");
    out
}

#[test]
fn quick_paper_experiment_is_complete_and_deterministic() {
    let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
    // The two runs go side by side to keep the test short.
    let children: Vec<_> = dirs
        .iter()
        .map(|d| {
            Command::new(BIN)
                .args(["experiment", "paper", "--quick", "--out"])
                .arg(d.path().join("r.md"))
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("run tetflip")
        })
        .collect();
    let mut docs = Vec::new();
    for (child, dir) in children.into_iter().zip(&dirs) {
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{err}");
        // Not a terminal: one progress line per step.
        assert!(err.contains("] 1/") && err.contains("P12 n=250"), "{err}");
        let doc = fs::read_to_string(dir.path().join("r.md")).unwrap();
        let svg = fs::read_to_string(dir.path().join("fig7.svg")).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("<circle") && svg.contains("TRSPH1") && svg.contains("TRMMSA1"));
        // Our three curves and the paper's three (dashed) in each panel.
        assert_eq!(svg.matches("(paper × ").count(), 6, "{svg}");
        docs.push(doc);
    }
    let doc = &docs[0];
    for no in 4..=16 {
        assert!(doc.contains(&format!("**Table {no}**")), "Table {no} missing");
    }
    for s in [
        "![Fig. 7](fig7.svg)",
        "Mode: **quick**",
        "Build profile:",
        "Machine:",
        "| 100 | 288 / 288 (=) |",
        "Problems where TRSPH2 and TRSPH3 do not end Delaunay",
        "**non-Delaunay, of 60**",
        "MSA1 > MSA2",
        "Fitted exponents",
        "**Result: all requirements hold.**",
        "Why our values differ",
        // Table 11 in the paper's arithmetic: LTP1 per tolerance (n = 100: paper 1,199, exact 1,230).
        "P12 in the paper's arithmetic",
        "| 100 | 1,199 | 1,230 |",
        "differs from the paper's by one flip only: 4801 vs 4800 at n = 200",
        // The one problem where TRMMSA3 and TRMMSA1 reach different SA-local optima.
        "**Where MSA3 ≠ MSA1: P8_500.**",
        "counts 0 and 0 violations",
        // Tables 1-3 and the five points of section 2, recomputed.
        "| Table 2, left | 17 | yes | no | yes | 6 |",
        "| Table 2, right | 13 | yes | yes | yes | 0 |",
        "are exactly these. TRSPH1 on these points builds Table 2 (right)",
        "TRSPH1 builds Fig. 1(ii), TRMMSA1 Fig. 1(i).",
        "Conjecture 2 and the note added in proof",
        // The final sweep apart, the fits separately, Fig. 7 with the paper's curves.
        "## The final sweep's time",
        "## What the time exponents say",
        "(5 × m × m grids, n = 980 … 2,000)",
        "Dashed, in lighter colours: the paper's",
        // Table 15 explained by the counting of Fig. 6(iii) faces (and the push order).
        "| P11 | default | -0.7 … +0.0 % | +17.5 … +38.6 % | -0.8 … +12.1 % | -57.3 … -48.7 % |",
        "| P11 | Fig. 6(iii) → NTF | -0.7 … +0.0 % | -4.0 … +8.2 % | -0.8 … +12.1 % | -21.3 … +10.1 % |",
        "| P11 | both | -0.4 … +0.0 % | -8.1 … +4.0 % | -0.5 … +1.9 % | -16.6 … +0.9 % |",
    ] {
        assert!(doc.contains(s), "{s:?} missing");
    }
    let (a, b) = (masked(&docs[0]), masked(&docs[1]));
    assert!(a.contains("**Table 5**") && !a.contains("TIM1 ours"));
    assert_eq!(a, b, "non-timing parts differ between two runs");
    assert_ne!(
        docs[0], docs[1],
        "the command line (temporary directory) at least differs"
    );
}

#[test]
fn paper_experiment_usage_errors() {
    let d = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .args(["experiment", "paper", "--quick", "--out"])
        .arg(d.path().join("r.txt"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = Command::new(BIN).args(["experiment", "nope"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}
