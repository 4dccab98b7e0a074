-- The tables of a Z-COACH study corpus in DuckDB (issue 24). Make the corpus with
--   zcoach export parquet --study STUDY_DIR... --out CORPUS
-- then, from the corpus directory (the paths below are relative to it):
--   cd CORPUS && duckdb -c ".read queries/duckdb_tables.sql" -c ".read queries/table2_means.sql"
-- The participant (and for corners the trial) is a Hive partition column, from the folder
-- names (participant=P-01/...). The queries in table2_means.sql and skill_agreement.sql use
-- only these four table names and standard SQL, so the same files run in DataFusion or Spark
-- once the four tables are registered there (scripts/check_study_sql.py does it for
-- DataFusion).
CREATE OR REPLACE VIEW trials AS
  SELECT * FROM read_parquet('trials/*/*.parquet', hive_partitioning = true);
CREATE OR REPLACE VIEW stages AS
  SELECT * FROM read_parquet('stages/*/*.parquet', hive_partitioning = true);
CREATE OR REPLACE VIEW participants AS
  SELECT * FROM read_parquet('participants/*/*.parquet', hive_partitioning = true);
CREATE OR REPLACE VIEW corners AS
  SELECT * FROM read_parquet('corners/*/*/*.parquet', hive_partitioning = true);
