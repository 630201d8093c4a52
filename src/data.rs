//! Measured data files (CSV): a header row, `#` comment lines, numeric cells. Errors name the
//! file, the row (1-based, counting every line of the file) and the column.

use std::path::Path;

use crate::error::{excerpt, Error, Result};

/// A numeric CSV table: column names and rows of optional numbers (an empty cell is `None`).
#[derive(Clone, Debug)]
pub struct DataTable {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Option<f64>>>,
    /// File line of each row, for error messages.
    pub lines: Vec<usize>,
}

/// The longest part of a bad cell quoted in a message, in characters: enough to find the cell,
/// too little to echo a file that is not a data file.
pub const CELL_EXCERPT_CHARS: usize = 40;

fn cell_excerpt(cell: &str) -> String {
    match cell.char_indices().nth(CELL_EXCERPT_CHARS) {
        None => cell.to_owned(),
        Some((i, _)) => format!("{}…", &cell[..i]),
    }
}

/// CSV text with its `#` comment lines removed here (not by the csv reader), so that every row
/// keeps the line number it has in the file: the reader of every data file with row numbers in
/// its errors.
pub(crate) struct CommentFreeCsv {
    /// `kept[i]`: the file line of the i-th kept line.
    kept: Vec<usize>,
    body: String,
}

impl CommentFreeCsv {
    pub(crate) fn new(text: &str) -> CommentFreeCsv {
        let mut kept = Vec::new();
        let mut body = String::with_capacity(text.len());
        for (i, l) in text.lines().enumerate() {
            if !l.trim_start().starts_with('#') {
                kept.push(i + 1);
                body.push_str(l);
                body.push('\n');
            }
        }
        CommentFreeCsv { kept, body }
    }

    /// A reader over the kept lines, cells trimmed, and the header it read (the error says why it
    /// could not be read).
    pub(crate) fn reader(&self) -> std::result::Result<(csv::Reader<&[u8]>, Vec<String>), String> {
        let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(self.body.as_bytes());
        let header =
            rdr.headers().map_err(|e| format!("cannot read the header: {e}"))?.iter().map(str::to_owned).collect();
        Ok((rdr, header))
    }

    /// The file line of a line the reader counts.
    pub(crate) fn file_line(&self, csv_line: u64) -> usize {
        self.kept.get(csv_line as usize - 1).copied().unwrap_or(csv_line as usize)
    }

    /// The file line of the header.
    pub(crate) fn header_line(&self) -> usize {
        self.kept.first().copied().unwrap_or(1)
    }
}

/// Columns that hold text and are kept out of the numeric table.
const TEXT_COLUMNS: &[&str] = &["note", "notes", "comment"];

impl DataTable {
    /// Reads a CSV file.
    pub fn read(path: &Path) -> Result<DataTable> {
        let text = crate::io::read_text(path)?;
        DataTable::parse(&text, path)
    }

    /// Parses CSV text; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<DataTable> {
        let err = |row: Option<usize>, column: Option<String>, message: String| Error::Data {
            file: file.to_path_buf(),
            row,
            column,
            message,
        };
        let csv = CommentFreeCsv::new(text);
        let file_line = |csv_line: u64| csv.file_line(csv_line);
        let (mut rdr, header) = csv.reader().map_err(|m| err(None, None, m))?;
        if header.iter().all(|h| h.is_empty()) {
            return Err(err(None, None, "no header row".into()));
        }
        let keep: Vec<usize> = (0..header.len()).filter(|&k| !TEXT_COLUMNS.contains(&header[k].as_str())).collect();
        let mut rows = Vec::new();
        let mut lines = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map(|p| file_line(p.line()));
                err(line, None, e.to_string())
            })?;
            let line = rec.position().map_or(0, |p| file_line(p.line()));
            let mut row = Vec::with_capacity(keep.len());
            for &k in &keep {
                let cell = rec.get(k).unwrap_or("");
                if cell.is_empty() {
                    row.push(None);
                    continue;
                }
                let v: f64 = cell.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                    err(
                        Some(line),
                        Some(excerpt(&header[k])),
                        format!("`{}` is not a finite number", cell_excerpt(cell)),
                    )
                })?;
                row.push(Some(v));
            }
            rows.push(row);
            lines.push(line);
        }
        Ok(DataTable { columns: keep.iter().map(|&k| header[k].clone()).collect(), rows, lines })
    }

    /// Index of a column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// A column that must exist and be filled in every row.
    pub fn required(&self, name: &str, file: &Path) -> Result<Vec<f64>> {
        let k = self.column(name).ok_or_else(|| Error::Data {
            file: file.to_path_buf(),
            row: None,
            column: Some(name.into()),
            message: format!("missing column `{name}`; columns are: {}", self.columns.join(", ")),
        })?;
        self.rows
            .iter()
            .zip(&self.lines)
            .map(|(r, &line)| {
                r[k].ok_or_else(|| Error::Data {
                    file: file.to_path_buf(),
                    row: Some(line),
                    column: Some(name.into()),
                    message: "empty cell".into(),
                })
            })
            .collect()
    }

    /// A column that may be absent; when present it must be filled in every row.
    pub fn optional(&self, name: &str, file: &Path) -> Result<Option<Vec<f64>>> {
        match self.column(name) {
            None => Ok(None),
            Some(_) => self.required(name, file).map(Some),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_comments_notes_and_numbers() {
        let t = DataTable::parse("# c\nslip,dp,note\n0.1,2.5,hello\n0.2,,x\n", Path::new("d.csv")).unwrap();
        assert_eq!(t.columns, ["slip", "dp"]);
        assert_eq!(t.rows, vec![vec![Some(0.1), Some(2.5)], vec![Some(0.2), None]]);
        let e = t.required("dp", Path::new("d.csv")).unwrap_err().to_string();
        assert!(e.contains("d.csv:row 4, column dp: empty cell"), "{e}");
        let e = t.required("te", Path::new("d.csv")).unwrap_err().to_string();
        assert!(e.contains("missing column `te`"), "{e}");
    }

    #[test]
    fn rows_keep_their_file_line_across_comments() {
        let e = DataTable::parse("# a\nslip,dp\n0.1,1\n# mid\n0.2,x\n", Path::new("d.csv")).unwrap_err().to_string();
        assert_eq!(e, "d.csv:row 5, column dp: `x` is not a finite number");
    }

    #[test]
    fn bad_cell_names_row_and_column() {
        let e = DataTable::parse("slip,dp\n0.1,abc\n", Path::new("d.csv")).unwrap_err().to_string();
        assert_eq!(e, "d.csv:row 2, column dp: `abc` is not a finite number");
    }

    #[test]
    fn the_kubota_table_reads() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/kubota_rc20p.csv");
        let t = DataTable::read(&path).unwrap();
        assert_eq!(t.rows.len(), 19);
        assert_eq!(t.required("slip", &path).unwrap()[18], 0.50);
    }
}
