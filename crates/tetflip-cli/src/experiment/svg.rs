//! Fig. 7 of the paper redrawn as a hand-written SVG: two panels of n versus TIM1
//! (left TRSPH1, right TRMMSA1), series the average of P1–P10 (circles), P11
//! (squares) and P12 (plus signs).

use std::fmt::Write;

/// How a series' points are drawn.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Marker {
    Circle,
    Square,
    Plus,
}

/// One series of a panel.
pub struct Series {
    pub label: String,
    pub marker: Marker,
    pub color: &'static str,
    /// `(n, value)` pairs.
    pub points: Vec<(f64, f64)>,
    /// Drawn with a dashed line (the paper's values beside ours).
    pub dashed: bool,
}

/// One panel: a title and its series.
pub struct Panel {
    pub title: String,
    pub series: Vec<Series>,
}

const PANEL_W: f64 = 460.0;
const H: f64 = 400.0;
const ML: f64 = 72.0;
const MR: f64 = 18.0;
const MT: f64 = 44.0;
const MB: f64 = 58.0;

/// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks over `range`.
pub fn nice_step(range: f64, target: f64) -> f64 {
    if range.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !range.is_finite() {
        return 1.0;
    }
    let raw = range / target;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

fn decimals(step: f64) -> usize {
    if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn marker(out: &mut String, m: Marker, x: f64, y: f64, color: &str) {
    let _ = match m {
        Marker::Circle => writeln!(
            out,
            r#"<circle cx="{x:.1}" cy="{y:.1}" r="4.5" fill="none" stroke="{color}" stroke-width="1.5"/>"#
        ),
        Marker::Square => writeln!(
            out,
            r#"<rect x="{:.1}" y="{:.1}" width="8" height="8" fill="none" stroke="{color}" stroke-width="1.5"/>"#,
            x - 4.0,
            y - 4.0
        ),
        Marker::Plus => writeln!(
            out,
            r#"<path d="M{:.1} {y:.1}H{:.1}M{x:.1} {:.1}V{:.1}" stroke="{color}" stroke-width="1.8"/>"#,
            x - 5.0,
            x + 5.0,
            y - 5.0,
            y + 5.0
        ),
    };
}

fn panel(out: &mut String, p: &Panel, x0: f64, x_label: &str, y_label: &str) {
    let all: Vec<(f64, f64)> = p.series.iter().flat_map(|s| s.points.iter().copied()).collect();
    let xmax = all.iter().map(|q| q.0).fold(0.0, f64::max);
    let ymax = all.iter().map(|q| q.1).fold(0.0, f64::max);
    let xs = nice_step(xmax, 5.0);
    let ys = nice_step(ymax, 5.0);
    let xtop = (xmax / xs).ceil().max(1.0) * xs;
    let ytop = (ymax / ys).ceil().max(1.0) * ys;
    let (left, right, top, bottom) = (x0 + ML, x0 + PANEL_W - MR, MT, H - MB);
    let px = |x: f64| left + (right - left) * x / xtop;
    let py = |y: f64| bottom - (bottom - top) * y / ytop;
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="24" text-anchor="middle" font-size="15" font-weight="bold">{}</text>"#,
        (left + right) / 2.0,
        esc(&p.title)
    );
    let _ = writeln!(
        out,
        r#"<rect x="{left:.1}" y="{top:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="black"/>"#,
        right - left,
        bottom - top
    );
    // Ticks and grid.
    let xd = decimals(xs);
    let mut k = 0.0;
    while k <= xtop + xs * 1e-9 {
        let x = px(k);
        let _ = writeln!(
            out,
            r##"<path d="M{x:.1} {bottom:.1}V{:.1}" stroke="black"/><path d="M{x:.1} {top:.1}V{bottom:.1}" stroke="#ddd"/>"##,
            bottom + 5.0
        );
        let _ = writeln!(
            out,
            r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle" font-size="12">{k:.xd$}</text>"#,
            bottom + 19.0
        );
        k += xs;
    }
    let yd = decimals(ys);
    let mut k = 0.0;
    while k <= ytop + ys * 1e-9 {
        let y = py(k);
        let _ = writeln!(
            out,
            r##"<path d="M{:.1} {y:.1}H{left:.1}" stroke="black"/><path d="M{left:.1} {y:.1}H{right:.1}" stroke="#ddd"/>"##,
            left - 5.0
        );
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end" font-size="12">{k:.yd$}</text>"#,
            left - 8.0,
            y + 4.0
        );
        k += ys;
    }
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="13">{}</text>"#,
        (left + right) / 2.0,
        H - 16.0,
        esc(x_label)
    );
    let (lx, ly) = (x0 + 18.0, (top + bottom) / 2.0);
    let _ = writeln!(
        out,
        r#"<text x="{lx:.1}" y="{ly:.1}" text-anchor="middle" font-size="13" transform="rotate(-90 {lx:.1} {ly:.1})">{}</text>"#,
        esc(y_label)
    );
    // Series: a thin line through the points, then the markers.
    for s in &p.series {
        if s.points.len() > 1 {
            let pts: Vec<String> = s
                .points
                .iter()
                .map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
                .collect();
            let _ = writeln!(
                out,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1"{}/>"#,
                pts.join(" "),
                s.color,
                if s.dashed { r#" stroke-dasharray="5,4""# } else { "" }
            );
        }
        for &(x, y) in &s.points {
            marker(out, s.marker, px(x), py(y), s.color);
        }
    }
    // Legend, top left inside the plot.
    for (i, s) in p.series.iter().enumerate() {
        let y = top + 16.0 + 18.0 * i as f64;
        let _ = writeln!(
            out,
            r#"<path d="M{:.1} {y:.1}H{:.1}" stroke="{}" stroke-width="1"{}/>"#,
            left + 2.0,
            left + 24.0,
            s.color,
            if s.dashed { r#" stroke-dasharray="5,4""# } else { "" }
        );
        marker(out, s.marker, left + 14.0, y, s.color);
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="12">{}</text>"#,
            left + 26.0,
            y + 4.0,
            esc(&s.label)
        );
    }
}

