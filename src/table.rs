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
        self.rows.iter().any(|r| !r[c].is_empty()) && self.rows.iter().all(|r| r[c].is_empty() || looks_numeric(&r[c]))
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

    /// The header and the rows.
    pub fn into_parts(self) -> (Vec<String>, Vec<Vec<String>>) {
        (self.header, self.rows)
    }

    /// Renders the table as an aligned Markdown pipe table, ending with a newline.
    pub fn render(&self) -> String {
        let right: Vec<bool> = (0..self.header.len()).map(|c| self.numeric(c)).collect();
        pipe_table(&self.header, &self.rows, &right)
    }
}

/// Whether a cell starts like a number ("0.4", "−3", "≤ 17", "–"): a column of such cells is
/// right-aligned.
pub fn looks_numeric(s: &str) -> bool {
    let s = s.trim_start_matches(['-', '+', '−', '~', '≈', '<', '>', '≤', '≥', ' ']);
    s.starts_with(|ch: char| ch.is_ascii_digit() || ch == '.') || s == "inf" || s == "NaN" || s == "–"
}

/// An aligned Markdown pipe table, ending with a newline: each column as wide as its widest cell
/// (in characters, at least 3), right-aligned where `right` says so (its rule then ends in `:`).
pub fn pipe_table(header: &[String], rows: &[Vec<String>], right: &[bool]) -> String {
    let n = header.len();
    let width: Vec<usize> = (0..n)
        .map(|c| rows.iter().map(|r| r[c].chars().count()).chain([header[c].chars().count(), 3]).max().unwrap_or(3))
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
    let mut out = line(header);
    let rule: Vec<String> = (0..n)
        .map(|c| if right[c] { format!("{}:", "-".repeat(width[c] - 1)) } else { "-".repeat(width[c]) })
        .collect();
    out.push_str(&format!("| {} |\n", rule.join(" | ")));
    for r in rows {
        out.push_str(&line(r));
    }
    out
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
    unsigned_zero(format!("{x:.decimals$}"))
}

/// A formatted number that rounds to zero without its minus sign: "0.0", never "-0.0".
fn unsigned_zero(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => s,
    }
}

/// A constraint's limits as text, with the unit when it has one (`-`: none): "≥ 2", "≤ 0.1 m",
/// "2 … 2.5", or "–" without either.
pub fn limits_text(lower: Option<f64>, upper: Option<f64>, unit: &str) -> String {
    let unit = if unit == "-" || unit.is_empty() { String::new() } else { format!(" {unit}") };
    match (lower, upper) {
        (Some(l), Some(u)) => format!("{} … {}{unit}", num(l), num(u)),
        (Some(l), None) => format!("≥ {}{unit}", num(l)),
        (None, Some(u)) => format!("≤ {}{unit}", num(u)),
        (None, None) => "–".into(),
    }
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
    unsigned_zero(format!("{x:.decimals$}"))
}

/// A fraction as a percentage with `decimals` decimals, e.g. "75.11 %".
pub fn pct(x: f64, decimals: usize) -> String {
    format!("{} %", unsigned_zero(format!("{:.decimals$}", 100.0 * x)))
}

/// CSV text, written by `csv::Writer`: comma-separated, `\n`-terminated, a cell quoted only when it
/// needs it (a comma, a quote or a line break in it). Every cell goes through [`csv_cell`], so
/// that no cell a spreadsheet opens can run as a formula.
pub struct Csv(csv::Writer<Vec<u8>>);

/// A CSV cell made safe to open in a spreadsheet (OWASP "CSV injection"): a cell that begins with
/// `=`, `+`, `-`, `@`, a tab or a carriage return is prefixed with a single quote, so that it
/// reads as text, never as a formula; a number (`-0.5`, `+3`, `-1e-7`, `-inf`) is kept as it is
/// and stays a number, and so is a lone `-` (the "none" of a unit column: nothing follows the
/// sign). Any other cell is unchanged.
pub fn csv_cell(cell: &str) -> std::borrow::Cow<'_, str> {
    let risky = cell.starts_with(['=', '+', '-', '@', '\t', '\r']) && cell != "-";
    if risky && cell.parse::<f64>().is_err() {
        std::borrow::Cow::Owned(format!("'{cell}"))
    } else {
        std::borrow::Cow::Borrowed(cell)
    }
}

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
        S: AsRef<str>,
    {
        let safe: Vec<String> = cells.into_iter().map(|c| csv_cell(c.as_ref()).into_owned()).collect();
        self.0.write_record(&safe).expect("a CSV row of the header's length, written to memory");
    }

    /// The text.
    pub fn finish(self) -> String {
        let bytes = self.0.into_inner().expect("writing to memory cannot fail");
        String::from_utf8(bytes).expect("the cells are UTF-8")
    }
}

