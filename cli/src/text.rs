//! Plain-text tables for terminal output, right-aligned numbers, as Design-Expert lays them out.

/// A table with a header row; the first column is left-aligned, the rest right-aligned.
#[derive(Debug, Default)]
pub struct TextTable {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl TextTable {
    /// A table with these column headings.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        TextTable { header: header.iter().map(|s| s.as_ref().to_string()).collect(), rows: Vec::new() }
    }

    /// Adds a row; missing cells are blank.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// Renders with two spaces between columns, indented by `indent` spaces.
    pub fn render(&self, indent: usize) -> String {
        let ncol = self.header.len();
        let mut width = vec![0usize; ncol];
        for r in std::iter::once(&self.header).chain(&self.rows) {
            for (i, c) in r.iter().enumerate().take(ncol) {
                width[i] = width[i].max(c.chars().count());
            }
        }
        let pad = " ".repeat(indent);
        let line = |r: &Vec<String>| {
            let mut s = pad.clone();
            for (i, w) in width.iter().enumerate() {
                let c = r.get(i).map(String::as_str).unwrap_or("");
                let n = c.chars().count();
                if i == 0 {
                    s.push_str(c);
                    s.push_str(&" ".repeat(w - n));
                } else {
                    s.push_str("  ");
                    s.push_str(&" ".repeat(w - n));
                    s.push_str(c);
                }
            }
            s.trim_end().to_string()
        };
        let mut out = line(&self.header);
        out.push('\n');
        out.push_str(&pad);
        out.push_str(&"-".repeat(width.iter().sum::<usize>() + 2 * (ncol - 1)));
        for r in &self.rows {
            out.push('\n');
            out.push_str(&line(r));
        }
        out.push('\n');
        out
    }
}

/// An optional number in Design-Expert format, blank when absent.
pub fn opt(x: Option<f64>) -> String {
    x.map(rsm::format::de).unwrap_or_default()
}

/// An optional p-value, blank when absent.
pub fn opt_p(x: Option<f64>) -> String {
    x.map(rsm::format::p_value).unwrap_or_default()
}
