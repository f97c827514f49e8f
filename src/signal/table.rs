//! A small reader for numeric CSV tables with a header line (the input of `analyze` and
//! `calibrate`). It parses text only; reading the file is the caller's business.
//!
//! Cells are separated by commas, or (see [`Delimiter`]) by semicolons, tabs or any run of
//! whitespace, as oscilloscopes write them. Blank lines and lines starting with `#` are skipped. Every data cell must parse as a number
//! (`NaN` is accepted as a placeholder; [`Table::column`] rejects it in a column that is used),
//! except in the text columns a caller names ([`Table::parse_labelled`], e.g. the `test`
//! column of an `analyze` campaign).
//! A leading UTF-8 byte-order mark, CRLF (or CR-only) line ends and double quotes around cells
//! are accepted, as spreadsheet programs write them. A column name may appear only once.

/// Why a table could not be read or a column could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// The text has no header line.
    #[error("the table is empty (no header line)")]
    Empty,
    /// A data line has a different number of cells than the header.
    #[error("line {line}: {found} cells, but the header has {expected}")]
    Ragged {
        /// 1-based line number in the file.
        line: usize,
        /// Cells in the header.
        expected: usize,
        /// Cells on this line.
        found: usize,
    },
    /// A cell is not a number.
    #[error("line {line}, column `{column}`: `{cell}` is not a number")]
    NotNumeric {
        /// 1-based line number in the file.
        line: usize,
        /// Header of the column.
        column: String,
        /// The offending cell text.
        cell: String,
    },
    /// A required column is absent.
    #[error("missing column `{wanted}` (the file has: {available})")]
    MissingColumn {
        /// The column (or alternatives) that was looked for.
        wanted: String,
        /// The header, comma separated.
        available: String,
    },
    /// Two header cells have the same name.
    #[error(
        "line {line}: column `{column}` appears twice in the header (columns {first} and {second})"
    )]
    DuplicateColumn {
        /// 1-based line number of the header.
        line: usize,
        /// The repeated name.
        column: String,
        /// 1-based position of its first appearance.
        first: usize,
        /// 1-based position of the repeat.
        second: usize,
    },
    /// The header holds `;` or tabs but no comma.
    #[error("line {line}: the header `{header}` is not comma-separated; write the cells separated by commas (not `;` or tabs) with `.` as the decimal point, or give analyze's --delimiter semicolon|tab|whitespace")]
    Separator {
        /// 1-based line number of the header.
        line: usize,
        /// The header line.
        header: String,
    },
    /// A used column holds NaN or an infinity.
    #[error("line {line}, column `{column}`: value is not finite")]
    NotFinite {
        /// 1-based line number in the file.
        line: usize,
        /// Header of the column.
        column: String,
    },
}

/// What separates the cells of a line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Delimiter {
    /// `,` (CSV).
    #[default]
    Comma,
    /// `;` (CSV as spreadsheets in many locales write it).
    Semicolon,
    /// A tab character.
    Tab,
    /// Any run of spaces or tabs (fixed-width text from oscilloscopes).
    Whitespace,
}

impl Delimiter {
    /// The cells of `line`, trimmed.
    fn split(self, line: &str) -> Vec<&str> {
        match self {
            Delimiter::Comma => line.split(',').map(unquote).collect(),
            Delimiter::Semicolon => line.split(';').map(unquote).collect(),
            Delimiter::Tab => line.split('\t').map(unquote).collect(),
            Delimiter::Whitespace => line.split_whitespace().map(unquote).collect(),
        }
    }
}

