//! Markdown tables and number formatting for the reproduction document.

/// How a number is printed.
#[derive(Clone, Copy, Debug)]
pub enum Fmt {
    /// Rounded to an integer, with thousands separators (the paper's `3,568`).
    Int,
    /// Fixed number of decimals.
    Dec(usize),
    /// Significant digits (scientific notation for very small or large magnitudes).
    Sig(usize),
}

/// `v` formatted as `f`.
pub fn num(v: f64, f: Fmt) -> String {
    if !v.is_finite() {
        return "—".to_string();
    }
    match f {
        Fmt::Int => group(v.round() as i64),
        Fmt::Dec(d) => format!("{v:.d$}"),
        Fmt::Sig(s) => sig(v, s),
    }
}

fn group(v: i64) -> String {
    let digits = v.unsigned_abs().to_string();
    let mut out = String::new();
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(ch);
    }
    if v < 0 {
        format!("-{out}")
    } else {
        out
    }
}

fn sig(v: f64, s: usize) -> String {
    let s = s.max(1);
    if v == 0.0 {
        return "0".to_string();
    }
    let e = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&e) {
        format!("{v:.*e}", s - 1)
    } else {
        let d = (s as i32 - 1 - e).max(0) as usize;
        format!("{v:.d$}")
    }
}

/// A cell showing our value beside the paper's and the difference:
/// `ours / paper (±d %)`, `(=)` where they agree to the printed digits.
pub fn pair(ours: f64, paper: f64, f: Fmt) -> String {
    let (o, p) = (num(ours, f), num(paper, f));
    format!("{o} / {p} ({})", difference(ours, paper, o == p))
}

/// (ours − paper) / paper in per cent, or `=` when `same`; the plain difference
/// where the paper's value is 0.
fn difference(ours: f64, paper: f64, same: bool) -> String {
    if same || !ours.is_finite() || !paper.is_finite() {
        return if same { "=".to_string() } else { "—".to_string() };
    }
    if paper == 0.0 {
        let d = ours - paper;
        return format!("{}{}", if d > 0.0 { "+" } else { "" }, sig(d, 3));
    }
    let d = 100.0 * (ours - paper) / paper;
    if d.abs() >= 0.05 {
        format!("{d:+.1} %")
    } else {
        format!("{}{} %", if d > 0.0 { "+" } else { "" }, sig(d, 2))
    }
}

/// A Markdown table.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headers.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Table {
        Table {
            header: header.iter().map(|h| h.as_ref().to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Append a row (padded or truncated to the number of columns).
    pub fn row(&mut self, mut cells: Vec<String>) {
        cells.resize(self.header.len(), String::new());
        self.rows.push(cells);
    }

    /// The table as GitHub-flavoured Markdown: first column left-aligned, the
    /// others right-aligned.
    pub fn render(&self) -> String {
        let esc = |s: &str| s.replace('|', "\\|");
        let mut out = String::new();
        out.push_str(&format!(
            "| {} |\n",
            self.header.iter().map(|h| esc(h)).collect::<Vec<_>>().join(" | ")
        ));
        let align: Vec<&str> = (0..self.header.len())
            .map(|i| if i == 0 { ":---" } else { "---:" })
            .collect();
        out.push_str(&format!("|{}|\n", align.join("|")));
        for r in &self.rows {
            out.push_str(&format!(
                "| {} |\n",
                r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | ")
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats() {
        assert_eq!(num(3568.4, Fmt::Int), "3,568");
        assert_eq!(num(1234567.0, Fmt::Int), "1,234,567");
        assert_eq!(num(12.0, Fmt::Int), "12");
        assert_eq!(num(504.0, Fmt::Dec(1)), "504.0");
        assert_eq!(num(0.00565, Fmt::Sig(3)), "0.00565");
        assert_eq!(num(10.44, Fmt::Sig(3)), "10.4");
        assert_eq!(num(1.234e-7, Fmt::Sig(3)), "1.23e-7");
        assert_eq!(num(f64::NAN, Fmt::Int), "—");
        assert_eq!(pair(3568.0, 3570.0, Fmt::Int), "3,568 / 3,570 (-0.1 %)");
        assert_eq!(pair(288.0, 288.0, Fmt::Int), "288 / 288 (=)");
        assert_eq!(pair(1613.0, 1834.0, Fmt::Int), "1,613 / 1,834 (-12.1 %)");
        assert_eq!(pair(3.0, 0.0, Fmt::Int), "3 / 0 (+3.00)");
    }

    #[test]
    fn markdown() {
        let mut t = Table::new(&["a", "b"]);
        t.row(vec!["x".into(), "1|2".into()]);
        t.row(vec!["y".into()]);
        assert_eq!(t.render(), "| a | b |\n|:---|---:|\n| x | 1\\|2 |\n| y |  |\n");
    }
}
