//! A topic's columns, read from the ros2msg schema text the recording carries (not from the
//! Rust types), so that the tables are what any MCAP reader sees and a file is readable from
//! itself alone.
//!
//! The schema is a list of `TYPE NAME` lines of primitives and fixed arrays; comment lines of
//! the form `# NAME: 0 label, 1 label, ...` name the codes of field `NAME`, which then gets a
//! second, text column `NAME_name`. `uint8[N] participant` is NUL-padded text; arrays named
//! `reserved` are padding and are left out.

use anyhow::{Result, bail};
use arrow::datatypes::{DataType, Field, Schema};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The primitive of a column, with its CDR size (and alignment).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Primitive {
    U8,
    U32,
    U64,
    I64,
    F64,
}

impl Primitive {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "uint8" => Primitive::U8,
            "uint32" => Primitive::U32,
            "uint64" => Primitive::U64,
            "int64" => Primitive::I64,
            "float64" => Primitive::F64,
            _ => return None,
        })
    }

    pub fn size(self) -> usize {
        match self {
            Primitive::U8 => 1,
            Primitive::U32 => 4,
            Primitive::U64 | Primitive::I64 | Primitive::F64 => 8,
        }
    }

    fn data_type(self) -> DataType {
        match self {
            Primitive::U8 => DataType::UInt8,
            Primitive::U32 => DataType::UInt32,
            Primitive::U64 => DataType::UInt64,
            Primitive::I64 => DataType::Int64,
            Primitive::F64 => DataType::Float64,
        }
    }
}

/// What a schema field becomes.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// A number, with the labels of its codes when the schema names them.
    Number {
        primitive: Primitive,
        labels: Option<BTreeMap<u64, String>>,
    },
    /// `uint8[N]` text, NUL-padded.
    Text { len: usize },
    /// Padding: read past, not a column.
    Skip { len: usize },
}

/// One field of the schema at its offset in the CDR body.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldLayout {
    pub name: String,
    pub offset: usize,
    pub column: Column,
}

/// A schema's fields, with their offsets in the CDR body, and the Arrow schema of the table.
#[derive(Debug, Clone)]
pub struct Layout {
    pub fields: Vec<FieldLayout>,
    /// Bytes of the CDR body the fields span.
    pub body_len: usize,
    pub schema: Arc<Schema>,
}

/// Columns every table starts with: the message's log time (session time, ns).
pub const LOG_TIME: &str = "log_time_ns";

impl Layout {
    /// Parses a ros2msg schema text. Errors name the line and what is wrong with it.
    pub fn parse(schema_name: &str, text: &str) -> Result<Self> {
        let mut labels: BTreeMap<String, BTreeMap<u64, String>> = BTreeMap::new();
        let mut fields = Vec::new();
        let mut offset = 0usize;
        for (n, raw) in text.lines().enumerate() {
            let line = raw.trim();
            let at = || format!("schema {schema_name}, line {}: \"{line}\"", n + 1);
            if line.is_empty() {
                continue;
            }
            if let Some(comment) = line.strip_prefix('#') {
                if let Some((name, codes)) = parse_labels(comment) {
                    labels.insert(name, codes);
                }
                continue;
            }
            let mut words = line.split_whitespace();
            let (Some(ty), Some(name), None) = (words.next(), words.next(), words.next()) else {
                bail!("{}: expected \"TYPE NAME\"", at());
            };
            let (base, len) = match ty.split_once('[') {
                Some((base, rest)) => match rest.strip_suffix(']').map(str::parse::<usize>) {
                    Some(Ok(len)) => (base, Some(len)),
                    _ => bail!("{}: array length must be a fixed number", at()),
                },
                None => (ty, None),
            };
            let Some(primitive) = Primitive::parse(base) else {
                bail!("{}: unsupported type {base}", at());
            };
            offset = offset.next_multiple_of(primitive.size());
            let column = match len {
                None if name == "reserved" => Column::Skip {
                    len: primitive.size(),
                },
                None => Column::Number {
                    primitive,
                    labels: None,
                },
                Some(len) if primitive == Primitive::U8 && name == "reserved" => {
                    Column::Skip { len }
                }
                Some(len) if primitive == Primitive::U8 => Column::Text { len },
                Some(_) => bail!(
                    "{}: only uint8 arrays (text or padding) are supported",
                    at()
                ),
            };
            let size = match &column {
                Column::Number { primitive, .. } => primitive.size(),
                Column::Text { len } | Column::Skip { len } => *len,
            };
            fields.push(FieldLayout {
                name: name.to_string(),
                offset,
                column,
            });
            offset += size;
        }
        if fields.is_empty() {
            bail!("schema {schema_name} has no fields");
        }
        for f in &mut fields {
            if let Column::Number { labels: l, .. } = &mut f.column {
                *l = labels.remove(&f.name);
            }
        }
        let mut columns = vec![Field::new(LOG_TIME, DataType::UInt64, false)];
        for f in &fields {
            match &f.column {
                Column::Number { primitive, labels } => {
                    columns.push(Field::new(&f.name, primitive.data_type(), false));
                    if labels.is_some() {
                        columns.push(Field::new(label_column(&f.name), DataType::Utf8, true));
                    }
                }
                Column::Text { .. } => columns.push(Field::new(&f.name, DataType::Utf8, false)),
                Column::Skip { .. } => {}
            }
        }
        Ok(Layout {
            fields,
            body_len: offset,
            schema: Arc::new(Schema::new(columns)),
        })
    }

