//! The page of a command's default output: a title, a summary of labelled facts, tables of rows
//! (laid out by comfy-table), notes and the files the command wrote.
//!
//! ```text
//! Limit cycles from the Hopf point, ζ = 0.39, β = 12, δ = 3
//!   Hopf point  q = 4.5244, ω = 2.2844, l1 = 3.2959e-4 (subcritical)
//!   grazing     q = 6.2011
//!
//!  q [-]   period [-]   …
//! ───────────────────────
//!  4.5244  2.7505       …
//!  358 points, 20 shown → /abs/path/cycles.json
//!
//! Files written:
//!   /abs/path/cycles.json
//! ```

use comfy_table::{CellAlignment, ColumnConstraint, Table};
use std::path::{Path, PathBuf};

/// Only a line under the header: no borders, no vertical lines (comfy-table's preset string,
/// component 5 and 6 are the header line and its intersections).
const HEADER_LINE_ONLY: &str = "     ──            ";

/// The rows of one table: headers with units (`q [-]`), cells already formatted, and the size
/// of the whole set when only representative rows are shown.
#[derive(Debug, Clone, Default)]
pub struct Rows {
    heading: Option<String>,
    headers: Vec<String>,
    body: Vec<Vec<String>>,
    whole: Option<(usize, String)>,
}

impl Rows {
    /// A table with these column headers.
    pub fn new<S: AsRef<str>>(headers: &[S]) -> Self {
        Rows {
            headers: headers.iter().map(|h| h.as_ref().to_string()).collect(),
            ..Rows::default()
        }
    }

    /// A line above the table.
    pub fn heading(mut self, text: impl Into<String>) -> Self {
        self.heading = Some(text.into());
        self
    }

    /// Appends a row.
    pub fn push(&mut self, cells: Vec<String>) {
        self.body.push(cells);
    }

    /// Says that the table shows some of `total` rows, all of which are in `where_all`
    /// (a file, or "--format csv"); printed as `N points, K shown → where_all`.
    pub fn of_total(mut self, total: usize, noun: &str, where_all: impl Into<String>) -> Self {
        if total > self.body.len() {
            self.whole = Some((total, format!("{noun} → {}", where_all.into())));
        }
        self
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.body.is_empty()
    }

    fn render(&self, out: &mut String) {
        if let Some(h) = &self.heading {
            out.push_str(h);
            out.push('\n');
        }
        let mut table = Table::new();
        table.load_preset(HEADER_LINE_ONLY);
        table.set_header(self.headers.clone());
        for row in &self.body {
            table.add_row(row.clone());
        }
        for column in table.column_iter_mut() {
            column.set_cell_alignment(CellAlignment::Left);
            column.set_constraint(ColumnConstraint::ContentWidth);
        }
        for line in table.lines() {
            out.push_str(line.trim_end());
            out.push('\n');
        }
        if let Some((total, text)) = &self.whole {
            out.push_str(&format!(" {total} {text} ({} shown)\n", self.body.len()));
        }
    }
}

enum Block {
    Table(Rows),
    Note(String),
}

/// A command's default output.
pub struct Page {
    title: String,
    facts: Vec<(String, String)>,
    blocks: Vec<Block>,
    files: Vec<PathBuf>,
}

impl Page {
    /// A page with this title (what was computed, at which parameters).
    pub fn new(title: impl Into<String>) -> Self {
        Page {
            title: title.into(),
            facts: Vec::new(),
            blocks: Vec::new(),
            files: Vec::new(),
        }
    }

    /// A summary line `label  text` (labels are aligned).
    pub fn fact(&mut self, label: &str, text: impl Into<String>) -> &mut Self {
        self.facts.push((label.to_string(), text.into()));
        self
    }

    /// A table; an empty one is left out (say why in a [`Page::note`]).
    pub fn table(&mut self, rows: Rows) -> &mut Self {
        if !rows.is_empty() {
            self.blocks.push(Block::Table(rows));
        }
        self
    }

    /// A line of its own after the summary (e.g. "no Hopf point for q in [0.1, 20]").
    pub fn note(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Note(text.into()));
        self
    }

    /// A file the command wrote (listed with its absolute path).
    pub fn file(&mut self, path: &Path) -> &mut Self {
        self.files.push(absolute(path));
        self
    }

    /// Files the command wrote, given as JSON strings (the `files` key of the outputs).
    pub fn files_of(&mut self, value: &serde_json::Value) -> &mut Self {
        if let Some(list) = value.get("files").and_then(|f| f.as_array()) {
            for f in list.iter().filter_map(|f| f.as_str()) {
                self.file(Path::new(f));
            }
        }
        self
    }

    /// The page as text.
    pub fn render(&self) -> String {
        let mut out = format!("{}\n", self.title);
        let width = self
            .facts
            .iter()
            .map(|(l, _)| l.chars().count())
            .max()
            .unwrap_or(0);
        for (label, text) in &self.facts {
            let pad = width - label.chars().count();
            out.push_str(&format!("  {label}{}  {text}\n", " ".repeat(pad)));
        }
        for block in &self.blocks {
            out.push('\n');
            match block {
                Block::Table(rows) => rows.render(&mut out),
                Block::Note(text) => {
                    out.push_str(text);
                    out.push('\n');
                }
            }
        }
        if !self.files.is_empty() {
            out.push_str("\nFiles written:\n");
            for f in &self.files {
                out.push_str(&format!("  {}\n", f.display()));
            }
        }
        out
    }
}

/// `path` made absolute against the working directory (as written; not resolved).
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn page_has_summary_table_and_files() {
        let mut rows = Rows::new(&["q [-]", "stable"]);
        rows.push(vec!["4.5244".into(), "no".into()]);
        let mut page = Page::new("T");
        page.fact("Hopf", "q = 4.5244")
            .fact("grazing", "none")
            .table(rows.of_total(358, "points", "/x/c.json"))
            .file(Path::new("/x/c.json"));
        let text = page.render();
        assert!(
            text.starts_with("T\n  Hopf     q = 4.5244\n  grazing  none\n"),
            "{text}"
        );
        assert!(text.contains("\n q [-]    stable\n"), "{text}");
        assert!(
            text.contains(" 358 points → /x/c.json (1 shown)\n"),
            "{text}"
        );
        assert!(text.ends_with("Files written:\n  /x/c.json\n"), "{text}");
    }

    #[test]
    fn empty_tables_are_left_out() {
        let mut page = Page::new("T");
        page.table(Rows::new(&["q [-]"])).note("no Hopf point");
        assert_eq!(page.render(), "T\n\nno Hopf point\n");
    }
}
