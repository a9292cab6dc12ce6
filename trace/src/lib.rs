//! A recorded time series, [`Trace`]: named columns of `f64`, one row per sample, and its CSV
//! (the simulation's `results.csv`, the co-simulation master's recording); and [`csv`], the
//! one CSV writer every table of the project is written with.
//!
//! Both the simulation (`sim`) and the FMU importer's master record into a [`Trace`], so this
//! crate sits below both and depends on nothing (`docs/design.md §12`).

#![forbid(unsafe_code)]

pub mod csv;

use std::io::{self, Write};

/// A recorded time series: one row per sample, one named column per quantity, stored row by
/// row. Every row has one value per column.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    names: Vec<String>,
    /// The rows one after the other, `names.len()` values each.
    values: Vec<f64>,
}

impl Trace {
    /// An empty trace with these columns.
    pub fn new(names: Vec<String>) -> Trace {
        Trace {
            names,
            values: Vec::new(),
        }
    }

    /// The column names, in column order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The number of columns.
    pub fn width(&self) -> usize {
        self.names.len()
    }

    /// The number of rows (none without columns).
    pub fn len(&self) -> usize {
        self.values.len() / self.width().max(1)
    }

    /// Whether there is no row.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Appends a row: one value per column.
    ///
    /// # Panics
    /// If `row` does not have one value per column.
    pub fn push(&mut self, row: &[f64]) {
        assert_eq!(
            row.len(),
            self.width(),
            "a trace row needs one value per column"
        );
        self.values.extend_from_slice(row);
    }

    /// Appends a row of zeros and returns it, to be filled in place.
    pub fn push_zeros(&mut self) -> &mut [f64] {
        let start = self.values.len();
        self.values.resize(start + self.width(), 0.0);
        &mut self.values[start..]
    }

    /// Keeps the first `rows` rows.
    pub fn truncate(&mut self, rows: usize) {
        self.values.truncate(rows * self.width());
    }

    /// The rows, in order.
    pub fn rows(&self) -> std::slice::ChunksExact<'_, f64> {
        self.values.chunks_exact(self.width().max(1))
    }

    /// Row `i`, if there is one.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        self.rows().nth(i)
    }

    /// The index of the column `name`.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The values of the column `name`, in row order.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.position(name)?;
        Some(self.rows().map(|r| r[k]).collect())
    }

    /// CSV ([`csv`]): a header of the column names, then one record per row, each number in
    /// Rust's shortest form that reads back bit for bit (`{}`: plain notation, `inf`, `-inf`,
    /// `NaN`).
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        let mut header = String::new();
        csv::push_record(&mut header, &self.names);
        w.write_all(header.as_bytes())?;
        for row in self.rows() {
            for (k, x) in row.iter().enumerate() {
                // A number never needs quoting.
                if k > 0 {
                    w.write_all(b",")?;
                }
                write!(w, "{x}")?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    }

    /// [`Trace::write_csv`] into a string.
    pub fn to_csv(&self) -> String {
        let mut out = Vec::new();
        self.write_csv(&mut out)
            .expect("writing into a Vec cannot fail");
        String::from_utf8(out).expect("the CSV is built from UTF-8 strings")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn rows_columns_and_the_csv() {
        let mut t = Trace::new(names(&["t", "a,b", "y"]));
        assert!(t.is_empty());
        assert_eq!((t.len(), t.to_csv().as_str()), (0, "t,\"a,b\",y\n"));
        t.push(&[0.0, 1.5, -2.0]);
        let r = t.push_zeros();
        r[0] = 0.25;
        r[2] = f64::INFINITY;
        t.push(&[0.5, f64::NAN, 1e-7]);
        assert_eq!(t.len(), 3);
        assert_eq!(t.width(), 3);
        assert_eq!(t.row(1), Some(&[0.25, 0.0, f64::INFINITY][..]));
        assert_eq!(t.row(3), None);
        assert_eq!(t.column("t"), Some(vec![0.0, 0.25, 0.5]));
        assert_eq!(t.position("y"), Some(2));
        assert_eq!(t.column("z"), None);
        assert_eq!(
            t.to_csv(),
            "t,\"a,b\",y\n0,1.5,-2\n0.25,0,inf\n0.5,NaN,0.0000001\n"
        );
        t.truncate(1);
        assert_eq!(t.rows().collect::<Vec<_>>(), [&[0.0, 1.5, -2.0][..]]);
    }

    #[test]
    fn numbers_read_back_bit_for_bit() {
        let xs = [
            0.1,
            1.0 / 3.0,
            6.02e23,
            -5e-324,
            f64::MAX,
            12_800.0_f64.recip(),
        ];
        let mut t = Trace::new(names(&["x"]));
        for x in xs {
            t.push(&[x]);
        }
        let back: Vec<f64> = t
            .to_csv()
            .lines()
            .skip(1)
            .map(|l| l.parse().unwrap())
            .collect();
        assert_eq!(
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }

    #[test]
    #[should_panic(expected = "one value per column")]
    fn a_row_of_the_wrong_width_is_refused() {
        Trace::new(names(&["t", "y"])).push(&[0.0]);
    }

    #[test]
    fn a_trace_without_columns_has_no_rows() {
        let mut t = Trace::new(Vec::new());
        t.push(&[]);
        assert!(t.is_empty() && t.rows().next().is_none());
        assert_eq!(t.len(), 0);
        assert_eq!(t.to_csv(), "\n");
    }
}