    /// Whether the table has a column `name`.
    pub fn has(&self, name: &str) -> bool {
        self.schema.column_with_name(name).is_some()
    }
}

/// The text column of a coded field.
pub fn label_column(field: &str) -> String {
    format!("{field}_name")
}

/// `NAME: 0 label, 1 label` (the labels may hold spaces, '/' and '-').
fn parse_labels(comment: &str) -> Option<(String, BTreeMap<u64, String>)> {
    let (name, rest) = comment.trim().split_once(':')?;
    let name = name.trim();
    if name.is_empty() || name.contains(char::is_whitespace) {
        return None;
    }
    let mut codes = BTreeMap::new();
    for item in rest.split(',') {
        let (code, label) = item.trim().split_once(' ')?;
        codes.insert(code.parse().ok()?, label.trim().to_string());
    }
    (!codes.is_empty()).then(|| (name.to_string(), codes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use zcoach_schemas::*;

    #[test]
    fn every_payload_layout_matches_its_rust_struct() {
        // The schema-derived body length is the struct's size, field offsets are CDR's.
        fn check<M: Message>() -> Layout {
            let l = Layout::parse(M::SCHEMA_NAME, M::SCHEMA).unwrap();
            assert_eq!(l.body_len, size_of::<M>(), "{}", M::SCHEMA_NAME);
            l
        }
        let state = check::<SimState>();
        assert_eq!(state.fields[0].name, "tick");
        assert_eq!(state.fields[2].offset, 16); // x after tick and run_tick
        check::<SimEvent>();
        check::<StudentInput>();
        check::<StudentTruth>();
        check::<AgentCommand>();
        check::<CoachEvent>();
        check::<CoachFeedback>();
        check::<SystemEvent>();
        let applied = check::<AppliedCommand>();
        assert!(applied.has("mode_name") && applied.has("skill_name"));
        let Column::Number {
            labels: Some(l), ..
        } = &applied
            .fields
            .iter()
            .find(|f| f.name == "mode")
            .unwrap()
            .column
        else {
            panic!("mode has labels")
        };
        assert_eq!(l[&1], "strong-sa");
        let command = check::<CoachCommand>();
        assert!(command.has("participant") && !command.has("reserved"));
        assert!(command.has("condition_name"));
    }

    #[test]
    fn bad_schemas_name_the_line() {
        let e = Layout::parse("t", "uint64 tick\nfloat32 x").unwrap_err();
        assert!(
            e.to_string().contains("line 2") && e.to_string().contains("float32"),
            "{e}"
        );
        let e = Layout::parse("t", "uint64").unwrap_err();
        assert!(e.to_string().contains("TYPE NAME"), "{e}");
        let e = Layout::parse("t", "float64[3] v").unwrap_err();
        assert!(e.to_string().contains("uint8 arrays"), "{e}");
        let e = Layout::parse("t", "uint8[n] v").unwrap_err();
        assert!(e.to_string().contains("fixed number"), "{e}");
        assert!(Layout::parse("t", "# only a comment").is_err());
    }
}
