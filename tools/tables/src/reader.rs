//! A recording streamed into Arrow record batches, one table per topic.
//!
//! The file is read front to back through zcoach-recording's checked scanner, a record at a
//! time (a chunk at a time, decompressed), and
//! each topic's rows go to builders that are cut into a batch every `batch_rows` rows and at
//! every change of trial, so memory stays flat whatever the file's size and a batch never
//! spans two trials. Chunk CRCs are checked, so a corrupt chunk is an error, not wrong rows.

use crate::layout::{Column, LOG_TIME, Layout, Primitive};
use anyhow::{Context, Result, anyhow, bail};
use arrow::array::{
    ArrayRef, Float64Builder, Int64Builder, StringBuilder, UInt8Builder, UInt32Builder,
    UInt64Builder,
};
use arrow::record_batch::RecordBatch;
use mcap::records::Record;
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;
use std::sync::Arc;
use zcoach_recording::scan::{ScanError, Scanner};
use zcoach_schemas::topics;

/// Rows per batch unless told otherwise: a three-minute trial at 20 Hz is 3,600 ticks.
pub const BATCH_ROWS: usize = 8192;

/// The table index of a channel that is read past (the derived `viz/` channels).
const SKIPPED: usize = usize::MAX;

/// A batch of one topic's rows (all of one trial when the topic has a trial column).
#[derive(Debug, Clone)]
pub struct TopicBatch {
    pub topic: String,
    pub trial: Option<u32>,
    pub batch: RecordBatch,
}

/// Streams a recording's topics as record batches. Iterate it; the metadata and attachments
/// are filled in as their records go by (the logger writes them before the messages).
pub struct TableReader<R> {
    name: String,
    /// The records, or why there are none (not an MCAP file).
    scanner: Result<Scanner<BufReader<R>>, Option<ScanError>>,
    state: State,
    done: bool,
}

impl TableReader<File> {
    /// Opens a recording.
    pub fn open(path: &Path) -> Result<Self> {
        let file = File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
        let len = file
            .metadata()
            .with_context(|| format!("cannot read {}", path.display()))?
            .len();
        Ok(Self::new(file, len, &path.display().to_string()))
    }
}

impl<R: Read> TableReader<R> {
    /// A reader over any byte source of `len` bytes; `name` is what errors call it.
    pub fn new(source: R, len: u64, name: &str) -> Self {
        TableReader {
            name: name.to_string(),
            scanner: Scanner::from_reader(BufReader::with_capacity(1 << 16, source), len)
                .map_err(Some),
            state: State {
                batch_rows: BATCH_ROWS,
                ..State::default()
            },
            done: false,
        }
    }

    /// Cuts batches every `rows` rows instead of [`BATCH_ROWS`].
    pub fn with_batch_rows(mut self, rows: usize) -> Self {
        self.state.batch_rows = rows.max(1);
        self
    }

    pub fn metadata(&self) -> &BTreeMap<String, BTreeMap<String, String>> {
        &self.state.metadata
    }

    pub fn attachments(&self) -> &BTreeMap<String, Vec<u8>> {
        &self.state.attachments
    }

    /// Bytes of the file read so far.
    pub fn bytes_read(&self) -> u64 {
        self.scanner.as_ref().map(Scanner::offset).unwrap_or(0)
    }

    /// The topics seen so far with their Arrow schemas.
    pub fn schemas(&self) -> impl Iterator<Item = (&str, &Arc<arrow::datatypes::Schema>)> {
        self.state
            .tables
            .iter()
            .map(|t| (t.topic.as_str(), &t.layout.schema))
    }

    fn advance(&mut self) -> Result<()> {
        let scanner = match &mut self.scanner {
            Ok(s) => s,
            Err(e) => {
                self.done = true;
                let e = e.take().expect("reported once");
                return Err(anyhow!("{e}"));
            }
        };
        match scanner.next() {
            None => {
                self.done = true;
                if !scanner.finalised() {
                    bail!(
                        "truncated MCAP: no footer after byte {} (the recording was cut short; \
                         repair it with `zcoach mcap recover`)",
                        Scanner::offset(scanner)
                    );
                }
                self.state.finish()
            }
            Some(Err(e)) => {
                self.done = true;
                Err(anyhow!(
                    "corrupt MCAP: {e}; `zcoach mcap recover` copies what is readable"
                ))
            }
            Some(Ok(item)) => self.state.record(item.record),
        }
    }
}

impl<R: Read> Iterator for TableReader<R> {
    type Item = Result<TopicBatch>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(b) = self.state.ready.pop_front() {
                return Some(Ok(b));
            }
            if self.done {
                return None;
            }
            if let Err(e) = self.advance() {
                self.done = true;
                self.state.ready.clear();
                return Some(Err(e.context(self.name.clone())));
            }
        }
    }
}

#[derive(Default)]
struct State {
    batch_rows: usize,
    /// Schemas by id: (name, encoding, text).
    schemas: HashMap<u16, (String, String, String)>,
    /// Table index by channel id.
    channels: Vec<Option<usize>>,
    tables: Vec<TableBuilder>,
    ready: VecDeque<TopicBatch>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    attachments: BTreeMap<String, Vec<u8>>,
}