/// A parsed table: named columns of numbers (and text columns), with the file line of every
/// row.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    headers: Vec<String>,
    /// One per header; a text column holds NaN here.
    columns: Vec<Vec<f64>>,
    lines: Vec<usize>,
    /// The text columns: header index and cells.
    text: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Parse comma-separated `text` whose first non-comment line is the header.
    pub fn parse(text: &str) -> Result<Self, TableError> {
        Self::parse_with(text, Delimiter::Comma)
    }

    /// Parse `text` with cells separated by `delimiter`; the first non-comment line is the header.
    pub fn parse_with(text: &str, delimiter: Delimiter) -> Result<Self, TableError> {
        Self::parse_labelled(text, delimiter, &[])
    }

    /// As [`Table::parse_with`], with the columns called one of `labels` read as text (see
    /// [`Table::text`]) where the header has them.
    pub fn parse_labelled(
        text: &str,
        delimiter: Delimiter,
        labels: &[&str],
    ) -> Result<Self, TableError> {
        let text = crate::limits::strip_bom(text);
        // Old Mac files end lines with CR alone.
        let text = if text.contains('\r') && !text.contains('\n') {
            std::borrow::Cow::Owned(text.replace('\r', "\n"))
        } else {
            std::borrow::Cow::Borrowed(text)
        };
        let mut rows = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = rows.next().ok_or(TableError::Empty)?;
        let other = header.contains(';') || header.contains('\t');
        if delimiter == Delimiter::Comma && !header.contains(',') && other {
            return Err(TableError::Separator { line: header_line, header: header.to_string() });
        }
        let headers: Vec<String> =
            delimiter.split(header).into_iter().map(str::to_string).collect();
        let mut seen = std::collections::HashMap::with_capacity(headers.len());
        for (second, name) in headers.iter().enumerate() {
            if let Some(first) = seen.insert(name.as_str(), second) {
                return Err(TableError::DuplicateColumn {
                    line: header_line,
                    column: name.clone(),
                    first: first + 1,
                    second: second + 1,
                });
            }
        }
        let mut columns = vec![Vec::new(); headers.len()];
        let mut text_columns: Vec<(usize, Vec<String>)> = (0..headers.len())
            .filter(|&k| labels.contains(&headers[k].as_str()))
            .map(|k| (k, Vec::new()))
            .collect();
        let mut lines = Vec::new();
        for (line, text) in rows {
            let cells = delimiter.split(text);
            if cells.len() != headers.len() {
                let (expected, found) = (headers.len(), cells.len());
                return Err(TableError::Ragged { line, expected, found });
            }
            for (k, (cell, column)) in cells.iter().zip(columns.iter_mut()).enumerate() {
                if let Some((_, cells)) = text_columns.iter_mut().find(|(i, _)| *i == k) {
                    cells.push(cell.to_string());
                    column.push(f64::NAN);
                    continue;
                }
                let value = cell.parse::<f64>().map_err(|_| TableError::NotNumeric {
                    line,
                    column: headers[k].clone(),
                    cell: cell.to_string(),
                })?;
                column.push(value);
            }
            lines.push(line);
        }
        Ok(Self { headers, columns, lines, text: text_columns })
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// True if the table has a header but no data rows.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// The 1-based file line of data row `row`.
    pub fn line_of(&self, row: usize) -> usize {
        self.lines.get(row).copied().unwrap_or(0)
    }

    /// The column names, in file order.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// The text column called `name` (one read as text by [`Table::parse_labelled`]).
    pub fn text(&self, name: &str) -> Option<&[String]> {
        let index = self.headers.iter().position(|h| h == name)?;
        self.text.iter().find(|(k, _)| *k == index).map(|(_, cells)| cells.as_slice())
    }

    /// The column called `name` as it stands (NaN placeholders included).
    pub fn values(&self, name: &str) -> Option<&[f64]> {
        let index = self.headers.iter().position(|h| h == name)?;
        Some(&self.columns[index])
    }

    /// The header for messages: the names, comma separated, at most 20 of them.
    fn available(&self) -> String {
        const SHOWN: usize = 20;
        let names: Vec<&str> = self.headers.iter().take(SHOWN).map(String::as_str).collect();
        match self.headers.len() {
            n if n > SHOWN => format!("{}, … ({n} columns)", names.join(", ")),
            _ => names.join(", "),
        }
    }

    /// True if the header has a column called `name`.
    pub fn has(&self, name: &str) -> bool {
        self.headers.iter().any(|h| h == name)
    }

    /// The column called `name`; every value must be finite.
    pub fn column(&self, name: &str) -> Result<&[f64], TableError> {
        let index = self.headers.iter().position(|h| h == name).ok_or_else(|| {
            TableError::MissingColumn { wanted: name.to_string(), available: self.available() }
        })?;
        let values = &self.columns[index];
        match values.iter().position(|v| !v.is_finite()) {
            Some(row) => {
                Err(TableError::NotFinite { line: self.lines[row], column: name.to_string() })
            }
            None => Ok(values),
        }
    }

    /// The first of `names` that the table has (see [`Table::column`]), with its name.
    pub fn first_of<'a>(&self, names: &[&'a str]) -> Result<(&'a str, &[f64]), TableError> {
        let name = names.iter().find(|n| self.has(n)).ok_or_else(|| TableError::MissingColumn {
            wanted: names.join(" or "),
            available: self.available(),
        })?;
        Ok((name, self.column(name)?))
    }

    /// The table of the data rows `rows` (indices into this table, in the order given), with
    /// their file lines.
    pub fn select(&self, rows: &[usize]) -> Table {
        Table {
            headers: self.headers.clone(),
            columns: self.columns.iter().map(|c| rows.iter().map(|&r| c[r]).collect()).collect(),
            lines: rows.iter().map(|&r| self.lines[r]).collect(),
            text: self
                .text
                .iter()
                .map(|(k, cells)| (*k, rows.iter().map(|&r| cells[r].clone()).collect()))
                .collect(),
        }
    }
}

