//! A hand-written progress bar on stderr: `[####....] 37/120 P5 n=30000`, redrawn
//! in place with `\r` when stderr is a terminal, one line per step otherwise.

use std::io::{IsTerminal, Write};

const WIDTH: usize = 30;

pub struct Progress {
    total: usize,
    done: usize,
    tty: bool,
    last_len: usize,
}

/// The bar for `done` of `total` steps followed by `what`.
pub fn line(done: usize, total: usize, what: &str) -> String {
    let filled = (done * WIDTH).checked_div(total).unwrap_or(WIDTH).min(WIDTH);
    format!(
        "[{}{}] {done}/{total} {what}",
        "#".repeat(filled),
        ".".repeat(WIDTH - filled)
    )
}

impl Progress {
    pub fn new(total: usize) -> Progress {
        Progress {
            total,
            done: 0,
            tty: std::io::stderr().is_terminal(),
            last_len: 0,
        }
    }

    /// Announce the next step (`what` is about to run).
    pub fn step(&mut self, what: &str) {
        self.done += 1;
        let s = line(self.done, self.total, what);
        let mut err = std::io::stderr().lock();
        if self.tty {
            let pad = self.last_len.saturating_sub(s.chars().count());
            let _ = write!(err, "\r{s}{}", " ".repeat(pad));
            self.last_len = s.chars().count();
        } else {
            let _ = writeln!(err, "{s}");
        }
        let _ = err.flush();
    }

    pub fn finish(&mut self) {
        if self.tty && self.last_len > 0 {
            let _ = writeln!(std::io::stderr());
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn bar() {
        assert_eq!(
            super::line(1, 2, "P5 n=30000"),
            format!("[{}{}] 1/2 P5 n=30000", "#".repeat(15), ".".repeat(15))
        );
        assert!(super::line(0, 0, "x").starts_with("[###"));
    }
}
