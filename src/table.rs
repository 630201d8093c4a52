//! Plain-text tables (GitHub Markdown pipe tables, aligned so they read well in a terminal too)
//! and number formatting.

/// A table with a header row.
#[derive(Clone, Debug, Default)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headers. Columns whose cells are all numbers are right-aligned.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Table {
        Table { header: header.iter().map(|h| h.as_ref().to_owned()).collect(), rows: Vec::new() }
    }

    /// A column is numeric when every non-empty cell starts like a number.
    fn numeric(&self, c: usize) -> bool {
        let looks = |s: &str| {
            let s = s.trim_start_matches(['-', '+', '−', '~', '≈', '<', '>', '≤', '≥', ' ']);
            s.starts_with(|ch: char| ch.is_ascii_digit() || ch == '.') || s == "inf" || s == "NaN" || s == "–"
        };
        self.rows.iter().any(|r| !r[c].is_empty()) && self.rows.iter().all(|r| r[c].is_empty() || looks(&r[c]))
    }

    /// Adds a row; it must have as many cells as the header.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) -> &mut Table {
        let r: Vec<String> = cells.into_iter().map(Into::into).collect();
        debug_assert_eq!(r.len(), self.header.len());
        self.rows.push(r);
        self
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Renders the table as an aligned Markdown pipe table, ending with a newline.
    pub fn render(&self) -> String {
        let n = self.header.len();
        let right: Vec<bool> = (0..n).map(|c| self.numeric(c)).collect();
        let width: Vec<usize> = (0..n)
            .map(|c| {
                self.rows
                    .iter()
                    .map(|r| r[c].chars().count())
                    .chain(std::iter::once(self.header[c].chars().count()))
                    .max()
                    .unwrap_or(0)
                    .max(3)
            })
            .collect();
        let pad = |s: &str, c: usize| {
            let fill = " ".repeat(width[c] - s.chars().count());
            if right[c] {
                format!("{fill}{s}")
            } else {
                format!("{s}{fill}")
            }
        };
        let line = |cells: &[String]| {
            let inner: Vec<String> = cells.iter().enumerate().map(|(c, s)| pad(s, c)).collect();
            format!("| {} |\n", inner.join(" | "))
        };
        let mut out = line(&self.header);
        let rule: Vec<String> = (0..n)
            .map(|c| if right[c] { format!("{}:", "-".repeat(width[c] - 1)) } else { "-".repeat(width[c]) })
            .collect();
        out.push_str(&format!("| {} |\n", rule.join(" | ")));
        for r in &self.rows {
            out.push_str(&line(r));
        }
        out
    }
}

/// Formats `x` with `sig` significant figures, in plain (not exponent) notation for ordinary
/// magnitudes.
pub fn sig(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-5..=8).contains(&mag) {
        return format!("{:.*e}", sig.saturating_sub(1), x);
    }
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// Up to 4 significant figures with trailing zeros dropped (for design parameters): 0.005, 2, 0.225.
pub fn num(x: f64) -> String {
    let s = sig(x, 4);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// Fixed decimals.
pub fn fix(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$}")
}

/// A fraction as a percentage with `decimals` decimals, e.g. "75.11 %".
pub fn pct(x: f64, decimals: usize) -> String {
    format!("{:.decimals$} %", 100.0 * x)
}

/// CSV text, written by `csv::Writer`: comma-separated, `\n`-terminated, a cell quoted only when it
/// needs it (a comma, a quote or a line break in it).
pub struct Csv(csv::Writer<Vec<u8>>);

impl Csv {
    /// A CSV with this header row.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Csv {
        let mut c = Csv(csv::Writer::from_writer(Vec::new()));
        c.row(header.iter().map(|h| h.as_ref()));
        c
    }

    /// Appends one row; every row has as many cells as the header.
    pub fn row<I, S>(&mut self, cells: I)
    where
        I: IntoIterator<Item = S>,
        S: AsRef<[u8]>,
    {
        self.0.write_record(cells).expect("a CSV row of the header's length, written to memory");
    }

    /// The text.
    pub fn finish(self) -> String {
        let bytes = self.0.into_inner().expect("writing to memory cannot fail");
        String::from_utf8(bytes).expect("the cells are UTF-8")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_only_cells_that_need_it() {
        let mut c = Csv::new(&["name", "value"]);
        c.row(["plain", "0.1"]);
        c.row(["a, b", ""]);
        c.row(["say \"hi\"", "-1e-7"]);
        assert_eq!(c.finish(), "name,value\nplain,0.1\n\"a, b\",\n\"say \"\"hi\"\"\",-1e-7\n");
    }

    #[test]
    fn significant_figures() {
        assert_eq!(sig(0.751_123, 4), "0.7511");
        assert_eq!(sig(16.35, 4), "16.35");
        assert_eq!(sig(1234.6, 3), "1235");
        assert_eq!(sig(0.000_123_45, 3), "0.000123");
        assert_eq!(sig(0.0, 4), "0");
        assert_eq!(sig(-6.748, 3), "-6.75");
        assert_eq!(num(0.005), "0.005");
        assert_eq!(num(2.0), "2");
        assert_eq!(num(0.22500001), "0.225");
    }

    #[test]
    fn table_aligns() {
        let mut t = Table::new(&["a", "value"]);
        t.row(["x", "1.5"]).row(["longer", "22"]);
        assert_eq!(t.render(), "| a      | value |\n| ------ | ----: |\n| x      |   1.5 |\n| longer |    22 |\n");
    }
}