impl State {
    fn record(&mut self, record: Record<'_>) -> Result<()> {
        match record {
            Record::Schema { header, data } => {
                let text = String::from_utf8(data.into_owned())
                    .map_err(|_| anyhow!("schema {} is not UTF-8 text", header.name))?;
                self.schemas
                    .insert(header.id, (header.name, header.encoding, text));
            }
            Record::Channel(c) => {
                if self
                    .channels
                    .get(c.id as usize)
                    .is_some_and(Option::is_some)
                {
                    return Ok(());
                }
                if zcoach_recording::viz::is_derived(&c.topic) {
                    // Derived channels for viewers: their data is in the Z-COACH topics.
                    let slot = c.id as usize;
                    if self.channels.len() <= slot {
                        self.channels.resize(slot + 1, None);
                    }
                    self.channels[slot] = Some(SKIPPED);
                    return Ok(());
                }
                let Some((name, encoding, text)) = self.schemas.get(&c.schema_id) else {
                    bail!("channel {} has no schema (id {})", c.topic, c.schema_id);
                };
                if encoding != "ros2msg" || c.message_encoding != "cdr" {
                    bail!(
                        "channel {}: schema {name} is {encoding:?} with {:?} messages; \
                         Z-COACH tables read ros2msg schemas with cdr messages",
                        c.topic,
                        c.message_encoding
                    );
                }
                if let Some(expected) = zcoach_schemas::schema_name_of(&c.topic)
                    && expected != name
                {
                    bail!("channel {} has schema {name}, expected {expected}", c.topic);
                }
                let layout =
                    Layout::parse(name, text).with_context(|| format!("channel {}", c.topic))?;
                let index = match self.tables.iter().position(|t| t.topic == c.topic) {
                    Some(i) => i,
                    None => {
                        self.tables.push(TableBuilder::new(&c.topic, layout));
                        self.tables.len() - 1
                    }
                };
                let slot = c.id as usize;
                if self.channels.len() <= slot {
                    self.channels.resize(slot + 1, None);
                }
                self.channels[slot] = Some(index);
            }
            Record::Message { header, data } => {
                let Some(&Some(index)) = self.channels.get(header.channel_id as usize) else {
                    bail!("message on unknown channel id {}", header.channel_id);
                };
                if index == SKIPPED {
                    return Ok(());
                }
                let table = &mut self.tables[index];
                if let Some(batch) = table.push(&data, header.log_time, self.batch_rows)? {
                    self.ready.push_back(batch);
                }
            }
            Record::Metadata(m) => {
                self.metadata.insert(m.name, m.metadata);
            }
            Record::Attachment { header, data, .. } => {
                self.attachments.insert(header.name, data.into_owned());
            }
            _ => {}
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        if !self.tables.iter().any(|t| t.topic == topics::SIM_STATE) {
            bail!(
                "no {} channel: not a Z-COACH session recording",
                topics::SIM_STATE
            );
        }
        for t in &mut self.tables {
            if let Some(b) = t.cut()? {
                self.ready.push_back(b);
            }
        }
        Ok(())
    }
}

/// One builder per column.
enum Builder {
    U8(UInt8Builder),
    U32(UInt32Builder),
    U64(UInt64Builder),
    I64(Int64Builder),
    F64(Float64Builder),
    Text(StringBuilder),
}

impl Builder {
    fn new(p: Primitive) -> Self {
        match p {
            Primitive::U8 => Builder::U8(UInt8Builder::new()),
            Primitive::U32 => Builder::U32(UInt32Builder::new()),
            Primitive::U64 => Builder::U64(UInt64Builder::new()),
            Primitive::I64 => Builder::I64(Int64Builder::new()),
            Primitive::F64 => Builder::F64(Float64Builder::new()),
        }
    }

    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::U8(b) => Arc::new(b.finish()),
            Builder::U32(b) => Arc::new(b.finish()),
            Builder::U64(b) => Arc::new(b.finish()),
            Builder::I64(b) => Arc::new(b.finish()),
            Builder::F64(b) => Arc::new(b.finish()),
            Builder::Text(b) => Arc::new(b.finish()),
        }
    }
}

/// A coded field's text column: its builder and the labels by code.
type LabelColumn = (StringBuilder, Labels);

/// The labels of a coded field by code, looked up per row without a map.
struct Labels(Vec<Option<String>>);

impl Labels {
    fn new(labels: &BTreeMap<u64, String>) -> Self {
        let len = labels
            .keys()
            .max()
            .map_or(0, |m| *m as usize + 1)
            .min(1 << 16);
        let mut by_code = vec![None; len];
        for (code, name) in labels {
            if let Some(slot) = by_code.get_mut(*code as usize) {
                *slot = Some(name.clone());
            }
        }
        Labels(by_code)
    }

    fn get(&self, code: u64) -> Option<&str> {
        self.0.get(code as usize).and_then(|l| l.as_deref())
    }
}

