//! # zcoach-tables
//!
//! Z-COACH recordings as Arrow tables: one table per topic with the columns of the topic's
//! ros2msg schema (read from the file itself), streamed in batches so memory stays flat
//! ([`reader`]); a whole session's tables, the per-tick topics joined on tick and the trials
//! cut by the coach's events ([`session`]); and Parquet datasets partitioned by participant
//! and trial for pandas, polars, DuckDB or DataFusion ([`parquet_export`]), with an analysis's
//! rows as derived tables beside them ([`rows`]).
//!
//! ```no_run
//! let tables = zcoach_tables::Tables::read("P-05-sample.mcap".as_ref())?;
//! let ticks = tables.ticks()?; // x, y, speed, ..., student_steer, agent_steer, applied_steer
//! for span in tables.trials()? {
//!     let rows = zcoach_tables::session::rows_of_trial(&ticks, &span)?;
//!     println!("trial {}: {} ticks", span.trial, rows.num_rows());
//! }
//! # anyhow::Ok(())
//! ```

pub mod layout;
pub mod parquet_export;
pub mod reader;
pub mod rows;
pub mod session;

pub use arrow;
pub use reader::{TableReader, TopicBatch};
pub use session::{Tables, TrialSpan};
