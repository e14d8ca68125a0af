//! Tables as data (issue 30, step 2): each column is declared once, with
//! its CSV name and its Markdown header, and every row holds one cell per
//! column; the same rows render to CSV and to Markdown, so the two files of
//! a table cannot list different columns.

/// One column: its CSV name, its Markdown header, and whether Markdown
/// aligns it right (numbers) or left (text).
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub csv: &'static str,
    pub header: &'static str,
    pub numeric: bool,
}

impl Column {
    pub const fn text(csv: &'static str, header: &'static str) -> Self {
        Self {
            csv,
            header,
            numeric: false,
        }
    }

    pub const fn number(csv: &'static str, header: &'static str) -> Self {
        Self {
            csv,
            header,
            numeric: true,
        }
    }
}

/// A cell: what the CSV holds (full precision or a plain value) and what
/// the Markdown shows (rounded, with an interval or a note).
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub csv: String,
    pub markdown: String,
}

impl Cell {
    /// The same text in both files.
    pub fn text(s: impl Into<String>) -> Self {
        let s = s.into();
        Self {
            csv: s.clone(),
            markdown: s,
        }
    }

    /// A number: full precision in the CSV, `precision` decimals in the
    /// Markdown; an empty cell when not finite.
    pub fn number(v: f64, precision: usize) -> Self {
        if !v.is_finite() {
            return Self::text("");
        }
        Self {
            csv: format!("{v}"),
            markdown: format!("{v:.precision$}"),
        }
    }

    /// A count.
    pub fn count(n: usize) -> Self {
        Self::text(n.to_string())
    }

    /// Different values for the two files.
    pub fn both(csv: impl Into<String>, markdown: impl Into<String>) -> Self {
        Self {
            csv: csv.into(),
            markdown: markdown.into(),
        }
    }
}

/// Columns and rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    columns: Vec<Column>,
    rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn new(columns: Vec<Column>) -> Self {
        Self {
            columns,
            rows: Vec::new(),
        }
    }

    /// Adds a row; it must have one cell per column (a programming error
    /// otherwise, so it panics naming both counts).
    pub fn push(&mut self, row: Vec<Cell>) {
        assert_eq!(
            row.len(),
            self.columns.len(),
            "a row of {} cells for {} columns",
            row.len(),
            self.columns.len()
        );
        self.rows.push(row);
    }

    pub fn rows(&self) -> usize {
        self.rows.len()
    }

    /// RFC 4180 CSV: a header line of the columns' CSV names, then the
    /// rows; a cell holding a comma, a quote or a line break is quoted.
    pub fn csv(&self) -> String {
        let quote = |s: &str| {
            if s.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.to_string()
            }
        };
        let mut out: Vec<String> = vec![self
            .columns
            .iter()
            .map(|c| quote(c.csv))
            .collect::<Vec<_>>()
            .join(",")];
        for row in &self.rows {
            out.push(
                row.iter()
                    .map(|c| quote(&c.csv))
                    .collect::<Vec<_>>()
                    .join(","),
            );
        }
        out.join("\n") + "\n"
    }

    /// A GitHub Markdown table; a `|` inside a cell is escaped.
    pub fn markdown(&self) -> String {
        let cell = |s: &str| s.replace('|', "\\|");
        let line = |cells: Vec<String>| format!("| {} |", cells.join(" | "));
        let mut out = vec![
            line(self.columns.iter().map(|c| cell(c.header)).collect()),
            format!(
                "|{}|",
                self.columns
                    .iter()
                    .map(|c| if c.numeric { "---:" } else { "---" })
                    .collect::<Vec<_>>()
                    .join("|")
            ),
        ];
        for row in &self.rows {
            out.push(line(row.iter().map(|c| cell(&c.markdown)).collect()));
        }
        out.join("\n") + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        let mut t = Table::new(vec![
            Column::text("arm", "arm"),
            Column::number("speed", "speed (m/s)"),
        ]);
        t.push(vec![Cell::text("a, b"), Cell::number(0.123456, 2)]);
        t.push(vec![Cell::text("x|y"), Cell::number(f64::NAN, 2)]);
        t
    }

    #[test]
    fn one_row_gives_the_same_columns_in_csv_and_markdown() {
        let t = table();
        assert_eq!(t.csv(), "arm,speed\n\"a, b\",0.123456\nx|y,\n");
        assert_eq!(
            t.markdown(),
            "| arm | speed (m/s) |\n|---|---:|\n| a, b | 0.12 |\n| x\\|y |  |\n"
        );
    }

    #[test]
    #[should_panic(expected = "a row of 1 cells for 2 columns")]
    fn a_short_row_is_refused() {
        table().push(vec![Cell::text("only one")]);
    }
}
