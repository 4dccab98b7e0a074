//! Rows of a derived table (one serde struct per row, as a command prints them in CSV) made an
//! Arrow table: a column per field, in the struct's order (the CSV header's), its type from the
//! values (a number column is Float64, or
//! Int64 when every value is an integer; text is Utf8, true/false Boolean; null where absent).
//! So that an analysis's rows reach Parquet with the names and values its CSV has.

use anyhow::{Result, bail};
use arrow::array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field, Schema};
use serde::Serialize;
use serde_json::Value;
use std::sync::Arc;

/// The table of `rows` (at least one row; every row the same struct).
pub fn batch_of<T: Serialize>(rows: &[T]) -> Result<RecordBatch> {
    let values: Vec<serde_json::Map<String, Value>> = rows
        .iter()
        .map(|r| match serde_json::to_value(r)? {
            Value::Object(m) => Ok(m),
            other => bail!("a row must be a struct, got {other}"),
        })
        .collect::<Result<_>>()?;
    if values.is_empty() {
        bail!("no rows");
    }
    let mut fields = Vec::new();
    let mut columns: Vec<ArrayRef> = Vec::new();
    for name in field_order(&rows[0])? {
        let name = name.as_str();
        let column: Vec<&Value> = values
            .iter()
            .map(|r| r.get(name).unwrap_or(&Value::Null))
            .collect();
        let present = || column.iter().filter(|v| !v.is_null());
        let (dtype, array): (DataType, ArrayRef) =
            if present().all(|v| v.is_boolean()) && present().next().is_some() {
                (
                    DataType::Boolean,
                    Arc::new(column.iter().map(|v| v.as_bool()).collect::<BooleanArray>()),
                )
            } else if present().all(|v| v.is_i64() || v.is_u64()) && present().next().is_some() {
                (
                    DataType::Int64,
                    Arc::new(column.iter().map(|v| v.as_i64()).collect::<Int64Array>()),
                )
            } else if present().all(|v| v.is_number()) {
                (
                    DataType::Float64,
                    Arc::new(column.iter().map(|v| v.as_f64()).collect::<Float64Array>()),
                )
            } else if present().all(|v| v.is_string()) {
                (
                    DataType::Utf8,
                    Arc::new(column.iter().map(|v| v.as_str()).collect::<StringArray>()),
                )
            } else {
                bail!("column {name} mixes kinds of value");
            };
        fields.push(Field::new(name, dtype, true));
        columns.push(array);
    }
    Ok(RecordBatch::try_new(
        Arc::new(Schema::new(fields)),
        columns,
    )?)
}

/// The row's field names in the struct's order: the header the csv crate writes for it (a
/// JSON object keeps its keys sorted).
fn field_order<T: Serialize>(row: &T) -> Result<Vec<String>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(row)?;
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    Ok(r.headers()?.iter().map(str::to_string).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Row {
        name: String,
        n: u32,
        x: f64,
        maybe: Option<f64>,
        yes: bool,
    }

    #[test]
    fn rows_become_typed_columns_with_nulls_where_absent() {
        let rows = [
            Row {
                name: "T1".into(),
                n: 1,
                x: 0.5,
                maybe: None,
                yes: true,
            },
            Row {
                name: "T2".into(),
                n: 2,
                x: 2.0,
                maybe: Some(1.5),
                yes: false,
            },
        ];
        let b = batch_of(&rows).unwrap();
        let types: Vec<_> = b
            .schema()
            .fields()
            .iter()
            .map(|f| (f.name().clone(), f.data_type().clone()))
            .collect();
        assert_eq!(
            types,
            [
                ("name".to_string(), DataType::Utf8),
                ("n".to_string(), DataType::Int64),
                ("x".to_string(), DataType::Float64),
                ("maybe".to_string(), DataType::Float64),
                ("yes".to_string(), DataType::Boolean),
            ]
        );
        assert_eq!(b.column(3).null_count(), 1);
        assert!(batch_of::<Row>(&[]).is_err());
    }
}