/// The column limit of default text output (`--wide` lifts it).
pub const TEXT_COLUMNS: usize = 100;

/// Fits Markdown text into `max` columns (counted in characters): a pipe table wider than that is
/// written as one list item per row ("first cell: header cell; …", wrapped), never split into
/// parts, and a prose or list line is wrapped at spaces (a list item's continuation is indented
/// under its text). Headings, code blocks and lines without a space to break at are kept as they
/// are. Every cell and word is kept.
pub fn fit_width(text: &str, max: usize) -> String {
    let mut out = String::with_capacity(text.len());
    let lines: Vec<&str> = text.split('\n').collect();
    let mut i = 0;
    let mut fenced = false;
    while i < lines.len() {
        let line = lines[i];
        if line.starts_with("```") {
            fenced = !fenced;
        }
        if !fenced && is_table_line(line) {
            let start = i;
            while i < lines.len() && is_table_line(lines[i]) {
                i += 1;
            }
            out.push_str(&split_table(&lines[start..i], max));
            continue;
        }
        if fenced || width(line) <= max {
            out.push_str(line);
        } else {
            out.push_str(&wrap(line, max));
        }
        if i + 1 < lines.len() {
            out.push('\n');
        }
        i += 1;
    }
    out
}

fn width(s: &str) -> usize {
    s.chars().count()
}

fn is_table_line(line: &str) -> bool {
    line.starts_with("| ") && line.ends_with(" |")
}

/// The cells of one rendered table line (their padding kept).
fn cells(line: &str) -> Vec<&str> {
    line[2..line.len() - 2].split(" | ").collect()
}

/// A rendered table (its lines, each ending without a newline) as it fits `max` columns: whole
/// when it fits, else one list item per row, "first cell: header cell; header cell; …", wrapped.
/// Each line returned ends with a newline.
fn split_table(lines: &[&str], max: usize) -> String {
    let rows: Vec<Vec<&str>> = lines.iter().map(|l| cells(l)).collect();
    let n = rows[0].len();
    let fits = lines.iter().all(|l| width(l) <= max);
    if fits || n < 2 || rows.iter().any(|r| r.len() != n) {
        return lines.iter().map(|l| format!("{l}\n")).collect();
    }
    let mut out = String::new();
    for r in rows.iter().skip(2) {
        let rest: Vec<String> = (1..n).map(|c| format!("{} {}", rows[0][c].trim(), r[c].trim())).collect();
        out.push_str(&wrap(&format!("- {}: {}", r[0].trim(), rest.join("; ")), max));
        out.push('\n');
    }
    out
}

/// One long line wrapped at spaces into lines of at most `max` columns where the words allow.
fn wrap(line: &str, max: usize) -> String {
    let body = line.trim_start();
    let lead = width(line) - width(body);
    // A list item ("- ", "* ", "1. ") continues under its text.
    let marker = if body.starts_with("- ") || body.starts_with("* ") {
        2
    } else {
        body.find(". ")
            .filter(|&k| k > 0 && k <= 3 && body[..k].chars().all(|c| c.is_ascii_digit()))
            .map_or(0, |k| k + 2)
    };
    let indent = " ".repeat(lead + marker);
    let mut out = String::new();
    let mut current = line[..line.len() - body.len()].to_string();
    let mut empty = true;
    for word in body.split(' ') {
        if !empty && width(&current) + 1 + width(word) > max {
            out.push_str(current.trim_end());
            out.push('\n');
            current = format!("{indent}{word}");
        } else {
            if !empty {
                current.push(' ');
            }
            current.push_str(word);
        }
        empty = false;
    }
    out.push_str(&current);
    out
}

/// Formats a number with at most `decimals` decimals and no trailing zeros ("0.2", "17", "−0.3").
pub fn short(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    let s = if s == "-0" { "0".to_string() } else { s };
    s.replace('-', "−")
}