/// A cell without surrounding blanks and double quotes.
fn unquote(cell: &str) -> &str {
    let cell = cell.trim();
    cell.strip_prefix('"').and_then(|c| c.strip_suffix('"')).map_or(cell, str::trim)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bom_crlf_cr_and_quotes_are_accepted() {
        for text in [
            "\u{feff}time_s,incident\r\n0,1\r\n1e-7,2\r\n",
            "time_s,incident\r0,1\r1e-7,2\r",
            "\"time_s\",\"incident\"\n\"0\",1\n1e-7,\"2\"\n",
        ] {
            let t = Table::parse(text).expect("parses");
            assert_eq!(t.column("time_s").expect("time"), &[0.0, 1e-7]);
            assert_eq!(t.column("incident").expect("incident"), &[1.0, 2.0]);
            assert_eq!(t.line_of(1), 3);
        }
    }

    #[test]
    fn named_text_columns_are_kept_and_others_stay_numeric() {
        let text = "test,time_s\nshot a,0\n\"shot b\",1e-7\n";
        let t = Table::parse_labelled(text, Delimiter::Comma, &["test", "absent"]).unwrap();
        assert_eq!(t.text("test").unwrap(), ["shot a", "shot b"]);
        assert_eq!(t.column("time_s").unwrap(), &[0.0, 1e-7]);
        assert_eq!(t.select(&[1]).text("test").unwrap(), ["shot b"]);
        assert!(t.text("time_s").is_none());
        let err = Table::parse(text).unwrap_err().to_string();
        assert!(err.contains("line 2, column `test`: `shot a` is not a number"), "{err}");
    }

    #[test]
    fn duplicate_columns_and_other_separators_are_named() {
        let err = Table::parse("a,b,a\n1,2,3\n").unwrap_err();
        assert!(err.to_string().contains("`a` appears twice"), "{err}");
        let err = Table::parse("# x\ntime_s;incident\n0;1\n").unwrap_err().to_string();
        assert!(err.contains("line 2") && err.contains("separated by commas"), "{err}");
    }
}
