//! Tables as data (issue 30, step 2): each column is declared once, with
//! its CSV name and its Markdown header, and every row holds one cell per
//! column; the same rows render to CSV and to Markdown, so the two files of
//! a table cannot list different columns.

/// One column: its CSV names (one, several: a value and its interval's
/// ends, or none: a Markdown-only column), its Markdown header (none: a
/// CSV-only column), and whether Markdown aligns it right (numbers) or
/// left (text).
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub csv: Vec<String>,
    pub header: Option<String>,
    pub numeric: bool,
}

impl Column {
    pub fn text(csv: &str, header: &str) -> Self {
        Self::split(&[csv], header, false)
    }

    pub fn number(csv: &str, header: &str) -> Self {
        Self::split(&[csv], header, true)
    }

    /// One Markdown column for several CSV columns (a value with its
    /// interval: `seeds_succeeded, seed_success_low, seed_success_high`).
    pub fn split(csv: &[&str], header: &str, numeric: bool) -> Self {
        Self {
            csv: csv.iter().map(|c| c.to_string()).collect(),
            header: Some(header.to_string()),
            numeric,
        }
    }

    /// A Markdown column with no CSV column (a table shown only).
    pub fn markdown_only(header: &str, numeric: bool) -> Self {
        Self {
            csv: Vec::new(),
            header: Some(header.to_string()),
            numeric,
        }
    }

    /// CSV columns with no Markdown column.
    pub fn csv_only(csv: &[&str]) -> Self {
        Self {
            csv: csv.iter().map(|c| c.to_string()).collect(),
            header: None,
            numeric: true,
        }
    }
}

/// A cell: what the CSV holds (full precision or a plain value; one value
/// per CSV name of its column) and what the Markdown shows (rounded, with
/// an interval or a note).
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub csv: Vec<String>,
    pub markdown: Option<String>,
}

impl Cell {
    /// The same text in both files.
    pub fn text(s: impl Into<String>) -> Self {
        let s = s.into();
        Self {
            csv: vec![s.clone()],
            markdown: Some(s),
        }
    }

    /// Several CSV values and one Markdown cell.
    pub fn split(csv: Vec<String>, markdown: impl Into<String>) -> Self {
        Self {
            csv,
            markdown: Some(markdown.into()),
        }
    }

    /// Markdown text only (a `Column::markdown_only`).
    pub fn markdown_only(markdown: impl Into<String>) -> Self {
        Self {
            csv: Vec::new(),
            markdown: Some(markdown.into()),
        }
    }

    /// CSV values only (a `Column::csv_only`).
    pub fn csv_only(csv: Vec<String>) -> Self {
        Self {
            csv,
            markdown: None,
        }
    }

    /// A number: full precision in the CSV, `precision` decimals in the
    /// Markdown; an empty cell when not finite.
    pub fn number(v: f64, precision: usize) -> Self {
        if !v.is_finite() {
            return Self::text("");
        }
        Self {
            csv: vec![format!("{v}")],
            markdown: Some(format!("{v:.precision$}")),
        }
    }

    /// A count.
    pub fn count(n: usize) -> Self {
        Self::text(n.to_string())
    }

    /// Different values for the two files.
    pub fn both(csv: impl Into<String>, markdown: impl Into<String>) -> Self {
        Self {
            csv: vec![csv.into()],
            markdown: Some(markdown.into()),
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

    /// Adds a row; it must have one cell per column, each with a value per
    /// CSV name and a Markdown text where the column has a header (a
    /// programming error otherwise, so it panics naming what differs).
    pub fn push(&mut self, row: Vec<Cell>) {
        assert_eq!(
            row.len(),
            self.columns.len(),
            "a row of {} cells for {} columns",
            row.len(),
            self.columns.len()
        );
        for (c, cell) in self.columns.iter().zip(&row) {
            assert_eq!(
                cell.csv.len(),
                c.csv.len(),
                "column {:?}: CSV values",
                c.csv
            );
            assert_eq!(
                cell.markdown.is_some(),
                c.header.is_some(),
                "column {:?}: Markdown text",
                c.header
            );
        }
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
        let line = |cells: Vec<&String>| {
            cells
                .into_iter()
                .map(|c| quote(c))
                .collect::<Vec<_>>()
                .join(",")
        };
        let mut out = vec![line(self.columns.iter().flat_map(|c| &c.csv).collect())];
        for row in &self.rows {
            out.push(line(row.iter().flat_map(|c| &c.csv).collect()));
        }
        out.join("\n") + "\n"
    }

    /// A GitHub Markdown table; a `|` inside a cell is escaped, an empty
    /// cell is `| |`.
    pub fn markdown(&self) -> String {
        let cell = |s: &str| s.replace('|', "\\|");
        let line = |cells: Vec<String>| {
            let mut l = String::from("|");
            for c in cells {
                if c.is_empty() {
                    l.push_str(" |");
                } else {
                    l.push_str(&format!(" {c} |"));
                }
            }
            l
        };
        let shown: Vec<&Column> = self.columns.iter().filter(|c| c.header.is_some()).collect();
        let mut out = vec![
            line(
                shown
                    .iter()
                    .filter_map(|c| c.header.as_deref())
                    .map(cell)
                    .collect(),
            ),
            format!(
                "|{}|",
                shown
                    .iter()
                    .map(|c| if c.numeric { "---:" } else { "---" })
                    .collect::<Vec<_>>()
                    .join("|")
            ),
        ];
        for row in &self.rows {
            out.push(line(
                row.iter()
                    .filter_map(|c| c.markdown.as_deref())
                    .map(cell)
                    .collect(),
            ));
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
            "| arm | speed (m/s) |\n|---|---:|\n| a, b | 0.12 |\n| x\\|y | |\n"
        );
    }

    #[test]
    #[should_panic(expected = "a row of 1 cells for 2 columns")]
    fn a_short_row_is_refused() {
        table().push(vec![Cell::text("only one")]);
    }
}