/// A signed number: "+0.2", "0", "−0.3".
pub fn signed(x: f64, decimals: usize) -> String {
    let s = short(x, decimals);
    if x > 0.0 && s != "0" {
        format!("+{s}")
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_percentage_that_rounds_to_zero_has_no_sign() {
        assert_eq!(pct(-1e-9, 1), "0.0 %");
        assert_eq!(pct(-0.0, 2), "0.00 %");
        assert_eq!(pct(-0.004, 1), "-0.4 %");
        assert_eq!(pct(0.5, 0), "50 %");
    }

    #[test]
    fn no_negative_zero() {
        assert_eq!(pct(-0.0, 1), "0.0 %");
        assert_eq!(pct(-1e-6, 1), "0.0 %");
        assert_eq!(pct(-0.002, 1), "-0.2 %");
        assert_eq!(fix(-0.0001, 2), "0.00");
        assert_eq!(fix(-0.5, 1), "-0.5");
        assert_eq!(sig(-0.0, 3), "0");
        assert_eq!(num(-0.0), "0");
    }

    #[test]
    fn limits_as_text() {
        assert_eq!(limits_text(Some(2.0), None, "-"), "≥ 2");
        assert_eq!(limits_text(None, Some(0.1), "m"), "≤ 0.1 m");
        assert_eq!(limits_text(Some(0.0275), Some(0.0372), ""), "0.0275 … 0.0372");
        assert_eq!(limits_text(None, None, "kPa"), "–");
    }

    #[test]
    fn csv_quotes_only_cells_that_need_it() {
        let mut c = Csv::new(&["name", "value"]);
        c.row(["plain", "0.1"]);
        c.row(["a, b", ""]);
        c.row(["say \"hi\"", "-1e-7"]);
        assert_eq!(c.finish(), "name,value\nplain,0.1\n\"a, b\",\n\"say \"\"hi\"\"\",-1e-7\n");
    }

    #[test]
    fn csv_cells_cannot_run_as_formulas() {
        let mut c = Csv::new(&["=name", "value"]);
        c.row(["=HYPERLINK(\"x\")", "-0.5"]);
        c.row(["+cmd", "+3"]);
        c.row(["-2+3", "-1e-7"]);
        c.row(["@SUM(A1)", "-inf"]);
        c.row(["\tx", "NaN"]);
        c.row(["\rx", "0.1"]);
        c.row(["a=b", "-"]);
        assert_eq!(
            c.finish(),
            "'=name,value\n\"'=HYPERLINK(\"\"x\"\")\",-0.5\n'+cmd,+3\n'-2+3,-1e-7\n'@SUM(A1),-inf\n'\tx,NaN\n\"'\rx\",0.1\na=b,-\n"
        );
        // A numeric cell stays numeric (table::looks_numeric agrees), a text one becomes text.
        assert_eq!(csv_cell("-0.5"), "-0.5");
        assert!(looks_numeric(&csv_cell("-12.25")));
        assert_eq!(csv_cell("-x"), "'-x");
        assert_eq!(csv_cell("plain"), "plain");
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
    fn wide_tables_become_records_and_long_lines_wrap_within_the_limit() {
        let mut t = Table::new(&["parameter", "a long column header", "another long column header", "third"]);
        t.row(["x", "1", "2", "3"]).row(["ÿÿÿÿ", "10", "20", "30"]);
        let text = format!("{}- {}\n", t.render(), "word ".repeat(30).trim_end());
        let fitted = fit_width(&text, 45);
        assert!(fitted.lines().all(|l| l.chars().count() <= 45), "{fitted}");
        // Every cell is still there, one record per row, never a table in parts.
        let joined = fitted.replace("\n  ", " ");
        for cell in ["a long column header 1", "another long column header 20", "third 30", "ÿÿÿÿ:"] {
            assert!(joined.contains(cell), "{cell} lost: {fitted}");
        }
        assert!(!fitted.contains("| parameter"), "{fitted}");
        assert!(
            fitted.starts_with("- x: a long column header 1; another long\n  column header 2; third 3\n"),
            "{fitted}"
        );
        assert_eq!(fitted.matches("word").count(), 30);
        assert!(fitted.lines().filter(|l| l.contains("word")).skip(1).all(|l| l.starts_with("  word")), "{fitted}");
        // Text that fits is unchanged.
        assert_eq!(fit_width(&text, 1000), text);
    }

    #[test]
    fn table_aligns() {
        let mut t = Table::new(&["a", "value"]);
        t.row(["x", "1.5"]).row(["longer", "22"]);
        assert_eq!(t.render(), "| a      | value |\n| ------ | ----: |\n| x      |   1.5 |\n| longer |    22 |\n");
    }
}