/// A topic's rows being gathered.
struct TableBuilder {
    topic: String,
    layout: Layout,
    log_time: UInt64Builder,
    /// Per schema field: its builder and, for coded fields, the label column's builder with
    /// the labels by code.
    columns: Vec<(Option<Builder>, Option<LabelColumn>)>,
    rows: usize,
    /// Offset of the `uint32 trial` field, when the topic has one.
    trial_offset: Option<usize>,
    trial: Option<u32>,
}

const CDR_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

impl TableBuilder {
    fn new(topic: &str, layout: Layout) -> Self {
        let columns = layout
            .fields
            .iter()
            .map(|f| match &f.column {
                Column::Number { primitive, labels } => (
                    Some(Builder::new(*primitive)),
                    labels
                        .as_ref()
                        .map(|l| (StringBuilder::new(), Labels::new(l))),
                ),
                Column::Text { .. } => (Some(Builder::Text(StringBuilder::new())), None),
                Column::Skip { .. } => (None, None),
            })
            .collect();
        // coach/command is not split by trial: its last row is the end-of-session command,
        // numbered as the trial that never came, and a partition of its own would look like
        // one more trial. Its trial column stays.
        let trial_offset = layout
            .fields
            .iter()
            .filter(|_| topic != topics::COACH_COMMAND)
            .find(|f| {
                f.name == "trial"
                    && matches!(
                        f.column,
                        Column::Number {
                            primitive: Primitive::U32,
                            ..
                        }
                    )
            })
            .map(|f| f.offset);
        TableBuilder {
            topic: topic.to_string(),
            layout,
            log_time: UInt64Builder::new(),
            columns,
            rows: 0,
            trial_offset,
            trial: None,
        }
    }

    /// Appends one CDR message; returns a finished batch when the trial changed or the batch
    /// is full.
    fn push(
        &mut self,
        data: &[u8],
        log_time: u64,
        batch_rows: usize,
    ) -> Result<Option<TopicBatch>> {
        let need = 4 + self.layout.body_len;
        if data.len() < need || data[..4] != CDR_HEADER {
            bail!(
                "{}: message at log time {log_time} ns is not a little-endian CDR message of \
                 {need} bytes ({} bytes)",
                self.topic,
                data.len()
            );
        }
        let body = &data[4..];
        let trial = self
            .trial_offset
            .map(|o| u32::from_le_bytes(body[o..o + 4].try_into().expect("4 bytes")));
        let mut out = None;
        if self.rows > 0 && (trial != self.trial || self.rows >= batch_rows) {
            out = self.cut()?;
        }
        self.trial = trial;
        self.log_time.append_value(log_time);
        for (f, (builder, label)) in self.layout.fields.iter().zip(&mut self.columns) {
            let at = &body[f.offset..];
            let code = match builder {
                None => continue,
                Some(Builder::U8(b)) => {
                    b.append_value(at[0]);
                    at[0] as u64
                }
                Some(Builder::U32(b)) => {
                    let v = u32::from_le_bytes(at[..4].try_into().expect("4 bytes"));
                    b.append_value(v);
                    v as u64
                }
                Some(Builder::U64(b)) => {
                    let v = u64::from_le_bytes(at[..8].try_into().expect("8 bytes"));
                    b.append_value(v);
                    v
                }
                Some(Builder::I64(b)) => {
                    let v = i64::from_le_bytes(at[..8].try_into().expect("8 bytes"));
                    b.append_value(v);
                    v as u64
                }
                Some(Builder::F64(b)) => {
                    b.append_value(f64::from_le_bytes(at[..8].try_into().expect("8 bytes")));
                    0
                }
                Some(Builder::Text(b)) => {
                    let Column::Text { len } = f.column else {
                        unreachable!("text builders belong to text fields")
                    };
                    b.append_value(zcoach_schemas::text::unpack(&at[..len]));
                    0
                }
            };
            if let Some((lb, labels)) = label {
                match labels.get(code) {
                    Some(name) => lb.append_value(name),
                    None => lb.append_null(),
                }
            }
        }
        self.rows += 1;
        Ok(out)
    }

    /// The rows gathered so far as a batch (none when empty).
    fn cut(&mut self) -> Result<Option<TopicBatch>> {
        if self.rows == 0 {
            return Ok(None);
        }
        let mut arrays: Vec<ArrayRef> = vec![Arc::new(self.log_time.finish())];
        for (builder, label) in &mut self.columns {
            if let Some(b) = builder {
                arrays.push(b.finish());
            }
            if let Some((l, _)) = label {
                arrays.push(Arc::new(l.finish()));
            }
        }
        self.rows = 0;
        let batch = RecordBatch::try_new(self.layout.schema.clone(), arrays)
            .with_context(|| format!("{}: building its table", self.topic))?;
        debug_assert_eq!(batch.schema().field(0).name(), LOG_TIME);
        Ok(Some(TopicBatch {
            topic: self.topic.clone(),
            trial: self.trial,
            batch,
        }))
    }
}
