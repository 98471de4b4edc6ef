//! A results CSV (contract: first column `time`, then `<instance>.<variable>`) held by column.

use std::path::Path;

use anyhow::{Context, Result};

/// Column-major numeric table; every column has the same length.
#[derive(Debug, Clone, Default)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    /// Build from named columns (synthetic gaits of the tests).
    #[cfg(test)]
    pub fn from_columns(columns: Vec<(String, Vec<f64>)>) -> Result<Self> {
        let len = columns.first().map_or(0, |(_, c)| c.len());
        if let Some((name, _)) = columns.iter().find(|(_, c)| c.len() != len) {
            anyhow::bail!("column {name} has a different length from the others");
        }
        let (names, columns) = columns.into_iter().unzip();
        Ok(Self { names, columns })
    }

    pub fn read_csv(path: &Path) -> Result<Self> {
        let file =
            std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
        Self::read_from(file).with_context(|| format!("cannot read {}", path.display()))
    }

    pub fn read_from(reader: impl std::io::Read) -> Result<Self> {
        let mut csv = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(reader);
        let names: Vec<String> = csv.headers()?.iter().map(str::to_owned).collect();
        let mut columns = vec![Vec::new(); names.len()];
        for (row, record) in csv.records().enumerate() {
            let record = record?;
            for (col, field) in record.iter().enumerate() {
                let value = parse_number(field)
                    .with_context(|| format!("row {}, column {}", row + 2, names[col]))?;
                columns[col].push(value);
            }
        }
        Ok(Self { names, columns })
    }

    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column names, `time` first.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    pub fn get(&self, name: &str) -> Option<&[f64]> {
        let index = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[index])
    }

    pub fn require(&self, name: &str) -> Result<&[f64]> {
        self.get(name)
            .with_context(|| format!("results table has no column `{name}`"))
    }
}

/// FMI Booleans may be recorded as `true`/`false`; everything else must be a number.
fn parse_number(field: &str) -> Result<f64> {
    match field {
        "true" => Ok(1.0),
        "false" => Ok(0.0),
        _ => field
            .parse()
            .with_context(|| format!("`{field}` is not a number")),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Write `table` in the contract's CSV layout (the master's job in production).
    pub fn write_csv(table: &Table, path: &Path) {
        let mut csv = csv::Writer::from_path(path).unwrap();
        csv.write_record(&table.names).unwrap();
        for row in 0..table.len() {
            csv.write_record(table.columns.iter().map(|c| c[row].to_string()))
                .unwrap();
        }
        csv.flush().unwrap();
    }

    #[test]
    fn reads_columns_by_name() {
        let text = "time,plant.ankle_angle\n0,0.1\n0.001,0.2\n";
        let table = Table::read_from(text.as_bytes()).unwrap();
        assert_eq!(table.len(), 2);
        assert_eq!(table.get("plant.ankle_angle"), Some(&[0.1, 0.2][..]));
        assert!(table.require("plant.heel_force").is_err());
    }

    #[test]
    fn rejects_non_numbers() {
        assert!(Table::read_from("time\nabc\n".as_bytes()).is_err());
    }
}