/// The whole figure: `panels` side by side.
pub fn figure(panels: &[Panel], x_label: &str, y_label: &str, caption: &str) -> String {
    let w = PANEL_W * panels.len() as f64;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{:.0}" viewBox="0 0 {w:.0} {:.0}" font-family="Helvetica, Arial, sans-serif">"#,
        H + 22.0,
        H + 22.0
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (i, p) in panels.iter().enumerate() {
        panel(&mut out, p, PANEL_W * i as f64, x_label, y_label);
    }
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="12">{}</text>"#,
        w / 2.0,
        H + 12.0,
        esc(caption)
    );
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(500.0, 5.0), 100.0);
        assert_eq!(nice_step(250.0, 5.0), 50.0);
        assert!((nice_step(0.0123, 5.0) - 0.005).abs() < 1e-15);
        assert_eq!(nice_step(0.0, 5.0), 1.0);
    }

    #[test]
    fn figure_is_svg_with_markers() {
        let p = Panel {
            title: "T <1>".into(),
            series: vec![
                Series {
                    label: "a".into(),
                    marker: Marker::Circle,
                    color: "black",
                    points: vec![(100.0, 1.0), (200.0, 2.0)],
                    dashed: false,
                },
                Series {
                    label: "b".into(),
                    marker: Marker::Square,
                    color: "red",
                    points: vec![(100.0, 0.5), (200.0, 0.7)],
                    dashed: true,
                },
                Series {
                    label: "c".into(),
                    marker: Marker::Plus,
                    color: "blue",
                    points: vec![(50.0, 0.2)],
                    dashed: false,
                },
            ],
        };
        let s = figure(&[p], "n", "TIM1", "cap");
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert!(s.contains("<circle") && s.contains("<rect x=") && s.contains("<polyline"));
        assert!(s.contains("T &lt;1&gt;"));
        assert_eq!(
            s.matches("stroke-dasharray").count(),
            2,
            "series b only: its line and its legend"
        );
    }
}
